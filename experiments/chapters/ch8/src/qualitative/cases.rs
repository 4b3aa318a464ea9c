//! The cases of chapter 8 (a pair, training or not, where it starts, its
//! obstacles), what a crossing unit returns, where an obstacle is placed,
//! and the small readings of attempts that the tables, figures and notes
//! share.

use serde::{Deserialize, Serialize};

use model::{Model, Obstacle, ObstacleKind, Terrain, Walker};
use skills::crossing::{Trial, TrialEnd, TrialStep};
use skills::modify::Modification;

use super::params::{QualitativeParams, TransferWalk};

/// One obstacle of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSpec {
    pub kind: ObstacleKind,
    /// Fence or step height (m), slope gradient; not read for trenches.
    pub height: f64,
    pub width: f64,
    /// e.g. `fence 8 mm`.
    pub label: String,
    /// The fence height in mm for the metric (fences only).
    pub height_mm: f64,
}

/// One experiment of chapter 8: a pair, training or not, where it starts,
/// and the obstacles it tries in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub name: String,
    pub pair: usize,
    pub training: bool,
    pub gap_m: f64,
    pub transfer: bool,
    pub obstacles: Vec<ObstacleSpec>,
    /// The thesis's figure it reproduces, e.g. `8.8`.
    pub figure: String,
}

/// The cases with a `qualitative/*` metric: (case, metric key).
pub const METRIC_CASES: [(&str, &str); 8] = [
    ("strong-no-training", "strong_no_training"),
    ("strong-training", "strong_training"),
    ("weak-no-training", "weak_no_training"),
    ("weak-closer-5mm", "weak_closer_5mm"),
    ("weak-further-5mm", "weak_further_5mm"),
    ("strong-further-5mm", "strong_further_5mm"),
    ("strong-transfer", "strong_transfer"),
    ("weak-transfer", "weak_transfer"),
];

/// Every case, in the order the stage runs and reports them.
pub(super) fn cases(p: &QualitativeParams) -> Vec<Case> {
    let fences: Vec<ObstacleSpec> = p
        .fence_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Wall,
            height: h,
            width: 0.0,
            label: format!("fence {} mm", fmt_mm(h)),
            height_mm: (1e6 * h).round() / 1e3,
        })
        .collect();
    let mut kinds: Vec<ObstacleSpec> = p
        .step_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Step,
            height: h,
            width: 1.0,
            label: format!(
                "step {} mm {}",
                fmt_mm(h.abs()),
                if h >= 0.0 { "up" } else { "down" }
            ),
            height_mm: f64::NAN,
        })
        .collect();
    kinds.push(ObstacleSpec {
        kind: ObstacleKind::Ditch,
        height: 0.0,
        width: p.trench_width_m,
        label: format!("trench {} mm", fmt_mm(p.trench_width_m)),
        height_mm: f64::NAN,
    });
    kinds.extend(p.slope_gradients.iter().map(|&g| ObstacleSpec {
        kind: ObstacleKind::Slope,
        height: g,
        width: 0.0,
        label: format!("slope {g}"),
        height_mm: f64::NAN,
    }));
    let case = |name: &str,
                pair,
                training,
                gap_m,
                transfer,
                obstacles: &Vec<ObstacleSpec>,
                figure: &str| Case {
        name: name.into(),
        pair,
        training,
        gap_m,
        transfer,
        obstacles: obstacles.clone(),
        figure: figure.into(),
    };
    let (g, s) = (p.gap_m, p.shift_m);
    vec![
        case("strong-no-training", 0, false, g, false, &fences, "8.8"),
        case("weak-no-training", 1, false, g, false, &fences, "8.9"),
        case("strong-training", 0, true, g, false, &fences, "8.10"),
        case("weak-training", 1, true, g, false, &fences, "8.11"),
        case("weak-closer-5mm", 1, true, g - s, false, &fences, "8.12"),
        case(
            "weak-further-5mm",
            1,
            true,
            g + s,
            false,
            &fences,
            "8.13-8.14",
        ),
        case("strong-closer-5mm", 0, true, g - s, false, &fences, ""),
        case("strong-further-5mm", 0, true, g + s, false, &fences, ""),
        case("strong-transfer", 0, true, g, true, &fences, "8.16"),
        case("weak-transfer", 1, true, g, true, &fences, "8.17"),
        case("strong-obstacles", 0, false, g, false, &kinds, ""),
        case("weak-obstacles", 1, false, g, false, &kinds, ""),
    ]
}

/// `m` metres as millimetres, to the micrometre.
pub(super) fn fmt_mm(m: f64) -> String {
    format!("{}", (1e6 * m).round() / 1e3)
}

/// One obstacle tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    pub obstacle: usize,
    pub terrain: Terrain,
    pub beyond_x: f64,
    pub trial: Trial,
    /// Repertoire size when the attempt started.
    pub repertoire: u64,
    /// Transfer: the walk toward the obstacle, which stood from its start.
    pub approach: Approach,
}

/// A transfer attempt's walk toward its standing obstacle (8.2.3); empty
/// for the other cases.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// The step ends, and what walked each step.
    pub ends: Vec<Walker>,
    pub by: Vec<TransferWalk>,
    /// Why the walk stopped where it did (the controller failed, the next
    /// step would reach the obstacle, the step limit).
    pub stop: Option<String>,
    /// Whether it stopped because the next step would reach the obstacle.
    pub reached: bool,
}

/// A unit's output: its attempts, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossOutput {
    pub attempts: Vec<Attempt>,
}

/// Places obstacle `o` `gap_m` ahead of the front foot of `start`.
pub fn place(model: &Model, start: &Walker, o: &ObstacleSpec, gap_m: f64) -> (Terrain, f64) {
    let front = start.foot[0].max(start.free_foot(model)[0]);
    let x = front + gap_m;
    let ob = Obstacle {
        kind: o.kind,
        x,
        height: o.height,
        width: o.width,
    };
    let beyond = ob.beyond_x();
    (
        Terrain {
            obstacles: vec![ob],
        },
        beyond,
    )
}

/// A path's modifications by name, in order.
pub(super) fn mods(path: &[Modification]) -> String {
    path.iter().map(|m| m.name()).collect::<Vec<_>>().join(" ")
}

/// What a case crossed of its fences, mm (0: none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FenceReach {
    /// 8.2's "crosses fences of up to h": the largest h such that every
    /// fence tried of height ≤ h was crossed with both legs (the thesis's
    /// metric).
    pub up_to: f64,
    /// The highest fence crossed with both legs, lower ones crossed or not
    /// (a departure row).
    pub both: f64,
    /// The highest fence with at least one leg across (a departure row).
    pub one: f64,
}

/// The largest h such that every fence of `fences` ((height mm, crossed))
/// of height ≤ h was crossed; 0 when the lowest was not.
pub(super) fn crossed_up_to(fences: &[(f64, bool)]) -> f64 {
    let mut sorted = fences.to_vec();
    // A failure at a height comes before a crossing at the same height.
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut up_to = 0.0;
    for (h, crossed) in sorted {
        if !crossed {
            break;
        }
        up_to = h;
    }
    up_to
}

/// What `case`'s attempts crossed of its fences ([`FenceReach`]).
pub(super) fn fence_reach(case: &Case, attempts: &[&Attempt]) -> FenceReach {
    let (both, one) = highest(case, attempts);
    let fences: Vec<(f64, bool)> = attempts
        .iter()
        .map(|a| {
            (
                case.obstacles[a.obstacle].height_mm,
                a.trial.end == TrialEnd::Crossed,
            )
        })
        .filter(|(h, _)| h.is_finite())
        .collect();
    FenceReach {
        up_to: crossed_up_to(&fences),
        both,
        one,
    }
}

/// Highest fence crossed with both legs, and with at least one, mm (0: none).
fn highest(case: &Case, attempts: &[&Attempt]) -> (f64, f64) {
    let mut both: f64 = 0.0;
    let mut one: f64 = 0.0;
    for at in attempts {
        let h = case.obstacles[at.obstacle].height_mm;
        if !h.is_finite() {
            continue;
        }
        if at.trial.end == TrialEnd::Crossed {
            both = both.max(h);
        }
        if at.trial.most_feet_across >= 1 {
            one = one.max(h);
        }
    }
    (both, one)
}

/// What a step executed: `gait k` (the repertoire's k-th, from 1) or its
/// modifications in order.
pub(super) fn step_used(s: &TrialStep) -> String {
    if s.candidate.path.is_empty() {
        format!("gait {}", s.candidate.origin + 1)
    } else {
        mods(&s.candidate.path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::BipedState;
    use skills::crossing::Trial;

    /// An attempt at obstacle `obstacle` that ended `end`.
    fn planted(obstacle: usize, end: TrialEnd, feet: u8) -> Attempt {
        let start = Walker::at_origin(BipedState::at_rest([0.0; 5]));
        Attempt {
            obstacle,
            terrain: Terrain::flat(),
            beyond_x: 0.0,
            trial: Trial {
                start,
                steps: Vec::new(),
                failed_search: None,
                end,
                most_feet_across: feet,
            },
            repertoire: 2,
            approach: Approach::default(),
        }
    }

    /// The weak pair failing at 2 mm and crossing 10 mm: "crosses fences
    /// of up to" 0 mm (the thesis's metric), 10 mm the highest crossed
    /// (the departure row), 12 mm with one leg.
    #[test]
    fn a_case_that_fails_the_lowest_fence_crosses_fences_of_up_to_0() {
        let case = cases(&QualitativeParams::default())
            .into_iter()
            .find(|c| c.name == "weak-no-training")
            .unwrap();
        let h = |k: usize| case.obstacles[k].height_mm;
        assert_eq!((h(0), h(4), h(5)), (2.0, 10.0, 12.0));
        let atts = [
            planted(0, TrialEnd::NoExecutableGait, 1),
            planted(1, TrialEnd::Crossed, 2),
            planted(4, TrialEnd::Crossed, 2),
            planted(5, TrialEnd::StepLimit, 1),
        ];
        let refs: Vec<&Attempt> = atts.iter().collect();
        let r = fence_reach(&case, &refs);
        assert_eq!(r.up_to, 0.0);
        assert_eq!(r.both, 10.0);
        assert_eq!(r.one, 12.0);
        // Crossing 2 mm as well: up to 10 (6 and 8 mm were not tried).
        let mut atts = atts;
        atts[0] = planted(0, TrialEnd::Crossed, 2);
        let refs: Vec<&Attempt> = atts.iter().collect();
        assert_eq!(fence_reach(&case, &refs).up_to, 10.0);
    }

    /// 8.2's "crosses fences of up to h": a case that fails at 2 mm and
    /// crosses 10 mm crosses fences of up to 0 mm, whatever it crosses
    /// higher up.
    #[test]
    fn every_fence_up_to_h_is_crossed() {
        let planted = [
            (2.0, false),
            (4.0, true),
            (6.0, true),
            (8.0, false),
            (10.0, true),
        ];
        assert_eq!(crossed_up_to(&planted), 0.0);
        let from_2 = [(2.0, true), (4.0, true), (6.0, false), (8.0, true)];
        assert_eq!(crossed_up_to(&from_2), 4.0);
        // Order of the attempts does not matter.
        let shuffled = [(8.0, true), (4.0, true), (6.0, false), (2.0, true)];
        assert_eq!(crossed_up_to(&shuffled), 4.0);
        let all = [(2.0, true), (4.0, true)];
        assert_eq!(crossed_up_to(&all), 4.0);
        // A height tried twice counts only if both crossed.
        let twice = [(2.0, true), (4.0, true), (4.0, false), (6.0, true)];
        assert_eq!(crossed_up_to(&twice), 2.0);
        assert_eq!(crossed_up_to(&[]), 0.0);
    }
}
