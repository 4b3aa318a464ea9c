//! Chapter 10: random obstacle courses, walked by chapter 9's walker
//! (`skills::obstacle_walk`).
//!
//! * [`random_courses`] (10.1, figure 9.1): courses of random fences, steps
//!   and slopes 90 mm and 120 mm apart, and rough terrain (10.2).
//! * [`course_sweep`] (gaitfarm's, beyond the thesis): the failure rate over
//!   spacing and obstacle height, with Wilson intervals.

pub mod course_sweep;
pub mod random_courses;
