//! What the hidden stage `diagnostics/converge` reads and keeps between
//! its rounds: its parameters and its state (in `Artifacts`), apart from
//! the stage itself so that `Artifacts` need not know the stages.

use serde::{Deserialize, Serialize};

model::params! {
    /// `[diagnostics.converge]`: the numbers `diagnostics/converge` halves,
    /// and when it stops. Not science: it tests stages that run in rounds.
    pub struct ConvergeParams {
        /// How many numbers; number `i` starts at `start * (1 + i / numbers)`.
        numbers: u64 = 16, count(0, 100_000);
        start: f64 = 100.0, real(0.0, 1e12);
        /// A number at or below it has converged.
        threshold: f64 = 1.0, real(1e-9, 1e12);
        /// The most rounds the stage takes.
        max_rounds: u64 = 20, count(1, 1000);
        /// Rounds with nothing left to halve (0 units) before it stops.
        settle_rounds: u64 = 0, count(0, 1000);
        /// Busy-loop iterations per unit, to make rounds take time (tests that
        /// interrupt a run mid-round).
        work: u64 = 0, count(0, 1_000_000_000);
    }
}

/// What `diagnostics/converge` keeps between its rounds (in
/// [`crate::Artifacts::converge`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergeState {
    pub params: ConvergeParams,
    /// Rounds gathered so far.
    pub round: u64,
    /// The numbers after the last round.
    pub values: Vec<f64>,
    /// Rounds that found nothing to halve.
    pub quiet_rounds: u64,
    /// Every halving so far: (round, number, value after it).
    pub history: Vec<(u64, u64, f64)>,
}

impl ConvergeState {
    /// Whether every number is at or below the threshold.
    pub fn converged(&self) -> bool {
        self.values.iter().all(|&v| v <= self.params.threshold)
    }
    /// Whether another round follows.
    pub fn again(&self) -> bool {
        self.round < self.params.max_rounds
            && (!self.converged() || self.quiet_rounds < self.params.settle_rounds)
    }
}
