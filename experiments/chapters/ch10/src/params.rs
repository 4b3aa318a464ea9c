//! `[random-courses]` and `[rough-terrain]`, and what the two experiments
//! read of the manifest.

use std::collections::BTreeMap;

use model::ModelParams;
use serde::{Deserialize, Serialize};
use skills::obstacle_walk::{AheadParams, WalkParams};
use skills::search::SearchParams;

model::params! {
    /// `[random-courses]`.
    pub struct RandomCoursesParams {
        /// The normal search (one of `[searches]`).
        search: String = "gaitfarm".into();
        /// Courses walked (10.1: 175).
        courses: u64 = 175, count(0, 1_000_000);
        /// Obstacles per course (10.1: "up to 4"), as many as fit `length-m`.
        obstacles: u64 = 4, count(1, 100);
        /// How a course's number of obstacles is drawn: `up-to` (uniformly
        /// from 1 to `obstacles`, the reading of 10.1's "up to 4") or
        /// `exactly` `obstacles`.
        obstacle_count: ObstacleCount = ObstacleCount::UpTo;
        /// Flat ground between obstacles, m: the thesis's 90 mm, and 120 mm.
        spacing_m: f64 = 0.09, real(0.0, 10.0);
        wide_spacing_m: f64 = 0.12, real(0.0, 10.0);
        /// Where the first obstacle starts, ahead of the front foot, m
        /// (default: the spacing the course is laid with, so that every
        /// obstacle has a spacing of flat ground before it, 10.1).
        first_gap_m: Option<f64> = None;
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
        if let Some(g) = p.first_gap_m {
            c.real("first-gap-m", g, 0.0, 1.0);
        }
        let shortest = p.shortest_spacing_m();
        for (key, s) in [("spacing-m", p.spacing_m), ("wide-spacing-m", p.wide_spacing_m)] {
            c.custom(
                key,
                s >= shortest,
                &format!(
                    "{s} m cannot hold an obstacle between two: the flat ground must be at \
                     least as long as the longest obstacle ({shortest} m)"
                ),
            );
        }
        c.section("walk", |c| p.walk.check(c));
    }
}

/// How a course's number of obstacles is drawn (`obstacle-count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleCount {
    /// Uniformly from 1 to `obstacles` (10.1's "up to 4").
    #[default]
    UpTo,
    /// Always `obstacles` (as many as fit).
    Exactly,
}

impl RandomCoursesParams {
    /// The longest obstacle a course lays, m: no spacing may be shorter.
    pub fn shortest_spacing_m(&self) -> f64 {
        model::terrain::WALL_WIDTH_M.max(self.slope_length_m)
    }

    /// Where the first obstacle starts ahead of the front foot when the
    /// course is laid `spacing` apart.
    pub fn first_gap(&self, spacing: f64) -> f64 {
        self.first_gap_m.unwrap_or(spacing)
    }
}

model::params! {
    /// `[rough-terrain]`.
    pub struct RoughTerrainParams {
        surfaces: u64 = 20, count(0, 1_000_000);
        /// Segments whose lengths are drawn uniformly from `min-segment-m`
        /// to `segment-m` (10.2: the slopes' width varies) and whose
        /// gradients are drawn from ±`max-gradient`.
        segment_m: f64 = 0.03, real(0.001, 1.0);
        min_segment_m: f64 = 0.01, real(0.001, 1.0);
        max_gradient: f64 = 0.2, real(0.0, 10.0);
        length_m: f64 = 0.3, real(0.01, 100.0);
    }
    check(p, c) {
        c.custom(
            "min-segment-m",
            p.min_segment_m <= p.segment_m,
            &format!("{} m is longer than `segment-m` ({} m)", p.min_segment_m, p.segment_m),
        );
    }
}

/// What `random-courses` reads of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub random_courses: RandomCoursesParams,
    pub rough_terrain: RoughTerrainParams,
    /// gaitfarm's terrain walker, walked on the same courses with the same
    /// `walk` limits.
    pub terrain_walker: AheadParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            random_courses: RandomCoursesParams::default(),
            rough_terrain: RoughTerrainParams::default(),
            terrain_walker: AheadParams::default(),
        }
    }
}
