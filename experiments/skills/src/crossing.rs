//! 8.2: searching for obstacle crossings over modified gaits.
//!
//! From the walker where the biped stands, the search evaluates every gait
//! of the repertoire (depth 0), then every modification of every one of
//! them (depth 1), then hill-climbs: the modifications of the best gait of
//! the previous depth, until some gait at a depth is *executable* (every
//! command runs without failure and the step ends where a support exchange
//! is feasible) or `max-depth` is reached. The best executable gait of that
//! depth is executed, and the search starts again from where it ended.
//!
//! Readings of what the thesis leaves unprinted, each a named option of
//! `[qualitative.crossing]` (the report echoes them):
//! * **Evaluation** ([`Evaluation`], "the displacement of the robot towards
//!   and across the obstacle"): by default (`swing-foot-forward`) the
//!   swinging foot's forward displacement over the gait, world x at its
//!   last state (the step's end, or the last slice that ran before a
//!   failure) minus where it stood before the exchange; `hip-forward` reads
//!   "the robot" as its hip. Neither looks at the obstacle.
//! * **Ties** ([`TieBreak`]): by default (`first-generated`) the first gait
//!   in generation order wins (repertoire order, then
//!   [`Modification::ALL`]'s order); `last-generated` prefers the last (with
//!   training, gaits of the newest repertoire gait). Gaits already evaluated
//!   in this search are not evaluated again.
//! * **Crossed** ([`Crossed`]): a foot is across when it stands beyond the
//!   obstacle's `beyond-x` (a fence's or trench's far edge, a step's or
//!   slope's near edge) at a step end; the crossing succeeds when both feet
//!   are (`both-feet-beyond`, the only reading).

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::codes::{CodeTable, Codes};
use super::modify::{Modification, successors};
use crate::gaits::{GaitFailure, check_end, start_step};
use model::{Model, Terrain, Walker};

/// One gait executed from a walker, slice by slice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Execution {
    /// The walker after the exchange, then after each slice that ran
    /// without failure.
    pub trace: Vec<Walker>,
    /// The step's end, or why the gait is not executable.
    pub result: Result<Walker, GaitFailure>,
    /// The swinging foot's forward displacement, m (the default
    /// evaluation, [`Evaluation::SwingFootForward`]).
    pub value: f64,
    /// Highest and lowest clearance of the swinging foot above the surface
    /// under it over the trace, m.
    pub peak_m: f64,
    pub low_m: f64,
}

impl Execution {
    pub fn executable(&self) -> bool {
        self.result.is_ok()
    }
}

/// Executes `codes` from `before` (a walker before its exchange).
pub fn execute(
    model: &Model,
    terrain: &Terrain,
    table: &CodeTable,
    before: &Walker,
    codes: &[Codes],
) -> Execution {
    let x0 = before.foot[0];
    let mut trace = Vec::with_capacity(codes.len() + 1);
    let (mut peak, mut low) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut note = |w: &Walker, trace: &mut Vec<Walker>| {
        let c = w.clearance(model, terrain);
        peak = peak.max(c);
        low = low.min(c);
        trace.push(*w);
    };
    let result = (|| {
        let mut w = start_step(model, terrain, before)?;
        note(&w, &mut trace);
        for &c in codes {
            w = w
                .advance(model, terrain, table.command(c))
                .map_err(GaitFailure::During)?;
            note(&w, &mut trace);
        }
        check_end(model, terrain, &w)?;
        // The next step must be able to start: the exchange at the end
        // must leave a posture that has not failed.
        if let Some(f) = w.exchange(model).posture_failure(model, terrain) {
            return Err(GaitFailure::AfterExchange(f));
        }
        Ok(w)
    })();
    let value = trace
        .last()
        .map_or(f64::NEG_INFINITY, |w| w.free_foot(model)[0] - x0);
    Execution {
        trace,
        result,
        value,
        peak_m: peak,
        low_m: low,
    }
}

/// What "the displacement of the robot towards and across the obstacle"
/// (8.2) measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Evaluation {
    /// The swinging foot's forward displacement over the gait, to its last
    /// state (the step's end or the last slice before a failure).
    #[default]
    SwingFootForward,
    /// The hip's forward displacement over the gait, to its last state.
    HipForward,
}

impl Evaluation {
    pub fn name(self) -> &'static str {
        match self {
            Evaluation::SwingFootForward => "swing-foot-forward",
            Evaluation::HipForward => "hip-forward",
        }
    }

    /// The evaluation of `e`, executed from `before`, m.
    pub fn of(self, model: &Model, before: &Walker, e: &Execution) -> f64 {
        match self {
            Evaluation::SwingFootForward => e.value,
            Evaluation::HipForward => e.trace.last().map_or(f64::NEG_INFINITY, |w| {
                w.hip(model)[0] - before.hip(model)[0]
            }),
        }
    }
}

/// Which of equally evaluated gaits the hill climb takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TieBreak {
    /// The first generated: repertoire order, then [`Modification::ALL`]'s.
    #[default]
    FirstGenerated,
    /// The last generated (with training: the newest repertoire gait's).
    LastGenerated,
}

impl TieBreak {
    pub fn name(self) -> &'static str {
        match self {
            TieBreak::FirstGenerated => "first-generated",
            TieBreak::LastGenerated => "last-generated",
        }
    }
}

/// What counts as crossed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Crossed {
    /// A foot is across when it stands beyond the obstacle's `beyond-x` at
    /// a step end; the obstacle is crossed when both feet are.
    #[default]
    BothFeetBeyond,
}

impl Crossed {
    pub fn name(self) -> &'static str {
        match self {
            Crossed::BothFeetBeyond => "both-feet-beyond",
        }
    }
}

model::params! {
    /// The search's settings (named options of the manifest).
    #[derive(Copy)]
    pub struct CrossingParams {
        /// Steps (executed gaits) a crossing may take: the step limit.
        max_steps: u64 = 8, count(1, 100);
        /// Modification depth a search may reach before it gives up.
        max_depth: u64 = 12, count(0, 100);
        /// A modified gait has at most this many slices.
        max_slices: u64 = 12, count(1, 30);
        /// What the hill climb maximises.
        evaluation: Evaluation = Evaluation::default();
        /// Which of equally evaluated gaits it takes.
        tie_break: TieBreak = TieBreak::default();
        /// What counts as crossed.
        crossed: Crossed = Crossed::default();
    }
}

/// A gait the search evaluated: where it came from and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub codes: Vec<Codes>,
    /// Index of the repertoire gait it was derived from.
    pub origin: usize,
    /// The modifications applied to it, in order.
    pub path: Vec<Modification>,
}

/// What one depth of a search saw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DepthStat {
    pub depth: u32,
    pub nodes: u32,
    pub executable: u32,
    /// The best evaluation at this depth ([`CrossingParams::evaluation`]), m.
    pub best_value_m: f64,
    /// The highest foot clearance any gait at this depth reached, m.
    pub peak_m: f64,
    /// Why the others were not executable: the foot hit the obstacle,
    /// the biped fell (or a leg overextended or spread), the foot sank
    /// into the ground, the step ended where no exchange is feasible.
    pub failures: [u32; 4],
}

/// The class of a failure in [`DepthStat::failures`].
pub fn failure_class(f: &GaitFailure) -> usize {
    use model::Failure;
    let posture = |f: &Failure| match f {
        Failure::HitObstacle(_) => 0,
        Failure::IntoGround => 2,
        _ => 1,
    };
    match f {
        GaitFailure::During(f) | GaitFailure::AfterExchange(f) => posture(f),
        GaitFailure::FootUp | GaitFailure::NoGround | GaitFailure::NotReady => 3,
    }
}

/// Names of the classes of [`DepthStat::failures`].
pub const FAILURE_CLASSES: [&str; 4] =
    ["hit the obstacle", "fell", "sank", "ended with no exchange"];

/// One search for an executable gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepSearch {
    /// The chosen gait and its execution; `None` when nothing executable
    /// was found within `max-depth`.
    pub chosen: Option<(Candidate, Execution)>,
    pub depths: Vec<DepthStat>,
}

impl StepSearch {
    pub fn nodes(&self) -> u64 {
        self.depths.iter().map(|d| u64::from(d.nodes)).sum()
    }
}

/// The index of the best score (among those `only` marks, when given),
/// ties broken by `tie`.
pub fn best_index(scores: &[f64], only: Option<&[bool]>, tie: TieBreak) -> Option<usize> {
    scores
        .iter()
        .enumerate()
        .filter(|(i, _)| only.is_none_or(|o| o[*i]))
        // max_by keeps the last of equals: for the first generated, compare
        // reversed indices.
        .max_by(|a, b| {
            a.1.total_cmp(b.1).then(match tie {
                TieBreak::FirstGenerated => b.0.cmp(&a.0),
                TieBreak::LastGenerated => a.0.cmp(&b.0),
            })
        })
        .map(|(i, _)| i)
}

/// Searches for the best executable gait from `before`.
pub fn search_step(
    model: &Model,
    terrain: &Terrain,
    table: &CodeTable,
    repertoire: &[Vec<Codes>],
    before: &Walker,
    p: &CrossingParams,
) -> StepSearch {
    let max_slices = p.max_slices as usize;
    let mut seen: BTreeSet<Vec<Codes>> = BTreeSet::new();
    let mut level: Vec<Candidate> = Vec::new();
    for (i, g) in repertoire.iter().enumerate() {
        if seen.insert(g.clone()) {
            level.push(Candidate {
                codes: g.clone(),
                origin: i,
                path: Vec::new(),
            });
        }
    }
    let mut depths = Vec::new();
    for depth in 0..=p.max_depth {
        let runs: Vec<Execution> = level
            .iter()
            .map(|c| execute(model, terrain, table, before, &c.codes))
            .collect();
        let scores: Vec<f64> = runs
            .iter()
            .map(|r| p.evaluation.of(model, before, r))
            .collect();
        let executable: Vec<bool> = runs.iter().map(Execution::executable).collect();
        let best_of = |ok: bool| best_index(&scores, ok.then_some(&executable[..]), p.tie_break);
        depths.push(DepthStat {
            depth: depth as u32,
            nodes: runs.len() as u32,
            executable: runs.iter().filter(|r| r.executable()).count() as u32,
            best_value_m: scores.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            peak_m: runs
                .iter()
                .map(|r| r.peak_m)
                .fold(f64::NEG_INFINITY, f64::max),
            failures: {
                let mut f = [0; 4];
                for r in &runs {
                    if let Err(e) = &r.result {
                        f[failure_class(e)] += 1;
                    }
                }
                f
            },
        });
        if let Some(i) = best_of(true) {
            let run = runs.into_iter().nth(i).expect("index of runs");
            return StepSearch {
                chosen: Some((level.swap_remove(i), run)),
                depths,
            };
        }
        if depth == p.max_depth {
            break;
        }
        let parents: Vec<&Candidate> = if depth == 0 {
            level.iter().collect()
        } else {
            best_of(false).map(|i| &level[i]).into_iter().collect()
        };
        let mut next = Vec::new();
        for parent in parents {
            for (m, codes) in successors(&parent.codes, max_slices) {
                if seen.insert(codes.clone()) {
                    let mut path = parent.path.clone();
                    path.push(m);
                    next.push(Candidate {
                        codes,
                        origin: parent.origin,
                        path,
                    });
                }
            }
        }
        if next.is_empty() {
            break;
        }
        level = next;
    }
    StepSearch {
        chosen: None,
        depths,
    }
}

/// Which gaits training adds to the repertoire (8.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrainingKeeps {
    /// Every gait the search found and executed, as soon as it ran.
    Executed,
    /// Only the gaits of crossings that got both legs across.
    Crossings,
}

/// One executed step of a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialStep {
    pub candidate: Candidate,
    pub execution: Execution,
    pub depths: Vec<DepthStat>,
    /// Feet beyond the obstacle at the step's end.
    pub feet_across: u8,
}

/// Why a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TrialEnd {
    /// Both feet stand beyond the obstacle.
    Crossed,
    /// No executable gait within the depth limit.
    NoExecutableGait,
    /// The step limit was reached.
    StepLimit,
}

impl TrialEnd {
    pub fn name(self) -> &'static str {
        match self {
            TrialEnd::Crossed => "crossed",
            TrialEnd::NoExecutableGait => "no-executable-gait",
            TrialEnd::StepLimit => "step-limit",
        }
    }
}

/// One crossing attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    pub start: Walker,
    pub steps: Vec<TrialStep>,
    /// The search that found nothing, when the trial ended so.
    pub failed_search: Option<Vec<DepthStat>>,
    pub end: TrialEnd,
    /// The most feet beyond the obstacle at any step end.
    pub most_feet_across: u8,
}

impl Trial {
    /// The failed search's failures per class ([`DepthStat::failures`]),
    /// summed over its depths; zeros when no search failed.
    pub fn failed_search_failures(&self) -> [u32; 4] {
        let mut fails = [0u32; 4];
        for d in self.failed_search.iter().flatten() {
            for (f, n) in fails.iter_mut().zip(d.failures) {
                *f += n;
            }
        }
        fails
    }
}

/// Feet of `w` beyond `beyond_x` (the default [`Crossed`] reading).
pub fn feet_across(model: &Model, w: &Walker, beyond_x: f64) -> u8 {
    Crossed::BothFeetBeyond.feet_across(model, w, beyond_x)
}

impl Crossed {
    /// Feet of `w` (at a step end) across the obstacle whose far side
    /// starts at `beyond_x`; crossed at 2.
    pub fn feet_across(self, model: &Model, w: &Walker, beyond_x: f64) -> u8 {
        match self {
            Crossed::BothFeetBeyond => {
                u8::from(w.foot[0] > beyond_x) + u8::from(w.free_foot(model)[0] > beyond_x)
            }
        }
    }
}

/// Tries to cross from `start`; with `train`, executed gaits join
/// `repertoire` as `keeps` says.
#[allow(clippy::too_many_arguments)]
pub fn trial(
    model: &Model,
    terrain: &Terrain,
    table: &CodeTable,
    repertoire: &mut Vec<Vec<Codes>>,
    start: Walker,
    beyond_x: f64,
    p: &CrossingParams,
    train: Option<TrainingKeeps>,
) -> Trial {
    let mut w = start;
    let mut steps: Vec<TrialStep> = Vec::new();
    let across_of = |w: &Walker| p.crossed.feet_across(model, w, beyond_x);
    let mut most = across_of(&w);
    let mut failed_search = None;
    let end = loop {
        if across_of(&w) == 2 {
            break TrialEnd::Crossed;
        }
        if steps.len() as u64 >= p.max_steps {
            break TrialEnd::StepLimit;
        }
        let s = search_step(model, terrain, table, repertoire, &w, p);
        let Some((candidate, execution)) = s.chosen else {
            failed_search = Some(s.depths);
            break TrialEnd::NoExecutableGait;
        };
        w = execution.result.expect("the chosen gait is executable");
        let across = across_of(&w);
        most = most.max(across);
        if train == Some(TrainingKeeps::Executed) && !repertoire.contains(&candidate.codes) {
            repertoire.push(candidate.codes.clone());
        }
        steps.push(TrialStep {
            candidate,
            execution,
            depths: s.depths,
            feet_across: across,
        });
    };
    if end == TrialEnd::Crossed && train == Some(TrainingKeeps::Crossings) {
        for s in &steps {
            if !repertoire.contains(&s.candidate.codes) {
                repertoire.push(s.candidate.codes.clone());
            }
        }
    }
    Trial {
        start,
        steps,
        failed_search,
        end,
        most_feet_across: most,
    }
}

/// How often each modification was applied in the executed gaits' paths.
pub fn usage(trial: &Trial) -> [u64; 14] {
    let mut u = [0; 14];
    for s in &trial.steps {
        for m in &s.candidate.path {
            u[m.index()] += 1;
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{BipedState, ModelParams, Obstacle, ObstacleKind};

    fn setup() -> (Model, CodeTable) {
        let mp = ModelParams::default();
        let t = CodeTable::new(&mp, Some([0.0, 0.657, 0.0]));
        (Model::new(mp), t)
    }

    #[test]
    fn the_evaluation_is_the_swinging_foots_displacement() {
        let (model, table) = setup();
        let w = Walker::at_origin(BipedState::at_rest([0.05, 0.0, 0.05, 0.1, -0.1]));
        let e = execute(&model, &Terrain::flat(), &table, &w, &[[5, 5, 5]; 3]);
        let last = e.trace.last().unwrap();
        assert_eq!(e.value, last.free_foot(&model)[0] - w.foot[0]);
        assert_eq!(
            e.trace.len(),
            1 + e.result.as_ref().map_or(e.trace.len() - 1, |_| 3)
        );
        assert!(e.peak_m >= e.low_m);
    }

    #[test]
    fn ties_go_to_the_first_or_the_last_generated_and_only_executable_gaits_are_chosen() {
        let scores = [1.0, 3.0, 3.0, 2.0, f64::NEG_INFINITY];
        assert_eq!(best_index(&scores, None, TieBreak::FirstGenerated), Some(1));
        assert_eq!(best_index(&scores, None, TieBreak::LastGenerated), Some(2));
        let ok = [true, false, true, true, true];
        for tie in [TieBreak::FirstGenerated, TieBreak::LastGenerated] {
            assert_eq!(best_index(&scores, Some(&ok), tie), Some(2));
            assert_eq!(best_index(&scores, Some(&[false; 5]), tie), None);
        }
        let ok = [true, true, true, true, false];
        assert_eq!(
            best_index(
                &[2.0, 2.0, 0.0, 2.0, 9.0],
                Some(&ok),
                TieBreak::LastGenerated
            ),
            Some(3)
        );
        assert_eq!(
            best_index(
                &[2.0, 2.0, 0.0, 2.0, 9.0],
                Some(&ok),
                TieBreak::FirstGenerated
            ),
            Some(0)
        );
    }

    #[test]
    fn the_evaluations_read_the_swinging_foot_or_the_hip() {
        let (model, table) = setup();
        let w = Walker::at_origin(BipedState::at_rest([0.05, 0.0, 0.05, 0.1, -0.1]));
        let flat = Terrain::flat();
        let g: Vec<Codes> = vec![[7, 5, 5]; 3];
        let e = execute(&model, &flat, &table, &w, &g);
        assert_eq!(Evaluation::SwingFootForward.of(&model, &w, &e), e.value);
        let last = e.trace.last().unwrap();
        let hip = Evaluation::HipForward.of(&model, &w, &e);
        assert_eq!(hip, last.hip(&model)[0] - w.hip(&model)[0]);
        assert_ne!(hip, e.value);
        // The search's depth statistics report the chosen evaluation.
        for evaluation in [Evaluation::SwingFootForward, Evaluation::HipForward] {
            let p = CrossingParams {
                max_depth: 0,
                evaluation,
                ..Default::default()
            };
            let s = search_step(&model, &flat, &table, std::slice::from_ref(&g), &w, &p);
            assert_eq!(s.depths[0].best_value_m, evaluation.of(&model, &w, &e));
        }
    }

    #[test]
    fn a_fence_in_the_way_makes_a_gait_unexecutable_and_the_search_says_how_deep_it_looked() {
        let (model, table) = setup();
        let w = Walker::at_origin(BipedState::at_rest([0.05, 0.0, 0.05, 0.1, -0.1]));
        let flat = Terrain::flat();
        // Some gait that walks on flat ground from here.
        let g: Vec<Codes> = vec![[5, 5, 5]; 4];
        let on_flat = execute(&model, &flat, &table, &w, &g);
        let p = CrossingParams {
            max_depth: 2,
            ..Default::default()
        };
        let s = search_step(&model, &flat, &table, std::slice::from_ref(&g), &w, &p);
        assert_eq!(s.depths[0].nodes, 1);
        if on_flat.executable() {
            assert_eq!(s.depths.len(), 1);
            assert_eq!(s.chosen.unwrap().0.path, vec![]);
        } else {
            // Depth 1 holds every modification of the one gait.
            assert!(s.depths.len() >= 2);
            assert_eq!(s.depths[1].nodes as usize, successors(&g, 12).len());
        }
        // A 5 cm fence right ahead of the swinging foot's path stops it.
        let x = w.free_foot(&model)[0].max(w.foot[0]) + 0.002;
        let fence = Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Wall,
                x,
                height: 0.05,
                width: 0.0,
            }],
        };
        let e = execute(&model, &fence, &table, &w, &[[5, 5, 5]; 8]);
        if e.trace.iter().any(|t| t.free_foot(&model)[0] > x + 0.011) {
            panic!("the foot passed a 5 cm fence: {:?}", e.result);
        }
    }
}

#[cfg(test)]
mod trial_tests {
    use super::*;
    use crate::gaits::testing::gait_from_walk;
    use model::{ModelParams, Obstacle, ObstacleKind};

    #[test]
    fn a_trial_keeps_its_rules_with_and_without_training() {
        let mp = ModelParams::default();
        let model = Model::new(mp);
        let table = CodeTable::new(&mp, Some([0.0, 0.657, 0.0]));
        let g = gait_from_walk(189, 3);
        let codes = table.codes(&g.recorded).unwrap();
        let start = g.walker();
        let x = start.foot[0].max(start.free_foot(&model)[0]) + 0.004;
        let terrain = Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Wall,
                x,
                height: 0.002,
                width: 0.0,
            }],
        };
        let beyond = x + model::terrain::WALL_WIDTH_M;
        let p = CrossingParams {
            max_steps: 5,
            max_depth: 4,
            max_slices: 12,
            ..Default::default()
        };
        for train in [None, Some(TrainingKeeps::Executed)] {
            let initial = vec![codes.clone()];
            let mut rep = initial.clone();
            let t = trial(&model, &terrain, &table, &mut rep, start, beyond, &p, train);
            assert!(t.steps.len() as u64 <= p.max_steps);
            let mut w = start;
            for s in &t.steps {
                // Each step is the chosen gait executed from where the last ended.
                let e = execute(&model, &terrain, &table, &w, &s.candidate.codes);
                assert_eq!(e, s.execution);
                w = e.result.unwrap();
                assert_eq!(s.feet_across, feet_across(&model, &w, beyond));
                assert!(s.depths.last().unwrap().executable > 0);
                assert_eq!(s.depths.len(), s.candidate.path.len() + 1);
            }
            match t.end {
                TrialEnd::Crossed => assert_eq!(feet_across(&model, &w, beyond), 2),
                TrialEnd::StepLimit => assert_eq!(t.steps.len() as u64, p.max_steps),
                TrialEnd::NoExecutableGait => {
                    assert!(
                        t.failed_search
                            .as_ref()
                            .unwrap()
                            .iter()
                            .all(|d| d.executable == 0)
                    )
                }
            }
            let mut expected = initial.clone();
            if train.is_some() {
                for s in &t.steps {
                    if !expected.contains(&s.candidate.codes) {
                        expected.push(s.candidate.codes.clone());
                    }
                }
            }
            assert_eq!(rep, expected);
            let used: u64 = usage(&t).iter().sum();
            assert_eq!(
                used,
                t.steps
                    .iter()
                    .map(|s| s.candidate.path.len() as u64)
                    .sum::<u64>()
            );
        }
    }
}
