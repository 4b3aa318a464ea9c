//! Chapter 7: look-up-table bang-bang control of gaits, and its robustness.
//!
//! * [`control`] (7.1, 7.2): the controllers and controlled gait execution.
//! * [`study`]: the protocol both controllers are tested with.
//! * [`inertial_control`] (7.1), [`positional_control`] (7.2): the two
//!   controllers' experiments.
//! * [`step_feedback`], [`gaitfarm_control`]: gaitfarm's controller (a
//!   departure): step-to-step feedback from the return map, in the same protocol.
//! * [`robustness`] (7.3): a changed robot and faulty perception.
//! * [`walk`] (7.4): walking by the controlled gait alone (`gaitfarm walk`).

pub mod control;
pub mod gaitfarm_control;
pub mod inertial_control;
pub mod positional_control;
pub mod robustness;
pub mod step_feedback;
pub mod study;
pub mod walk;

use crate::pipeline::Experiment;

/// The experiment whose artifacts hold the gaits chapter 7 controls.
pub(crate) const GAITS_FROM: &str = "linearise";

/// Chapter 7's experiments, in pipeline order.
pub const EXPERIMENTS: &[Experiment] = &[
    inertial_control::EXPERIMENT,
    positional_control::EXPERIMENT,
    gaitfarm_control::EXPERIMENT,
    robustness::EXPERIMENT,
];
