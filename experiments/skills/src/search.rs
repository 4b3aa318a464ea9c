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

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::kinematics::{Kinematics, SinCosMemo};
use model::{Command, Failure, Model, Terrain, Walker};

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
    /// The thesis's search: greedy, survival weights, start-posture goal.
    pub fn thesis(backtrack: bool) -> Self {
        SearchParams {
            algorithm: Algorithm::Greedy,
            backtrack,
            beam_width: 20,
            candidates: 4,
            lookahead: 2,
            weights: WeightSource::Survival,
            goal: GoalKind::StartPosture,
            goal_step_m: 0.012,
            foot_placement: 0.0,
            neutral_nm: None,
            min_slices: 1,
            max_slices: 12,
            height_unit_m: None,
            profile_lead_m: None,
            step_backtracks: 0,
            first_support: FirstSupport::Exchange,
        }
    }

    /// gaitfarm's capture search (issue 16's): the beam of
    /// [`SearchParams::gaitfarm`] with the capture-point evaluation (θ and
    /// η unweighted: no motor moves them, so within a beam layer they only
    /// rank one step length against another; foot-placement k = 1, which
    /// makes the placement terms the next support leg's divergent
    /// components θ + θ'/ω and η + η'/ω), either foot first, and an 18 mm
    /// step goal.
    pub fn gaitfarm_capture() -> Self {
        SearchParams {
            weights: WeightSource::Fixed([0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0]),
            foot_placement: 1.0,
            goal_step_m: 0.018,
            first_support: FirstSupport::EitherFoot,
            ..Self::gaitfarm()
        }
    }

    /// gaitfarm's search: a beam over the 27 commands with a foot-placement
    /// term and a symmetric-cycle goal (a departure from 6.2.4).
    pub fn gaitfarm() -> Self {
        SearchParams {
            algorithm: Algorithm::Beam,
            backtrack: false,
            beam_width: 20,
            candidates: 4,
            lookahead: 2,
            weights: WeightSource::Unit,
            goal: GoalKind::SymmetricCycle,
            goal_step_m: 0.012,
            foot_placement: 1.5,
            neutral_nm: Some([0.0, 0.657, 0.0]),
            min_slices: 1,
            max_slices: 12,
            height_unit_m: None,
            profile_lead_m: None,
            step_backtracks: 0,
            first_support: FirstSupport::Exchange,
        }
    }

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

/// Goal values of θ ψ φ η ζ, foot height and hip height (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Goal(pub [f64; 7]);

impl Goal {
    /// The posture of `w` as a goal (the thesis's start-posture goal).
    pub fn posture_of(model: &Model, terrain: &Terrain, w: &Walker) -> Goal {
        let q = w.state.q;
        Goal([
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            w.clearance(model, terrain),
            w.hip_height(model),
        ])
    }
}

/// The evaluation of 6.2.4 with its options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub weights: [f64; 7],
    /// Weights of the five rates (goal: at rest); zero in the thesis's
    /// evaluation, random in the "dynamic" weightings of Fig. 6.5.
    pub rate_weights: [f64; 5],
    pub goal: Goal,
    pub foot_placement: f64,
    /// The heights' unit, m (`None`: the leg length).
    pub height_unit_m: Option<f64>,
    /// See [`SearchParams::profile_lead_m`].
    pub profile_lead_m: Option<f64>,
}

const OMEGA_ROLL: f64 = 5.830_951_894_845_301; // √34
const OMEGA_PITCH: f64 = 6.115_553_940_568_498; // √37.4

impl Evaluation {
    /// E(s): weighted squared errors over the inner state space.
    pub fn eval(&self, model: &Model, terrain: &Terrain, w: &Walker) -> f64 {
        self.eval_of(model, terrain, w, &w.kinematics(model))
    }

    /// [`Evaluation::eval`] given the walker's kinematics.
    pub fn eval_of(&self, model: &Model, terrain: &Terrain, w: &Walker, kin: &Kinematics) -> f64 {
        let l = self
            .height_unit_m
            .unwrap_or_else(|| model.params().leg_length_m);
        let q = w.state.q;
        let v = w.state.v;
        let g = self.goal.0;
        let k = self.foot_placement;
        let mut e = [0.0; 7];
        for i in 0..5 {
            e[i] = q[i] - g[i];
        }
        e[2] += k * v[0] / OMEGA_ROLL;
        e[4] += k * v[3] / OMEGA_PITCH;
        let foot = w.free_foot_of(kin);
        let ground = match self.profile_lead_m {
            None => terrain.surface(foot[0]).height,
            Some(lead) => {
                let ground = profile_height(terrain, foot[0], lead);
                // The hip roll lifts the free foot by 2r sin ψ
                // (`Kinematics::foot_z`): its goal is the roll that lifts
                // the foot to the ground ahead.
                let rise = ground - terrain.surface(w.foot[0]).height;
                let r2 = 2.0 * model.params().hip_half_width_m;
                e[1] = q[1] - (g[1].sin() + rise / r2).clamp(-1.0, 1.0).asin();
                ground
            }
        };
        e[5] = (foot[2] - ground - g[5]) / l;
        e[6] = (kin.hip_height - g[6]) / l;
        let rates: f64 = v
            .iter()
            .zip(&self.rate_weights)
            .map(|(v, w)| w * v * v)
            .sum();
        e.iter()
            .zip(&self.weights)
            .map(|(e, w)| w * e * e)
            .sum::<f64>()
            + rates
    }
}

/// The highest ground from `x` to `lead` ahead of it, sampled every
/// millimetre (the obstacle's profile as the teacher's goal reads it; a
/// fence stands `WALL_WIDTH_M` wide on the terrain, so the samples see it).
pub fn profile_height(terrain: &Terrain, x: f64, lead: f64) -> f64 {
    let mm = (lead / 0.001).round() as u64;
    (0..=mm)
        .map(|k| terrain.surface(x + k as f64 * 0.001).height)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Builds the goal of a search from the start walker.
pub fn goal(p: &SearchParams, model: &Model, terrain: &Terrain, start: &Walker) -> Goal {
    let q0 = start.state.q;
    let hh0 = start.hip_height(model);
    match p.goal {
        GoalKind::StartPosture => Goal::posture_of(model, terrain, start),
        GoalKind::SymmetricCycle => {
            let (l, k, step_m) = (model.params().leg_length_m, p.foot_placement, p.goal_step_m);
            // Half a slice-quantised step of 0.2 s: the fall over 0.1 s.
            let a = (step_m / (2.0 * l)).asin();
            let eta = a;
            let zeta = -a + k * (OMEGA_PITCH * 0.1).tanh().recip() * a;
            let ts = 0.5 * (q0[0] - q0[2]);
            let theta = ts;
            let phi = -ts + k * (OMEGA_ROLL * 0.1).tanh() * ts;
            Goal([theta, 0.0, phi, eta, zeta, 0.0, hh0])
        }
    }
}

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

/// A state of the beam: its parent in the previous layer and the command
/// that reached it, so paths are rebuilt only for the winners.
#[derive(Debug, Clone)]
struct Node {
    e: f64,
    parent: usize,
    command: u8,
    walker: Walker,
    exchangeable: bool,
}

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

    fn greedy(&self, start: Walker, backtrack: bool) -> Result<Step, WalkFailure> {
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

    fn beam(
        &self,
        start: Walker,
        width: usize,
        candidates: usize,
        lookahead: u64,
        mut skip: usize,
    ) -> Result<Step, WalkFailure> {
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
        for (e, depth, index) in ends.into_iter().take(candidates) {
            let w = layers[depth][index].walker;
            let next = w.exchange(self.model);
            if next.posture_failure(self.model, self.terrain).is_none()
                && self.survivable(&next, lookahead)
            {
                if skip > 0 {
                    skip -= 1;
                    continue;
                }
                let mut commands = Vec::with_capacity(depth);
                let (mut d, mut i) = (depth, index);
                while d > 0 {
                    let node = &layers[d][i];
                    commands.push(node.command);
                    i = node.parent;
                    d -= 1;
                }
                commands.reverse();
                *self.layers.borrow_mut() = layers;
                return Ok(Step {
                    commands,
                    end: w,
                    evaluation: e,
                });
            }
        }
        *self.layers.borrow_mut() = layers;
        Err(WalkFailure::NoStepEnd)
    }
}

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

/// The searches of a manifest: the thesis's plain and backtracking searches,
/// gaitfarm's beam search, forward and backward (the backward walks give
/// gait discovery its backward gaits), and gaitfarm's capture search.
pub fn default_searches() -> BTreeMap<String, SearchParams> {
    BTreeMap::from([
        ("thesis".to_owned(), SearchParams::thesis(false)),
        ("thesis-backtrack".to_owned(), SearchParams::thesis(true)),
        ("gaitfarm".to_owned(), SearchParams::gaitfarm()),
        (
            "gaitfarm-backward".to_owned(),
            SearchParams {
                goal_step_m: -0.012,
                ..SearchParams::gaitfarm()
            },
        ),
        (
            "gaitfarm-capture".to_owned(),
            SearchParams::gaitfarm_capture(),
        ),
    ])
}

/// The 7-D weights a search uses.
pub fn weights_for(source: &WeightSource, survival: [f64; 7]) -> [f64; 7] {
    match source {
        WeightSource::Survival => survival,
        WeightSource::Unit => [1.0; 7],
        WeightSource::Fixed(w) => *w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::starts::{StartPositionsParams, find_posture};
    use model::{BipedState, ModelParams};

    fn start(cell: u64) -> Walker {
        let model = Model::new(ModelParams::default());
        let p = StartPositionsParams::default();
        let (q, _) = find_posture(&model, &p.cell(cell), p.grid);
        Walker::at_origin(BipedState::at_rest(q.expect("feasible cell")))
    }

    const SURVIVAL: [f64; 7] = [2.3, 3.1, 1.4, 3.3, 2.4, 1.0, 1.0];

    fn walk_with(params: &SearchParams, weights: [f64; 7], cell: u64, steps: u64) -> Walk {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let s = start(cell);
        walk(
            &Searcher::new(&model, &terrain, params, weights, &s),
            s,
            steps,
        )
    }

    #[test]
    fn the_thesis_search_reads_its_weights() {
        let p = SearchParams::thesis(false);
        let differs = (0..392).step_by(13).any(|cell| {
            let a = walk_with(&p, SURVIVAL, cell, 3);
            let b = walk_with(&p, [1.0, 0.1, 1.0, 0.1, 3.0, 0.5, 0.5], cell, 3);
            a != b
        });
        assert!(differs, "changing the weights changed no walk");
    }

    #[test]
    fn backtracking_never_completes_fewer_steps_than_plain_search() {
        for cell in (0..392).step_by(9) {
            let plain = walk_with(&SearchParams::thesis(false), SURVIVAL, cell, 20);
            let back = walk_with(&SearchParams::thesis(true), SURVIVAL, cell, 20);
            assert!(back.steps.len() >= plain.steps.len(), "cell {cell}");
        }
    }

    #[test]
    fn a_recorded_walk_replayed_command_by_command_reproduces_its_states() {
        let model = Model::new(ModelParams::default());
        let p = SearchParams::gaitfarm();
        let s = start(200);
        let w = walk_with(&p, SURVIVAL, 200, 10);
        assert!(!w.steps.is_empty());
        let mut torques = model.params().torques;
        torques.neutral_nm = p.neutral_nm.unwrap();
        let ends = replay(&model, &Command::all(&torques), s, &w);
        let recorded: Vec<Walker> = w.steps.iter().map(|s| s.end).collect();
        assert_eq!(ends, recorded);
    }

    /// Replays `w` from `start` with `p`'s commands and checks every step
    /// end against the recorded one.
    fn assert_replays(p: &SearchParams, start: Walker, w: &Walk) {
        let model = Model::new(ModelParams::default());
        let mut torques = model.params().torques;
        torques.neutral_nm = p.neutral_nm.unwrap();
        let ends = replay(&model, &Command::all(&torques), start, w);
        let recorded: Vec<Walker> = w.steps.iter().map(|s| s.end).collect();
        assert_eq!(ends, recorded);
    }

    /// Cell 11 (θ = -0.098) falls within 10 steps when its free leg takes
    /// the first step; standing on the other leg first, it walks on, and
    /// the walk replays from the walker `Walk::first` gives.
    #[test]
    fn either_foot_first_walks_on_where_the_exchange_fails_and_replays() {
        let either = SearchParams::gaitfarm_capture();
        let exchange = SearchParams {
            first_support: FirstSupport::Exchange,
            ..either.clone()
        };
        let w = weights_for(&either.weights, [1.0; 7]);
        let lost = walk_with(&exchange, w, 11, 10);
        assert!(lost.failure.is_some() && !lost.kept_support, "{lost:?}");
        let kept = walk_with(&either, w, 11, 10);
        assert!(kept.failure.is_none() && kept.kept_support);
        assert_replays(&either, start(11), &kept);
        // From a moving biped's step end the walk always exchanges.
        let model = Model::new(ModelParams::default());
        let (terrain, moving) = (Terrain::flat(), lost.steps[0].end);
        assert_ne!(moving.state.v, [0.0; 5]);
        let from_moving =
            |p: &SearchParams| walk(&Searcher::new(&model, &terrain, p, w, &moving), moving, 10);
        let plain = from_moving(&exchange);
        assert!(plain.failure.is_some());
        assert_eq!(from_moving(&either), plain);
        // A walk that needs no second try is the exchange's.
        let fine = walk_with(&either, w, 189, 10);
        assert!(fine.failure.is_none() && !fine.kept_support);
        assert_eq!(fine.steps, walk_with(&exchange, w, 189, 10).steps);
    }

    /// Taking back steps never walks fewer, and what it walks replays. Of
    /// the 392 cells' 12-step walks, only cell 142's changes: 9 steps
    /// where the plain walk dies after 8 — the walks that fail are lost
    /// long before the step that finds no end.
    #[test]
    fn step_backtracks_take_back_steps_and_the_walk_replays() {
        let plain = SearchParams::gaitfarm();
        let back = SearchParams {
            step_backtracks: 20,
            ..plain.clone()
        };
        for cell in [142, 0, 189] {
            let a = walk_with(&plain, [1.0; 7], cell, 12);
            let b = walk_with(&back, [1.0; 7], cell, 12);
            assert!(b.steps.len() >= a.steps.len(), "cell {cell}");
            assert_replays(&back, start(cell), &b);
            if cell == 142 {
                assert_eq!((a.steps.len(), b.steps.len()), (8, 9));
                assert!(b.failure.is_some());
            }
        }
    }

    #[test]
    fn the_profile_is_the_highest_ground_within_the_lead() {
        use model::{Obstacle, ObstacleKind};
        let step = |height| Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Step,
                x: 0.1,
                height,
                width: 1.0,
            }],
        };
        let up = step(0.01);
        assert_eq!(profile_height(&up, 0.07, 0.02), 0.0);
        assert_eq!(profile_height(&up, 0.085, 0.02), 0.01);
        assert_eq!(profile_height(&up, 0.12, 0.02), 0.01);
        let down = step(-0.01);
        assert_eq!(profile_height(&down, 0.09, 0.02), 0.0);
        assert_eq!(profile_height(&down, 0.1, 0.02), -0.01);
        // A fence stands 10 mm wide on the terrain.
        let fence = Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Wall,
                x: 0.1,
                height: 0.01,
                width: 0.0,
            }],
        };
        assert_eq!(profile_height(&fence, 0.07, 0.02), 0.0);
        assert_eq!(profile_height(&fence, 0.085, 0.02), 0.01);
        assert_eq!(profile_height(&fence, 0.1, 0.02), 0.01);
        assert_eq!(profile_height(&fence, 0.111, 0.02), 0.0);
    }

    /// The teacher's evaluation equals the normal one on flat ground; in
    /// front of a step up it prefers a free foot (and a hip roll) raised
    /// toward the step's top.
    #[test]
    fn the_teachers_goal_follows_the_obstacles_profile() {
        use model::{Obstacle, ObstacleKind};
        let model = Model::new(ModelParams::default());
        let s = start(200).exchange(&model);
        let plain = SearchParams::gaitfarm();
        let teacher = SearchParams {
            profile_lead_m: Some(0.02),
            ..plain.clone()
        };
        let flat = Terrain::flat();
        let e = |p: &SearchParams, t: &Terrain, w: &Walker| {
            Searcher::new(&model, t, p, [1.0; 7], &s).e(w)
        };
        assert_eq!(e(&teacher, &flat, &s), e(&plain, &flat, &s));
        let foot = s.free_foot(&model)[0];
        let up = Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Step,
                x: foot + 0.01,
                height: 0.01,
                width: 1.0,
            }],
        };
        // The same posture with the free hip rolled up by 0.1 rad: its foot
        // 7.5 mm higher.
        let mut raised = s;
        raised.state.q[1] += 0.1;
        let gain = |p: &SearchParams| e(p, &up, &s) - e(p, &up, &raised);
        assert!(gain(&teacher) > 0.0, "the teacher prefers the raised foot");
        assert!(gain(&plain) < 0.0, "the normal search prefers it down");
        // A step down ahead changes nothing until the foot is past its edge.
        let down = |x| Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Step,
                x,
                height: -0.01,
                width: 1.0,
            }],
        };
        let ahead = down(foot + 0.01);
        assert_eq!(e(&teacher, &ahead, &s), e(&plain, &ahead, &s));
        let past = down(foot - 0.001);
        assert_ne!(e(&teacher, &past, &s), e(&plain, &past, &s));
    }

    /// Pins gaitfarm's search from one start so a refactor cannot change
    /// behaviour unnoticed.
    #[test]
    fn gaitfarm_search_first_steps_from_cell_200_are_pinned() {
        let w = walk_with(&SearchParams::gaitfarm(), SURVIVAL, 200, 4);
        let summary: Vec<String> = w
            .steps
            .iter()
            .map(|s| {
                format!(
                    "{:?} x={:.4} E={:.5}",
                    s.commands, s.end.foot[0], s.evaluation
                )
            })
            .collect();
        expect_test::expect![[r#"
            (
                [
                    "[18] x=-0.0476 E=0.06238",
                    "[23, 23] x=-0.0069 E=0.12509",
                    "[21, 18] x=-0.0516 E=0.08796",
                    "[23] x=-0.0266 E=0.18642",
                ],
                None,
            )
        "#]]
        .assert_debug_eq(&(summary, w.failure));
    }
}
