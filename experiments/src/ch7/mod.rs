//! Chapter 7: look-up-table bang-bang control of gaits, and its robustness.

use crate::pipeline::Experiment;

/// Chapter 7's experiments, in pipeline order.
pub const EXPERIMENTS: &[Experiment] = &[];
