//! Chapter 10: random obstacle courses, walked by chapter 9's walker
//! (`skills::obstacle_walk`).
//!
//! * [`random_courses`] (10.1, figure 9.1): courses of random fences, steps
//!   and slopes 90 mm and 120 mm apart, and rough terrain (10.2).
//! * [`course_sweep`] (gaitfarm's, beyond the thesis): the failure rate over
//!   spacing and obstacle height, with Wilson intervals.
//!
//! The files follow the stages: `params` (`[random-courses]`,
//! `[rough-terrain]` and what the two experiments read), `common` (a
//! course drawn and laid, chapter 9's walker in a context, a failed walk's
//! class: what every stage shares), `courses` (10.1's stage), `figures`
//! (its figures 9.1 and 10.1-10.11), `animate` (its walks replayed: the
//! animations of whole courses, and figures 10.1-10.3 following one fence
//! crossing), `rough` (10.2's stage) and `sweep`
//! (the course sweep). The two public modules below name their items.

mod animate;
mod common;
mod courses;
mod figures;
mod params;
mod rough;
mod sweep;

/// 10.1 and 10.2: `random-courses` and `rough-terrain`.
pub mod random_courses {
    pub use crate::common::{
        CourseOutput, CoursesContext, Kind, LaidWalk, charge, course_start, draw, failure_class,
        lay,
    };
    pub use crate::courses::{Courses, EXPERIMENT};
    pub use crate::params::{Inputs, RandomCoursesParams, RoughTerrainParams};
    pub use crate::rough::{ROUGH_EXPERIMENT, Rough, RoughContext};
}

/// Beyond the thesis: `course-sweep`.
pub mod course_sweep {
    pub use crate::sweep::{
        CourseSweepParams, EXPERIMENT, Inputs, Points, SweepContext, SweepOutput, SweepWalk,
    };
}
