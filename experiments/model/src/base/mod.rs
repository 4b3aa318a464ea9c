//! The foundation every layer may use: range checks, parameters declared
//! once, tidy tables and the per-unit random number generators. It imports nothing else of the crate.

pub mod check;
pub mod params;
pub mod rng;
pub mod stats;
pub mod table;
