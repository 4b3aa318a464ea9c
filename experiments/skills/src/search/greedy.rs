//! The thesis's greedy search (6.2.4): hill-climbing on the evaluation,
//! the step ending at a local minimum, with optional one-level
//! backtracking.

use model::{Failure, Walker};

use super::{Searcher, Step, Successor, WalkFailure};

impl Searcher<'_> {
    pub(super) fn greedy(&self, start: Walker, backtrack: bool) -> Result<Step, WalkFailure> {
        let mut cur = start;
        let mut cur_e = self.e(&cur);
        let mut path: Vec<u8> = Vec::new();
        // B's successors and which of them C is (for one-level backtracking).
        let mut prev: Option<(Vec<Successor>, usize)> = None;
        while (path.len() as u64) < self.params.max_slices {
            let (succ, failure) = self.successors(&cur);
            if succ.is_empty() {
                // Dead end at C: try B's next operator, never further back.
                if let (true, Some((siblings, i))) = (backtrack, prev.as_mut())
                    && *i + 1 < siblings.len()
                {
                    *i += 1;
                    let (e, u, n) = siblings[*i];
                    path.pop();
                    path.push(u);
                    cur = n;
                    cur_e = e;
                    continue;
                }
                return Err(WalkFailure::DeadEnd(failure.unwrap_or(Failure::Fell)));
            }
            let (best_e, u, n) = succ[0];
            if best_e >= cur_e && path.len() as u64 >= self.params.min_slices {
                break; // a local minimum: the step is done
            }
            path.push(u);
            cur = n;
            cur_e = best_e;
            prev = Some((succ, 0));
        }
        Ok(Step {
            commands: path,
            end: cur,
            evaluation: cur_e,
        })
    }
}
