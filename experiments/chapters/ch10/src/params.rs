//! `[random-courses]` and `[rough-terrain]`, and what the two experiments
//! read of the manifest.

use std::collections::BTreeMap;

use model::ModelParams;
use skills::obstacle_walk::WalkParams;
use skills::search::SearchParams;

model::params! {
    /// `[random-courses]`.
    pub struct RandomCoursesParams {
        /// The normal search (one of `[searches]`).
        search: String = "gaitfarm".into();
        /// Courses walked (10.1: 175).
        courses: u64 = 175, count(0, 1_000_000);
        /// Obstacles per course (10.1: up to 4).
        obstacles: u64 = 4, count(1, 100);
        /// Flat ground between obstacles, m: the thesis's 90 mm, and 120 mm.
        spacing_m: f64 = 0.09, real(0.0, 10.0);
        wide_spacing_m: f64 = 0.12, real(0.0, 10.0);
        /// Where the first obstacle starts, ahead of the front foot, m.
        first_gap_m: f64 = 0.02, real(0.0, 1.0);
        /// A course's length, m (10.1: 50 cm).
        length_m: f64 = 0.5, real(0.01, 100.0);
        fence_height_m: f64 = 0.01, real(0.0, 0.1);
        step_height_m: f64 = 0.01, real(0.0, 0.1);
        /// A slope obstacle: this gradient (up or down) over this length.
        slope_gradient: f64 = 0.2, real(0.0, 10.0);
        slope_length_m: f64 = 0.03, real(0.0, 1.0);
        /// The walker (10.1: at most 20 backtracks).
        walk: WalkParams = WalkParams { max_backtracks: 20, max_steps: 200, ..WalkParams::default() };
        /// A course is crossed with both feet this far beyond its last obstacle.
        goal_margin_m: f64 = 0.02, real(0.0, 1.0);
    }
    check(p, c, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("`{}` is not one of the searches", p.search),
        );
        c.section("walk", |c| p.walk.check(c));
    }
}

model::params! {
    /// `[rough-terrain]`.
    pub struct RoughTerrainParams {
        surfaces: u64 = 20, count(0, 1_000_000);
        /// Segments of this length with gradients drawn from ±`max-gradient`.
        segment_m: f64 = 0.03, real(0.001, 1.0);
        max_gradient: f64 = 0.2, real(0.0, 10.0);
        length_m: f64 = 0.3, real(0.01, 100.0);
    }
}

/// What `random-courses` reads of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub random_courses: RandomCoursesParams,
    pub rough_terrain: RoughTerrainParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            random_courses: RandomCoursesParams::default(),
            rough_terrain: RoughTerrainParams::default(),
        }
    }
}
