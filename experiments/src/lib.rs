//! The science of gaitfarm, after T. U. Vogel, "Learning in large state
//! spaces with an application to biped robot walking" (1991).
//!
//! Everything here is pure: no I/O, no clock, and no randomness that was not
//! handed in as a seeded [`rand_chacha`] generator. Work is organised as
//! [`pipeline::Stage`]s whose units are computed anywhere (in-process or in a
//! worker process) and gathered by the coordinator.

pub mod ch5;
pub mod ch6;
pub mod ch7;
pub mod ch8;
pub mod manifest;
pub mod model;
pub mod pipeline;
pub mod rng;
pub mod space;
pub mod thesis;

pub use manifest::Manifest;

/// A fingerprint of this crate's source (computed by `build.rs`): results
/// are only ever reused (resumed, merged) by the build that computed them.
pub const BUILD_FINGERPRINT: &str = env!("GAITFARM_SCIENCE_FINGERPRINT");
pub use pipeline::{Artifacts, Experiment, Stage, StageKey};
