//! `[random-courses]` and `[rough-terrain]`, and what the two experiments
//! read of the manifest.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::ModelParams;
use model::base::check::Checker;
use skills::obstacle_walk::WalkParams;
use skills::search::SearchParams;

/// `[random-courses]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct RandomCoursesParams {
    /// The normal search (one of `[searches]`).
    pub search: String,
    /// Courses walked (10.1: 175).
    pub courses: u64,
    /// Obstacles per course (10.1: up to 4).
    pub obstacles: u64,
    /// Flat ground between obstacles, m: the thesis's 90 mm, and 120 mm.
    pub spacing_m: f64,
    pub wide_spacing_m: f64,
    /// Where the first obstacle starts, ahead of the front foot, m.
    pub first_gap_m: f64,
    /// A course's length, m (10.1: 50 cm).
    pub length_m: f64,
    pub fence_height_m: f64,
    pub step_height_m: f64,
    /// A slope obstacle: this gradient (up or down) over this length.
    pub slope_gradient: f64,
    pub slope_length_m: f64,
    /// The walker (10.1: at most 20 backtracks).
    pub walk: WalkParams,
    /// A course is crossed with both feet this far beyond its last obstacle.
    pub goal_margin_m: f64,
}

impl Default for RandomCoursesParams {
    fn default() -> Self {
        RandomCoursesParams {
            search: "gaitfarm".into(),
            courses: 175,
            obstacles: 4,
            spacing_m: 0.09,
            wide_spacing_m: 0.12,
            first_gap_m: 0.02,
            length_m: 0.5,
            fence_height_m: 0.01,
            step_height_m: 0.01,
            slope_gradient: 0.2,
            slope_length_m: 0.03,
            walk: WalkParams {
                max_backtracks: 20,
                max_steps: 200,
                ..WalkParams::default()
            },
            goal_margin_m: 0.02,
        }
    }
}

impl RandomCoursesParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&self.search),
            &format!("`{}` is not one of the searches", self.search),
        );
        c.count("courses", self.courses, 0, 1_000_000);
        c.count("obstacles", self.obstacles, 1, 100);
        c.real("spacing-m", self.spacing_m, 0.0, 10.0);
        c.real("wide-spacing-m", self.wide_spacing_m, 0.0, 10.0);
        c.real("first-gap-m", self.first_gap_m, 0.0, 1.0);
        c.real("length-m", self.length_m, 0.01, 100.0);
        c.real("fence-height-m", self.fence_height_m, 0.0, 0.1);
        c.real("step-height-m", self.step_height_m, 0.0, 0.1);
        c.real("slope-gradient", self.slope_gradient, 0.0, 10.0);
        c.real("slope-length-m", self.slope_length_m, 0.0, 1.0);
        c.section("walk", |c| self.walk.check(c));
        c.real("goal-margin-m", self.goal_margin_m, 0.0, 1.0);
    }
}

/// `[rough-terrain]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct RoughTerrainParams {
    pub surfaces: u64,
    /// Segments of this length with gradients drawn from ±`max-gradient`.
    pub segment_m: f64,
    pub max_gradient: f64,
    pub length_m: f64,
}

impl Default for RoughTerrainParams {
    fn default() -> Self {
        RoughTerrainParams {
            surfaces: 20,
            segment_m: 0.03,
            max_gradient: 0.2,
            length_m: 0.3,
        }
    }
}

impl RoughTerrainParams {
    pub fn check(&self, c: &mut Checker) {
        c.count("surfaces", self.surfaces, 0, 1_000_000);
        c.real("segment-m", self.segment_m, 0.001, 1.0);
        c.real("max-gradient", self.max_gradient, 0.0, 10.0);
        c.real("length-m", self.length_m, 0.01, 100.0);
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
