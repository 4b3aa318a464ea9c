//! The protocol 7.1 and 7.2 share, for either controller:
//!
//! * `trajectories` (figures 7.1-7.4, 7.7-7.10): the controlled gait from its
//!   own start, and from another start after 0, 1 and 2 search steps toward
//!   the gait's start; deviation statistics per slice.
//! * `starts` (figures 7.5, 7.6, 7.11): every start cell that leans the
//!   gait's way, after n = 0..N search steps toward the gait's start.
//! * `procedure` (7.1's last paragraph): from every start cell, search in
//!   the gait's direction until the biped leans that way, then a few steps
//!   toward the gait's start, then control.

mod procedure;
mod starts;
mod trajectories;

pub use procedure::{Procedure, ProcedureOutcome};
pub use starts::{StartOutcome, Starts, Try, spearman};
pub use trajectories::{Stats, Trajectories, TrajectoryOutput};

use serde::{Deserialize, Serialize};

use model::{BipedState, Model, ModelParams, Terrain, Walker};
use skills::control::{ControlledRun, Controller, Plant, Track, run_controlled};
use skills::gaits::{Direction, Gait, GaitLibrary, inner};
use skills::search::SearchParams;
use skills::search::weights_for;
use stage::{Artifacts, StageOutput};

model::params! {
    /// `[control]`: what both controllers are tested on, and how.
    pub struct ControlParams {
        /// The gait to control, by name in the gait library; when the run
        /// found no such gait, the first present of [`GAIT_PREFERENCE`].
        gait: String = "regular-forward".into();
        /// Executions a controlled gait must survive to count as controlled.
        repetitions: u64 = 50, count(1, 100_000);
        /// Search steps toward the gait's start tried before control (0..=N).
        search_steps: u64 = 5, count(0, 100);
        /// The whole procedure: steps toward the gait's start after it leans
        /// the gait's way.
        procedure_steps: u64 = 3, count(0, 100);
        /// The whole procedure: at most this many steps of the direction search.
        direction_steps: u64 = 5, count(0, 100);
        /// The search that walks toward the gait's start (its goal replaced by
        /// that posture) and, for a forward gait, in the gait's direction.
        search: String = "gaitfarm-capture".into();
        /// The direction search for a backward gait.
        backward_search: String = "gaitfarm-backward".into();
        /// Bins of the evaluation-value histogram (Fig. 7.6).
        histogram_bins: u64 = 10, count(1, 1000);
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.custom("gait", !p.gait.is_empty(), "names a gait");
        for (field, name) in [
            ("search", &p.search),
            ("backward-search", &p.backward_search),
        ] {
            c.custom(
                field,
                searches.contains_key(name),
                &format!("no search `{name}` in [searches]"),
            );
        }
    }
}

/// The gaits tried, in order, when `[control] gait` is missing from the run.
pub const GAIT_PREFERENCE: [&str; 5] = [
    "regular-forward",
    "most-regular",
    "fast-forward",
    "regular-backward",
    "fast-backward",
];

/// The gait `name` of a library, else the first present of
/// [`GAIT_PREFERENCE`].
pub fn pick<'a>(name: &str, lib: &'a GaitLibrary) -> Option<&'a Gait> {
    std::iter::once(name)
        .chain(GAIT_PREFERENCE)
        .find_map(|n| lib.get(n))
}

/// The gait to control: `[control] gait`, else the first present of
/// [`GAIT_PREFERENCE`].
/// The motors' range for `gait` (the hard limit of every controller):
/// the torques of codes 0 and 9 (8.1.2) of its search's code table.
pub fn torque_range(
    model: &ModelParams,
    searches: &std::collections::BTreeMap<String, SearchParams>,
    gait: &Gait,
) -> skills::step_feedback::TorqueRange {
    skills::codes::CodeTable::new(model, searches.get(&gait.search).and_then(|s| s.neutral_nm))
        .range()
}

pub fn choose_gait(p: &ControlParams, a: &Artifacts) -> Result<Gait, String> {
    let lib = a
        .gaits
        .as_ref()
        .ok_or("the run has no gait library (no gait was found)")?;
    pick(&p.gait, lib)
        .cloned()
        .ok_or_else(|| format!("the gait library has no gait `{}` nor any fallback", p.gait))
}

/// Whether a posture leans the gait's way: its η has the sign of the
/// gait's direction (η > 0: the hip ahead of the support foot).
pub fn leans(direction: Direction, q: &[f64; 5]) -> bool {
    q[3] * direction.sign() > 0.0
}

/// What a study needs, once a gait and a controller exist.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Setup {
    pub gait: Gait,
    pub controller: Controller,
    /// The search toward the gait's start, and its weights.
    pub toward: SearchParams,
    pub toward_weights: [f64; 7],
    /// The search in the gait's direction, and its weights.
    pub direction: SearchParams,
    pub direction_weights: [f64; 7],
    pub direction_name: String,
    /// Every feasible start cell, and those that lean the gait's way.
    pub feasible: Vec<(u64, [f64; 5])>,
    pub candidates: Vec<(u64, [f64; 5])>,
    /// The motors' range for the gait ([`torque_range`]).
    pub torque_range_nm: skills::step_feedback::TorqueRange,
    /// The candidate nearest the gait's start in the inner state space:
    /// the "different start" of figures 7.2-7.4.
    pub example: Option<u64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyContext {
    pub control: ControlParams,
    pub model: ModelParams,
    /// The setup, or why the study cannot run.
    pub setup: Result<Setup, String>,
}

/// What distinguishes the two controllers' studies.
pub trait Kind: Send + Sync + 'static {
    const EXPERIMENT: &'static str;
    /// Thesis figures: own start, another start after 0, 1, 2 search
    /// steps; controllable after n steps; the evaluation histogram.
    const FIGURES: [&'static str; 6];
    /// A metric of the share of candidates controllable within n steps.
    const STEPS_METRIC: Option<(&'static str, u64)>;
    /// Whether the candidates and the procedure's success rate are
    /// this experiment's metrics.
    const PROCEDURE_METRICS: bool;
    /// What the thesis reports for the whole procedure, as a note's
    /// parenthesis (empty when it reports nothing).
    const PROCEDURE_THESIS: &'static str;
    /// What the experiment reads of the manifest.
    type Inputs: 'static;
    /// The part of the inputs every control study reads.
    fn study(inputs: &Self::Inputs) -> &StudyInputs;
    /// The controller, or why there is none.
    fn controller(inputs: &Self::Inputs, a: &Artifacts) -> Result<Controller, String>;
}

/// What every control study reads of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyInputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, SearchParams>,
    pub control: ControlParams,
}

/// The thesis's manifest.
impl Default for StudyInputs {
    fn default() -> Self {
        StudyInputs {
            model: Default::default(),
            searches: skills::search::default_searches(),
            control: Default::default(),
        }
    }
}

fn prepare<K: Kind>(inputs: &K::Inputs, a: &Artifacts) -> StudyContext {
    let m = K::study(inputs);
    let p = m.control.clone();
    let setup = (|| {
        let controller = K::controller(inputs, a)?;
        let gait = choose_gait(&p, a)?;
        let starts = a
            .start_positions
            .as_ref()
            .ok_or("the run has no start positions")?;
        let feasible: Vec<(u64, [f64; 5])> = starts.feasible().collect();
        let candidates: Vec<(u64, [f64; 5])> = feasible
            .iter()
            .copied()
            .filter(|(_, q)| leans(gait.direction, q))
            .collect();
        let model = Model::new(m.model);
        let terrain = Terrain::flat();
        let target = inner(&model, &terrain, &gait.walker());
        let example = candidates
            .iter()
            .map(|&(cell, q)| {
                let w = Walker::at_origin(BipedState::at_rest(q));
                let d = skills::gaits::distance(&target, &inner(&model, &terrain, &w));
                (d, cell)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, c)| c);
        let direction_name = match gait.direction {
            Direction::Forward => p.search.clone(),
            Direction::Backward => p.backward_search.clone(),
        };
        let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
        let (toward, direction) = (&m.searches[&p.search], &m.searches[&direction_name]);
        Ok(Setup {
            torque_range_nm: torque_range(&m.model, &m.searches, &gait),
            controller,
            toward_weights: weights_for(&toward.weights, survival),
            toward: toward.clone(),
            direction_weights: weights_for(&direction.weights, survival),
            direction: direction.clone(),
            direction_name,
            gait,
            feasible,
            candidates,
            example,
        })
    })();
    StudyContext {
        control: p,
        model: m.model,
        setup,
    }
}

impl Setup {
    /// The robot: the model, its motors limited to the gait's range.
    pub fn plant(&self) -> Plant {
        Plant {
            torque_range_nm: Some(self.torque_range_nm),
            ..Plant::default()
        }
    }
}

/// The start walker of a cell.
fn start_of(q: [f64; 5]) -> Walker {
    Walker::at_origin(BipedState::at_rest(q))
}

/// One controlled run from `start` (a posture before its exchange).
fn control(c: &StudyContext, s: &Setup, start: Walker, record: bool) -> ControlledRun {
    let model = Model::new(c.model);
    let track = Track::of(&model, &s.gait);
    run_controlled(
        &model,
        &Terrain::flat(),
        &track,
        Some(&s.controller),
        &s.plant(),
        start,
        c.control.repetitions,
        record,
    )
}

fn failure_name(r: &ControlledRun) -> String {
    r.failure.map_or("none".into(), |f| f.name())
}

/// `word` or `words` for a count.
pub fn plural(n: u64, word: &str) -> String {
    if n == 1 {
        word.to_owned()
    } else {
        format!("{word}s")
    }
}

/// A figure's name stem from a thesis figure number: `7.1` -> `fig7-1`.
fn fig(n: &str) -> String {
    format!("fig{}", n.replace('.', "-"))
}

fn no_setup(c: &StudyContext, out: &mut StageOutput) -> bool {
    if let Err(why) = &c.setup {
        out.notes.push(format!("Not run: {why}."));
        return true;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use skills::gaits::testing::gait_from_walk;

    #[test]
    fn spearman_is_one_for_a_monotone_relation_and_minus_one_reversed() {
        let up: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, (i * i) as f64)).collect();
        assert!((spearman(&up) - 1.0).abs() < 1e-12);
        let down: Vec<(f64, f64)> = up.iter().map(|&(x, y)| (x, -y)).collect();
        assert!((spearman(&down) + 1.0).abs() < 1e-12);
        // Ties get their mean rank; no spread is undefined.
        assert!(spearman(&[(1.0, 2.0), (1.0, 3.0)]).is_nan());
    }

    #[test]
    fn a_start_leans_the_gaits_way_when_its_eta_has_the_directions_sign() {
        let q = |eta| [0.0, 0.0, 0.0, eta, 0.0];
        assert!(leans(Direction::Forward, &q(0.02)));
        assert!(!leans(Direction::Forward, &q(-0.02)));
        assert!(leans(Direction::Backward, &q(-0.02)));
        assert!(!leans(Direction::Forward, &q(0.0)));
    }

    #[test]
    fn a_missing_gait_falls_back_in_order_of_preference() {
        let g = |name: &str| Gait {
            name: name.into(),
            ..gait_from_walk(189, 3)
        };
        let lib = GaitLibrary::new(0.04, vec![g("fast-backward"), g("most-regular")]);
        assert_eq!(pick("regular-forward", &lib).unwrap().name, "most-regular");
        assert_eq!(pick("fast-backward", &lib).unwrap().name, "fast-backward");
        assert!(pick("x", &GaitLibrary::new(0.04, vec![])).is_none());
    }
}
