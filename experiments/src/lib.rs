//! The science of gaitfarm, after T. U. Vogel, "Learning in large state
//! spaces with an application to biped robot walking" (1991).
//!
//! Everything here is pure: no I/O, no clock, and no randomness that was not
//! handed in as a seeded [`rand_chacha`] generator.
//!
//! The modules are layers; each imports only from the layers below it
//! (`experiments/tests/layers.rs` checks this):
//!
//! 1. [`base`]: range checks, tidy tables, per-unit RNGs.
//! 2. [`model`]: Biper3 and its world (chapter 4).
//! 3. [`space`]: the 24-D state space (5.5.1).
//! 4. [`skills`]: what the biped can do — subspaces and the look-up table,
//!    weights, start postures, the searches, gaits, switching, control.
//! 5. [`stage`]: the stage API the experiments implement, the artifacts
//!    stages hand on, and the thesis's numbers.
//! 6. [`chapters`]: the experiments, grouped by thesis chapter; they
//!    measure the skills and make the artifacts. A chapter never imports
//!    another: they meet through skills and [`stage::Artifacts`].
//! 7. [`catalog`] and [`manifest`]: the list of experiments, the manifest,
//!    and each experiment's inputs built from it.
//!
//! Work is organised as [`stage::Stage`]s whose units are computed
//! anywhere (in-process or in a worker process) and gathered by the
//! coordinator.

pub mod base;
pub mod catalog;
pub mod chapters;
pub mod manifest;
pub mod model;
pub mod skills;
pub mod space;
pub mod stage;

pub use manifest::Manifest;

/// A fingerprint of this crate's source (computed by `build.rs`): results
/// are only ever reused (resumed, merged) by the build that computed them.
pub const BUILD_FINGERPRINT: &str = env!("GAITFARM_SCIENCE_FINGERPRINT");
pub use stage::{Artifacts, Experiment, Stage, StageKey};
