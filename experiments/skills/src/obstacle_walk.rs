//! Walking over obstacles with everything chapter 9 learns: the normal
//! search outside the obstacle spaces, a box's virtual evaluation function
//! inside it, and step-length adjustment by backtracking (9.3).
//!
//! The biped sees an obstacle when the ground between its feet and
//! `look-ahead-m` ahead of the front one differs from the ground under its
//! support foot by more than `detect-m` (10.2's 2 mm), or has no ground.
//! Until then the obstacle dimensions of its state read "no obstacle".
//!
//! Readings of what the thesis leaves open (named in the report):
//! * **The normal search** is gaitfarm's beam search on the real terrain
//!   (the thesis's greedy search walks from no start cell). It plans a
//!   whole step at its start and follows it; after a stretch under a VEF
//!   it plans the rest of the step from where the biped is.
//! * **The standard transition** of a state (9.1) is the first slice of
//!   the step the same search plans from that state on flat ground (at the
//!   support foot's height), with the walk's goal; when the beam finds no
//!   step end from there, the successor of least evaluation.
//! * **No candidate matches the VEF** (9.1.2 leaves it open): the
//!   candidates whose difference from the standard successor differs from
//!   the VEF in the fewest parameters, then the furthest of them.
//! * **The normal gait** (gaitfarm's controller, a departure): where no
//!   obstacle is in sight and no box holds the biped, and `normal` is
//!   `controller`, a step is one execution of the walk's gait (chapter 8's
//!   strong pair's first gait) under gaitfarm's step-to-step controller,
//!   taken when the controller holds it: the execution completes on the
//!   real terrain, and the controller then completes `hold-check` more on
//!   flat ground (predicted with the model, as the search predicts). Where
//!   it does not hold, the search plans the step. Step-length adjustment
//!   returns to a gait step as to a search step.
//! * **A wider beam near obstacles** (gaitfarm's): while an obstacle is in
//!   sight, and wherever the normal search finds no step, the step is
//!   planned with a beam and candidate step ends `widen` times wider. The
//!   search's own beam, pruned by the evaluation, keeps only the strides
//!   that run into the obstacle and then finds no step end.
//! * **Step-length adjustment** (9.3): skipping the first local minimum has
//!   no analogue in a beam, which looks at every step end at once. A
//!   backtrack returns to the start of the last step planned by the normal
//!   search (before the biped met the obstacle) and plans it again with a
//!   different length: first at least `length-change` slices longer (the
//!   thesis's longer step), then at least as many shorter; when both were
//!   tried it goes back one more normal step.

use serde::{Deserialize, Serialize};

use std::collections::VecDeque;

use super::gaits::execute;
use super::obstacle_space::{Adjuster, ObstacleBox};
use super::return_map::{HEIGHT, point_of};
use super::search::{Goal, SearchParams, Searcher};
use super::step_feedback::{Memory, StepFeedback};
use super::vef::Vef;
use model::terrain::WALL_WIDTH_M;
use model::{BipedState, Command, Failure, Model, ObstacleKind, Terrain, Walker};

/// The dimensions of the obstacle space, in order: the inner state in the
/// thesis's order of 9.4 (η ζ θ ψ φ, rad), the free foot's height above
/// the ground under it (m), and the seen obstacle's distance ahead of the
/// support foot (m), height (m; a slope's gradient) and width (m).
pub const DIMS: [&str; 9] = [
    "eta",
    "zeta",
    "theta",
    "psi",
    "phi",
    "foot-height",
    "distance",
    "obstacle-height",
    "obstacle-width",
];

/// The inner state's dimensions among [`DIMS`].
pub const INNER: [usize; 5] = [0, 1, 2, 3, 4];
pub const FOOT_HEIGHT: usize = 5;
pub const DISTANCE: usize = 6;
pub const OBSTACLE_HEIGHT: usize = 7;
pub const OBSTACLE_WIDTH: usize = 8;

/// The distance read when no obstacle is seen, m.
pub const NO_OBSTACLE_M: f64 = 1.0;

/// The inner state of `w` in the thesis's order (η ζ θ ψ φ).
pub fn inner(w: &Walker) -> [f64; 5] {
    let q = w.state.q;
    [q[3], q[4], q[0], q[1], q[2]]
}

model::params! {
    /// What the walker sees and how it walks (`[virtual-evaluation.walk]`).
    #[derive(Copy)]
    pub struct WalkParams {
        /// A difference of the ground ahead that counts as an obstacle, m.
        detect_m: f64 = 0.002, real(0.0, 0.1);
        /// How far ahead of the front foot the biped looks, m.
        look_ahead_m: f64 = 0.05, real(0.0, 1.0);
        /// Backtracks allowed in one walk (9.4: 5).
        max_backtracks: u64 = 5, count(0, 1000);
        /// Steps a walk may take before it counts as stuck.
        max_steps: u64 = 40, count(1, 10_000);
        /// Slices one step may take (under VEFs a step has no planned end).
        max_step_slices: u64 = 30, count(1, 1000);
        /// How many slices longer (or shorter) an adjusted step is at least.
        length_change: u64 = 2, count(1, 50);
        /// When the normal search finds no step, it searches again with its
        /// beam and its candidate step ends this many times wider (1: never).
        widen: u64 = 4, count(1, 100);
        /// What walks where no obstacle is in sight and no box holds the biped.
        normal: NormalWalk = NormalWalk::Controller;
        /// The controller takes a step only if it then holds the gait this
        /// many further executions on flat ground (predicted).
        hold_check: u64 = 3, count(0, 1000);
    }
}

/// What walks the normal steps (`walk.normal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalWalk {
    /// gaitfarm's controller holding the walk's gait where it holds it,
    /// the search otherwise (a departure).
    #[default]
    Controller,
    /// The normal search alone.
    Search,
}

impl NormalWalk {
    pub fn name(self) -> &'static str {
        match self {
            NormalWalk::Controller => "controller",
            NormalWalk::Search => "search",
        }
    }
}

/// The obstacle-space coordinates of `w` on `terrain` (see [`DIMS`]).
pub fn coordinates(model: &Model, terrain: &Terrain, w: &Walker, p: &WalkParams) -> [f64; 9] {
    let mut c = [0.0; 9];
    c[..5].copy_from_slice(&inner(w));
    c[FOOT_HEIGHT] = w.clearance(model, terrain);
    let (d, h, wd) = seen(model, terrain, w, p).unwrap_or((NO_OBSTACLE_M, 0.0, 0.0));
    c[DISTANCE] = d;
    c[OBSTACLE_HEIGHT] = h;
    c[OBSTACLE_WIDTH] = wd;
    c
}

/// The obstacle the biped sees: distance of its near edge ahead of the
/// support foot, its height and width; `None` when the ground ahead is
/// level within `detect-m`.
fn seen(model: &Model, terrain: &Terrain, w: &Walker, p: &WalkParams) -> Option<(f64, f64, f64)> {
    let support = w.foot[0];
    let free = w.free_foot(model)[0];
    let (rear, front) = (support.min(free), support.max(free));
    let ground = terrain.surface(support).height;
    let mm = ((front + p.look_ahead_m - rear) / 0.001).ceil().max(0.0) as u64;
    let differs = (0..=mm).any(|k| {
        let s = terrain.surface(rear + k as f64 * 0.001);
        !s.solid || (s.height - ground).abs() > p.detect_m
    });
    if !differs {
        return None;
    }
    let o = terrain
        .obstacles
        .iter()
        .filter(|o| o.beyond_x() > rear)
        .min_by(|a, b| a.x.total_cmp(&b.x))?;
    let width = match o.kind {
        ObstacleKind::Wall => WALL_WIDTH_M,
        ObstacleKind::Slope => 0.0,
        ObstacleKind::Ditch | ObstacleKind::Step => o.width,
    };
    Some((o.x - support, o.height, width))
}

/// The standard transition of `w` (9.1): the successor the normal search
/// chooses on flat ground. `flat` searches on [`Terrain::flat`].
pub fn standard_successor(flat: &Searcher<'_>, w: &Walker) -> Option<Walker> {
    let mut at = *w;
    at.foot[2] = 0.0;
    let first = match flat.plan(at) {
        Ok(step) => step.commands[0],
        Err(_) => flat.best_successor(&at)?.0,
    };
    Some(Walker {
        state: flat.model.step(&w.state, flat.commands[first as usize]),
        ..*w
    })
}

/// 9.1.2's successor under `vef`: among the commands whose successors
/// (on the real terrain) have not failed, the one whose difference from the
/// standard successor is `vef` and furthest from it; when none matches,
/// the fewest mismatched parameters first. Returns the command index and
/// whether it matched.
pub fn vef_successor(
    real: &Searcher<'_>,
    flat: &Searcher<'_>,
    w: &Walker,
    vef: &Vef,
    theta: f64,
) -> Option<(u8, Walker, bool)> {
    let standard = inner(&standard_successor(flat, w)?);
    let mut best: Option<(usize, f64, u8, Walker)> = None;
    for (i, &u) in real.commands.iter().enumerate() {
        let Ok(n) = w.advance(real.model, real.terrain, u) else {
            continue;
        };
        let x = inner(&n);
        let diff = Vef::difference(&x, &standard, theta);
        let mismatched = diff.0.iter().zip(&vef.0).filter(|(a, b)| a != b).count();
        let d: f64 = x
            .iter()
            .zip(&standard)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        if best
            .as_ref()
            .is_none_or(|&(m, bd, ..)| mismatched < m || (mismatched == m && d > bd))
        {
            best = Some((mismatched, d, i as u8, n));
        }
    }
    best.map(|(m, _, u, n)| (u, n, m == 0))
}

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
}

/// One step of an attempt, from its start on.
#[derive(Clone)]
struct Taken {
    /// The state just after its exchange.
    start: BipedState,
    /// Whether the controller walked it.
    by_gait: bool,
    /// The torques of its slices.
    commands: Vec<Command>,
}

/// The starts of `taken`, how many of its first `steps` the controller
/// walked, and their torques ([`CourseWalk`]'s fields).
fn split(taken: Vec<Taken>, steps: u64) -> (Vec<BipedState>, u64, Vec<Vec<Command>>) {
    let gait_steps = taken
        .iter()
        .take(steps as usize)
        .filter(|t| t.by_gait)
        .count() as u64;
    let (starts, commands) = taken.into_iter().map(|t| (t.start, t.commands)).unzip();
    (starts, gait_steps, commands)
}

/// A failed attempt, kept while it is the furthest.
struct Attempt {
    end: WalkEnd,
    cause: Cause,
    dots: Vec<Dot>,
    taken: Vec<Taken>,
    last: BipedState,
    steps: u64,
    reached: f64,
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

/// A normal step start the walk may come back to.
struct Decision {
    before: Walker,
    dots: usize,
    steps: u64,
    /// 0: as planned; 1: longer; 2: shorter.
    variant: u8,
    /// Slices of the step as first planned.
    planned: u64,
}

/// What a walk needs.
#[derive(Debug)]
pub struct Walking<'a> {
    pub model: &'a Model,
    pub terrain: &'a Terrain,
    pub search: &'a SearchParams,
    pub weights: [f64; 7],
    pub boxes: &'a [ObstacleBox],
    pub theta: f64,
    pub params: &'a WalkParams,
    /// The walk's gait under gaitfarm's controller (with `normal` =
    /// `controller`).
    pub gait: Option<&'a StepFeedback>,
}

/// The torques of the next execution under `f` from `before` (a walker
/// before its exchange), its support foot's height taken above the ground
/// under it.
fn controlled(
    f: &StepFeedback,
    memory: &mut Memory,
    terrain: &Terrain,
    before: &Walker,
) -> Vec<Command> {
    let mut x = point_of(before);
    x[HEIGHT] -= terrain.surface(before.foot[0]).height;
    f.commands_with(memory, &x)
}

impl Walking<'_> {
    /// One execution of the gait under the controller from `before`, when
    /// the controller holds it: the execution completes on the terrain, and
    /// `hold-check` more complete on flat ground after it. Updates the
    /// controller's memory only when it returns the step.
    fn gait_step(&self, memory: &mut Memory, before: &Walker) -> Option<Vec<Command>> {
        let f = match (self.params.normal, self.gait) {
            (NormalWalk::Controller, Some(f)) => f,
            _ => return None,
        };
        let mut m = memory.clone();
        let commands = controlled(f, &mut m, self.terrain, before);
        let end = execute(self.model, self.terrain, before, &commands).ok()?;
        let flat = Terrain::flat();
        let mut ahead = end;
        ahead.foot[2] -= self.terrain.surface(end.foot[0]).height;
        let mut predicted = m.clone();
        for _ in 0..self.params.hold_check {
            let c = controlled(f, &mut predicted, &flat, &ahead);
            ahead = execute(self.model, &flat, &ahead, &c).ok()?;
        }
        *memory = m;
        Some(commands)
    }

    /// Walks from `start` (a walker before its exchange) until both feet
    /// stand beyond `goal_x`.
    pub fn walk(&self, start: Walker, goal_x: f64) -> CourseWalk {
        let flat_terrain = Terrain::flat();
        let goal: Goal = super::search::goal(self.search, self.model, &flat_terrain, &start);
        let real = Searcher::with_goal(self.model, self.terrain, self.search, self.weights, goal);
        let flat = Searcher::with_goal(self.model, &flat_terrain, self.search, self.weights, goal);
        let p = self.params;
        // The normal search, and the same `widen` times wider: for the
        // steps planned while an obstacle is in sight, and wherever the
        // narrow one finds no step (in front of an obstacle a narrow beam
        // keeps only the strides that run into it).
        let wider = |sp: &SearchParams| SearchParams {
            beam_width: sp.beam_width * p.widen,
            candidates: sp.candidates * p.widen,
            ..sp.clone()
        };
        let wide_search = wider(self.search);
        let wide = Searcher::with_goal(self.model, self.terrain, &wide_search, self.weights, goal);
        let plan_step = |narrow: &Searcher<'_>, wide: &Searcher<'_>, w: Walker| {
            if p.widen > 1 && seen(self.model, self.terrain, &w, p).is_some() {
                return wide.plan(w).ok();
            }
            narrow
                .plan(w)
                .ok()
                .or_else(|| (p.widen > 1).then(|| wide.plan(w).ok()).flatten())
        };
        let mut stack: Vec<Decision> = Vec::new();
        let mut dots: Vec<Dot> = Vec::new();
        let (mut vef_slices, mut unmatched, mut backtracks) = (0, 0, 0);
        let mut w = start;
        let mut steps = 0;
        let mut taken: Vec<Taken> = Vec::new();
        let mut memory = Memory::default();
        let mut furthest: Option<Attempt> = None;
        // The last state the attempt reached.
        let mut last = start.state;
        // The variant of the next normal step (set by a backtrack).
        let mut redo: Option<Decision> = None;
        'walk: loop {
            let (failure, cause) = 'attempt: {
                let rear = w.foot[0].min(w.free_foot(self.model)[0]);
                if rear > goal_x {
                    let (starts, gait_steps, commands) = split(taken, steps);
                    return CourseWalk {
                        end: WalkEnd::Crossed,
                        backtracks,
                        steps,
                        vef_slices,
                        unmatched,
                        dots,
                        starts,
                        cause: None,
                        gait_steps,
                        commands,
                        last: w.state,
                    };
                }
                if steps >= p.max_steps {
                    break 'attempt (WalkEnd::Stuck, Cause::Stuck);
                }
                if w.can_exchange(self.model, self.terrain).is_err() {
                    break 'attempt (WalkEnd::NoStep, Cause::NoExchange);
                }
                let before = w;
                let mut cur = w.exchange(self.model);
                last = cur.state;
                taken.push(Taken {
                    start: cur.state,
                    by_gait: false,
                    commands: Vec::new(),
                });
                if let Some(f) = cur.posture_failure(self.model, self.terrain) {
                    break 'attempt (WalkEnd::Fell, Cause::Model(f));
                }
                let boxed = |x: &Walker| {
                    let c = coordinates(self.model, self.terrain, x, p);
                    self.boxes.iter().position(|b| b.contains(&c))
                };
                // The step's plan: commands still to run, when the gait or
                // the normal search plans the step.
                let mut plan: Option<VecDeque<Command>> = None;
                if boxed(&cur).is_none() {
                    let (variant, planned) = match redo.take() {
                        Some(d) => (d.variant, d.planned),
                        None => (0, 0),
                    };
                    let gait = (variant == 0 && seen(self.model, self.terrain, &cur, p).is_none())
                        .then(|| self.gait_step(&mut memory, &before))
                        .flatten();
                    let step = match (variant, gait) {
                        (0, Some(commands)) => {
                            taken.last_mut().expect("pushed above").by_gait = true;
                            Some(commands)
                        }
                        (0, None) => {
                            plan_step(&real, &wide, cur).map(|s| real.torques(&s.commands))
                        }
                        (v, _) => {
                            let mut sp = self.search.clone();
                            if v == 1 {
                                sp.min_slices = planned + p.length_change;
                                sp.max_slices = sp.max_slices.max(sp.min_slices);
                            } else if planned > p.length_change {
                                sp.max_slices = planned - p.length_change;
                                sp.min_slices = sp.min_slices.min(sp.max_slices);
                            } else {
                                break 'attempt (WalkEnd::NoStep, Cause::NoStep);
                            }
                            let wide_sp = wider(&sp);
                            plan_step(
                                &Searcher::with_goal(
                                    self.model,
                                    self.terrain,
                                    &sp,
                                    self.weights,
                                    goal,
                                ),
                                &Searcher::with_goal(
                                    self.model,
                                    self.terrain,
                                    &wide_sp,
                                    self.weights,
                                    goal,
                                ),
                                cur,
                            )
                            .map(|s| real.torques(&s.commands))
                        }
                    };
                    let Some(step) = step else {
                        break 'attempt (WalkEnd::NoStep, Cause::NoStep);
                    };
                    stack.push(Decision {
                        before,
                        dots: dots.len(),
                        steps,
                        variant,
                        planned: if variant == 0 {
                            step.len() as u64
                        } else {
                            planned
                        },
                    });
                    plan = Some(step.into());
                }
                // The controller's memory holds only over consecutive
                // executions of its gait.
                if !taken.last().is_some_and(|t| t.by_gait) {
                    memory = Memory::default();
                }
                let mut slices = 0;
                loop {
                    if slices >= p.max_step_slices {
                        break 'attempt (WalkEnd::Stuck, Cause::Stuck);
                    }
                    let (next, in_box) = match boxed(&cur) {
                        Some(b) => {
                            plan = None;
                            // A box took over: the step is not the gait's,
                            // and the controller's memory of it is void.
                            if let Some(t) = taken.last_mut()
                                && t.by_gait
                            {
                                t.by_gait = false;
                                memory = Memory::default();
                            }
                            let Some((u, n, matched)) =
                                vef_successor(&real, &flat, &cur, &self.boxes[b].vef, self.theta)
                            else {
                                break 'attempt (WalkEnd::Fell, Cause::NoSurvivingCommand);
                            };
                            taken
                                .last_mut()
                                .expect("pushed above")
                                .commands
                                .push(real.commands[u as usize]);
                            vef_slices += 1;
                            unmatched += u64::from(!matched);
                            (n, Some(b as u16))
                        }
                        None => {
                            if plan.is_none() {
                                match plan_step(&real, &wide, cur) {
                                    Some(s) => plan = Some(real.torques(&s.commands).into()),
                                    None => break 'attempt (WalkEnd::NoStep, Cause::NoStep),
                                }
                            }
                            let command = plan
                                .as_mut()
                                .and_then(|q| q.pop_front())
                                .unwrap_or(real.commands[0]);
                            match cur.advance(self.model, self.terrain, command) {
                                Ok(n) => {
                                    let t = taken.last_mut().expect("pushed above");
                                    t.commands.push(command);
                                    (n, None)
                                }
                                Err(f) => {
                                    last = self.model.step(&cur.state, command);
                                    break 'attempt (WalkEnd::Fell, Cause::Model(f));
                                }
                            }
                        }
                    };
                    cur = next;
                    last = cur.state;
                    slices += 1;
                    dots.push(Dot {
                        free: cur.free_foot(self.model),
                        support: cur.foot,
                        boxed: in_box,
                    });
                    if plan.as_ref().is_some_and(|q| q.is_empty()) {
                        break;
                    }
                }
                w = cur;
                steps += 1;
                continue 'walk;
            };
            let reached = dots
                .last()
                .map_or(f64::NEG_INFINITY, |d| d.free[0].min(d.support[0]));
            if furthest.as_ref().is_none_or(|a| reached > a.reached) {
                furthest = Some(Attempt {
                    end: failure,
                    cause,
                    dots: dots.clone(),
                    taken: taken.clone(),
                    last,
                    steps,
                    reached,
                });
            }
            // Backtrack: the last normal step with a length not yet tried.
            let mut resumed = false;
            if backtracks < p.max_backtracks {
                while let Some(d) = stack.pop() {
                    if d.variant < 2 {
                        w = d.before;
                        dots.truncate(d.dots);
                        taken.truncate(d.steps as usize);
                        steps = d.steps;
                        last = w.state;
                        redo = Some(Decision {
                            variant: d.variant + 1,
                            ..d
                        });
                        backtracks += 1;
                        resumed = true;
                        break;
                    }
                }
            }
            if !resumed {
                let a = furthest.expect("a failed attempt was just kept");
                let (starts, gait_steps, commands) = split(a.taken, a.steps);
                return CourseWalk {
                    end: a.end,
                    backtracks,
                    steps: a.steps,
                    vef_slices,
                    unmatched,
                    dots: a.dots,
                    gait_steps,
                    starts,
                    commands,
                    cause: Some(a.cause),
                    last: a.last,
                };
            }
        }
    }
}

/// What a stage's units need to walk a course, but the course and the
/// boxes: chapters 9 and 10 carry it in their contexts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkSetup {
    /// The crossing model ([`model::ModelParams::crossing`]).
    pub model: model::ModelParams,
    pub search: SearchParams,
    /// The search's weights (its own, or the run's survival weights).
    pub weights: [f64; 7],
    /// θ of the VEFs, rad.
    pub theta: f64,
    pub params: WalkParams,
    /// Where every walk starts (before its exchange); `None`: no walks.
    pub start: Option<Walker>,
    /// The walk's gait under gaitfarm's controller (chapter 8's strong
    /// pair's first gait); `None`: the search walks the normal steps.
    pub gait: Option<StepFeedback>,
}

impl WalkSetup {
    /// Walks `terrain` until both feet stand beyond `goal_x`.
    ///
    /// # Panics
    /// Without a start: a stage has no units then.
    pub fn walk(
        &self,
        model: &Model,
        terrain: &Terrain,
        boxes: &[ObstacleBox],
        goal_x: f64,
    ) -> CourseWalk {
        Walking {
            model,
            terrain,
            search: &self.search,
            weights: self.weights,
            boxes,
            theta: self.theta,
            params: &self.params,
            gait: self.gait.as_ref(),
        }
        .walk(self.start.expect("units exist only with a start"), goal_x)
    }
}

/// One walk over one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Course {
    /// e.g. `step up 10 mm at 27.5 mm`.
    pub name: String,
    /// `fence`, `step-up`, `step-down`, `trench` or `slope`.
    pub kind: String,
    pub terrain: Terrain,
    pub goal_x: f64,
}

/// What chapter 9 hands on: the start of its walks, the obstacle space and
/// the boundary adjuster with its test crossings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VirtualEvaluationArtifacts {
    /// Where every walk of this experiment starts (before its exchange).
    pub start: Walker,
    /// The walks' gait under gaitfarm's controller, when one was designed.
    pub gait: Option<StepFeedback>,
    /// The obstacle space's dimensions (indices into [`DIMS`]).
    pub dims: Vec<usize>,
    /// The boxes as spanned by the annotated states (9.2.2).
    pub initial: Vec<ObstacleBox>,
    pub adjuster: Adjuster,
    pub max_rounds: u64,
    /// θ of the VEFs, rad.
    pub threshold: f64,
    /// The adjuster's test crossings.
    pub tests: Vec<Course>,
    /// Per round: candidates, the best score among them, boxes after it,
    /// and the test crossings walked.
    pub history: Vec<[u64; 4]>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaits::testing::gait_from_walk;
    use model::{ModelParams, Obstacle};
    use std::collections::BTreeSet;

    fn model() -> Model {
        let mut mp = ModelParams::default();
        mp.contact.max_sink_m = mp.contact.crossing_max_sink_m;
        Model::new(mp)
    }

    fn fence_at(x: f64) -> Terrain {
        Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Wall,
                x,
                height: 0.01,
                width: 0.0,
            }],
        }
    }

    #[test]
    fn an_obstacle_is_seen_only_within_the_look_ahead_and_until_both_feet_pass_it() {
        let model = model();
        let w = gait_from_walk(189, 3).walker();
        let p = WalkParams::default();
        let x = w.foot[0];
        let front = x.max(w.free_foot(&model)[0]);
        let flat = coordinates(&model, &Terrain::flat(), &w, &p);
        assert_eq!(flat[DISTANCE], NO_OBSTACLE_M);
        assert_eq!(flat[..5], inner(&w));
        let near = coordinates(&model, &fence_at(front + 0.02), &w, &p);
        assert!(
            (near[DISTANCE] - (front + 0.02 - x)).abs() < 1e-12,
            "{near:?}"
        );
        assert_eq!(
            (near[OBSTACLE_HEIGHT], near[OBSTACLE_WIDTH]),
            (0.01, WALL_WIDTH_M)
        );
        let far = coordinates(&model, &fence_at(front + p.look_ahead_m + 0.01), &w, &p);
        assert_eq!(far[DISTANCE], NO_OBSTACLE_M);
        let rear = x.min(w.free_foot(&model)[0]);
        let passed = coordinates(&model, &fence_at(rear - 0.03), &w, &p);
        assert_eq!(passed[DISTANCE], NO_OBSTACLE_M);
    }

    /// 9.1.2 on the biped: the command chosen under a VEF that some
    /// command's successor shows is one of those, the furthest from the
    /// standard successor.
    #[test]
    fn the_vef_successor_matches_the_vef_and_is_the_furthest_that_does() {
        let model = model();
        let search = SearchParams::gaitfarm();
        let flat = Terrain::flat();
        let start = gait_from_walk(189, 3).walker();
        let goal = super::super::search::goal(&search, &model, &flat, &start);
        let real = Searcher::with_goal(&model, &flat, &search, [1.0; 7], goal);
        let fs = Searcher::with_goal(&model, &flat, &search, [1.0; 7], goal);
        let w = start.exchange(&model);
        let standard = inner(&standard_successor(&fs, &w).unwrap());
        let theta = 0.01;
        let successors: Vec<[f64; 5]> = real
            .commands
            .iter()
            .filter_map(|&u| w.advance(&model, &flat, u).ok())
            .map(|n| inner(&n))
            .collect();
        let vefs: BTreeSet<Vef> = successors
            .iter()
            .map(|s| Vef::difference(s, &standard, theta))
            .collect();
        assert!(vefs.len() > 1, "the commands differ qualitatively");
        for v in &vefs {
            let (_, n, matched) = vef_successor(&real, &fs, &w, v, theta).unwrap();
            assert!(matched, "{v}");
            let x = inner(&n);
            assert_eq!(&Vef::difference(&x, &standard, theta), v);
            let d = |a: &[f64; 5]| -> f64 {
                a.iter().zip(&standard).map(|(p, q)| (p - q).powi(2)).sum()
            };
            let furthest = successors
                .iter()
                .filter(|s| &Vef::difference(*s, &standard, theta) == v)
                .map(d)
                .fold(0.0, f64::max);
            assert_eq!(d(&x), furthest, "{v}");
        }
    }

    /// A walk over `terrain` with no obstacle space.
    fn without_boxes<'a>(
        model: &'a Model,
        terrain: &'a Terrain,
        search: &'a SearchParams,
        params: &'a WalkParams,
        gait: Option<&'a StepFeedback>,
    ) -> Walking<'a> {
        Walking {
            model,
            terrain,
            search,
            weights: [1.0; 7],
            boxes: &[],
            theta: 0.03,
            params,
            gait,
        }
    }

    #[test]
    fn without_boxes_the_walk_is_the_normal_search_and_reaches_a_goal_on_flat_ground() {
        let model = model();
        let search = SearchParams::gaitfarm();
        let start = gait_from_walk(189, 3).walker();
        let p = WalkParams::default();
        let flat = Terrain::flat();
        let walking = without_boxes(&model, &flat, &search, &p, None);
        let goal = start.foot[0].max(start.free_foot(&model)[0]) + 0.03;
        let r = walking.walk(start, goal);
        assert_eq!(r.end, WalkEnd::Crossed, "{r:?}");
        assert_eq!((r.vef_slices, r.backtracks), (0, 0));
        assert!(r.dots.iter().all(|d| d.boxed.is_none()));
        let last = r.dots.last().unwrap();
        assert!(last.support[0].min(last.free[0]) > goal - 0.02);
        // The same walk again: deterministic.
        assert_eq!(walking.walk(start, goal), r);
    }

    /// The torques a walk records re-execute to the states it shows, step
    /// by step, after backtracks and where a box takes over mid-step.
    #[test]
    fn the_recorded_torques_replay_the_walk_shown_after_backtracks_and_boxes() {
        use crate::obstacle_space::Bound;
        use crate::vef::Qual;
        let model = model();
        let search = SearchParams::gaitfarm();
        let start = gait_from_walk(189, 3).walker();
        let p = WalkParams::default();
        let front = start.foot[0].max(start.free_foot(&model)[0]);
        let terrain = fence_at(front + 0.02);
        // A box wherever the fence is in sight, lifting the hip in roll.
        let vef = Vef(vec![
            Qual::Zero,
            Qual::Zero,
            Qual::Zero,
            Qual::Plus,
            Qual::Zero,
        ]);
        let boxed = [ObstacleBox {
            vef,
            bounds: vec![Bound {
                dim: DISTANCE,
                lo: -1.0,
                hi: 0.5,
            }],
        }];
        let goal = front + 0.05;
        for boxes in [&[][..], &boxed[..]] {
            let walking = Walking {
                boxes,
                ..without_boxes(&model, &terrain, &search, &p, None)
            };
            let r = walking.walk(start, goal);
            // One entry per step start: the completed steps, and the one
            // that failed, if any.
            assert_eq!(r.commands.len(), r.starts.len(), "{r:?}");
            let failed = u64::from(!r.crossed());
            assert_eq!(r.commands.len() as u64, r.steps + failed, "{r:?}");
            let mut w = start;
            let mut dots = Vec::new();
            for (commands, state) in r.commands.iter().zip(&r.starts) {
                w = w.exchange(&model);
                assert_eq!(&w.state, state);
                for &u in commands {
                    w.state = model.step(&w.state, u);
                    dots.push((w.free_foot(&model), w.foot));
                }
            }
            let shown: Vec<_> = r.dots.iter().map(|d| (d.free, d.support)).collect();
            assert_eq!(dots, shown[..dots.len()], "boxes: {}", boxes.len());
            if boxes.is_empty() {
                assert!(r.backtracks > 0, "the fence makes the plain walk backtrack");
            } else {
                assert!(r.vef_slices > 0, "the box took over");
            }
        }
    }

    #[test]
    fn on_flat_ground_the_controller_walks_every_step_and_search_mode_none() {
        use crate::step_feedback::{GaitfarmControlParams, design};
        let model = model();
        let g = gait_from_walk(189, 3);
        let f = design(&model, &g, &GaitfarmControlParams::default())
            .unwrap()
            .feedback;
        let search = SearchParams::gaitfarm();
        let start = g.walker();
        let flat = Terrain::flat();
        let goal = start.foot[0].max(start.free_foot(&model)[0]) + 0.08;
        let walk = |p: &WalkParams, gait: Option<&StepFeedback>| {
            without_boxes(&model, &flat, &search, p, gait).walk(start, goal)
        };
        let mut p = WalkParams::default();
        let held = walk(&p, Some(&f));
        assert_eq!(held.end, WalkEnd::Crossed, "{held:?}");
        assert!(held.steps >= 4, "{held:?}");
        assert_eq!(held.gait_steps, held.steps, "{held:?}");
        p.normal = NormalWalk::Search;
        let searched = walk(&p, Some(&f));
        assert_eq!(searched.gait_steps, 0);
        assert_eq!(searched, walk(&p, None), "`search` ignores the gait");
        assert_ne!(searched.dots, held.dots);
    }
}
