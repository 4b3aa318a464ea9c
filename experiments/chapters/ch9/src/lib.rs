//! Chapter 9: learning from examples. The virtual evaluation functions,
//! obstacle spaces, the boundary adjuster and the walker that uses them
//! are skills (`skills::vef`, `obstacle_space`, `obstacle_walk`).
//!
//! * [`virtual_evaluation`] (9.1-9.4): chapter 8's exemplars annotated
//!   with their VEFs, the obstacle space's dimensions, its boxes adjusted
//!   in rounds of test crossings on the farm, and the crossings of 9.4;
//!   figures 9.4-9.12. The experiment and what its stages make public; the
//!   stages are the modules `annotate`, `adjust` and `crossings`, its
//!   parameters `params` and the helpers they share `common`.
//! * [`teacher`] (9.1): exemplars of the kinds chapter 8 crossed none of,
//!   walked by gaitfarm's teacher (the search with the obstacle's profile
//!   in its goal); its first stage.

mod adjust;
mod annotate;
mod common;
mod crossings;
mod params;
pub mod teacher;
pub mod virtual_evaluation;
