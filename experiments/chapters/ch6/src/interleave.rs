//! 6.3.2 (figure 6.15): interleaving gait execution with search.
//!
//! From a gait's start posture the biped executes the gait's commands while
//! its state is within a tolerance Θ of that start posture (the Euclidean
//! distance in the 7-D inner state space); otherwise it searches one step
//! toward the start posture. A trial ends at the first failure or after
//! `max-steps` actions (steps or gait executions), as in the thesis.

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{Model, Terrain, Walker};
use skills::gaits::{self, GAIT_NAMES, Gait, named_gaits};
use skills::search::weights_for;
use skills::search::{SearchParams, Searcher};
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `interleave` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub interleave: InterleaveParams,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct InterleaveParams {
    /// The gaits interleaved with search, by library name (missing ones
    /// are skipped and named in the notes).
    pub gaits: Vec<String>,
    /// The search that steps back toward a gait's start (a name in
    /// `[searches]`; its goal is replaced by the start posture).
    pub search: String,
    /// The tolerances Θ tried (distance in the inner state space). Each
    /// gait also gets a trial that only executes the gait (Θ = ∞).
    pub thetas: Vec<f64>,
    /// Actions per trial (the thesis: 40 steps or gait executions).
    pub max_steps: u64,
}

impl Default for InterleaveParams {
    fn default() -> Self {
        InterleaveParams {
            gaits: GAIT_NAMES.map(String::from).to_vec(),
            search: "gaitfarm".into(),
            thetas: (0..=10).map(|i| f64::from(i) * 0.01).collect(),
            max_steps: 40,
        }
    }
}

impl InterleaveParams {
    pub fn check(
        &self,
        c: &mut Checker,
        searches: &std::collections::BTreeMap<String, SearchParams>,
    ) {
        c.custom(
            "search",
            searches.contains_key(&self.search),
            &format!("no search `{}` in [searches]", self.search),
        );
        c.count("thetas", self.thetas.len() as u64, 1, 1000);
        for (i, t) in self.thetas.iter().enumerate() {
            c.real(&format!("thetas[{i}]"), *t, 0.0, 100.0);
        }
        c.count("gaits", self.gaits.len() as u64, 0, 100);
        c.count("max-steps", self.max_steps, 1, 100_000);
    }
}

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

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: InterleaveParams,
    search: SearchParams,
    weights: [f64; 7],
    model: model::ModelParams,
    gaits: Vec<Gait>,
    missing: Vec<String>,
}

impl Context {
    /// Trials per gait: each Θ, then the gait alone.
    fn per_gait(&self) -> usize {
        self.params.thetas.len() + 1
    }
    fn theta(&self, i: usize) -> f64 {
        self.params.thetas.get(i).copied().unwrap_or(f64::INFINITY)
    }
}

#[derive(Debug)]
pub struct Trials;

impl TypedStage for Trials {
    type Inputs = Inputs;
    type Context = Context;
    type Output = Trial;
    const KEY: StageKey = StageKey {
        experiment: "interleave",
        stage: "trials",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let p = m.interleave.clone();
        let search = m.searches[&p.search].clone();
        let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
        let (gaits, missing) = named_gaits(a.gaits.as_ref(), &p.gaits);
        Context {
            weights: weights_for(&search.weights, survival),
            search,
            params: p,
            model: m.model,
            gaits,
            missing,
        }
    }
    fn units(c: &Context) -> u64 {
        (c.gaits.len() * c.per_gait()) as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> Trial {
        let (g, t) = (unit as usize / c.per_gait(), unit as usize % c.per_gait());
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let gait = &c.gaits[g];
        let searcher = gait.searcher_toward_start(&model, &terrain, &c.search, c.weights);
        interleave(
            &model,
            &terrain,
            &searcher,
            gait,
            c.theta(t),
            c.params.max_steps,
        )
    }
    fn gather(c: &Context, trials: Vec<Trial>, _: &mut Artifacts, out: &mut StageOutput) {
        let dt = c.model.dt_s;
        let max = c.params.max_steps as usize;
        let theta_label = |t: f64| {
            if t.is_finite() {
                format!("{t}")
            } else {
                "gait-only".to_owned()
            }
        };
        let mut per_trial = Table::new(
            "interleave-trials",
            &[
                "gait",
                "theta",
                "actions_done",
                "gait_executions",
                "searches",
                "survived_s",
                "outcome",
                "attempted_action",
                "failure_due_to",
                "forward_mm",
                "sequence",
            ],
        );
        let mut drift = Table::new(
            "interleave-gait-drift",
            &["gait", "execution", "distance_from_start"],
        );
        for (g, gait) in c.gaits.iter().enumerate() {
            for ti in 0..c.per_gait() {
                let t = &trials[g * c.per_gait() + ti];
                let n_gait = t.actions.iter().filter(|a| **a == Action::Gait).count();
                per_trial.push(vec![
                    gait.name.as_str().into(),
                    theta_label(c.theta(ti)).into(),
                    t.actions.len().into(),
                    n_gait.into(),
                    (t.actions.len() - n_gait).into(),
                    (t.slices as f64 * dt).into(),
                    t.failure
                        .as_ref()
                        .map_or("survived".to_owned(), |f| f.reason.clone())
                        .into(),
                    t.failure
                        .as_ref()
                        .map_or("none", |f| f.attempted.name())
                        .into(),
                    t.failure
                        .as_ref()
                        .map_or("none", |f| f.due_to.map_or("start", Action::name))
                        .into(),
                    (1000.0 * t.forward_m).into(),
                    t.actions
                        .iter()
                        .map(|a| a.letter())
                        .collect::<String>()
                        .into(),
                ]);
            }
            // The gait alone: how far each execution ends from the start.
            let alone = &trials[g * c.per_gait() + c.params.thetas.len()];
            for (i, d) in alone.distances.iter().enumerate().skip(1) {
                drift.push(vec![gait.name.as_str().into(), i.into(), (*d).into()]);
            }
        }

        let mut summary = Table::new(
            "interleave-summary",
            &[
                "theta",
                "trials",
                "survived",
                "mean_actions_done",
                "gait_share",
                "failures_due_to_gait",
                "failures_due_to_search",
            ],
        );
        for ti in 0..c.per_gait() {
            let mine: Vec<&Trial> = (0..c.gaits.len())
                .map(|g| &trials[g * c.per_gait() + ti])
                .collect();
            let done: usize = mine.iter().map(|t| t.actions.len()).sum();
            let gait: usize = mine
                .iter()
                .map(|t| t.actions.iter().filter(|a| **a == Action::Gait).count())
                .sum();
            let failed = |a: Action| {
                mine.iter()
                    .filter(|t| t.failure.as_ref().is_some_and(|f| f.due_to == Some(a)))
                    .count()
            };
            let n = mine.len().max(1) as f64;
            summary.push(vec![
                theta_label(c.theta(ti)).into(),
                mine.len().into(),
                mine.iter().filter(|t| t.failure.is_none()).count().into(),
                (done as f64 / n).into(),
                (gait as f64 / done.max(1) as f64).into(),
                failed(Action::Gait).into(),
                failed(Action::Search).into(),
            ]);
        }

        if !c.missing.is_empty() {
            out.notes.push(format!(
                "The gait library has no {}: no trials for {}.",
                c.missing
                    .iter()
                    .map(|m| format!("`{m}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
                if c.missing.len() == 1 { "it" } else { "them" }
            ));
        }
        if c.gaits.is_empty() {
            out.notes
                .push("No gaits to interleave: the tables are empty.".into());
        } else {
            out.notes.extend(findings(c, &trials, max));
        }

        // Figure 6.15, one per gait: a row per Θ, squares for search,
        // circles for gait executions, a mark after the last action where
        // the next one failed.
        for (g, gait) in c.gaits.iter().enumerate() {
            let (mut search, mut exec, mut fail) = (Vec::new(), Vec::new(), Vec::new());
            for ti in 0..c.params.thetas.len() {
                let t = &trials[g * c.per_gait() + ti];
                let y = c.theta(ti);
                for (i, a) in t.actions.iter().enumerate() {
                    let p = ((i + 1) as f64, y);
                    match a {
                        Action::Search => search.push(p),
                        Action::Gait => exec.push(p),
                    }
                }
                if t.failure.is_some() {
                    fail.push(((t.actions.len() + 1) as f64, y));
                }
            }
            out.figures.push(Figure {
                name: format!("interleave-fig-6-15-{}", gait.name),
                title: format!(
                    "Figure 6.15: interleaving search and `{}` (trials end after {max})",
                    gait.name
                ),
                x_label: "step or gait execution (n)".into(),
                y_label: "tolerance Θ (distance in the inner state space)".into(),
                series: vec![
                    Series {
                        label: "search".into(),
                        style: SeriesStyle::Squares,
                        points: search,
                    },
                    Series {
                        label: "gait execution".into(),
                        style: SeriesStyle::Points,
                        points: exec,
                    },
                    Series {
                        label: "failure".into(),
                        style: SeriesStyle::Points,
                        points: fail,
                    },
                ],
            });
        }
        out.tables.push(summary);
        out.tables.push(per_trial);
        out.tables.push(drift);
    }
}

/// The notes on what the trials show, beside the thesis's finding.
fn findings(c: &Context, trials: &[Trial], max: usize) -> Vec<String> {
    let mut notes = Vec::new();
    let n_theta = c.params.thetas.len();
    let at = |g: usize, ti: usize| &trials[g * c.per_gait() + ti];
    // Per gait: the gait alone, search alone (Θ = 0 when listed), and the
    // largest Θ at which the trial still survived.
    for (g, gait) in c.gaits.iter().enumerate() {
        let alone = at(g, n_theta);
        let survived: Vec<f64> = (0..n_theta)
            .filter(|&ti| at(g, ti).failure.is_none())
            .map(|ti| c.theta(ti))
            .collect();
        let best_share = (0..n_theta)
            .filter(|&ti| at(g, ti).failure.is_none())
            .map(|ti| {
                let t = at(g, ti);
                t.actions.iter().filter(|a| **a == Action::Gait).count()
            })
            .max();
        notes.push(format!(
            "`{}`: executed alone it {}; the trial survives {max} actions at {} of the {n_theta} \
             tolerances{}.",
            gait.name,
            match &alone.failure {
                Some(f) => format!(
                    "completes {} executions and fails with `{}`",
                    alone.actions.len(),
                    f.reason
                ),
                None => format!("completes all {max} executions"),
            },
            survived.len(),
            match (survived.iter().copied().reduce(f64::max), best_share) {
                (Some(t), Some(k)) => format!(
                    " (the largest Θ = {t}); a surviving trial executes the gait at most {k} of \
                     {max} times"
                ),
                _ => String::new(),
            }
        ));
    }
    let failures: Vec<&Failed> = (0..c.gaits.len())
        .flat_map(|g| (0..n_theta).map(move |ti| (g, ti)))
        .filter_map(|(g, ti)| at(g, ti).failure.as_ref())
        .collect();
    let due = |a: Action| failures.iter().filter(|f| f.due_to == Some(a)).count();
    let after_gait = failures
        .iter()
        .filter(|f| f.attempted == Action::Search && f.due_to == Some(Action::Gait))
        .count();
    notes.push(format!(
        "Of the {} interleaved trials {} failed: {} because of a gait execution the tolerance had \
         allowed ({after_gait} of them at the exchange that started the following search), {} \
         because of a search step. The thesis: \"the system often considered the robot close \
         enough ... and failed nevertheless\"; the summary table gives, per Θ, the trials that \
         survived and the share of actions that executed the stored commands.",
        c.gaits.len() * n_theta,
        failures.len(),
        due(Action::Gait),
        due(Action::Search),
    ));
    notes
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "interleave",
    section: "6.3.2",
    requires: &["linearise"],
    stages: &[erase::<Trials>()],
    method: "Each trial starts at a library gait's start posture (before its exchange). Before \
             every action the distance between the current state and the gait's start in the 7-D \
             inner state space (the five angles, foot and hip height divided by the leg length) \
             is compared with the tolerance Θ: below Θ the gait's commands are executed once \
             (exchange, then one command per slice); otherwise one step of search: gaitfarm's beam \
             search with its goal replaced by the gait's start posture. Both actions start and end \
             before a support exchange, so they compose. A trial ends at the first failure or after \
             `max-steps` actions (40, the thesis's). Θ = 0 is search alone; each gait also gets a trial of the gait alone. \
             Departures: the thesis applies Θ to the evaluation function in its figure and to the \
             inner-state distance in its text; this uses the distance. The searching step is \
             gaitfarm's beam search, not the thesis's greedy search (which does not walk in this \
             model, see step-search). The Θ values are fixed, 0 to 0.1 in steps of 0.01, picked by \
             hand to span the distances of the gaits' step ends from their starts that a first \
             run measured (the drift table prints them for every run).",
};

#[cfg(test)]
mod tests {
    use super::*;
    use model::ModelParams;
    use skills::gaits::testing::gait_from_walk;
    use skills::search::SearchParams;

    #[test]
    fn the_rule_executes_the_gait_within_theta_and_searches_outside() {
        assert_eq!(decide(0.01, 0.05), Action::Gait);
        assert_eq!(decide(0.05, 0.05), Action::Search);
        assert_eq!(decide(0.2, 0.05), Action::Search);
        assert_eq!(decide(0.0, 0.0), Action::Search, "Θ = 0 is search alone");
        assert_eq!(decide(1e9, f64::INFINITY), Action::Gait);
    }

    /// Every action of a trial is the one the rule asks for at the
    /// recorded distance, and the recorded distances are those of the
    /// states the actions really reach.
    #[test]
    fn a_trial_follows_the_rule_at_every_step_and_replays() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let search = SearchParams::gaitfarm();
        let g = gait_from_walk(189, 3);
        let searcher = g.searcher_toward_start(&model, &terrain, &search, [1.0; 7]);
        let mut kinds = std::collections::BTreeSet::new();
        let mut failures = 0;
        for theta in [0.0, 0.03, 0.08, f64::INFINITY] {
            let t = interleave(&model, &terrain, &searcher, &g, theta, 12);
            assert_eq!(t.distances[0], 0.0);
            for (a, d) in t.actions.iter().zip(&t.distances) {
                assert_eq!(*a, decide(*d, theta), "Θ {theta}: {t:?}");
                kinds.insert(a.letter());
            }
            if let Some(f) = &t.failure {
                assert_eq!(f.attempted, decide(t.distances[t.actions.len()], theta));
            }
            // Replaying: the gait's commands, or a fresh search step, from
            // each state reproduces the next recorded distance.
            let target = gaits::inner(&model, &terrain, &g.walker());
            let mut w = g.walker();
            for (i, a) in t.actions.iter().enumerate() {
                w = match a {
                    Action::Gait => gaits::execute(&model, &terrain, &w, &g.commands()).unwrap(),
                    Action::Search => searcher.step(&w).unwrap().end,
                };
                if let Some(d) = t.distances.get(i + 1) {
                    assert_eq!(
                        *d,
                        gaits::distance(&target, &gaits::inner(&model, &terrain, &w))
                    );
                }
            }
            // A failure at the exchange is the last step end's, any other
            // the attempted action's.
            if let Some(f) = &t.failure {
                let blame = match gaits::start_step(&model, &terrain, &w) {
                    Err(_) => t.actions.last().copied(),
                    Ok(_) => Some(f.attempted),
                };
                assert_eq!(f.due_to, blame, "Θ {theta}: {t:?}");
                failures += 1;
            }
        }
        assert!(failures > 0, "some trial fails");
        assert_eq!(
            kinds.len(),
            2,
            "the trials both search and execute the gait"
        );
    }

    #[test]
    fn search_alone_never_executes_the_gait_and_the_gait_alone_never_searches() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let search = SearchParams::gaitfarm();
        let g = gait_from_walk(280, 6);
        let searcher = g.searcher_toward_start(&model, &terrain, &search, [1.0; 7]);
        let s = interleave(&model, &terrain, &searcher, &g, 0.0, 10);
        assert!(s.actions.iter().all(|a| *a == Action::Search));
        let alone = interleave(&model, &terrain, &searcher, &g, f64::INFINITY, 40);
        assert!(alone.actions.iter().all(|a| *a == Action::Gait));
        let r = gaits::repeat(&model, &terrain, g.walker(), &g.commands(), 40);
        assert_eq!(alone.actions.len() as u64, r.repeats);
    }
}
