//! Obstacle spaces (9.2): the hyperrectangles of the state space in which a
//! virtual evaluation function is used, and the *boundary adjuster* that
//! refines their bounds by hill climbing on the number of successful test
//! crossings.
//!
//! A box starts as the minimum and maximum, on every dimension of the
//! obstacle space, of the states annotated with its VEF (9.2.2). Bounds
//! are inclusive, A ≤ x ≤ B as 9.2.3 writes them (9.2.2's strict
//! inequalities would leave out the very states the box was made from).
//!
//! The adjuster is a state machine, so that each round's candidates can be
//! scored anywhere (as units on the farm): [`Adjuster::candidates`] lists
//! the box sets to score, [`Adjuster::advance`] takes their scores and moves
//! on. It adjusts one bound of one box at a time: it tries dropping the
//! bound's dimension and moving the bound one step in or out, and keeps
//! the candidate that scores at least as well as the current boxes and is
//! preferred by (more successes, fewer bounding planes, narrower). It stops
//! after a pass over every bound changes nothing.

use serde::{Deserialize, Serialize};

use super::vef::Vef;

/// A ≤ x\[dim\] ≤ B.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    pub dim: usize,
    pub lo: f64,
    pub hi: f64,
}

/// A hyperrectangle labelled with the VEF used inside it. A dimension
/// without a bound is unconstrained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleBox {
    pub vef: Vef,
    pub bounds: Vec<Bound>,
}

impl ObstacleBox {
    /// 9.2.2: the box spanned by `states` on the dimensions `dims`.
    pub fn spanning(vef: Vef, states: &[&[f64]], dims: &[usize]) -> ObstacleBox {
        assert!(!states.is_empty(), "a box spans at least one state");
        let bounds = dims
            .iter()
            .map(|&dim| Bound {
                dim,
                lo: states.iter().map(|s| s[dim]).fold(f64::INFINITY, f64::min),
                hi: states
                    .iter()
                    .map(|s| s[dim])
                    .fold(f64::NEG_INFINITY, f64::max),
            })
            .collect();
        ObstacleBox { vef, bounds }
    }

    pub fn contains(&self, x: &[f64]) -> bool {
        self.bounds
            .iter()
            .all(|b| b.lo <= x[b.dim] && x[b.dim] <= b.hi)
    }

    /// Width in steps of each dimension, summed (the adjuster's "narrower").
    fn width(&self, step: &impl Fn(usize) -> f64) -> f64 {
        self.bounds
            .iter()
            .map(|b| (b.hi - b.lo) / step(b.dim))
            .sum()
    }

    /// Whether two boxes share a point.
    pub fn overlaps(&self, other: &ObstacleBox) -> bool {
        self.bounds.iter().all(|a| {
            other
                .bounds
                .iter()
                .filter(|b| b.dim == a.dim)
                .all(|b| a.lo <= b.hi && b.lo <= a.hi)
        })
    }

    /// 9.2.4: the ways of cutting `other`'s region out of this box along
    /// one shared dimension (keeping the part below or above it).
    pub fn without(&self, other: &ObstacleBox) -> Vec<ObstacleBox> {
        let mut out = Vec::new();
        for (i, a) in self.bounds.iter().enumerate() {
            let Some(b) = other.bounds.iter().find(|b| b.dim == a.dim) else {
                continue;
            };
            if a.lo < b.lo {
                let mut c = self.clone();
                c.bounds[i].hi = c.bounds[i].hi.min(b.lo.next_down());
                out.push(c);
            }
            if b.hi < a.hi {
                let mut c = self.clone();
                c.bounds[i].lo = c.bounds[i].lo.max(b.hi.next_up());
                out.push(c);
            }
        }
        out
    }
}

/// Which bound of which box is being adjusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Cursor {
    boxed: usize,
    bound: usize,
}

/// The boundary adjuster (9.2.3) as rounds of candidates to score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adjuster {
    pub boxes: Vec<ObstacleBox>,
    /// The current boxes' score (successful test crossings), once known.
    pub score: Option<u64>,
    /// The step of each dimension, by dimension index.
    steps: Vec<f64>,
    cursor: Cursor,
    /// Bounds visited since the last change.
    unchanged: usize,
    pub rounds: u64,
}

impl Adjuster {
    /// `steps[d]` is how far one move shifts a bound of dimension d.
    pub fn new(boxes: Vec<ObstacleBox>, steps: Vec<f64>) -> Adjuster {
        Adjuster {
            boxes,
            score: None,
            steps,
            cursor: Cursor { boxed: 0, bound: 0 },
            unchanged: 0,
            rounds: 0,
        }
    }

    fn bounds_total(&self) -> usize {
        self.boxes.iter().map(|b| b.bounds.len()).sum()
    }

    /// Whether the adjuster has finished: a full pass changed nothing.
    pub fn done(&self) -> bool {
        self.score.is_some() && self.unchanged >= self.bounds_total()
    }

    /// The box sets to score this round. The first round scores the
    /// current boxes alone; later rounds the moves of one bound.
    pub fn candidates(&self) -> Vec<Vec<ObstacleBox>> {
        if self.score.is_none() {
            return vec![self.boxes.clone()];
        }
        if self.done() {
            return Vec::new();
        }
        let Cursor { boxed, bound } = self.cursor;
        let b = self.boxes[boxed].bounds[bound];
        let step = self.steps[b.dim];
        let mut out = Vec::new();
        let mut with = |f: &dyn Fn(&mut ObstacleBox)| {
            let mut set = self.boxes.clone();
            f(&mut set[boxed]);
            out.push(set);
        };
        with(&|x| {
            x.bounds.remove(bound);
        });
        for (dlo, dhi) in [(step, 0.0), (-step, 0.0), (0.0, -step), (0.0, step)] {
            if b.lo + dlo <= b.hi + dhi {
                with(&|x| {
                    x.bounds[bound].lo += dlo;
                    x.bounds[bound].hi += dhi;
                });
            }
        }
        out
    }

    /// Takes the scores of [`Self::candidates`], in order, and moves on.
    pub fn advance(&mut self, scores: &[u64]) {
        self.rounds += 1;
        let Some(current) = self.score else {
            self.score = Some(scores[0]);
            return;
        };
        let candidates = self.candidates();
        assert_eq!(scores.len(), candidates.len(), "one score per candidate");
        let steps = &self.steps;
        let step = |d: usize| steps[d];
        let key = |set: &[ObstacleBox], score: u64| {
            let planes: usize = set.iter().map(|b| 2 * b.bounds.len()).sum();
            let width: f64 = set.iter().map(|b| b.width(&step)).sum();
            (std::cmp::Reverse(score), planes, width)
        };
        let mut best: Option<(usize, _)> = None;
        for (i, (set, &s)) in candidates.iter().zip(scores).enumerate() {
            if s < current {
                continue;
            }
            let k = key(set, s);
            if best
                .as_ref()
                .is_none_or(|(_, b)| k.partial_cmp(b).is_some_and(|o| o.is_lt()))
            {
                best = Some((i, k));
            }
        }
        let here = key(&self.boxes, current);
        match best {
            Some((i, k)) if k.partial_cmp(&here).is_some_and(|o| o.is_lt()) => {
                let dropped = candidates[i][self.cursor.boxed].bounds.len()
                    < self.boxes[self.cursor.boxed].bounds.len();
                self.boxes = candidates[i].clone();
                self.score = Some(scores[i]);
                self.unchanged = 0;
                if dropped {
                    self.normalise_cursor();
                }
            }
            _ => {
                self.unchanged += 1;
                self.next_bound();
            }
        }
    }

    fn next_bound(&mut self) {
        self.cursor.bound += 1;
        self.normalise_cursor();
    }

    /// Moves the cursor onto an existing bound (wrapping over the boxes).
    fn normalise_cursor(&mut self) {
        if self.bounds_total() == 0 {
            return;
        }
        while self.cursor.bound >= self.boxes[self.cursor.boxed].bounds.len() {
            self.cursor.bound = 0;
            self.cursor.boxed = (self.cursor.boxed + 1) % self.boxes.len();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skills::vef::Qual;

    fn vef() -> Vef {
        Vef(vec![Qual::Zero, Qual::Plus])
    }

    #[test]
    fn a_box_spans_its_states_inclusively() {
        let s: [&[f64]; 3] = [&[1.0, 5.0], &[3.0, -2.0], &[2.0, 0.0]];
        let b = ObstacleBox::spanning(vef(), &s, &[0, 1]);
        assert_eq!(
            b.bounds,
            [
                Bound {
                    dim: 0,
                    lo: 1.0,
                    hi: 3.0
                },
                Bound {
                    dim: 1,
                    lo: -2.0,
                    hi: 5.0
                }
            ]
        );
        assert!(s.iter().all(|x| b.contains(x)));
        assert!(!b.contains(&[3.5, 0.0]));
    }

    /// Runs the adjuster against a scorer, as the farm would round by round.
    fn adjust(a: &mut Adjuster, score: impl Fn(&[ObstacleBox]) -> u64) {
        while !a.done() {
            let scores: Vec<u64> = a.candidates().iter().map(|c| score(c)).collect();
            a.advance(&scores);
            assert!(a.rounds < 1000, "the adjuster terminates");
        }
    }

    /// Test crossings succeed when the box covers x0 ∈ [2, 4] (what the
    /// crossing needs) and nothing of x0 ≥ 6 (where the VEF does harm); x1
    /// does not matter, so its dimension is dropped.
    #[test]
    fn the_adjuster_drops_what_does_not_matter_and_keeps_what_does() {
        let start = ObstacleBox {
            vef: vef(),
            bounds: vec![
                Bound {
                    dim: 0,
                    lo: 1.0,
                    hi: 7.0,
                },
                Bound {
                    dim: 1,
                    lo: 0.0,
                    hi: 1.0,
                },
            ],
        };
        let score = |set: &[ObstacleBox]| {
            let b = &set[0];
            let covers = |x0: f64| (0..=10).all(|k| b.contains(&[x0, f64::from(k) / 10.0]));
            let needed = [2.0, 3.0, 4.0].iter().filter(|&&x| covers(x)).count();
            let harm = [6.0, 7.0]
                .iter()
                .filter(|&&x| b.contains(&[x, 0.5]))
                .count();
            (needed + 2 - harm) as u64
        };
        let mut a = Adjuster::new(vec![start], vec![1.0, 0.5]);
        adjust(&mut a, score);
        assert_eq!(a.score, Some(5));
        let b = &a.boxes[0];
        assert!(b.bounds.iter().all(|x| x.dim == 0), "x1 dropped: {b:?}");
        let x0 = b.bounds[0];
        assert!(x0.lo <= 2.0 && (4.0..6.0).contains(&x0.hi), "{x0:?}");
    }

    #[test]
    fn overlapping_boxes_can_be_cut_apart_on_either_side() {
        let a = ObstacleBox {
            vef: vef(),
            bounds: vec![Bound {
                dim: 0,
                lo: 0.0,
                hi: 10.0,
            }],
        };
        let b = ObstacleBox {
            vef: Vef(vec![Qual::Zero, Qual::Minus]),
            bounds: vec![Bound {
                dim: 0,
                lo: 6.0,
                hi: 12.0,
            }],
        };
        assert!(a.overlaps(&b));
        let cuts = a.without(&b);
        assert_eq!(cuts.len(), 1, "only the part below b remains possible");
        assert!(!cuts[0].overlaps(&b));
        assert_eq!(cuts[0].bounds[0].lo, 0.0);
        let back = b.without(&a);
        assert_eq!(back.len(), 1);
        assert!(!back[0].overlaps(&a));
    }
}
