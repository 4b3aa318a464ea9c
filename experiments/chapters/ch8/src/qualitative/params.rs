//! The experiment's parameters (`[qualitative]`), the transfer walk's
//! options, what the experiment reads of the manifest, and the names of
//! the two pairs.

use serde::{Deserialize, Serialize};

use model::ModelParams;
use skills::crossing::{CrossingParams, TrainingKeeps};
use skills::lift::LiftParams;
use skills::search::SearchParams;
use skills::step_feedback::GaitfarmControlParams;

model::params! {
    /// The experiment's parameters (`[qualitative]`).
    pub struct QualitativeParams {
        /// The search over gaits for foot height that makes the strong and
        /// weak pairs.
        lift: LiftParams = LiftParams::default(), section;
        /// The crossing search (8.2).
        crossing: CrossingParams = CrossingParams::default(), section;
        /// Which gaits training keeps (8.2.2).
        training_keeps: TrainingKeeps = TrainingKeeps::Executed;
        /// Fence heights tried, m (8.2: 2 to 20 mm).
        fence_heights_m: Vec<f64> = vec![0.002, 0.004, 0.006, 0.008, 0.01, 0.012, 0.014, 0.016, 0.018, 0.02];
        /// The obstacle's near edge ahead of the front foot at the start, m.
        gap_m: f64 = 0.006, real(0.0, 0.2);
        /// "5 mm closer" and "5 mm further away" (8.2.2), m.
        shift_m: f64 = 0.005, real(0.0, 0.1);
        /// Transfer (8.2.3): how the biped walks toward the obstacle before it
        /// crosses, and the search it walks with (`search`, or where the
        /// controller cannot hold the gait with `controller-then-search`).
        transfer_walk: TransferWalk = TransferWalk::Controller;
        transfer_search: String = "gaitfarm".into();
        /// "Several steps away from the fence": the obstacle stands from the
        /// start this many of the first gait's strides plus `gap-m` ahead of
        /// the front foot.
        transfer_steps: u64 = 3, count(0, 100);
        /// The most steps the walk toward the obstacle takes (it stops
        /// before, where the next step would reach the obstacle or the gait
        /// is not held).
        transfer_max_steps: u64 = 10, count(0, 1000);
        /// Every other obstacle kind: steps (m, negative: down), trenches
        /// (width, m) and slopes (gradients).
        step_heights_m: Vec<f64> = vec![0.01, -0.01];
        trench_width_m: f64 = 0.005, real(0.0, 0.1);
        slope_gradients: Vec<f64> = vec![0.1, -0.1];
        /// The start of the thesis's example gait (8.1.2, figure 8.1): θ ψ φ η
        /// ζ as printed, read as degrees.
        example_start_deg: [f64; 5] = [-2.5, 5.0, -4.8, -0.2, -6.0];
        /// Climb for lifting gaits from gait discovery's candidate steps too,
        /// not only from the named forward gaits.
        candidate_bases: bool = true;
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.count("fence-heights-m", p.fence_heights_m.len() as u64, 1, 100);
        for (i, h) in p.fence_heights_m.iter().enumerate() {
            c.real(&format!("fence-heights-m[{i}]"), *h, 0.0, 0.1);
        }
        c.custom(
            "shift-m",
            p.gap_m - p.shift_m > 0.0,
            "must be less than gap-m: the closer start would stand on the obstacle",
        );
        c.custom(
            "transfer-search",
            searches.contains_key(&p.transfer_search),
            &format!("`{}` is not one of the searches", p.transfer_search),
        );
        for (i, h) in p.step_heights_m.iter().enumerate() {
            c.real(&format!("step-heights-m[{i}]"), *h, -0.1, 0.1);
        }
        for (i, g) in p.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -1.0, 1.0);
        }
        for (i, a) in p.example_start_deg.iter().enumerate() {
            c.real(&format!("example-start-deg[{i}]"), *a, -90.0, 90.0);
        }
    }
}

/// How the transfer walk (8.2.3) steps toward the obstacle, which stands
/// from its start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransferWalk {
    /// 8.2.3's protocol: the pair's first gait under gaitfarm's controller
    /// (`[gaitfarm-control]`, a departure: the thesis's chapter 7
    /// controllers hold a named gait at most a few executions on this
    /// model) until it fails to execute the gait or the next step would
    /// reach the obstacle; the crossing starts there.
    Controller,
    /// The same, then the `transfer-search` search on toward the obstacle
    /// where the controller failed (gaitfarm's).
    ControllerThenSearch,
    /// The `transfer-search` search for every step.
    Search,
}

impl TransferWalk {
    pub fn name(self) -> &'static str {
        match self {
            TransferWalk::Controller => "controller",
            TransferWalk::ControllerThenSearch => "controller-then-search",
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
