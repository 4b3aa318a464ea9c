//! A search's settings: which search, its weights, its goal, and the
//! options beyond the thesis.

use serde::{Deserialize, Serialize};

use model::base::check::Checker;

/// Which search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Hill-climbing (thesis 6.2.4).
    Greedy,
    /// A beam over the 27 commands (gaitfarm's departure).
    Beam,
}

/// Where the weights of E come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightSource {
    /// The run's survival-time weights (chapter 5), as the thesis does.
    Survival,
    /// All ones.
    Unit,
    /// Explicit weights of θ ψ φ η ζ, foot height, hip height.
    Fixed([f64; 7]),
}

/// What a step aims at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalKind {
    /// The start posture (thesis 6.2.3).
    StartPosture,
    /// The exchange posture of a symmetric cycle of step length
    /// `goal-step-m`, its roll amplitude taken from the start posture
    /// (gaitfarm's).
    SymmetricCycle,
}

/// Which foot a walk from a start with both feet down stands on first.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FirstSupport {
    /// Every step begins with a support exchange, the first too (6.2.4):
    /// the start's free leg becomes the support leg.
    #[default]
    Exchange,
    /// gaitfarm's: when the walk from the exchange fails, the walk from the
    /// start's own support leg is tried as well (its first step planned
    /// without an exchange), and the walk that went further is kept (the
    /// exchange's on a tie). Both feet are on the ground at the start, so
    /// either may take the first step; only from a start at rest (a walk
    /// from a moving biped's step end always exchanges).
    EitherFoot,
}

/// One search's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct SearchParams {
    pub algorithm: Algorithm,
    /// Greedy: one-level backtracking — when every successor of C fails,
    /// try the next operator in C's predecessor B, never further back.
    #[serde(default)]
    pub backtrack: bool,
    /// Beam: states kept per slice.
    #[serde(default = "twenty")]
    pub beam_width: u64,
    /// Beam: best step ends checked for a survivable continuation.
    #[serde(default = "four")]
    pub candidates: u64,
    /// Beam: slices the continuation after the exchange must survive.
    #[serde(default = "two")]
    pub lookahead: u64,
    pub weights: WeightSource,
    pub goal: GoalKind,
    /// Step length of the symmetric-cycle goal, m.
    #[serde(default = "twelve_mm")]
    pub goal_step_m: f64,
    /// k of the foot-placement term; 0 leaves the thesis's evaluation.
    #[serde(default)]
    pub foot_placement: f64,
    /// Neutral torques of the search's commands, N m (default: the model's).
    #[serde(default)]
    pub neutral_nm: Option<[f64; 3]>,
    /// A step has at least this many slices.
    #[serde(default = "one")]
    pub min_slices: u64,
    /// A step has at most this many slices.
    #[serde(default = "twelve")]
    pub max_slices: u64,
    /// The unit the evaluation measures the free foot's and the hip's
    /// heights in, m (6.2.4 does not print it; default: the leg length,
    /// so that they weigh like the angles in rad).
    #[serde(default)]
    pub height_unit_m: Option<f64>,
    /// The obstacle's profile in the goal (gaitfarm's teacher of 9.1): the
    /// free foot's height is measured above the highest ground from under
    /// it to this far ahead of it, m, and the hip roll's goal is the roll
    /// that lifts the free foot to that ground above the support foot's.
    /// `None`: the ground under the foot and the goal's own roll.
    #[serde(default)]
    pub profile_lead_m: Option<f64>,
    /// With `profile-lead-m` (gaitfarm's terrain walker): the ground ahead
    /// is read over the plane of the slope under the free foot, so that
    /// sloped ground rises ahead only where its gradient grows (a slope's
    /// foot, a step, a fence); on an even slope the foot's goal is the
    /// ground under it, where it lands. `false`: the highest ground ahead
    /// as it stands (the teacher's reading).
    #[serde(default)]
    pub profile_over_slope: bool,
    /// Beam: when no end of a step survives, the walk takes back the step
    /// before and takes its next surviving end instead, at most this many
    /// times per walk from each first foot (gaitfarm's; 0: a walk ends at
    /// its first dead step).
    #[serde(default)]
    pub step_backtracks: u64,
    /// Which foot a walk stands on first.
    #[serde(default)]
    pub first_support: FirstSupport,
}

fn one() -> u64 {
    1
}
fn two() -> u64 {
    2
}
fn four() -> u64 {
    4
}
fn twenty() -> u64 {
    20
}
fn twelve_mm() -> f64 {
    0.012
}
fn twelve() -> u64 {
    12
}

impl SearchParams {
    pub fn check(&self, c: &mut Checker) {
        c.count("beam-width", self.beam_width, 1, 10_000);
        c.count("candidates", self.candidates, 1, 10_000);
        c.count("lookahead", self.lookahead, 0, 4);
        c.count("step-backtracks", self.step_backtracks, 0, 100_000);
        c.custom(
            "step-backtracks",
            self.step_backtracks == 0 || self.algorithm == Algorithm::Beam,
            "takes back steps of the beam search only (the greedy search has one end per step)",
        );
        if let WeightSource::Fixed(w) = &self.weights {
            for (i, v) in w.iter().enumerate() {
                c.real(&format!("weights.fixed[{i}]"), *v, 0.0, 1e6);
            }
        }
        c.real("goal-step-m", self.goal_step_m, -0.3, 0.3);
        c.real("foot-placement", self.foot_placement, -10.0, 10.0);
        if let Some(n) = self.neutral_nm {
            for (i, v) in n.iter().enumerate() {
                c.real(&format!("neutral-nm[{i}]"), *v, -10.0, 10.0);
            }
        }
        c.count("min-slices", self.min_slices, 1, 100);
        c.count("max-slices", self.max_slices, self.min_slices.max(1), 100);
        if let Some(u) = self.height_unit_m {
            c.real("height-unit-m", u, 1e-6, 10.0);
        }
        if let Some(lead) = self.profile_lead_m {
            c.real("profile-lead-m", lead, 0.0, 1.0);
        }
    }
}

/// The 7-D weights a search uses.
pub fn weights_for(source: &WeightSource, survival: [f64; 7]) -> [f64; 7] {
    match source {
        WeightSource::Survival => survival,
        WeightSource::Unit => [1.0; 7],
        WeightSource::Fixed(w) => *w,
    }
}
