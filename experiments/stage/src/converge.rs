//! What the hidden stage `diagnostics/converge` reads and keeps between
//! its rounds: its parameters and its state (in `Artifacts`), apart from
//! the stage itself so that `Artifacts` need not know the stages.

use serde::{Deserialize, Serialize};

/// `[diagnostics.converge]`: the numbers `diagnostics/converge` halves,
/// and when it stops. Not science: it tests stages that run in rounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ConvergeParams {
    /// How many numbers; number `i` starts at `start * (1 + i / numbers)`.
    pub numbers: u64,
    pub start: f64,
    /// A number at or below it has converged.
    pub threshold: f64,
    /// The most rounds the stage takes.
    pub max_rounds: u64,
    /// Rounds with nothing left to halve (0 units) before it stops.
    pub settle_rounds: u64,
    /// Busy-loop iterations per unit, to make rounds take time (tests that
    /// interrupt a run mid-round).
    pub work: u64,
}

impl Default for ConvergeParams {
    fn default() -> Self {
        ConvergeParams {
            numbers: 16,
            start: 100.0,
            threshold: 1.0,
            max_rounds: 20,
            settle_rounds: 0,
            work: 0,
        }
    }
}

impl ConvergeParams {
    /// Range checks (the manifest's section `diagnostics.converge`).
    pub fn check(&self, c: &mut model::base::check::Checker) {
        c.count("numbers", self.numbers, 0, 100_000);
        c.real("start", self.start, 0.0, 1e12);
        c.real("threshold", self.threshold, 1e-9, 1e12);
        c.count("max-rounds", self.max_rounds, 1, 1000);
        c.count("settle-rounds", self.settle_rounds, 0, 1000);
        c.count("work", self.work, 0, 1_000_000_000);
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
