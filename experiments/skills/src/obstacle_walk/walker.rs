//! The walker of chapter 9: the normal search (or gaitfarm's controller)
//! outside the obstacle spaces, a box's VEF inside it, and 9.3's
//! step-length adjustment by backtracking.

use std::borrow::Cow;
use std::collections::VecDeque;

use model::{BipedState, Command, Model, Obstacle, Terrain, Walker};

use super::outcome::{Cause, CourseWalk, Dot, WalkEnd};
use super::params::{AheadParams, NormalWalk, WalkParams};
use super::space::{coordinates, seen};
use super::transition::vef_successor;
use crate::gaits::execute;
use crate::obstacle_space::ObstacleBox;
use crate::return_map::{HEIGHT, point_of};
use crate::search::{Goal, SearchParams, Searcher, Step};
use crate::step_feedback::{Memory, StepFeedback};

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
    /// gaitfarm's terrain walker: plan on the ground in view, steps ahead
    /// (`None`: the thesis's walker).
    pub ahead: Option<&'a AheadParams>,
}

/// The rest of a plan of the terrain walker: the view it was made on, the
/// state the next step starts from (after its exchange), and its steps'
/// torques.
#[derive(Clone)]
struct Planned {
    view: Vec<Obstacle>,
    next: Walker,
    steps: VecDeque<(Vec<Command>, Walker)>,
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
        let view = self.view(before);
        let commands = controlled(f, &mut m, &view, before);
        let end = execute(self.model, &view, before, &commands).ok()?;
        let flat = Terrain::flat();
        let mut ahead = end;
        ahead.foot[2] -= view.surface(end.foot[0]).height;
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
        let goal: Goal = crate::search::goal(self.search, self.model, &flat_terrain, &start);
        let real = Searcher::with_goal(self.model, self.terrain, self.search, self.weights, goal);
        let flat = Searcher::with_goal(self.model, &flat_terrain, self.search, self.weights, goal);
        let wide_search = self.wider(self.search);
        let wide = Searcher::with_goal(self.model, self.terrain, &wide_search, self.weights, goal);
        let searches = Searches {
            goal,
            real,
            flat,
            wide,
        };
        let mut at = Progress::new(start);
        loop {
            let rear = at.w.foot[0].min(at.w.free_foot(self.model)[0]);
            if rear > goal_x {
                return at.crossed();
            }
            let Err((failure, cause)) = self.take_step(&searches, &mut at) else {
                continue;
            };
            at.keep_if_furthest(failure, cause);
            // Backtrack: the last normal step with a length not yet tried.
            if !at.backtrack(self.params.max_backtracks) {
                let left = at.backtracks < self.params.max_backtracks;
                return at.furthest(left);
            }
        }
    }

    /// The normal search's parameters, the same `widen` times wider: for
    /// the steps planned while an obstacle is in sight, and wherever the
    /// narrow one finds no step (in front of an obstacle a narrow beam
    /// keeps only the strides that run into it).
    fn wider(&self, sp: &SearchParams) -> SearchParams {
        let p = self.params;
        SearchParams {
            beam_width: sp.beam_width * p.widen,
            candidates: sp.candidates * p.widen,
            ..sp.clone()
        }
    }

    /// The step from `w` the narrow search plans, or the wide one while an
    /// obstacle is in sight or where the narrow one finds none.
    fn plan_step(&self, narrow: &Searcher<'_>, wide: &Searcher<'_>, w: Walker) -> Option<Step> {
        let p = self.params;
        if p.widen > 1 && seen(self.model, self.terrain, &w, p).is_some() {
            return wide.plan(w).ok();
        }
        narrow
            .plan(w)
            .ok()
            .or_else(|| (p.widen > 1).then(|| wide.plan(w).ok()).flatten())
    }

    /// The ground as the walker sees it from `w`: all of it for the
    /// thesis's walker, for the terrain walker up to its sensing range
    /// ahead of the front foot.
    fn view(&self, w: &Walker) -> Cow<'_, Terrain> {
        match self.ahead {
            None => Cow::Borrowed(self.terrain),
            Some(a) => {
                let front = w.foot[0].max(w.free_foot(self.model)[0]);
                Cow::Owned(self.terrain.seen_up_to(front + a.sensing_range_m))
            }
        }
    }

    /// Whether the biped at `w` sees an obstacle on `view`: within
    /// `look-ahead-m` of the front foot (the thesis's walker), or within the
    /// sensing range (the terrain walker).
    fn in_sight(&self, view: &Terrain, w: &Walker) -> bool {
        match self.ahead {
            None => seen(self.model, view, w, self.params).is_some(),
            Some(a) => {
                let p = WalkParams {
                    look_ahead_m: a.sensing_range_m,
                    ..*self.params
                };
                seen(self.model, view, w, &p).is_some()
            }
        }
    }

    /// The terrain walker's plan from `cur` (after its exchange) on
    /// `view`: up to `plan-steps` steps, each the best surviving end of
    /// the (wide) search such that the steps after it survive too, found
    /// depth first within `plan-budget` searches; the first step by `sp`,
    /// the rest by the walker's search. The plan that got furthest when
    /// none is complete; empty when not even the first step has an end.
    fn plan_ahead(
        &self,
        a: &AheadParams,
        sp: &SearchParams,
        goal: Goal,
        view: &Terrain,
        cur: Walker,
    ) -> Vec<Step> {
        let (first_sp, rest_sp) = (self.wider(sp), self.wider(self.search));
        let first = Searcher::with_goal(self.model, view, &first_sp, self.weights, goal);
        let rest = Searcher::with_goal(self.model, view, &rest_sp, self.weights, goal);
        let mut plan = Plan {
            a,
            view,
            budget: a.plan_budget,
            path: Vec::new(),
            best: Vec::new(),
        };
        self.deepen(&mut plan, &first, &rest, cur);
        plan.best
    }

    /// One level of [`Walking::plan_ahead`]'s depth-first search from `w`
    /// (after its exchange); whether the plan is complete.
    fn deepen(
        &self,
        plan: &mut Plan<'_>,
        s: &Searcher<'_>,
        rest: &Searcher<'_>,
        w: Walker,
    ) -> bool {
        if plan.budget == 0 {
            return false;
        }
        plan.budget -= 1;
        for st in s.plans(w, plan.a.plan_branches as usize) {
            let end = st.end;
            plan.path.push(st);
            let complete =
                plan.path.len() as u64 >= plan.a.plan_steps || !self.in_sight(plan.view, &end);
            if complete || plan.path.len() > plan.best.len() {
                plan.best = plan.path.clone();
            }
            if complete {
                return true;
            }
            if end.can_exchange(self.model, plan.view).is_ok() {
                let next = end.exchange(self.model);
                if next.posture_failure(self.model, plan.view).is_none()
                    && self.deepen(plan, rest, rest, next)
                {
                    return true;
                }
            }
            plan.path.pop();
        }
        false
    }

    /// The terrain walker's next step from `cur` (after its exchange): the
    /// rest of its plan while the view is the one it was made on, else a
    /// new plan (by `sp` for its first step).
    fn ahead_step(
        &self,
        a: &AheadParams,
        sp: &SearchParams,
        goal: Goal,
        at: &mut Progress,
        cur: Walker,
        replan: bool,
    ) -> Option<Vec<Command>> {
        let view = self.view(&cur);
        if !replan
            && let Some(mut p) = at.planned.take()
            && p.view == view.obstacles
            && p.next == cur
            && let Some((commands, end)) = p.steps.pop_front()
        {
            p.next = end.exchange(self.model);
            if !p.steps.is_empty() {
                at.planned = Some(p);
            }
            return Some(commands);
        }
        at.planned = None;
        let steps = self.plan_ahead(a, sp, goal, &view, cur);
        let mut steps = steps.into_iter();
        let first = steps.next()?;
        let torques = |st: &Step| {
            st.commands
                .iter()
                .map(|&u| self.searcher_commands()[u as usize])
                .collect::<Vec<_>>()
        };
        let rest: VecDeque<(Vec<Command>, Walker)> =
            steps.map(|st| (torques(&st), st.end)).collect();
        if !rest.is_empty() {
            at.planned = Some(Planned {
                view: view.obstacles.clone(),
                next: first.end.exchange(self.model),
                steps: rest,
            });
        }
        Some(torques(&first))
    }

    /// The 27 commands of the walker's searches (the same for every
    /// search of a walk: they share the neutral torques).
    fn searcher_commands(&self) -> [Command; 27] {
        let mut torques = self.model.params().torques;
        if let Some(n) = self.search.neutral_nm {
            torques.neutral_nm = n;
        }
        Command::all(&torques)
    }

    /// The box of the obstacle space that holds `x`, if any.
    fn boxed(&self, x: &Walker) -> Option<usize> {
        let c = coordinates(self.model, self.terrain, x, self.params);
        self.boxes.iter().position(|b| b.contains(&c))
    }

    /// One step of the attempt under way from `at.w`: its exchange, its
    /// plan where no box holds the biped, and its slices until the plan is
    /// done; what ended the attempt when it fails.
    fn take_step(&self, s: &Searches<'_>, at: &mut Progress) -> Result<(), Failed> {
        let p = self.params;
        if at.steps >= p.max_steps {
            return Err((WalkEnd::Stuck, Cause::Stuck));
        }
        if at.w.can_exchange(self.model, self.terrain).is_err() {
            return Err((WalkEnd::NoStep, Cause::NoExchange));
        }
        let before = at.w;
        let mut cur = at.w.exchange(self.model);
        at.last = cur.state;
        at.taken.push(Taken {
            start: cur.state,
            by_gait: false,
            commands: Vec::new(),
        });
        if let Some(f) = cur.posture_failure(self.model, self.terrain) {
            return Err((WalkEnd::Fell, Cause::Model(f)));
        }
        // The step's plan: commands still to run, when the gait or the
        // normal search plans the step.
        let mut plan: Option<VecDeque<Command>> = None;
        if self.boxed(&cur).is_none() {
            plan = Some(self.plan_normal(s, at, before, cur)?.into());
        }
        // The controller's memory holds only over consecutive executions
        // of its gait.
        if !at.taken.last().is_some_and(|t| t.by_gait) {
            at.memory = Memory::default();
        }
        let mut slices = 0;
        loop {
            if slices >= p.max_step_slices {
                return Err((WalkEnd::Stuck, Cause::Stuck));
            }
            let (next, in_box) = match self.boxed(&cur) {
                Some(b) => {
                    plan = None;
                    (self.vef_slice(s, at, &cur, b)?, Some(b as u16))
                }
                None => (self.planned_slice(s, at, &cur, &mut plan)?, None),
            };
            cur = next;
            at.last = cur.state;
            slices += 1;
            at.dots.push(Dot {
                free: cur.free_foot(self.model),
                support: cur.foot,
                boxed: in_box,
            });
            if plan.as_ref().is_some_and(|q| q.is_empty()) {
                break;
            }
        }
        at.w = cur;
        at.steps += 1;
        Ok(())
    }

    /// The plan of a step that starts outside the boxes, `cur` just after
    /// the exchange from `before`: one execution of the gait where the
    /// controller holds it, else the normal search's step, as planned or,
    /// after a backtrack, longer or shorter. Kept as a decision to come
    /// back to.
    fn plan_normal(
        &self,
        s: &Searches<'_>,
        at: &mut Progress,
        before: Walker,
        cur: Walker,
    ) -> Result<Vec<Command>, Failed> {
        let (variant, planned) = match at.redo.take() {
            Some(d) => (d.variant, d.planned),
            None => (0, 0),
        };
        let gait = (variant == 0 && !self.in_sight(&self.view(&cur), &cur))
            .then(|| self.gait_step(&mut at.memory, &before))
            .flatten();
        let step = match (variant, gait, self.ahead) {
            (0, Some(commands), _) => {
                at.planned = None;
                at.taken.last_mut().expect("pushed above").by_gait = true;
                Some(commands)
            }
            (0, None, Some(a)) => self.ahead_step(a, self.search, s.goal, at, cur, false),
            (0, None, None) => self
                .plan_step(&s.real, &s.wide, cur)
                .map(|st| s.real.torques(&st.commands)),
            (v, _, Some(a)) => {
                let sp = self.adjusted_params(v, planned)?;
                self.ahead_step(a, &sp, s.goal, at, cur, true)
            }
            (v, _, None) => self.adjusted_step(s, v, planned, cur)?,
        };
        let Some(step) = step else {
            return Err((WalkEnd::NoStep, Cause::NoStep));
        };
        at.stack.push(Decision {
            before,
            dots: at.dots.len(),
            steps: at.steps,
            variant,
            planned: if variant == 0 {
                step.len() as u64
            } else {
                planned
            },
        });
        Ok(step)
    }

    /// A step planned again after a backtrack (9.3), `planned` slices as
    /// first planned: with `variant` 1 at least `length-change` slices
    /// longer, with 2 at least as many shorter (none when it cannot be).
    fn adjusted_step(
        &self,
        s: &Searches<'_>,
        variant: u8,
        planned: u64,
        cur: Walker,
    ) -> Result<Option<Vec<Command>>, Failed> {
        let sp = self.adjusted_params(variant, planned)?;
        let wide_sp = self.wider(&sp);
        Ok(self
            .plan_step(
                &Searcher::with_goal(self.model, self.terrain, &sp, self.weights, s.goal),
                &Searcher::with_goal(self.model, self.terrain, &wide_sp, self.weights, s.goal),
                cur,
            )
            .map(|st| s.real.torques(&st.commands)))
    }

    /// The search of a step planned again after a backtrack (see
    /// [`Walking::adjusted_step`]).
    fn adjusted_params(&self, variant: u8, planned: u64) -> Result<SearchParams, Failed> {
        let p = self.params;
        let mut sp = self.search.clone();
        if variant == 1 {
            sp.min_slices = planned + p.length_change;
            sp.max_slices = sp.max_slices.max(sp.min_slices);
        } else if planned > p.length_change {
            sp.max_slices = planned - p.length_change;
            sp.min_slices = sp.min_slices.min(sp.max_slices);
        } else {
            return Err((WalkEnd::NoStep, Cause::NoStep));
        }
        Ok(sp)
    }

    /// One slice from `cur` under box `b`'s VEF.
    fn vef_slice(
        &self,
        s: &Searches<'_>,
        at: &mut Progress,
        cur: &Walker,
        b: usize,
    ) -> Result<Walker, Failed> {
        // A box took over: the step is not the gait's, and the
        // controller's memory of it is void.
        if let Some(t) = at.taken.last_mut()
            && t.by_gait
        {
            t.by_gait = false;
            at.memory = Memory::default();
        }
        let Some((u, n, matched)) =
            vef_successor(&s.real, &s.flat, cur, &self.boxes[b].vef, self.theta)
        else {
            return Err((WalkEnd::Fell, Cause::NoSurvivingCommand));
        };
        at.taken
            .last_mut()
            .expect("pushed above")
            .commands
            .push(s.real.commands[u as usize]);
        at.vef_slices += 1;
        at.unmatched += u64::from(!matched);
        Ok(n)
    }

    /// One slice from `cur` by the step's plan, planned by the normal
    /// search from here when it has none (after a stretch under a VEF).
    fn planned_slice(
        &self,
        s: &Searches<'_>,
        at: &mut Progress,
        cur: &Walker,
        plan: &mut Option<VecDeque<Command>>,
    ) -> Result<Walker, Failed> {
        if plan.is_none() {
            match self.plan_step(&s.real, &s.wide, *cur) {
                Some(st) => *plan = Some(s.real.torques(&st.commands).into()),
                None => return Err((WalkEnd::NoStep, Cause::NoStep)),
            }
        }
        let command = plan
            .as_mut()
            .and_then(|q| q.pop_front())
            .unwrap_or(s.real.commands[0]);
        match cur.advance(self.model, self.terrain, command) {
            Ok(n) => {
                let t = at.taken.last_mut().expect("pushed above");
                t.commands.push(command);
                Ok(n)
            }
            Err(f) => {
                at.last = self.model.step(&cur.state, command);
                Err((WalkEnd::Fell, Cause::Model(f)))
            }
        }
    }
}

/// What ended an attempt: how, and why.
type Failed = (WalkEnd, Cause);

/// [`Walking::plan_ahead`]'s search under way.
struct Plan<'v> {
    a: &'v AheadParams,
    view: &'v Terrain,
    budget: u64,
    path: Vec<Step>,
    best: Vec<Step>,
}

/// The searches of one walk, toward its goal: the normal search on the
/// real terrain, the same on flat ground (the standard transition), and
/// the normal search `widen` times wider.
struct Searches<'s> {
    goal: Goal,
    real: Searcher<'s>,
    flat: Searcher<'s>,
    wide: Searcher<'s>,
}

/// Where a walk stands: the attempt under way, the normal step starts it
/// may come back to, and the furthest failed attempt.
struct Progress {
    stack: Vec<Decision>,
    dots: Vec<Dot>,
    vef_slices: u64,
    unmatched: u64,
    backtracks: u64,
    w: Walker,
    steps: u64,
    taken: Vec<Taken>,
    memory: Memory,
    furthest: Option<Attempt>,
    /// The last state the attempt reached.
    last: BipedState,
    /// The variant of the next normal step (set by a backtrack).
    redo: Option<Decision>,
    /// The terrain walker's plan, while it has steps left.
    planned: Option<Planned>,
}

impl Progress {
    fn new(start: Walker) -> Progress {
        Progress {
            stack: Vec::new(),
            dots: Vec::new(),
            vef_slices: 0,
            unmatched: 0,
            backtracks: 0,
            w: start,
            steps: 0,
            taken: Vec::new(),
            memory: Memory::default(),
            furthest: None,
            last: start.state,
            redo: None,
            planned: None,
        }
    }

    /// The walk, its attempt under way having crossed.
    fn crossed(self) -> CourseWalk {
        let (starts, gait_steps, commands) = split(self.taken, self.steps);
        CourseWalk {
            end: WalkEnd::Crossed,
            backtracks: self.backtracks,
            steps: self.steps,
            vef_slices: self.vef_slices,
            unmatched: self.unmatched,
            dots: self.dots,
            starts,
            cause: None,
            gait_steps,
            commands,
            last: self.w.state,
            nothing_to_backtrack_to: false,
        }
    }

    /// Keeps the attempt that just failed when it got further than every
    /// one before it.
    fn keep_if_furthest(&mut self, failure: WalkEnd, cause: Cause) {
        let reached = self
            .dots
            .last()
            .map_or(f64::NEG_INFINITY, |d| d.free[0].min(d.support[0]));
        if self.furthest.as_ref().is_none_or(|a| reached > a.reached) {
            self.furthest = Some(Attempt {
                end: failure,
                cause,
                dots: self.dots.clone(),
                taken: self.taken.clone(),
                last: self.last,
                steps: self.steps,
                reached,
            });
        }
    }

    /// Returns to the last normal step with a length not yet tried, when a
    /// backtrack is left; whether it did.
    fn backtrack(&mut self, max_backtracks: u64) -> bool {
        if self.backtracks < max_backtracks {
            while let Some(d) = self.stack.pop() {
                if d.variant < 2 {
                    self.w = d.before;
                    self.dots.truncate(d.dots);
                    self.taken.truncate(d.steps as usize);
                    self.steps = d.steps;
                    self.last = self.w.state;
                    self.redo = Some(Decision {
                        variant: d.variant + 1,
                        ..d
                    });
                    self.backtracks += 1;
                    self.planned = None;
                    return true;
                }
            }
        }
        false
    }

    /// The walk, no backtrack being left (`left`: none was left to take,
    /// though the walk had backtracks to spend): the furthest attempt
    /// shown.
    fn furthest(self, left: bool) -> CourseWalk {
        let a = self.furthest.expect("a failed attempt was just kept");
        let (starts, gait_steps, commands) = split(a.taken, a.steps);
        CourseWalk {
            end: a.end,
            backtracks: self.backtracks,
            steps: a.steps,
            vef_slices: self.vef_slices,
            unmatched: self.unmatched,
            dots: a.dots,
            gait_steps,
            starts,
            commands,
            cause: Some(a.cause),
            last: a.last,
            nothing_to_backtrack_to: left,
        }
    }
}
