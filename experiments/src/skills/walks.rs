//! Walks as records: the footsteps, step lengths and commands of a search's
//! walk from a start cell, and the library of every walk of the step search
//! (6.2.4) that later stages choose gaits and starts from.

use serde::{Deserialize, Serialize};

use crate::model::{Model, Walker};
use crate::skills::search::WalkFailure;

/// Summary of one walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkRecord {
    pub search: u32,
    pub cell: u64,
    pub steps: u64,
    pub failure: Option<WalkFailure>,
    /// World (x, y) of the support foot after each exchange, m.
    pub footsteps: Vec<(f64, f64)>,
    /// Slices of each step.
    pub slices: Vec<u8>,
    /// E at each step end.
    pub evaluations: Vec<f64>,
    /// Each step's commands (indices into the search's 27 commands).
    pub commands: Vec<Vec<u8>>,
}

/// Every walk of the step search, for later stages (gait discovery,
/// the weighting study's choice of start).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WalkLibrary {
    /// Search names, indexed by `WalkRecord::search`.
    pub searches: Vec<String>,
    pub walks: Vec<WalkRecord>,
}

impl WalkLibrary {
    /// The walks of search `name`.
    pub fn of<'a>(&'a self, name: &str) -> impl Iterator<Item = &'a WalkRecord> + 'a {
        let i = self.searches.iter().position(|s| s == name);
        self.walks
            .iter()
            .filter(move |w| Some(w.search as usize) == i)
    }

    /// The search that walked the long walk from the most cells.
    pub fn best_search(&self) -> Option<&str> {
        let steps = |i: usize| {
            self.walks
                .iter()
                .filter(|w| w.search as usize == i)
                .map(|w| w.steps)
                .sum::<u64>()
        };
        (0..self.searches.len())
            .max_by_key(|&i| (steps(i), std::cmp::Reverse(i)))
            .map(|i| self.searches[i].as_str())
    }
}

/// Summarises a walk from `start` (the support foot at the origin).
pub fn record(
    model: &Model,
    start: Walker,
    search: u32,
    cell: u64,
    w: &crate::skills::search::Walk,
) -> WalkRecord {
    let mut footsteps = Vec::with_capacity(w.steps.len());
    let mut before = start;
    for s in &w.steps {
        let f = before.free_foot(model);
        footsteps.push((f[0], f[1]));
        before = s.end;
    }
    WalkRecord {
        search,
        cell,
        steps: w.steps.len() as u64,
        failure: w.failure,
        footsteps,
        slices: w.steps.iter().map(|s| s.commands.len() as u8).collect(),
        evaluations: w.steps.iter().map(|s| s.evaluation).collect(),
        commands: w.steps.iter().map(|s| s.commands.clone()).collect(),
    }
}

impl WalkRecord {
    /// Forward displacement of the first `n` steps, m.
    pub fn forward(&self, n: usize) -> f64 {
        self.footsteps
            .get(n.min(self.footsteps.len()).wrapping_sub(1))
            .map_or(0.0, |f| f.0)
    }
}
