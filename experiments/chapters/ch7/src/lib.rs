//! Chapter 7: look-up-table bang-bang control of gaits, and its robustness.
//! The controllers themselves are a skill (`skills::control`).
//!
//! * [`study`]: the protocol both controllers are tested with.
//! * [`inertial_control`] (7.1), [`positional_control`] (7.2): the two
//!   controllers' experiments.
//! * [`gaitfarm_control`]: gaitfarm's controller (a departure,
//!   `skills::step_feedback`) in the same protocol.
//! * [`robustness`] (7.3): a changed robot and faulty perception.

pub mod faults;
pub mod gaitfarm_control;
pub mod inertial_control;
pub mod positional_control;
pub mod robustness;
pub mod study;

/// The experiment whose artifacts hold the gaits chapter 7 controls.
pub const GAITS_FROM: &str = "linearise";
