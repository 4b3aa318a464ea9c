//! One trial of 6.3.2's rule: the actions, how a trial failed and which
//! action that is due to, and [`interleave`], which runs a trial.

use serde::{Deserialize, Serialize};

use model::{Model, Terrain, Walker};
use skills::gaits::{self, Gait};
use skills::search::Searcher;

/// What the biped does at a step boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Action {
    /// One step of search toward the gait's start posture.
    Search,
    /// One execution of the gait's commands.
    Gait,
}

impl Action {
    pub fn name(self) -> &'static str {
        match self {
            Action::Search => "search",
            Action::Gait => "gait",
        }
    }
    pub fn letter(self) -> char {
        match self {
            Action::Search => 'S',
            Action::Gait => 'G',
        }
    }
}

/// 6.3.2's rule: the gait executes when the state is within Θ of its start
/// (strictly, so that Θ = 0 is search alone); otherwise search.
pub fn decide(distance: f64, theta: f64) -> Action {
    if distance < theta {
        Action::Gait
    } else {
        Action::Search
    }
}

/// How a trial ended early.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failed {
    /// The action being attempted.
    pub attempted: Action,
    pub reason: String,
    /// The action the failure is due to: the attempted one when it failed
    /// during its commands (or its search); the previous one when the step
    /// end that one left allowed no support exchange, or failed right after
    /// it; `None` when that was the trial's start.
    pub due_to: Option<Action>,
}

/// Whether the state before a step failed at the step's exchange (the
/// previous step's end is to blame), for either kind of action.
fn at_exchange(e: &ActionFailure) -> bool {
    use skills::gaits::GaitFailure as G;
    use skills::search::WalkFailure as W;
    match e {
        // A gait's own end is checked by the gait: only its start can be
        // the previous action's fault.
        ActionFailure::Gait(f) => matches!(f, G::NotReady | G::AfterExchange(_)),
        ActionFailure::Search(f) => matches!(f, W::FootUp | W::NoGround | W::AfterExchange(_)),
    }
}

enum ActionFailure {
    Gait(gaits::GaitFailure),
    Search(skills::search::WalkFailure),
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// The actions completed, in order.
    pub actions: Vec<Action>,
    /// The distance to the gait's start before each action, the failed one
    /// included.
    pub distances: Vec<f64>,
    /// `None` when `max-steps` actions were done.
    pub failure: Option<Failed>,
    /// Slices of the completed actions.
    pub slices: u64,
    /// World x of the support foot at the end minus at the start, m.
    pub forward_m: f64,
}

/// Interleaves `gait` with `searcher` (a search toward the gait's start
/// posture) from the gait's start, at tolerance `theta`. Both actions start
/// from a posture before its exchange and end before the next exchange, so
/// they compose.
pub fn interleave(
    model: &Model,
    terrain: &Terrain,
    searcher: &Searcher<'_>,
    gait: &Gait,
    theta: f64,
    max_steps: u64,
) -> Trial {
    let start = gait.walker();
    let target = gaits::inner(model, terrain, &start);
    let commands = gait.commands();
    let mut w = start;
    let mut t = Trial {
        actions: Vec::new(),
        distances: Vec::new(),
        failure: None,
        slices: 0,
        forward_m: 0.0,
    };
    for _ in 0..max_steps {
        let d = gaits::distance(&target, &gaits::inner(model, terrain, &w));
        t.distances.push(d);
        let action = decide(d, theta);
        let next: Result<(Walker, usize), ActionFailure> = match action {
            Action::Gait => gaits::execute(model, terrain, &w, &commands)
                .map(|n| (n, commands.len()))
                .map_err(ActionFailure::Gait),
            Action::Search => searcher
                .step(&w)
                .map(|s| (s.end, s.commands.len()))
                .map_err(ActionFailure::Search),
        };
        match next {
            Ok((n, slices)) => {
                w = n;
                t.actions.push(action);
                t.slices += slices as u64;
            }
            Err(e) => {
                let reason = match &e {
                    ActionFailure::Gait(f) => f.name(),
                    ActionFailure::Search(f) => f.name(),
                };
                let due_to = if at_exchange(&e) {
                    t.actions.last().copied()
                } else {
                    Some(action)
                };
                t.failure = Some(Failed {
                    attempted: action,
                    reason,
                    due_to,
                });
                break;
            }
        }
    }
    t.forward_m = w.foot[0] - start.foot[0];
    t
}
