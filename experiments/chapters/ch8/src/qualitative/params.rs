//! The experiment's parameters (`[qualitative]`), the transfer walk's
//! options, what the experiment reads of the manifest, and the names of
//! the two pairs.

use serde::{Deserialize, Serialize};

use model::ModelParams;
use model::base::check::Checker;
use skills::crossing::{CrossingParams, TrainingKeeps};
use skills::lift::LiftParams;
use skills::search::SearchParams;
use skills::step_feedback::GaitfarmControlParams;

/// The experiment's parameters (`[qualitative]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct QualitativeParams {
    /// The search over gaits for foot height that makes the strong and
    /// weak pairs.
    pub lift: LiftParams,
    /// The crossing search (8.2).
    pub crossing: CrossingParams,
    /// Which gaits training keeps (8.2.2).
    pub training_keeps: TrainingKeeps,
    /// Fence heights tried, m (8.2: 2 to 20 mm).
    pub fence_heights_m: Vec<f64>,
    /// The obstacle's near edge ahead of the front foot at the start, m.
    pub gap_m: f64,
    /// "5 mm closer" and "5 mm further away" (8.2.2), m.
    pub shift_m: f64,
    /// Transfer (8.2.3): how the biped walks toward the obstacle before it
    /// crosses, for how many steps, and the search it falls back on where
    /// the controller cannot hold the gait.
    pub transfer_walk: TransferWalk,
    pub transfer_search: String,
    pub transfer_steps: u64,
    /// Every other obstacle kind: steps (m, negative: down), trenches
    /// (width, m) and slopes (gradients).
    pub step_heights_m: Vec<f64>,
    pub trench_width_m: f64,
    pub slope_gradients: Vec<f64>,
    /// The start of the thesis's example gait (8.1.2, figure 8.1): θ ψ φ η
    /// ζ as printed, read as degrees.
    pub example_start_deg: [f64; 5],
    /// Climb for lifting gaits from gait discovery's candidate steps too,
    /// not only from the named forward gaits.
    pub candidate_bases: bool,
}

impl Default for QualitativeParams {
    fn default() -> Self {
        QualitativeParams {
            lift: LiftParams::default(),
            crossing: CrossingParams::default(),
            training_keeps: TrainingKeeps::Executed,
            fence_heights_m: vec![
                0.002, 0.004, 0.006, 0.008, 0.01, 0.012, 0.014, 0.016, 0.018, 0.02,
            ],
            gap_m: 0.006,
            shift_m: 0.005,
            transfer_walk: TransferWalk::Controller,
            transfer_search: "gaitfarm".into(),
            transfer_steps: 3,
            step_heights_m: vec![0.01, -0.01],
            trench_width_m: 0.005,
            slope_gradients: vec![0.1, -0.1],
            example_start_deg: [-2.5, 5.0, -4.8, -0.2, -6.0],
            candidate_bases: true,
        }
    }
}

impl QualitativeParams {
    pub fn check(
        &self,
        c: &mut Checker,
        searches: &std::collections::BTreeMap<String, SearchParams>,
    ) {
        c.section("qualitative.lift", |c| self.lift.check(c));
        c.section("qualitative.crossing", |c| self.crossing.check(c));
        c.count("fence-heights-m", self.fence_heights_m.len() as u64, 1, 100);
        for (i, h) in self.fence_heights_m.iter().enumerate() {
            c.real(&format!("fence-heights-m[{i}]"), *h, 0.0, 0.1);
        }
        c.real("gap-m", self.gap_m, 0.0, 0.2);
        c.real("shift-m", self.shift_m, 0.0, 0.1);
        c.custom(
            "shift-m",
            self.gap_m - self.shift_m > 0.0,
            "must be less than gap-m: the closer start would stand on the obstacle",
        );
        c.custom(
            "transfer-search",
            searches.contains_key(&self.transfer_search),
            &format!("`{}` is not one of the searches", self.transfer_search),
        );
        c.count("transfer-steps", self.transfer_steps, 0, 100);
        for (i, h) in self.step_heights_m.iter().enumerate() {
            c.real(&format!("step-heights-m[{i}]"), *h, -0.1, 0.1);
        }
        c.real("trench-width-m", self.trench_width_m, 0.0, 0.1);
        for (i, g) in self.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -1.0, 1.0);
        }
        for (i, a) in self.example_start_deg.iter().enumerate() {
            c.real(&format!("example-start-deg[{i}]"), *a, -90.0, 90.0);
        }
    }
}

/// How the transfer walk (8.2.3) steps toward the obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransferWalk {
    /// gaitfarm's controller (`[gaitfarm-control]`, a departure: the
    /// thesis's chapter 7 controllers hold a named gait at most a few
    /// executions on this model) on
    /// the pair's first gait, for as many steps as it holds it; the
    /// `transfer-search` search for the rest.
    Controller,
    /// The `transfer-search` search for every step.
    Search,
}

impl TransferWalk {
    pub fn name(self) -> &'static str {
        match self {
            TransferWalk::Controller => "controller",
            TransferWalk::Search => "search",
        }
    }
}

/// What `qualitative` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: std::collections::BTreeMap<String, SearchParams>,
    pub qualitative: QualitativeParams,
    /// gaitfarm's controller, for the transfer walk.
    pub gaitfarm_control: GaitfarmControlParams,
}

/// The pairs by index: 0 strong, 1 weak.
pub(super) const STRENGTHS: [&str; 2] = ["strong", "weak"];
