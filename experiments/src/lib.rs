//! The catalogue of gaitfarm's science, after T. U. Vogel, "Learning in
//! large state spaces with an application to biped robot walking" (1991):
//! every experiment in pipeline order, the manifest that parameterises
//! them, and the functions behind the science commands. This crate is the
//! top of the science and the only one the farm (coordinator and worker)
//! depends on, with the stage API it re-exports.
//!
//! Everything here is pure: no I/O, no clock, and no randomness that was
//! not handed in as a seeded generator.
//!
//! The science is a stack of crates; each depends only on those below it,
//! so Cargo itself enforces the layers:
//!
//! 1. `model`: Biper3 and its world (chapter 4), the 24-D state space
//!    (5.5.1), range checks, tidy tables and per-unit RNGs.
//! 2. `skills`: what the biped can do — subspaces and the look-up table,
//!    weights, start postures, the searches, gaits, switching, control,
//!    crossings and obstacle spaces.
//! 3. [`stage`]: the stage API the experiments implement, the artifacts
//!    stages hand on, and the thesis's numbers.
//! 4. `ch5` … `ch10`: the experiments of each thesis chapter; they measure
//!    the skills and make the artifacts. No chapter depends on another:
//!    they meet through skills and [`stage::Artifacts`].
//! 5. This crate: [`catalog`], [`manifest`] and the science commands.

pub mod catalog;
pub mod commands;
pub mod manifest;

pub use manifest::Manifest;
pub use stage;

/// A fingerprint of the science's source, every crate of it (computed by
/// `build.rs`): results are only ever reused (resumed, merged) by the build
/// that computed them.
pub const BUILD_FINGERPRINT: &str = env!("GAITFARM_SCIENCE_FINGERPRINT");
pub use stage::{Artifacts, Experiment, Stage, StageKey};
