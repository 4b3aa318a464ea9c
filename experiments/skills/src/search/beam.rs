//! gaitfarm's beam search: a beam over the 27 commands, every state inside
//! the exchange window a candidate step end, the best candidates checked
//! for a survivable next step.

use model::Walker;

use super::{Searcher, Step, WalkFailure};

/// A state of the beam: its parent in the previous layer and the command
/// that reached it, so paths are rebuilt only for the winners.
#[derive(Debug, Clone)]
pub(super) struct Node {
    e: f64,
    parent: usize,
    command: u8,
    walker: Walker,
    exchangeable: bool,
}

impl Searcher<'_> {
    /// Whether some `slices`-long continuation of `w` survives.
    fn survivable(&self, w: &Walker, slices: u64) -> bool {
        if slices == 0 {
            return true;
        }
        self.commands.iter().any(|&u| {
            w.advance(self.model, self.terrain, u)
                .is_ok_and(|n| self.survivable(&n, slices - 1))
        })
    }

    pub(super) fn beam(
        &self,
        start: Walker,
        width: usize,
        candidates: usize,
        lookahead: u64,
        skip: usize,
    ) -> Result<Step, WalkFailure> {
        let mut ends = self.beam_ends(start, width, candidates, lookahead, skip + 1);
        if ends.len() > skip {
            Ok(ends.swap_remove(skip))
        } else {
            Err(WalkFailure::NoStepEnd)
        }
    }

    /// The beam's best surviving step ends from `start`, best first, at
    /// most `keep` of them (of the `candidates` checked).
    pub(super) fn beam_ends(
        &self,
        start: Walker,
        width: usize,
        candidates: usize,
        lookahead: u64,
        keep: usize,
    ) -> Vec<Step> {
        let window = self.model.params().contact.exchange_window_m;
        let root = Node {
            e: self.e(&start),
            parent: 0,
            command: 0,
            walker: start,
            exchangeable: false,
        };
        let mut layers = std::mem::take(&mut *self.layers.borrow_mut());
        for l in &mut layers {
            l.clear();
        }
        if layers.is_empty() {
            layers.push(Vec::new());
        }
        layers[0].push(root);
        // A layer's nodes stay where they were made; the beam is the
        // indices of the last layer's best `width`, best first. Sorting
        // (E, index) keys, stably, orders exactly as sorting the nodes
        // would, without moving them.
        let mut beam: Vec<usize> = vec![0];
        let mut keys: Vec<(f64, usize)> = Vec::with_capacity(width * 27);
        let mut ends: Vec<(f64, usize, usize)> = Vec::new(); // (E, depth, index)
        for depth in 1..=self.params.max_slices as usize {
            if layers.len() <= depth {
                layers.push(Vec::with_capacity(width * 27));
            }
            let (done, rest) = layers.split_at_mut(depth);
            let (prev, children) = (&done[depth - 1], &mut rest[0]);
            for &b in &beam {
                let node = &prev[b];
                self.each_successor(&node.walker, |command, r| {
                    if let Ok((walker, e, k)) = r {
                        let foot = walker.free_foot_of(&k);
                        let s = self.terrain.surface(foot[0]);
                        let exchangeable = s.solid && foot[2] - s.height <= window;
                        children.push(Node {
                            e,
                            parent: b,
                            command,
                            walker,
                            exchangeable,
                        });
                    }
                });
            }
            if children.is_empty() {
                break;
            }
            // Ties keep beam order, then command order: the index, which
            // follows both, breaks them.
            if depth as u64 >= self.params.min_slices {
                ends.extend(
                    children
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| c.exchangeable)
                        .map(|(i, c)| (c.e, depth, i)),
                );
            }
            keys.clear();
            keys.extend(children.iter().enumerate().map(|(i, c)| (c.e, i)));
            let by_key =
                |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
            if keys.len() > width {
                keys.select_nth_unstable_by(width, by_key);
                keys.truncate(width);
            }
            keys.sort_unstable_by(by_key);
            beam.clear();
            beam.extend(keys.iter().map(|&(_, i)| i));
        }
        // By E, then depth, then place in the layer: the order in which
        // the old stable sorts ranked them.
        let by_rank = |a: &(f64, usize, usize), b: &(f64, usize, usize)| {
            a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
        };
        if ends.len() > candidates {
            ends.select_nth_unstable_by(candidates, by_rank);
            ends.truncate(candidates);
        }
        ends.sort_unstable_by(by_rank);
        let mut kept = Vec::new();
        for (e, depth, index) in ends.into_iter().take(candidates) {
            if kept.len() >= keep {
                break;
            }
            let w = layers[depth][index].walker;
            let next = w.exchange(self.model);
            if next.posture_failure(self.model, self.terrain).is_none()
                && self.survivable(&next, lookahead)
            {
                let mut commands = Vec::with_capacity(depth);
                let (mut d, mut i) = (depth, index);
                while d > 0 {
                    let node = &layers[d][i];
                    commands.push(node.command);
                    i = node.parent;
                    d -= 1;
                }
                commands.reverse();
                kept.push(Step {
                    commands,
                    end: w,
                    evaluation: e,
                });
            }
        }
        *self.layers.borrow_mut() = layers;
        kept
    }
}
