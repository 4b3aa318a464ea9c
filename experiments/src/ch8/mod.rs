//! Chapter 8: interpreting and modifying gaits as qualitative functions.
//!
//! * [`codes`] (8.1.2): torque codes 0-9 and the thesis's triplets.
//! * [`modify`] (8.1.1): the gait modifications.
//! * [`crossing`] (8.2): the hill-climbing search over modified gaits.
//! * [`lift`]: the search over gaits for foot height (strong and weak pairs).
//! * [`exemplars`]: successful crossings, `exemplars.toml`, for chapter 9.
//! * [`qualitative`] (8.2.1-8.2.3): the experiments.

pub mod codes;
pub mod crossing;
pub mod exemplars;
pub mod lift;
pub mod modify;
pub mod qualitative;

use crate::pipeline::Experiment;

/// Chapter 8's experiments.
pub const EXPERIMENTS: &[Experiment] = &[qualitative::EXPERIMENT];
