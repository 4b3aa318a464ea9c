//! Walks: steps in a row from a start, on the foot the search says, with
//! the beam's step backtracking; and their replay.

use serde::{Deserialize, Serialize};

use model::{Command, Model, Walker};

use super::params::FirstSupport;
use super::{Searcher, Step, WalkFailure};

/// A walk of up to `max_steps` steps from a start walker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Walk {
    pub steps: Vec<Step>,
    /// `None` when all steps were done.
    pub failure: Option<WalkFailure>,
    /// The first step kept the start's support leg and began without an
    /// exchange ([`FirstSupport::EitherFoot`]).
    pub kept_support: bool,
}

impl Walk {
    /// The walker a walk from `start` begins with: `start` itself, or with
    /// the support kept, the walker whose exchange is `start` (for a start
    /// at rest the exchange is an involution, up to rounding of the foot's
    /// position), so that every step of the walk, the first too, begins
    /// with an exchange.
    pub fn first(model: &Model, start: Walker, kept_support: bool) -> Walker {
        if kept_support {
            start.exchange(model)
        } else {
            start
        }
    }
}

/// Walks from `start` (a posture with both feet on the ground), on the
/// foot `first-support` says. Either foot is tried only from a start at
/// rest: the exchange renames the rates too (the free leg's become the
/// support leg's, assumption 8), so only at rest is the walker whose
/// exchange is `start` the same biped standing on its other foot.
pub fn walk(searcher: &Searcher<'_>, start: Walker, max_steps: u64) -> Walk {
    let w = walk_from(searcher, start, max_steps);
    if w.failure.is_none()
        || searcher.params.first_support == FirstSupport::Exchange
        || start.state.v != [0.0; 5]
    {
        return w;
    }
    let other = walk_from(
        searcher,
        Walk::first(searcher.model, start, true),
        max_steps,
    );
    if other.steps.len() > w.steps.len() {
        Walk {
            kept_support: true,
            ..other
        }
    } else {
        w
    }
}

/// [`walk`] with every step, the first too, beginning with an exchange.
/// With `step-backtracks`, a step that finds no end takes back the step
/// before and plans it again passing over the ends already tried; a step
/// whose ends are all spent takes back the one before it, and so on.
fn walk_from(searcher: &Searcher<'_>, start: Walker, max_steps: u64) -> Walk {
    let mut steps: Vec<Step> = Vec::new();
    // The surviving ends passed over at each step taken.
    let mut skipped: Vec<usize> = Vec::new();
    let mut budget = searcher.params.step_backtracks;
    let mut skip = 0;
    // The walk that got furthest before failing, returned when the
    // backtracks are spent.
    let mut furthest: Option<Walk> = None;
    while (steps.len() as u64) < max_steps {
        let before = steps.last().map_or(start, |s| s.end);
        match searcher.step_skipping(&before, skip) {
            Ok(s) => {
                steps.push(s);
                skipped.push(skip);
                skip = 0;
            }
            Err(f) => {
                let further = |w: &Walk| w.steps.len() >= steps.len();
                if budget == 0 || steps.is_empty() {
                    // This walk, or an earlier try that got as far.
                    return match furthest {
                        Some(w) if further(&w) => w,
                        _ => Walk {
                            steps,
                            failure: Some(f),
                            kept_support: false,
                        },
                    };
                }
                if !furthest.as_ref().is_some_and(further) {
                    furthest = Some(Walk {
                        steps: steps.clone(),
                        failure: Some(f),
                        kept_support: false,
                    });
                }
                budget -= 1;
                steps.pop();
                skip = skipped.pop().expect("one per step") + 1;
            }
        }
    }
    Walk {
        steps,
        failure: None,
        kept_support: false,
    }
}

/// Replays a recorded walk from `start`, the walker it was walked from,
/// command by command (from [`Walk::first`]: exchange, then the step's
/// commands), returning the walker at each step end.
pub fn replay(model: &Model, commands: &[Command; 27], start: Walker, walk: &Walk) -> Vec<Walker> {
    let mut w = Walk::first(model, start, walk.kept_support);
    let mut ends = Vec::new();
    for s in &walk.steps {
        w = w.exchange(model);
        for &c in &s.commands {
            w = Walker {
                state: model.step(&w.state, commands[c as usize]),
                ..w
            };
        }
        ends.push(w);
    }
    ends
}
