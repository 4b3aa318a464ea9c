//! What `virtual-evaluation` reads of the manifest: its parameters
//! (`[virtual-evaluation]`, with 9.1's teacher's `[virtual-evaluation.teacher]`)
//! and the [`Inputs`] the catalogue builds.

use std::collections::BTreeMap;

use model::ModelParams;
use skills::obstacle_space::OverlapCuts;
use skills::obstacle_walk::{
    AheadParams, DIMS, FOOT_HEIGHT, INNER, OBSTACLE_HEIGHT, OBSTACLE_WIDTH, WalkParams,
};
use skills::search::SearchParams;
use skills::step_feedback::GaitfarmControlParams;

/// The experiment's name, its stages' and metrics' prefix.
pub(crate) const EXPERIMENT_NAME: &str = "virtual-evaluation";

model::params! {
    /// The experiment's parameters (`[virtual-evaluation]`).
    pub struct VirtualEvaluationParams {
        /// The normal search (one of `[searches]`).
        search: String = "gaitfarm".into();
        /// θ of the qualitative difference, rad (the thesis does not print it).
        threshold: f64 = 0.03, real(0.0, 1.0);
        /// Thresholds whose VEF counts are reported beside θ's.
        thresholds_reported: Vec<f64> = vec![0.01, 0.02, 0.03, 0.05];
        /// A VEF gets a box when at least this many states carry it.
        min_states: u64 = 1, count(1, 1_000_000);
        /// How the walker sees and walks.
        walk: WalkParams = WalkParams::default();
        /// 9.2.1: how far a distance, height or width is changed, m.
        perturb_m: f64 = 0.002, real(0.0, 0.1);
        /// 9.2.1: how far a slope's gradient is changed.
        perturb_gradient: f64 = 0.05, real(0.0, 1.0);
        /// The least move of a bound: angles (rad), heights (m), distances (m).
        min_step_rad: f64 = 0.005, real(1e-6, 1.0);
        min_step_height_m: f64 = 0.0005, real(1e-6, 0.1);
        min_step_distance_m: f64 = 0.001, real(1e-6, 0.1);
        /// 9.2.3: the test obstacles of each kind (fence, step up, step down),
        /// as gaps ahead of the front foot, m. The thesis used 3.
        test_positions_m: Vec<f64> = vec![0.008, 0.022, 0.036];
        /// The most rounds the boundary adjuster may take.
        max_rounds: u64 = 100, count(1, 10_000);
        /// Whether the adjuster also tries, each round, every move of the last
        /// round that scored as well as the one kept, at once (gaitfarm's).
        compound_moves: bool = true;
        /// Whether the adjuster may remove a whole box (gaitfarm's: 9.2.3
        /// only adjusts a box's bounds and drops its dimensions).
        remove_boxes: bool = true;
        /// How overlapping boxes are cut apart (9.2.4): `best` (gaitfarm's:
        /// the cut that crosses most, even when fewer than before) or
        /// `unaffected` (9.2.4: only a cut that crosses as many as before;
        /// an overlap no cut keeps so is left).
        overlap_cuts: OverlapCuts = OverlapCuts::Best;
        /// 9.4: where steps up, steps down and trenches are placed, m ahead of
        /// the front foot (5 positions over 5-50 mm).
        positions_m: Vec<f64> = vec![0.005, 0.01625, 0.0275, 0.03875, 0.05];
        /// 9.4: fences at this many random positions in 5-50 mm.
        random_fences: u64 = 5, count(0, 1000);
        step_height_m: f64 = 0.01, real(0.0, 0.1);
        fence_height_m: f64 = 0.01, real(0.0, 0.1);
        trench_width_m: f64 = 0.005, real(0.0, 0.1);
        /// 9.4.3: slopes of increasing gradient (1.2 is the thesis's 120%).
        slope_gradients: Vec<f64> = vec![0.2, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0];
        /// A walk succeeds when both feet stand this far beyond the obstacle, m.
        goal_margin_m: f64 = 0.02, real(0.0, 1.0);
        /// 9.1's teacher, for the kinds chapter 8 crossed none of.
        teacher: TeacherParams = TeacherParams::default();
    }
    check(p, c, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("`{}` is not one of the searches", p.search),
        );
        for (i, t) in p.thresholds_reported.iter().enumerate() {
            c.real(&format!("thresholds-reported[{i}]"), *t, 0.0, 1.0);
        }
        c.section("walk", |c| p.walk.check(c));
        c.count(
            "test-positions-m",
            p.test_positions_m.len() as u64,
            1,
            100,
        );
        for (i, g) in p.test_positions_m.iter().enumerate() {
            c.real(&format!("test-positions-m[{i}]"), *g, 0.0, 0.5);
        }
        for (i, g) in p.positions_m.iter().enumerate() {
            c.real(&format!("positions-m[{i}]"), *g, 0.0, 0.5);
        }
        for (i, g) in p.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -10.0, 10.0);
        }
        c.section("teacher", |c| p.teacher.check(c));
    }
}

impl VirtualEvaluationParams {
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
    /// gaitfarm's terrain walker, walked on 9.4's courses beside the
    /// thesis's walker.
    pub terrain_walker: AheadParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            virtual_evaluation: VirtualEvaluationParams::default(),
            gaitfarm_control: GaitfarmControlParams::default(),
            terrain_walker: AheadParams::default(),
        }
    }
}

/// The kinds the teacher knows (those `placed` builds).
const TEACHER_KINDS: [&str; 4] = ["fence", "step-up", "step-down", "trench"];

model::params! {
    /// `[virtual-evaluation.teacher]`.
    pub struct TeacherParams {
        /// The kinds the teacher teaches when chapter 8 crossed none of them
        /// (empty: no teacher).
        kinds: Vec<String> = vec!["step-up".into(), "step-down".into()];
        /// Crossings tried per kind, each at a position drawn in `gap-m`.
        exemplars: u64 = 5, count(0, 1000);
        /// Where the obstacle is placed, m ahead of the front foot.
        gap_m: [f64; 2] = [0.005, 0.05];
        /// How far ahead of the free foot the teacher's goal reads the
        /// obstacle's profile, m.
        profile_lead_m: f64 = 0.02, real(0.0, 1.0);
    }
    check(p, c) {
        for (i, k) in p.kinds.iter().enumerate() {
            c.custom(
                &format!("kinds[{i}]"),
                TEACHER_KINDS.contains(&k.as_str()),
                &format!("`{k}` is not one of {}", TEACHER_KINDS.join(", ")),
            );
            c.custom(
                &format!("kinds[{i}]"),
                !p.kinds[..i].contains(k),
                &format!("`{k}` is listed twice"),
            );
        }
        c.real("gap-m[0]", p.gap_m[0], 0.0, 0.5);
        c.real("gap-m[1]", p.gap_m[1], p.gap_m[0], 0.5);
    }
}
