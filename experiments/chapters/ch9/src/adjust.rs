//! Stage `adjust` (9.2.3, 9.2.4): the boundary adjuster, one round per
//! stage round; each round's units are its candidate box sets, each
//! walking the test crossings in order until it has walked them all or can
//! no longer reach the score it needs; its score the number that succeed.
//! The last round writes the adjusted boxes (`obstacle-spaces.toml`).

use serde::{Deserialize, Serialize};

use model::Model;
use model::base::rng::UnitRng;
use skills::obstacle_space::{
    BoundEntry, BoxEntry, OBSTACLE_SPACES_FILE, OBSTACLE_SPACES_FORMAT, ObstacleBox,
    ObstacleSpaces, OverlapCuts,
};
use skills::obstacle_walk::{
    Course, DIMS, DISTANCE, FOOT_HEIGHT, OBSTACLE_HEIGHT, OBSTACLE_WIDTH,
    VirtualEvaluationArtifacts, WalkSetup,
};
use stage::{Artifacts, Document, StageKey, StageOutput, Table, TypedStage, Value};

use crate::common::walk_setup;
use crate::params::{EXPERIMENT_NAME, Inputs};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdjustContext {
    pub walk: WalkSetup,
    pub candidates: Vec<Vec<ObstacleBox>>,
    pub tests: Vec<Course>,
    /// The least score a candidate needs ([`Adjuster::needed`](skills::obstacle_space::Adjuster::needed)).
    pub needed: u64,
}

/// One candidate's test crossings: how many it crossed of those it walked
/// (it stops when it can no longer reach the score it needs, so a score
/// below that is a lower bound).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Scored {
    pub score: u64,
    pub walked: u64,
}

#[derive(Debug)]
pub struct Adjust;

impl TypedStage for Adjust {
    type Inputs = Inputs;
    type Context = AdjustContext;
    type Output = Scored;
    const KEY: StageKey = StageKey {
        experiment: EXPERIMENT_NAME,
        stage: "adjust",
    };
    const REPEATS: bool = true;

    fn prepare(m: &Inputs, a: &Artifacts) -> AdjustContext {
        let v = a.virtual_evaluation.as_ref();
        AdjustContext {
            walk: walk_setup(m, a, v),
            candidates: v.map(|v| v.adjuster.candidates()).unwrap_or_default(),
            tests: v.map(|v| v.tests.clone()).unwrap_or_default(),
            needed: v.map_or(0, |v| v.adjuster.needed()),
        }
    }

    fn units(c: &AdjustContext) -> u64 {
        c.candidates.len() as u64
    }

    /// One candidate's test crossings, in order, until it has crossed them
    /// all or can no longer reach `needed`.
    fn run_unit(c: &AdjustContext, unit: u64, _rng: &mut UnitRng) -> Scored {
        let model = Model::new(c.walk.model);
        let set = &c.candidates[unit as usize];
        let n = c.tests.len() as u64;
        let mut s = Scored {
            score: 0,
            walked: 0,
        };
        for course in &c.tests {
            if s.score + (n - s.walked) < c.needed {
                break;
            }
            s.walked += 1;
            s.score += u64::from(
                c.walk
                    .walk(&model, &course.terrain, set, course.goal_x)
                    .crossed(),
            );
        }
        s
    }

    fn again(a: &Artifacts) -> bool {
        a.virtual_evaluation
            .as_ref()
            .is_some_and(|v| !v.adjuster.done() && v.adjuster.rounds < v.max_rounds)
    }

    fn gather(c: &AdjustContext, outputs: Vec<Scored>, a: &mut Artifacts, out: &mut StageOutput) {
        let Some(v) = a.virtual_evaluation.as_mut() else {
            return;
        };
        if !c.candidates.is_empty() {
            let scores: Vec<u64> = outputs.iter().map(|s| s.score).collect();
            v.adjuster.advance(&scores);
            v.history.push([
                c.candidates.len() as u64,
                scores.iter().copied().max().unwrap_or(0),
                v.adjuster.boxes.len() as u64,
                outputs.iter().map(|s| s.walked).sum(),
            ]);
        }
        if Self::again(a) {
            return;
        }
        let v = a.virtual_evaluation.as_ref().expect("checked above");
        adjusted_outputs(v, out);
    }
}

fn bound_text(b: &ObstacleBox) -> String {
    b.bounds
        .iter()
        .map(|x| {
            let (scale, unit) = match x.dim {
                FOOT_HEIGHT | DISTANCE | OBSTACLE_WIDTH => (1000.0, " mm"),
                OBSTACLE_HEIGHT => (1000.0, " mm"),
                _ => (1.0, ""),
            };
            format!(
                "{:.3}{unit} ≥ {} ≥ {:.3}{unit}",
                x.hi * scale,
                DIMS[x.dim],
                x.lo * scale
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The tables, note and file of the adjusted boxes.
fn adjusted_outputs(v: &VirtualEvaluationArtifacts, out: &mut StageOutput) {
    let boxes = boxes_table(v);
    let rounds = rounds_table(v);
    out.notes.push(adjuster_note(v));
    out.tables.extend([boxes, rounds]);
    out.documents.push(Document {
        name: OBSTACLE_SPACES_FILE.into(),
        text: obstacle_spaces(v).to_toml(),
    });
}

/// The boxes before and after adjustment, and 9.4.1's as the thesis
/// prints them.
fn boxes_table(v: &VirtualEvaluationArtifacts) -> Table {
    let mut boxes = Table::new(
        "virtual-evaluation-boxes",
        &["when", "vef", "planes", "bounds"],
    );
    for (when, set) in [("before", &v.initial), ("after", &v.adjuster.boxes)] {
        for b in set {
            boxes.push(vec![
                Value::Text(when.into()),
                Value::Text(b.vef.to_string()),
                Value::Int(2 * b.bounds.len() as i64),
                Value::Text(bound_text(b)),
            ]);
        }
    }
    // 9.4.1's boxes, as the thesis prints them (distances and heights in mm).
    for (when, vef, planes, bounds) in [
        (
            "thesis-before",
            "(000+0)",
            14,
            "42 ≥ distance ≥ -34 mm; 7.3 ≥ foot-height ≥ -1.0 mm; 0.04 ≥ eta ≥ -0.11; 0.12 ≥ zeta ≥ \
             -0.04; 0.01 ≥ theta ≥ -0.11; 0.16 ≥ psi ≥ 0.04; -0.05 ≥ phi ≥ -0.12",
        ),
        (
            "thesis-after",
            "(000+0)",
            4,
            "25 ≥ distance ≥ -6 mm; -0.04 ≥ eta ≥ -0.11",
        ),
        (
            "thesis-before",
            "(000-0)",
            14,
            "9 ≥ distance ≥ -34 mm; 1.6 ≥ foot-height ≥ -1.6 mm; 0.02 ≥ eta ≥ -0.08; 0.07 ≥ zeta ≥ \
             0.01; 0.01 ≥ theta ≥ -0.11; 0.1 ≥ psi ≥ -0.03; -0.11 ≥ phi ≥ -0.12",
        ),
        ("thesis-after", "(000-0)", 2, "-6 ≥ distance ≥ -34 mm"),
    ] {
        boxes.push(vec![
            Value::Text(when.into()),
            Value::Text(vef.into()),
            Value::Int(planes),
            Value::Text(bounds.into()),
        ]);
    }
    boxes
}

/// The adjuster's rounds: candidates, best score, boxes and test walks.
fn rounds_table(v: &VirtualEvaluationArtifacts) -> Table {
    let mut rounds = Table::new(
        "virtual-evaluation-rounds",
        &[
            "round",
            "candidates",
            "units",
            "best_score",
            "tests",
            "boxes",
            "test_walks",
        ],
    );
    for (i, [cands, best, nboxes, walks]) in v.history.iter().enumerate() {
        rounds.push(vec![
            Value::Int(i as i64 + 1),
            Value::Int(*cands as i64),
            Value::Int(*cands as i64),
            Value::Int(*best as i64),
            Value::Int(v.tests.len() as i64),
            Value::Int(*nboxes as i64),
            Value::Int(*walks as i64),
        ]);
    }
    rounds
}

/// The note of the adjustment: its rounds, test crossings and score.
fn adjuster_note(v: &VirtualEvaluationArtifacts) -> String {
    let a = &v.adjuster;
    format!(
        "The boundary adjuster took {} rounds ({}) with {} test crossings per candidate ({} walked: \
         a candidate stops at the failure that leaves it short of the score it needs); its boxes \
         score {} of {} and are {} box(es) after adjustment (from {}), {} overlapping pair(s) \
         left. Removing a whole box {} (`remove-boxes = {}`; 9.2.3 only adjusts bounds and \
         drops dimensions); overlaps were cut with `overlap-cuts = \"{}\"` ({}).",
        a.rounds,
        if a.done() {
            "converged"
        } else {
            "stopped at `max-rounds`"
        },
        v.tests.len(),
        v.history.iter().map(|h| h[3]).sum::<u64>(),
        a.score.unwrap_or(0),
        v.tests.len(),
        a.boxes.len(),
        v.initial.len(),
        a.overlaps_left(),
        if a.removes_boxes() {
            "was a candidate, gaitfarm's departure"
        } else {
            "was not a candidate"
        },
        a.removes_boxes(),
        a.overlap_cuts().name(),
        match a.overlap_cuts() {
            OverlapCuts::Best => {
                "gaitfarm's departure: the cut that crosses most, even when fewer than before"
            }
            OverlapCuts::Unaffected => {
                "9.2.4's reading: only a cut with which the crossings stay as many as before"
            }
        },
    )
}

/// The file of the adjusted boxes.
fn obstacle_spaces(v: &VirtualEvaluationArtifacts) -> ObstacleSpaces {
    ObstacleSpaces {
        format: OBSTACLE_SPACES_FORMAT,
        dimensions: DIMS.iter().map(|d| (*d).to_owned()).collect(),
        threshold_rad: v.threshold,
        rounds: v.adjuster.rounds,
        converged: v.adjuster.done(),
        boxes: v
            .adjuster
            .boxes
            .iter()
            .map(|b| BoxEntry {
                vef: b.vef.to_string(),
                bounds: b
                    .bounds
                    .iter()
                    .map(|x| BoundEntry {
                        dimension: DIMS[x.dim].into(),
                        min: x.lo,
                        max: x.hi,
                    })
                    .collect(),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacle_spaces_round_trip_through_toml() {
        let v = ObstacleSpaces {
            format: OBSTACLE_SPACES_FORMAT,
            dimensions: DIMS.iter().map(|d| (*d).to_owned()).collect(),
            threshold_rad: 0.03,
            rounds: 3,
            converged: true,
            boxes: vec![BoxEntry {
                vef: "(000+0)".into(),
                bounds: vec![BoundEntry {
                    dimension: "distance".into(),
                    min: -0.006,
                    max: 0.025,
                }],
            }],
        };
        let back: ObstacleSpaces = toml::from_str(&v.to_toml()).unwrap();
        assert_eq!(back, v);
    }
}
