//! Walks as records: the footsteps, step lengths and commands of a search's
//! walk from a start cell (and its replay, slice by slice), and the library
//! of every walk of the step search (6.2.4) that later stages choose gaits
//! and starts from.

use serde::{Deserialize, Serialize};

use crate::search::WalkFailure;
use model::{Command, Model, Walker};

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
    /// The walk stood on the start's support leg first (see
    /// [`crate::search::Walk::kept_support`]).
    #[serde(default)]
    pub kept_support: bool,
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
    w: &crate::search::Walk,
) -> WalkRecord {
    let mut footsteps = Vec::with_capacity(w.steps.len());
    let mut before = crate::search::Walk::first(model, start, w.kept_support);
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
        kept_support: w.kept_support,
    }
}

impl WalkRecord {
    /// Forward displacement of the first `n` steps, m.
    pub fn forward(&self, n: usize) -> f64 {
        self.footsteps
            .get(n.min(self.footsteps.len()).wrapping_sub(1))
            .map_or(0.0, |f| f.0)
    }

    /// Forward displacement of each step, m.
    pub fn step_lengths(&self) -> Vec<f64> {
        let mut prev = 0.0;
        self.footsteps
            .iter()
            .map(|f| {
                let d = f.0 - prev;
                prev = f.0;
                d
            })
            .collect()
    }

    /// The walker this walk began with, from the cell's start posture
    /// `start` (the posture itself, or its exchange when the walk kept the
    /// start's support leg): every recorded step begins with an exchange
    /// from here.
    pub fn first(&self, model: &Model, start: Walker) -> Walker {
        crate::search::Walk::first(model, start, self.kept_support)
    }

    /// The walk's first `steps` steps replayed from the cell's start
    /// posture `start` with the search's 27 `commands`: every slice,
    /// exchanges included (for stick figures and animations).
    pub fn replay(
        &self,
        model: &Model,
        commands: &[Command; 27],
        start: Walker,
        steps: usize,
    ) -> Vec<Walker> {
        let mut w = self.first(model, start);
        let mut out = vec![w];
        for step in self.commands.iter().take(steps) {
            w = w.exchange(model);
            out.push(w);
            for &c in step {
                w = Walker {
                    state: model.step(&w.state, commands[c as usize]),
                    ..w
                };
                out.push(w);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::{SearchParams, Searcher, walk};
    use crate::starts::{StartPositionsParams, find_posture};
    use model::{BipedState, ModelParams, Terrain};

    /// A recorded walk replayed from its start passes through the states
    /// the search walked, and its step lengths add up to where it got.
    #[test]
    fn a_record_replays_its_walk_and_knows_its_step_lengths() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let p = StartPositionsParams::default();
        let (q, _) = find_posture(&model, &p.cell(189), p.grid);
        let start = Walker::at_origin(BipedState::at_rest(q.unwrap()));
        let search = SearchParams::gaitfarm();
        let w = walk(
            &Searcher::new(&model, &terrain, &search, [1.0; 7], &start),
            start,
            4,
        );
        let r = record(&model, start, 0, 189, &w);
        let lengths = r.step_lengths();
        assert_eq!(lengths.len(), 4);
        let sum: f64 = lengths.iter().sum();
        assert!((sum - r.forward(4)).abs() < 1e-12, "{sum} {}", r.forward(4));
        let mut torques = model.params().torques;
        if let Some(n) = search.neutral_nm {
            torques.neutral_nm = n;
        }
        let commands = Command::all(&torques);
        let frames = r.replay(&model, &commands, start, 3);
        let slices: usize = r.commands.iter().take(3).map(Vec::len).sum();
        assert_eq!(frames.len(), 1 + 3 + slices);
        assert_eq!(frames.last().unwrap().state, w.steps[2].end.state);
    }
}
