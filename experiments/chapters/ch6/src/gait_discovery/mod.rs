//! 6.3: discovering gaits in the 200-step walks.
//!
//! Every walk that completed the step search's long walk is replayed; each
//! of its steps is measured by how close its end comes back to its start
//! (the inner-state distance of 6.3.1) and how far it moves. Walks are
//! ranked by regularity (the mean evaluation at their step ends) and
//! displacement; the named gaits are the most linear step of the most
//! regular walk, the most regular forward (backward) walk, and the fastest
//! forward (backward) walk.
//!
//! Its files: this one holds the parameters ([`GaitDiscoveryParams`]), what
//! the experiment reads of the manifest ([`Inputs`]), the stage [`Rank`]
//! and [`EXPERIMENT`]; `select` picks the named gaits and the candidate
//! pool; `tables`, `figures` and `notes` are what the gather writes.

mod figures;
mod notes;
mod select;
mod tables;

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Command, Model, ModelParams, Terrain, Walker};
use skills::gaits::{Direction, GaitLibrary, LIBRARY_FILE, distance, inner};
use skills::search::SearchParams;
use skills::walks::WalkRecord;
use stage::{Artifacts, Document, Experiment, StageKey, StageOutput, TypedStage, erase};

/// What `gait-discovery` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub step_search: super::step_search::StepSearchParams,
    pub gait_discovery: GaitDiscoveryParams,
}

/// Executions of a named gait in its animation, at most.
const ANIMATED_EXECUTIONS: u64 = 40;

model::params! {
    pub struct GaitDiscoveryParams {
        /// Searches whose long walks are ranked (their walks come from
        /// step-search, which must run them).
        searches: Vec<String> = vec!["gaitfarm".into(), "gaitfarm-backward".into()];
        /// A step moves "forward" or "backward" when it covers at least this, m.
        min_step_m: f64 = 0.005, real(0.0, 0.3);
        /// Steps of more slices are not made into gaits (6.3.1 tries 3^n
        /// changes per motor; the thesis's steps had about 5 slices).
        max_slices: u64 = 8, count(1, 10);
        /// Most linear steps of each walk offered to the candidate pool.
        steps_per_walk: u64 = 3, count(1, 1000);
        /// Candidate gaits (the most linear steps of all walks) whose
        /// linearisation 6.3.1's statistics are taken over.
        candidates: u64 = 40, count(0, 10_000);
        /// Steps of each named gait's walk drawn as stick figures (6.6-6.8).
        figure_steps: u64 = 3, count(0, 50);
    }
    check(p, c, step_searches: &[String]) {
        for (i, s) in p.searches.iter().enumerate() {
            c.custom(
                &format!("searches[{i}]"),
                step_searches.contains(s),
                &format!("`{s}` is not one of step-search.searches, so it has no walks"),
            );
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: GaitDiscoveryParams,
    model: ModelParams,
    /// (search name, its 27 commands' torques).
    searches: Vec<(String, Vec<[f64; 3]>)>,
    /// The long walks: (index into `searches`, start posture, record).
    walks: Vec<(usize, [f64; 5], WalkRecord)>,
    long_steps: u64,
}

/// One step of a walk that could become a gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepCandidate {
    pub step: u64,
    /// Before the exchange.
    pub start: BipedState,
    pub commands: Vec<[f64; 3]>,
    /// Inner-state distance of the step's end from its start.
    pub distance: f64,
    /// Forward displacement, m.
    pub dx: f64,
}

/// A replayed walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkStats {
    pub search: u32,
    pub cell: u64,
    pub steps: u64,
    /// Mean evaluation at the step ends (regularity: lower is more regular).
    pub mean_end_evaluation: f64,
    /// Net forward displacement per step, m.
    pub forward_per_step_m: f64,
    /// Mean inner-state distance of a step's end from its start.
    pub mean_step_distance: f64,
    /// Its most linear steps in its own direction, most linear first.
    pub best: Vec<StepCandidate>,
}

#[derive(Debug)]
pub struct Rank;

/// The torques of a search's 27 commands.
pub fn command_torques(model: &ModelParams, search: &SearchParams) -> Vec<[f64; 3]> {
    let mut torques = model.torques;
    if let Some(n) = search.neutral_nm {
        torques.neutral_nm = n;
    }
    Command::all(&torques).iter().map(|c| c.u).collect()
}

impl TypedStage for Rank {
    type Inputs = Inputs;
    type Context = Context;
    type Output = WalkStats;
    const KEY: StageKey = StageKey {
        experiment: "gait-discovery",
        stage: "rank",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let lib = a.walks.as_ref().expect("step-search runs first");
        let starts = a
            .start_positions
            .as_ref()
            .expect("start-positions runs first");
        let q_of = |cell: u64| starts.feasible().find(|s| s.0 == cell).map(|s| s.1);
        let params = &m.gait_discovery;
        let mut searches = Vec::new();
        let mut walks = Vec::new();
        for name in &params.searches {
            let si = searches.len();
            searches.push((name.clone(), command_torques(&m.model, &m.searches[name])));
            for w in lib.of(name) {
                if w.steps >= m.step_search.max_steps
                    && let Some(q) = q_of(w.cell)
                {
                    walks.push((si, q, w.clone()));
                }
            }
        }
        Context {
            params: params.clone(),
            model: m.model,
            searches,
            walks,
            long_steps: m.step_search.max_steps,
        }
    }
    fn units(c: &Context) -> u64 {
        c.walks.len() as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> WalkStats {
        let (si, q, record) = &c.walks[unit as usize];
        let torques = &c.searches[*si].1;
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let mut w = record.first(&model, Walker::at_origin(BipedState::at_rest(*q)));
        let mut steps = Vec::with_capacity(record.commands.len());
        for (k, step) in record.commands.iter().enumerate() {
            let before = w;
            let commands: Vec<[f64; 3]> = step.iter().map(|&i| torques[i as usize]).collect();
            w = w.exchange(&model);
            for &u in &commands {
                w = Walker {
                    state: model.step(&w.state, Command { u }),
                    ..w
                };
            }
            let dx = w.free_foot(&model)[0] - before.free_foot(&model)[0];
            let d = distance(
                &inner(&model, &terrain, &before),
                &inner(&model, &terrain, &w),
            );
            steps.push(StepCandidate {
                step: k as u64,
                start: before.state,
                commands,
                distance: d,
                dx,
            });
        }
        let n = steps.len().max(1) as f64;
        let forward = steps.iter().map(|s| s.dx).sum::<f64>() / n;
        let mean_d = steps.iter().map(|s| s.distance).sum::<f64>() / n;
        let sign = Direction::of(forward).sign();
        let mut best: Vec<StepCandidate> = steps
            .into_iter()
            .filter(|s| {
                s.dx * sign >= c.params.min_step_m && s.commands.len() as u64 <= c.params.max_slices
            })
            .collect();
        // Stable: ties keep step order.
        best.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        best.truncate(c.params.steps_per_walk as usize);
        WalkStats {
            search: *si as u32,
            cell: record.cell,
            steps: record.steps,
            mean_end_evaluation: record.evaluations.iter().sum::<f64>()
                / record.evaluations.len().max(1) as f64,
            forward_per_step_m: forward,
            mean_step_distance: mean_d,
            best,
        }
    }
    fn gather(
        c: &Context,
        walks: Vec<WalkStats>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let table = tables::walks_table(&c.searches, &walks);
        let usable: Vec<&WalkStats> = walks.iter().filter(|w| !w.best.is_empty()).collect();
        let (gaits, missing) = select::named_gaits(c, &usable);
        out.notes.extend(missing);
        let pool = select::pool(c, &usable, &gaits);
        let candidates = select::candidates(c, &pool);
        let model = Model::new(c.model);
        let gait_table = tables::gaits_table(&model, &c.searches, &usable, &gaits);
        out.notes.push(notes::library(
            walks.len(),
            c.long_steps,
            gaits.len(),
            candidates.len(),
            select::span(&pool, candidates.len()),
        ));
        out.animations.extend(figures::animations(&model, &gaits));
        out.figures.extend(figures::walk_strips(
            &model,
            &c.searches,
            &c.walks,
            c.params.figure_steps,
            &gaits,
        ));
        out.figures
            .push(figures::ranking(c.searches.iter().map(|(n, _)| n), &walks));
        out.tables.push(gait_table);
        out.tables.push(table);
        let lib = GaitLibrary::new(c.model.dt_s, gaits);
        out.documents.push(Document {
            name: LIBRARY_FILE.into(),
            text: lib.to_toml(),
        });
        artifacts.gaits = Some(lib);
        artifacts.gait_candidates = Some(candidates);
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "gait-discovery",
    section: "6.3",
    requires: &["step-search"],
    stages: &[erase::<Rank>()],
    method: "Every walk of the searches named in `gait-discovery.searches` that completed the long \
             walk is replayed command by command. Each step is measured by the Euclidean distance of \
             its end from its start in the 7-D inner state space (the five angles, foot and hip \
             height over the leg length) and by its forward displacement. A walk's regularity is \
             its mean evaluation at the step ends (lower is more regular), its speed its net \
             displacement per step. Named gaits: `most-regular` from the most regular walk; \
             `regular-forward` (`-backward`) from the walk of that direction with the best sum of \
             regularity rank and speed rank; `fast-forward` (`-backward`) from the fastest. The \
             gait is that walk's most linear step in the walk's direction that moves at least \
             `min-step-m` and has at most `max-slices` slices: its start posture and rates (before \
             the exchange) and its torques. The thesis combines regularity and displacement \
             without saying how; the rank sum is gaitfarm's reading. The backward gaits come from \
             `gaitfarm-backward`, gaitfarm's search with a -12 mm step goal, since the forward \
             goal never walks backward. The most linear steps of all walks form the candidate pool \
             over which `linearise` reports its statistics.",
};

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(search: u32, cell: u64, e: f64, fwd: f64) -> WalkStats {
        WalkStats {
            search,
            cell,
            steps: 4,
            mean_end_evaluation: e,
            forward_per_step_m: fwd,
            mean_step_distance: 0.01,
            best: vec![StepCandidate {
                step: 1,
                start: BipedState::at_rest([0.0, 0.1, -0.05, 0.02, -0.02]),
                commands: vec![[0.0, 0.657, 0.0]; 4],
                distance: e,
                dx: fwd,
            }],
        }
    }

    fn context() -> Context {
        Context {
            params: GaitDiscoveryParams {
                figure_steps: 0,
                ..GaitDiscoveryParams::default()
            },
            model: ModelParams::default(),
            searches: vec![("f".into(), vec![]), ("b".into(), vec![])],
            walks: vec![],
            long_steps: 4,
        }
    }

    fn gather(walks: Vec<WalkStats>) -> (GaitLibrary, StageOutput) {
        let mut a = Artifacts::default();
        let mut out = StageOutput::default();
        Rank::gather(&context(), walks, &mut a, &mut out);
        (a.gaits.unwrap(), out)
    }

    #[test]
    fn the_named_gaits_come_from_the_walks_the_ranking_names() {
        let (lib, _) = gather(vec![
            stats(0, 1, 0.05, 0.010),  // regular, slow forward
            stats(0, 2, 0.50, 0.030),  // fast forward, irregular
            stats(0, 3, 0.10, 0.020),  // second on both
            stats(1, 4, 0.01, -0.011), // the most regular of all, backward
            stats(1, 5, 0.40, -0.025),
        ]);
        let cell = |n: &str| lib.get(n).map(|g| g.cell);
        assert_eq!(cell("most-regular"), Some(4));
        assert_eq!(cell("fast-forward"), Some(2));
        assert_eq!(cell("fast-backward"), Some(5));
        // Rank sums 0+2, 2+0, 1+1 tie; regularity breaks the tie.
        assert_eq!(cell("regular-forward"), Some(1));
        assert_eq!(cell("regular-backward"), Some(4));
        assert_eq!(lib.get("fast-backward").unwrap().search, "b");
        assert_eq!(
            lib.get("fast-backward").unwrap().direction,
            Direction::Backward
        );
    }

    #[test]
    fn a_direction_no_walk_took_has_no_gaits_and_says_so() {
        let (lib, out) = gather(vec![stats(0, 1, 0.05, 0.010)]);
        assert!(lib.get("regular-backward").is_none());
        assert!(lib.get("fast-backward").is_none());
        assert_eq!(lib.gaits.len(), 3);
        assert!(out.notes.iter().any(|n| n.contains("backward")));
        let (empty, _) = gather(vec![]);
        assert!(empty.gaits.is_empty());
    }
}
