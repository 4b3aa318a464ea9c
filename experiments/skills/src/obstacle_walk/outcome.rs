//! How a walk over a course went: its end and cause, the slices it shows,
//! and the steps it took.

use serde::{Deserialize, Serialize};

use model::{BipedState, Command, Failure};

/// Where the free and support feet were after one slice, and under which
/// box's VEF it was chosen (figures 9.2-9.12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dot {
    pub free: [f64; 3],
    pub support: [f64; 3],
    /// The box whose VEF chose the slice; `None`: the normal search.
    pub boxed: Option<u16>,
}

/// How a walk over a course ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WalkEnd {
    /// Both feet beyond the goal.
    Crossed,
    /// How the furthest attempt ended, when no backtrack was left.
    Fell,
    NoStep,
    Stuck,
}

impl WalkEnd {
    pub fn name(self) -> &'static str {
        match self {
            WalkEnd::Crossed => "crossed",
            WalkEnd::Fell => "fell",
            WalkEnd::NoStep => "no-step",
            WalkEnd::Stuck => "stuck",
        }
    }
}

/// One walk over a course.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CourseWalk {
    pub end: WalkEnd,
    pub backtracks: u64,
    /// Steps of the attempt shown (see `dots`).
    pub steps: u64,
    /// Slices chosen under a VEF, and how many of them found no command
    /// matching it.
    pub vef_slices: u64,
    pub unmatched: u64,
    /// The attempt shown, slice by slice: the crossing one, or, when no
    /// attempt crossed, the one that got furthest (the first of equals).
    pub dots: Vec<Dot>,
    /// That attempt's states just after each support exchange (each step's
    /// start, in the new support leg's frame).
    pub starts: Vec<BipedState>,
    /// What ended that attempt, when it did not cross.
    pub cause: Option<Cause>,
    /// Steps of that attempt walked by the gait under gaitfarm's
    /// controller (the rest: the search, or a VEF).
    pub gait_steps: u64,
    /// That attempt's torques, step by step and slice by slice (what an
    /// exemplar records).
    pub commands: Vec<Vec<Command>>,
    /// The last state that attempt reached (after a failing slice: the
    /// failed state).
    pub last: BipedState,
    /// The walk stopped with backtracks left: no earlier normal step had a
    /// length not yet tried (false for a crossed walk).
    pub nothing_to_backtrack_to: bool,
}

/// What ended a walk's final attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Cause {
    /// A slice (or the exchange) failed in the model.
    Model(Failure),
    /// Under a VEF, every one of the 27 commands failed.
    NoSurvivingCommand,
    /// The free foot could not be put down (too high, or over no ground).
    NoExchange,
    /// The search found no step, or no shorter one was left to try.
    NoStep,
    /// The step or slice limit was reached.
    Stuck,
}

impl CourseWalk {
    pub fn crossed(&self) -> bool {
        self.end == WalkEnd::Crossed
    }
}
