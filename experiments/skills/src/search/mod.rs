//! 6.2.4: searching for steps.
//!
//! A step starts with a support exchange; then a search over the 27
//! commands, slice by slice, looks for a path back toward the goal. Two
//! searches:
//!
//! * [`Algorithm::Greedy`]: the thesis's hill-climbing on the weighted
//!   evaluation; the step ends at a local minimum; optionally one-level
//!   backtracking when every successor fails.
//! * [`Algorithm::Beam`]: gaitfarm's own: a beam over the 27 commands, every
//!   state inside the exchange window a candidate step end, the best
//!   candidates checked for a survivable next step.
//!
//! The evaluation E = Σ w_i e_i² runs over the 7-D inner state space (the
//! five angles, foot height and hip height, heights divided by the leg
//! length). Options beyond the thesis: a foot-placement term (the free leg's
//! errors shifted by the support leg's fall velocity, capture-point style)
//! and a goal that carries direction (the exchange posture of a symmetric
//! cycle) instead of the start posture.

mod beam;
mod evaluation;
mod greedy;
mod named;
mod params;
#[cfg(test)]
mod tests;
mod walking;

pub use evaluation::{Evaluation, Goal, goal, profile_height, profile_over_slope};
pub use named::default_searches;
pub use params::{Algorithm, FirstSupport, GoalKind, SearchParams, WeightSource, weights_for};
pub use walking::{Walk, replay, walk};

use serde::{Deserialize, Serialize};

use model::kinematics::{Kinematics, SinCosMemo};
use model::{Command, Failure, Model, Terrain, Walker};

use beam::Node;

/// Why a walk stopped before its last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WalkFailure {
    /// The biped failed during the search (all successors failed).
    DeadEnd(Failure),
    /// The step ended with the free foot too high for an exchange.
    FootUp,
    /// The step ended with the free foot over a ditch.
    NoGround,
    /// The state right after an exchange had failed.
    AfterExchange(Failure),
    /// The beam found no state in the exchange window.
    NoStepEnd,
}

impl WalkFailure {
    pub fn name(self) -> String {
        match self {
            WalkFailure::DeadEnd(f) => format!("dead-end:{}", f.name()),
            WalkFailure::FootUp => "foot-up-at-step-end".into(),
            WalkFailure::NoGround => "no-ground-at-step-end".into(),
            WalkFailure::AfterExchange(f) => format!("after-exchange:{}", f.name()),
            WalkFailure::NoStepEnd => "no-step-end".into(),
        }
    }
}

/// A completed step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Indices into the search's 27 commands, one per slice.
    pub commands: Vec<u8>,
    /// The walker at the end of the step, before the next exchange.
    pub end: Walker,
    /// E at the end of the step.
    pub evaluation: f64,
}

/// A successor: its evaluation, the command index that reached it, the state.
type Successor = (f64, u8, Walker);

/// A prepared search: model, commands, evaluation.
#[derive(Debug, Clone)]
pub struct Searcher<'a> {
    pub model: &'a Model,
    pub terrain: &'a Terrain,
    pub params: &'a SearchParams,
    pub commands: [Command; 27],
    pub eval: Evaluation,
    /// The beam's layers, kept between steps so that a walk allocates them
    /// once (allocating them per step cost a tenth of the run in page faults).
    layers: std::cell::RefCell<Vec<Vec<Node>>>,
}

impl<'a> Searcher<'a> {
    pub fn new(
        model: &'a Model,
        terrain: &'a Terrain,
        params: &'a SearchParams,
        weights: [f64; 7],
        start: &Walker,
    ) -> Self {
        Self::with_goal(
            model,
            terrain,
            params,
            weights,
            goal(params, model, terrain, start),
        )
    }

    /// A search toward `target`'s posture: another gait's start, for
    /// interleaving, turning, switching and reaching a gait before control.
    pub fn toward(
        model: &'a Model,
        terrain: &'a Terrain,
        params: &'a SearchParams,
        weights: [f64; 7],
        target: &Walker,
    ) -> Self {
        Self::with_goal(
            model,
            terrain,
            params,
            weights,
            Goal::posture_of(model, terrain, target),
        )
    }

    /// A search toward an explicit goal.
    pub fn with_goal(
        model: &'a Model,
        terrain: &'a Terrain,
        params: &'a SearchParams,
        weights: [f64; 7],
        goal: Goal,
    ) -> Self {
        let mut torques = model.params().torques;
        if let Some(n) = params.neutral_nm {
            torques.neutral_nm = n;
        }
        Searcher {
            model,
            terrain,
            params,
            commands: Command::all(&torques),
            layers: std::cell::RefCell::new(Vec::new()),
            eval: Evaluation {
                weights,
                rate_weights: [0.0; 5],
                goal,
                foot_placement: params.foot_placement,
                height_unit_m: params.height_unit_m,
                profile_lead_m: params.profile_lead_m,
                profile_over_slope: params.profile_over_slope,
            },
        }
    }

    fn e(&self, w: &Walker) -> f64 {
        self.eval.eval(self.model, self.terrain, w)
    }

    /// The torques of a planned step's command indices.
    pub fn torques(&self, commands: &[u8]) -> Vec<Command> {
        commands
            .iter()
            .map(|&u| self.commands[u as usize])
            .collect()
    }

    /// The successor of `w` with the least E among those that have not
    /// failed, with its command index.
    pub fn best_successor(&self, w: &Walker) -> Option<(u8, Walker)> {
        self.successors(w).0.first().map(|&(_, u, n)| (u, n))
    }

    /// Successors of `w` that have not failed, sorted by E (stable, so ties
    /// keep command order).
    fn successors(&self, w: &Walker) -> (Vec<Successor>, Option<Failure>) {
        let mut out = Vec::with_capacity(27);
        let mut last_failure = None;
        self.each_successor(w, |i, r| match r {
            Ok((n, e, _)) => out.push((e, i, n)),
            Err(f) => last_failure = Some(f),
        });
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        (out, last_failure)
    }

    /// Calls `f` with each command index and its successor of `w` (with E)
    /// or the failure it leads to. The parent's free foot and each
    /// successor's kinematics are computed once, and each distinct angle's
    /// sine and cosine once over the 27 successors.
    fn each_successor(
        &self,
        w: &Walker,
        mut f: impl FnMut(u8, Result<(Walker, f64, Kinematics), Failure>),
    ) {
        let from = w.free_foot(self.model);
        let mut trig = SinCosMemo::default();
        for (i, &u) in self.commands.iter().enumerate() {
            let next = Walker {
                state: self.model.step(&w.state, u),
                ..*w
            };
            let k = Kinematics::of_sin_cos(self.model.params(), trig.of(&next.state.q));
            let r = Walker::checked_with(self.model, self.terrain, from, next, k)
                .map(|(n, k)| (n, self.eval.eval_of(self.model, self.terrain, &n, &k), k));
            f(i as u8, r);
        }
    }

    /// One step from the walker *before* its exchange.
    pub fn step(&self, before: &Walker) -> Result<Step, WalkFailure> {
        self.step_skipping(before, 0)
    }

    /// [`Searcher::step`] that passes over the best `skip` surviving step
    /// ends of the beam (the greedy search has one end: it ignores `skip`).
    fn step_skipping(&self, before: &Walker, skip: usize) -> Result<Step, WalkFailure> {
        match before.can_exchange(self.model, self.terrain) {
            Ok(()) => {}
            Err(model::walker::NoExchange::FootUp) => return Err(WalkFailure::FootUp),
            Err(model::walker::NoExchange::NoGround) => return Err(WalkFailure::NoGround),
        }
        let w = before.exchange(self.model);
        if let Some(f) = w.posture_failure(self.model, self.terrain) {
            return Err(WalkFailure::AfterExchange(f));
        }
        self.plan_skipping(w, skip)
    }

    /// The rest of a step from `w`, a walker after its exchange or in the
    /// middle of a step: the commands the search chooses from here to the
    /// step's end.
    pub fn plan(&self, w: Walker) -> Result<Step, WalkFailure> {
        self.plan_skipping(w, 0)
    }

    /// The best surviving ends of the rest of a step from `w`, best first,
    /// at most `n` (the greedy search has one end).
    pub fn plans(&self, w: Walker, n: usize) -> Vec<Step> {
        let p = self.params;
        match p.algorithm {
            Algorithm::Greedy => self.greedy(w, p.backtrack).ok().into_iter().collect(),
            Algorithm::Beam => self.beam_ends(
                w,
                p.beam_width as usize,
                p.candidates as usize,
                p.lookahead,
                n,
            ),
        }
    }

    fn plan_skipping(&self, w: Walker, skip: usize) -> Result<Step, WalkFailure> {
        let p = self.params;
        match p.algorithm {
            Algorithm::Greedy => self.greedy(w, p.backtrack),
            Algorithm::Beam => self.beam(
                w,
                p.beam_width as usize,
                p.candidates as usize,
                p.lookahead,
                skip,
            ),
        }
    }
}
