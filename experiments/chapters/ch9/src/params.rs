//! What `virtual-evaluation` reads of the manifest: its parameters
//! (`[virtual-evaluation]`, with 9.1's teacher's `[virtual-evaluation.teacher]`)
//! and the [`Inputs`] the catalogue builds.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::ModelParams;
use model::base::check::Checker;
use skills::obstacle_walk::{
    DIMS, FOOT_HEIGHT, INNER, OBSTACLE_HEIGHT, OBSTACLE_WIDTH, WalkParams,
};
use skills::search::SearchParams;
use skills::step_feedback::GaitfarmControlParams;

/// The experiment's name, its stages' and metrics' prefix.
pub(crate) const EXPERIMENT_NAME: &str = "virtual-evaluation";

/// The experiment's parameters (`[virtual-evaluation]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct VirtualEvaluationParams {
    /// The normal search (one of `[searches]`).
    pub search: String,
    /// θ of the qualitative difference, rad (the thesis does not print it).
    pub threshold: f64,
    /// Thresholds whose VEF counts are reported beside θ's.
    pub thresholds_reported: Vec<f64>,
    /// A VEF gets a box when at least this many states carry it.
    pub min_states: u64,
    /// How the walker sees and walks.
    pub walk: WalkParams,
    /// 9.2.1: how far a distance, height or width is changed, m.
    pub perturb_m: f64,
    /// 9.2.1: how far a slope's gradient is changed.
    pub perturb_gradient: f64,
    /// The least move of a bound: angles (rad), heights (m), distances (m).
    pub min_step_rad: f64,
    pub min_step_height_m: f64,
    pub min_step_distance_m: f64,
    /// 9.2.3: the test obstacles of each kind (fence, step up, step down),
    /// as gaps ahead of the front foot, m. The thesis used 3.
    pub test_positions_m: Vec<f64>,
    /// The most rounds the boundary adjuster may take.
    pub max_rounds: u64,
    /// Whether the adjuster also tries, each round, every move of the last
    /// round that scored as well as the one kept, at once (gaitfarm's).
    pub compound_moves: bool,
    /// 9.4: where steps up, steps down and trenches are placed, m ahead of
    /// the front foot (5 positions over 5-50 mm).
    pub positions_m: Vec<f64>,
    /// 9.4: fences at this many random positions in 5-50 mm.
    pub random_fences: u64,
    pub step_height_m: f64,
    pub fence_height_m: f64,
    pub trench_width_m: f64,
    /// 9.4.3: slopes of increasing gradient (1.2 is the thesis's 120%).
    pub slope_gradients: Vec<f64>,
    /// A walk succeeds when both feet stand this far beyond the obstacle, m.
    pub goal_margin_m: f64,
    /// 9.1's teacher, for the kinds chapter 8 crossed none of.
    pub teacher: TeacherParams,
}

impl Default for VirtualEvaluationParams {
    fn default() -> Self {
        VirtualEvaluationParams {
            search: "gaitfarm".into(),
            threshold: 0.03,
            thresholds_reported: vec![0.01, 0.02, 0.03, 0.05],
            min_states: 1,
            walk: WalkParams::default(),
            perturb_m: 0.002,
            perturb_gradient: 0.05,
            min_step_rad: 0.005,
            min_step_height_m: 0.0005,
            min_step_distance_m: 0.001,
            test_positions_m: vec![0.008, 0.022, 0.036],
            max_rounds: 100,
            compound_moves: true,
            positions_m: vec![0.005, 0.01625, 0.0275, 0.03875, 0.05],
            random_fences: 5,
            step_height_m: 0.01,
            fence_height_m: 0.01,
            trench_width_m: 0.005,
            slope_gradients: vec![0.2, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0],
            goal_margin_m: 0.02,
            teacher: TeacherParams::default(),
        }
    }
}

impl VirtualEvaluationParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&self.search),
            &format!("`{}` is not one of the searches", self.search),
        );
        c.real("threshold", self.threshold, 0.0, 1.0);
        for (i, t) in self.thresholds_reported.iter().enumerate() {
            c.real(&format!("thresholds-reported[{i}]"), *t, 0.0, 1.0);
        }
        c.count("min-states", self.min_states, 1, 1_000_000);
        c.section("walk", |c| self.walk.check(c));
        c.real("perturb-m", self.perturb_m, 0.0, 0.1);
        c.real("perturb-gradient", self.perturb_gradient, 0.0, 1.0);
        c.real("min-step-rad", self.min_step_rad, 1e-6, 1.0);
        c.real("min-step-height-m", self.min_step_height_m, 1e-6, 0.1);
        c.real("min-step-distance-m", self.min_step_distance_m, 1e-6, 0.1);
        c.count(
            "test-positions-m",
            self.test_positions_m.len() as u64,
            1,
            100,
        );
        for (i, g) in self.test_positions_m.iter().enumerate() {
            c.real(&format!("test-positions-m[{i}]"), *g, 0.0, 0.5);
        }
        c.count("max-rounds", self.max_rounds, 1, 10_000);
        for (i, g) in self.positions_m.iter().enumerate() {
            c.real(&format!("positions-m[{i}]"), *g, 0.0, 0.5);
        }
        c.count("random-fences", self.random_fences, 0, 1000);
        c.real("step-height-m", self.step_height_m, 0.0, 0.1);
        c.real("fence-height-m", self.fence_height_m, 0.0, 0.1);
        c.real("trench-width-m", self.trench_width_m, 0.0, 0.1);
        for (i, g) in self.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -10.0, 10.0);
        }
        c.real("goal-margin-m", self.goal_margin_m, 0.0, 1.0);
        c.section("teacher", |c| self.teacher.check(c));
    }

    pub(crate) fn min_steps(&self) -> Vec<f64> {
        (0..DIMS.len())
            .map(|d| match d {
                _ if INNER.contains(&d) => self.min_step_rad,
                FOOT_HEIGHT | OBSTACLE_HEIGHT | OBSTACLE_WIDTH => self.min_step_height_m,
                _ => self.min_step_distance_m,
            })
            .collect()
    }
}

/// What `virtual-evaluation` reads of the manifest (the catalogue builds it).

#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub virtual_evaluation: VirtualEvaluationParams,
    /// The design of gaitfarm's controller, which holds the walks' gait.
    pub gaitfarm_control: GaitfarmControlParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            virtual_evaluation: VirtualEvaluationParams::default(),
            gaitfarm_control: GaitfarmControlParams::default(),
        }
    }
}

/// The kinds the teacher knows (those `placed` builds).
const TEACHER_KINDS: [&str; 4] = ["fence", "step-up", "step-down", "trench"];

/// `[virtual-evaluation.teacher]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct TeacherParams {
    /// The kinds the teacher teaches when chapter 8 crossed none of them
    /// (empty: no teacher).
    pub kinds: Vec<String>,
    /// Crossings tried per kind, each at a position drawn in `gap-m`.
    pub exemplars: u64,
    /// Where the obstacle is placed, m ahead of the front foot.
    pub gap_m: [f64; 2],
    /// How far ahead of the free foot the teacher's goal reads the
    /// obstacle's profile, m.
    pub profile_lead_m: f64,
}

impl Default for TeacherParams {
    fn default() -> Self {
        TeacherParams {
            kinds: vec!["step-up".into(), "step-down".into()],
            exemplars: 5,
            gap_m: [0.005, 0.05],
            profile_lead_m: 0.02,
        }
    }
}

impl TeacherParams {
    pub fn check(&self, c: &mut Checker) {
        for (i, k) in self.kinds.iter().enumerate() {
            c.custom(
                &format!("kinds[{i}]"),
                TEACHER_KINDS.contains(&k.as_str()),
                &format!("`{k}` is not one of {}", TEACHER_KINDS.join(", ")),
            );
            c.custom(
                &format!("kinds[{i}]"),
                !self.kinds[..i].contains(k),
                &format!("`{k}` is listed twice"),
            );
        }
        c.count("exemplars", self.exemplars, 0, 1000);
        c.real("gap-m[0]", self.gap_m[0], 0.0, 0.5);
        c.real("gap-m[1]", self.gap_m[1], self.gap_m[0], 0.5);
        c.real("profile-lead-m", self.profile_lead_m, 0.0, 1.0);
    }
}
