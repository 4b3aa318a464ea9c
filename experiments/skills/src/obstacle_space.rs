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
//! on. It first cuts overlapping boxes apart, one pair per round (9.2.4),
//! keeping the cut that crosses most. Then it adjusts one box per round:
//! it tries removing the box, dropping one of its bounds, or moving one
//! bound a quarter of its width inward, and keeps the candidate that scores
//! at least as well as the current boxes and is preferred by (more
//! successes, fewer bounding planes, narrower). It stops when every box in
//! turn kept its bounds.
//!
//! **Two departures, each an option** (9.2.3 adjusts a box's bounds and
//! drops its dimensions; 9.2.4 removes an overlap from one box when "the
//! obstacle crossing capabilities of the robot remain unaffected"):
//! * removing a whole box is a candidate ([`Adjuster::with_box_removal`],
//!   on by default; off, a box keeps at least its VEF, and an overlap with
//!   no bounded dimension to cut along is left);
//! * an overlap is cut by the cut that crosses most even when it crosses
//!   fewer than before ([`OverlapCuts::Best`], the default), or, 9.2.4's
//!   reading ([`OverlapCuts::Unaffected`]), only by a cut that crosses as
//!   many as before; an overlap no cut keeps so is left, and the boxes'
//!   moves may keep it (they never add one).
//!
//! **Compound moves** (gaitfarm's, `compound`): a round that keeps a move
//! of a box's bounds also remembers every other move of that box that
//! scored as well; the next round adds one more candidate, all of them at
//! once (a bound dropped by any of them is dropped, the others take the
//! innermost of their moves). It is scored like every other candidate and
//! kept only when it is preferred, so the adjuster still only climbs, in
//! fewer rounds where the moves are independent.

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

/// How the adjuster cuts overlapping boxes apart (9.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OverlapCuts {
    /// gaitfarm's: every overlap is cut, by the cut that crosses most, even
    /// when that is fewer than before.
    Best,
    /// 9.2.4's reading: a cut is kept only when the crossings stay as they
    /// were (the best such); an overlap no cut keeps so is left.
    Unaffected,
}

impl OverlapCuts {
    pub fn name(self) -> &'static str {
        match self {
            OverlapCuts::Best => "best",
            OverlapCuts::Unaffected => "unaffected",
        }
    }
}

/// What the adjuster does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Phase {
    /// Cutting overlapping boxes apart (9.2.4), one pair per round.
    Overlaps,
    /// Hill-climbing the bounds of box `boxed`; `unchanged` boxes in a row
    /// have kept their bounds.
    Bounds { boxed: usize, unchanged: usize },
}

/// The boundary adjuster (9.2.3, 9.2.4) as rounds of candidates to score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adjuster {
    pub boxes: Vec<ObstacleBox>,
    /// The current boxes' score (successful test crossings), once known.
    pub score: Option<u64>,
    /// The narrowest move of a bound, by dimension index.
    min_steps: Vec<f64>,
    phase: Phase,
    pub rounds: u64,
    /// Whether to try compound moves.
    compound: bool,
    /// The compound move the next round tries: box `boxed` with every
    /// move of the last round that scored as well as the one kept.
    pending: Option<ObstacleBox>,
    /// Whether removing a whole box is a candidate (gaitfarm's).
    remove: bool,
    /// How overlaps are cut apart.
    cuts: OverlapCuts,
    /// Overlapping pairs left as they are (no cut kept the crossings, or
    /// none was possible), as the boxes were when left.
    left: Vec<(ObstacleBox, ObstacleBox)>,
}

/// Whether box `i` of `set` overlaps a box of it that box `i` of `before`
/// did not (the sets differ only in box `i`).
fn new_overlap(before: &[ObstacleBox], set: &[ObstacleBox], i: usize) -> bool {
    set.iter()
        .enumerate()
        .any(|(j, b)| j != i && set[i].overlaps(b) && !before[i].overlaps(&before[j]))
}

impl Adjuster {
    /// `min_steps[d]`: a bound of dimension d never moves by less.
    pub fn new(boxes: Vec<ObstacleBox>, min_steps: Vec<f64>) -> Adjuster {
        Adjuster {
            boxes,
            score: None,
            min_steps,
            phase: Phase::Overlaps,
            rounds: 0,
            compound: false,
            pending: None,
            remove: true,
            cuts: OverlapCuts::Best,
            left: Vec::new(),
        }
    }

    /// The same adjuster with removing a whole box a candidate or not (see
    /// the module doc).
    pub fn with_box_removal(mut self, on: bool) -> Adjuster {
        self.remove = on;
        self
    }

    /// The same adjuster cutting overlaps as `cuts` says.
    pub fn with_overlap_cuts(mut self, cuts: OverlapCuts) -> Adjuster {
        self.cuts = cuts;
        self
    }

    /// Whether removing a whole box is a candidate.
    pub fn removes_boxes(&self) -> bool {
        self.remove
    }

    /// How overlaps are cut apart.
    pub fn overlap_cuts(&self) -> OverlapCuts {
        self.cuts
    }

    /// The first overlapping pair not left as it is.
    fn next_overlap(&self) -> Option<(usize, usize)> {
        let set = &self.boxes;
        (0..set.len())
            .flat_map(|i| (i + 1..set.len()).map(move |j| (i, j)))
            .find(|&(i, j)| {
                set[i].overlaps(&set[j])
                    && !self.left.iter().any(|(a, b)| *a == set[i] && *b == set[j])
            })
    }

    /// The overlapping pairs among the boxes (after the overlaps are cut,
    /// those left as they are: none unless 9.2.4's reading or no box
    /// removal left some).
    pub fn overlaps_left(&self) -> usize {
        let set = &self.boxes;
        (0..set.len())
            .flat_map(|i| (i + 1..set.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| set[i].overlaps(&set[j]))
            .count()
    }

    /// The same adjuster trying compound moves (see the module doc).
    pub fn with_compound_moves(mut self, on: bool) -> Adjuster {
        self.compound = on;
        self
    }

    /// Whether the adjuster has finished: every box kept its bounds for a
    /// whole round of its own, or no box is left.
    pub fn done(&self) -> bool {
        self.score.is_some()
            && match self.phase {
                Phase::Overlaps => false,
                Phase::Bounds { unchanged, .. } => {
                    self.boxes.is_empty() || unchanged >= self.boxes.len()
                }
            }
    }

    /// The least score a candidate of this round needs to be kept: the
    /// current boxes' while adjusting bounds (and while cutting overlaps
    /// with [`OverlapCuts::Unaffected`]), 0 (every score counts) before
    /// and while cutting overlaps with [`OverlapCuts::Best`]. A
    /// candidate's count may stop as soon as it cannot reach it.
    pub fn needed(&self) -> u64 {
        match (self.score, self.phase, self.cuts) {
            (Some(s), Phase::Bounds { .. }, _)
            | (Some(s), Phase::Overlaps, OverlapCuts::Unaffected) => s,
            _ => 0,
        }
    }

    /// The box sets to score this round: the current boxes alone first;
    /// then the ways of cutting apart the first overlapping pair (not left
    /// as it is); then every move of one box: removing it (with box
    /// removal), dropping one of its bounds, or moving one bound a quarter
    /// of the box's width on that dimension inward (never by less than the
    /// dimension's least step). A move that makes two boxes overlap that
    /// did not is not a candidate.
    pub fn candidates(&self) -> Vec<Vec<ObstacleBox>> {
        if self.score.is_none() {
            return vec![self.boxes.clone()];
        }
        if self.done() {
            return Vec::new();
        }
        let replace = |i: usize, b: Option<ObstacleBox>| {
            let mut set = self.boxes.clone();
            match b {
                Some(b) => set[i] = b,
                None => {
                    set.remove(i);
                }
            }
            set
        };
        match self.phase {
            Phase::Overlaps => {
                let Some((i, j)) = self.next_overlap() else {
                    return Vec::new();
                };
                let mut out: Vec<Vec<ObstacleBox>> = Vec::new();
                out.extend(
                    self.boxes[i]
                        .without(&self.boxes[j])
                        .into_iter()
                        .map(|c| replace(i, Some(c))),
                );
                out.extend(
                    self.boxes[j]
                        .without(&self.boxes[i])
                        .into_iter()
                        .map(|c| replace(j, Some(c))),
                );
                if out.is_empty() && self.remove {
                    // No bounded dimension to cut along: one box goes.
                    out.push(replace(i, None));
                    out.push(replace(j, None));
                }
                out
            }
            Phase::Bounds { boxed, .. } => {
                let b = &self.boxes[boxed];
                let mut out = Vec::new();
                if self.remove {
                    out.push(replace(boxed, None));
                }
                for (k, bound) in b.bounds.iter().enumerate() {
                    let mut dropped = b.clone();
                    dropped.bounds.remove(k);
                    out.push(replace(boxed, Some(dropped)));
                    let step = ((bound.hi - bound.lo) / 4.0).max(self.min_steps[bound.dim]);
                    // Inward only, while the bound stays a bound: a box
                    // starts as the span of every state that used its VEF,
                    // and the adjuster looks for the smallest that crosses
                    // (outward moves were tried: the default run's
                    // crossings did not change and the adjuster took 40%
                    // longer).
                    if bound.lo + step <= bound.hi {
                        for (dlo, dhi) in [(step, 0.0), (0.0, -step)] {
                            let mut moved = b.clone();
                            moved.bounds[k].lo += dlo;
                            moved.bounds[k].hi += dhi;
                            out.push(replace(boxed, Some(moved)));
                        }
                    }
                }
                if let Some(c) = &self.pending
                    && !out.iter().any(|set| set.get(boxed) == Some(c))
                {
                    out.push(replace(boxed, Some(c.clone())));
                }
                out.retain(|set| {
                    set.len() < self.boxes.len() || !new_overlap(&self.boxes, set, boxed)
                });
                if out.is_empty() {
                    // Nothing to try (no bound, no removal): the box as it
                    // is, so that the round still moves on.
                    out.push(self.boxes.clone());
                }
                out
            }
        }
    }

    /// (more successes, fewer bounding planes, narrower): smaller is better.
    fn key(&self, set: &[ObstacleBox], score: u64) -> (std::cmp::Reverse<u64>, usize, f64) {
        let steps = &self.min_steps;
        let step = |d: usize| steps[d];
        let planes: usize = set.iter().map(|b| 2 * b.bounds.len()).sum();
        let width: f64 = set.iter().map(|b| b.width(&step)).sum();
        (std::cmp::Reverse(score), planes, width)
    }

    /// Takes the scores of [`Self::candidates`], in order, and moves on.
    pub fn advance(&mut self, scores: &[u64]) {
        let candidates = self.candidates();
        assert_eq!(scores.len(), candidates.len(), "one score per candidate");
        self.rounds += 1;
        let Some(current) = self.score else {
            self.score = Some(scores[0]);
            self.settle_overlaps();
            return;
        };
        let phase = self.phase;
        self.pending = None;
        let any_cut = phase == Phase::Overlaps && self.cuts == OverlapCuts::Best;
        let best = (0..candidates.len())
            .filter(|&i| any_cut || scores[i] >= current)
            .min_by(|&a, &b| {
                self.key(&candidates[a], scores[a])
                    .partial_cmp(&self.key(&candidates[b], scores[b]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
        match self.phase {
            Phase::Overlaps => {
                match best {
                    Some(i) => {
                        self.boxes = candidates[i].clone();
                        self.score = Some(scores[i]);
                    }
                    None => {
                        // No cut keeps the crossings: the overlap is left.
                        let (i, j) = self.next_overlap().expect("a pair was cut");
                        self.left
                            .push((self.boxes[i].clone(), self.boxes[j].clone()));
                    }
                }
                self.settle_overlaps();
            }
            Phase::Bounds { boxed, unchanged } => {
                let better = best.filter(|&i| {
                    self.key(&candidates[i], scores[i]) < self.key(&self.boxes, current)
                });
                match better {
                    Some(i) => {
                        if self.compound && candidates[i].len() == self.boxes.len() {
                            self.pending = compound(
                                &self.boxes[boxed],
                                (0..candidates.len())
                                    .filter(|&j| {
                                        candidates[j].len() == self.boxes.len()
                                            && scores[j] >= scores[i]
                                    })
                                    .map(|j| &candidates[j][boxed]),
                            )
                            .filter(|c| *c != candidates[i][boxed]);
                        }
                        self.boxes = candidates[i].clone();
                        self.score = Some(scores[i]);
                        let boxed = if self.boxes.is_empty() {
                            0
                        } else {
                            boxed % self.boxes.len()
                        };
                        self.phase = Phase::Bounds {
                            boxed,
                            unchanged: 0,
                        };
                    }
                    None => {
                        self.phase = Phase::Bounds {
                            boxed: (boxed + 1) % self.boxes.len(),
                            unchanged: unchanged + 1,
                        };
                    }
                }
            }
        }
    }

    /// Moves on to the bounds once no overlap is left to cut: overlaps
    /// with no candidate at all (no bounded dimension to cut along, no box
    /// removal) are left at once.
    fn settle_overlaps(&mut self) {
        while let Some((i, j)) = self.next_overlap() {
            if !self.candidates_of_overlap_empty() {
                return;
            }
            self.left
                .push((self.boxes[i].clone(), self.boxes[j].clone()));
        }
        self.phase = Phase::Bounds {
            boxed: 0,
            unchanged: 0,
        };
    }

    /// Whether the first overlap not left has no cut (and no removal) to try.
    fn candidates_of_overlap_empty(&self) -> bool {
        let Some((i, j)) = self.next_overlap() else {
            return true;
        };
        !self.remove
            && self.boxes[i].without(&self.boxes[j]).is_empty()
            && self.boxes[j].without(&self.boxes[i]).is_empty()
    }
}

/// `old` with every one of `moved` (each `old` with one bound dropped or
/// moved) at once: a dimension any of them dropped is dropped, the others
/// take the innermost of their bounds; `None` when that leaves a bound
/// empty.
fn compound<'a>(
    old: &ObstacleBox,
    moved: impl Iterator<Item = &'a ObstacleBox>,
) -> Option<ObstacleBox> {
    let mut out = old.clone();
    for m in moved {
        out.bounds
            .retain(|b| m.bounds.iter().any(|x| x.dim == b.dim));
        for b in &mut out.bounds {
            let x = m
                .bounds
                .iter()
                .find(|x| x.dim == b.dim)
                .expect("kept above");
            b.lo = b.lo.max(x.lo);
            b.hi = b.hi.min(x.hi);
        }
    }
    out.bounds.iter().all(|b| b.lo <= b.hi).then_some(out)
}

/// The file a run writes its learned obstacle spaces to.
pub const OBSTACLE_SPACES_FILE: &str = "obstacle-spaces.toml";

/// The version of `obstacle-spaces.toml` this build writes and reads.
pub const OBSTACLE_SPACES_FORMAT: u32 = 1;

/// `obstacle-spaces.toml`: the learned boxes with their VEFs and bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ObstacleSpaces {
    pub format: u32,
    /// The dimensions' names, in the order of the state's coordinates.
    pub dimensions: Vec<String>,
    pub threshold_rad: f64,
    pub rounds: u64,
    pub converged: bool,
    #[serde(default, rename = "box")]
    pub boxes: Vec<BoxEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct BoxEntry {
    /// The VEF as the thesis writes it, over η ζ θ ψ φ, e.g. `(000+0)`.
    pub vef: String,
    #[serde(default, rename = "bound")]
    pub bounds: Vec<BoundEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct BoundEntry {
    pub dimension: String,
    pub min: f64,
    pub max: f64,
}

impl ObstacleSpaces {
    pub fn to_toml(&self) -> String {
        format!(
            "# The obstacle spaces learned by chapter 9's boundary adjuster: one box per\n\
             # virtual evaluation function (over eta zeta theta psi phi), bounds inclusive.\n\
             # Angles in rad, heights and distances in m.\n{}",
            toml::to_string(self).expect("obstacle spaces serialise")
        )
    }

    /// Parses `obstacle-spaces.toml`; the error names the byte range.
    pub fn from_toml(text: &str) -> Result<Self, super::exemplars::ExemplarsError> {
        let spaces: ObstacleSpaces =
            toml::from_str(text).map_err(|e| super::exemplars::ExemplarsError {
                span: e.span(),
                message: e.message().to_owned(),
            })?;
        if spaces.format != OBSTACLE_SPACES_FORMAT {
            return Err(super::exemplars::ExemplarsError {
                span: None,
                message: format!(
                    "field `format`: {} is not the format this build reads ({OBSTACLE_SPACES_FORMAT})",
                    spaces.format
                ),
            });
        }
        Ok(spaces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vef::Qual;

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
            let Some(b) = set.first() else {
                return 2; // no box: nothing crossed, nothing harmed
            };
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

    /// Compound moves reach the same kind of box as single moves, in
    /// fewer rounds, and the adjuster still only climbs.
    #[test]
    fn compound_moves_take_fewer_rounds_to_the_same_kind_of_box() {
        let start = ObstacleBox {
            vef: vef(),
            bounds: vec![
                Bound {
                    dim: 0,
                    lo: 0.0,
                    hi: 40.0,
                },
                Bound {
                    dim: 1,
                    lo: -40.0,
                    hi: 40.0,
                },
            ],
        };
        // The box must cover x0 ∈ [10, 12] (any x1) and nothing of x0 > 30.
        let score = |set: &[ObstacleBox]| -> u64 {
            let Some(b) = set.first() else { return 1 };
            let covers =
                (10..=12).all(|x| (-4..=4).all(|y| b.contains(&[x as f64, 10.0 * y as f64])));
            u64::from(covers) + u64::from(!b.contains(&[35.0, 0.0]))
        };
        let run = |compound: bool| {
            let mut a =
                Adjuster::new(vec![start.clone()], vec![1.0, 1.0]).with_compound_moves(compound);
            let mut scores = Vec::new();
            while !a.done() {
                let s: Vec<u64> = a.candidates().iter().map(|c| score(c)).collect();
                a.advance(&s);
                scores.push(a.score.unwrap());
                assert!(a.rounds < 1000);
            }
            assert!(scores.windows(2).all(|w| w[0] <= w[1]), "{scores:?}");
            a
        };
        let (plain, compound) = (run(false), run(true));
        for a in [&plain, &compound] {
            assert_eq!(a.score, Some(2));
            let b = &a.boxes[0];
            assert!(b.bounds.iter().all(|x| x.dim == 0), "x1 dropped: {b:?}");
            assert!(
                b.bounds[0].lo <= 10.0 && (12.0..35.0).contains(&b.bounds[0].hi),
                "{b:?}"
            );
        }
        assert!(
            compound.rounds < plain.rounds,
            "{} vs {}",
            compound.rounds,
            plain.rounds
        );
    }

    /// Two moves that each keep the score but together lose it: the
    /// compound is tried and not kept.
    #[test]
    fn a_compound_move_that_scores_worse_than_its_parts_is_not_kept() {
        let start = ObstacleBox {
            vef: vef(),
            bounds: vec![Bound {
                dim: 0,
                lo: 0.0,
                hi: 40.0,
            }],
        };
        // Crosses when the box holds x = 5 or x = 35, and never x = 100.
        let score = |set: &[ObstacleBox]| -> u64 {
            let Some(b) = set.first() else { return 0 };
            u64::from((b.contains(&[5.0]) || b.contains(&[35.0])) && !b.contains(&[100.0]))
        };
        let mut a = Adjuster::new(vec![start], vec![1.0]).with_compound_moves(true);
        let mut tried = false;
        while !a.done() {
            let candidates = a.candidates();
            tried |= candidates.iter().any(|set| {
                set.first()
                    .and_then(|b| b.bounds.first())
                    .is_some_and(|x| x.lo == 10.0 && x.hi == 30.0)
            });
            let s: Vec<u64> = candidates.iter().map(|c| score(c)).collect();
            a.advance(&s);
            assert_eq!(a.score, Some(1), "never worse");
            assert!(a.rounds < 1000);
        }
        assert!(tried, "the compound of the first two moves was a candidate");
        assert_eq!(score(&a.boxes), 1);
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

    /// 9.2.4 in the adjuster: overlapping boxes are cut apart first, by
    /// the cut that keeps most crossings, and hill-climbing never makes
    /// them overlap again.
    #[test]
    fn the_adjuster_cuts_overlaps_apart_keeping_what_crosses() {
        let b = |q: Qual, lo: f64, hi: f64| ObstacleBox {
            vef: Vef(vec![Qual::Zero, q]),
            bounds: vec![Bound { dim: 0, lo, hi }],
        };
        // Crossings need (0+) at 2 and at 7, (0-) at 11.
        let score = |set: &[ObstacleBox]| {
            let at = |q: Qual, x: f64| set.iter().any(|b| b.vef.0[1] == q && b.contains(&[x]));
            u64::from(at(Qual::Plus, 2.0))
                + u64::from(at(Qual::Plus, 7.0))
                + u64::from(at(Qual::Minus, 11.0))
        };
        let mut a = Adjuster::new(
            vec![b(Qual::Plus, 0.0, 10.0), b(Qual::Minus, 6.0, 12.0)],
            vec![0.5],
        );
        a.advance(&[score(&a.candidates()[0])]);
        assert_eq!(a.score, Some(3));
        // The cut of the (0+) box loses 7; the cut of the (0-) box keeps all.
        let cuts = a.candidates();
        assert_eq!(cuts.len(), 2);
        let scores: Vec<u64> = cuts.iter().map(|c| score(c)).collect();
        assert_eq!(scores, [2, 3]);
        a.advance(&scores);
        assert!(!a.boxes[0].overlaps(&a.boxes[1]));
        assert_eq!(a.boxes[0].bounds[0].hi, 10.0);
        adjust(&mut a, score);
        assert_eq!(a.score, Some(3));
        assert!(
            a.boxes.len() < 2 || !a.boxes[0].overlaps(&a.boxes[1]),
            "{:?}",
            a.boxes
        );
    }

    /// A box that only does harm: gaitfarm's adjuster removes it; with
    /// box removal off (9.2.3) it is never a candidate to remove, and the
    /// adjuster keeps the box, narrowed to where it harms least.
    #[test]
    fn without_box_removal_a_box_is_never_removed() {
        let start = ObstacleBox {
            vef: vef(),
            bounds: vec![Bound {
                dim: 0,
                lo: 0.0,
                hi: 8.0,
            }],
        };
        // Each of x = 1, 3, 5, 7 inside the box costs a crossing.
        let score = |set: &[ObstacleBox]| -> u64 {
            4 - [1.0, 3.0, 5.0, 7.0]
                .iter()
                .filter(|&&x| set.iter().any(|b| b.contains(&[x])))
                .count() as u64
        };
        let mut gaitfarm = Adjuster::new(vec![start.clone()], vec![0.5]);
        adjust(&mut gaitfarm, score);
        assert!(gaitfarm.boxes.is_empty(), "{:?}", gaitfarm.boxes);
        assert_eq!(gaitfarm.score, Some(4));
        let mut thesis = Adjuster::new(vec![start], vec![0.5]).with_box_removal(false);
        let mut removals = 0;
        while !thesis.done() {
            let candidates = thesis.candidates();
            removals += candidates.iter().filter(|c| c.is_empty()).count();
            let scores: Vec<u64> = candidates.iter().map(|c| score(c)).collect();
            thesis.advance(&scores);
            assert!(thesis.rounds < 1000);
        }
        assert_eq!(removals, 0);
        assert_eq!(thesis.boxes.len(), 1);
        assert!(thesis.score.unwrap() >= 3, "{:?}", thesis.boxes);
    }

    /// Two overlapping boxes whose every cut loses a crossing: gaitfarm's
    /// adjuster cuts them apart anyway, at a cost; 9.2.4's reading leaves
    /// the overlap, keeps every crossing, and no move adds an overlap.
    #[test]
    fn the_thesiss_overlap_cuts_never_lower_the_score() {
        let b = |q: Qual, lo: f64, hi: f64| ObstacleBox {
            vef: Vef(vec![Qual::Zero, q]),
            bounds: vec![Bound { dim: 0, lo, hi }],
        };
        // Crossings need (0+) at 2 and 7 and (0-) at 6 and 11: no cut of
        // [0, 10] against [5, 12] keeps them all.
        let score = |set: &[ObstacleBox]| {
            let at = |q: Qual, x: f64| set.iter().any(|b| b.vef.0[1] == q && b.contains(&[x]));
            u64::from(at(Qual::Plus, 2.0))
                + u64::from(at(Qual::Plus, 7.0))
                + u64::from(at(Qual::Minus, 6.0))
                + u64::from(at(Qual::Minus, 11.0))
        };
        let boxes = vec![b(Qual::Plus, 0.0, 10.0), b(Qual::Minus, 5.0, 12.0)];
        let mut gaitfarm = Adjuster::new(boxes.clone(), vec![0.5]);
        adjust(&mut gaitfarm, score);
        assert!(gaitfarm.score.unwrap() < 4, "{:?}", gaitfarm.boxes);
        assert_eq!(gaitfarm.overlaps_left(), 0);
        let mut thesis = Adjuster::new(boxes, vec![0.5]).with_overlap_cuts(OverlapCuts::Unaffected);
        thesis.advance(&[score(&thesis.candidates()[0])]);
        assert_eq!(thesis.needed(), 4, "a cut must keep every crossing");
        let mut scores = Vec::new();
        while !thesis.done() {
            let s: Vec<u64> = thesis.candidates().iter().map(|c| score(c)).collect();
            thesis.advance(&s);
            scores.push(thesis.score.unwrap());
            assert!(thesis.rounds < 1000);
        }
        assert!(scores.iter().all(|&s| s == 4), "{scores:?}");
        assert_eq!(thesis.boxes.len(), 2);
        assert_eq!(thesis.overlaps_left(), 1, "{:?}", thesis.boxes);
    }
}
