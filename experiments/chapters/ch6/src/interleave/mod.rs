//! 6.3.2 (figure 6.15): interleaving gait execution with search.
//!
//! From a gait's start posture the biped executes the gait's commands while
//! its state is within a tolerance Θ of that start posture (the Euclidean
//! distance in the 7-D inner state space); otherwise it searches one step
//! toward the start posture. A trial ends at the first failure or after
//! `max-steps` actions (steps or gait executions), as in the thesis.
//!
//! Its files: this one holds the parameters ([`InterleaveParams`]), what
//! the experiment reads of the manifest ([`Inputs`]), the stage [`Trials`]
//! and [`EXPERIMENT`]; `trial` is one trial ([`interleave`], [`Action`],
//! [`Trial`]); `tables`, `figures` and `notes` are what the gather writes.

mod figures;
mod notes;
mod tables;
mod trial;

pub use trial::{Action, Failed, Trial, decide, interleave};

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::gaits::{GAIT_NAMES, Gait, named_gaits};
use skills::search::SearchParams;
use skills::search::weights_for;
use stage::{Artifacts, Experiment, StageKey, StageOutput, TypedStage, erase};

/// What `interleave` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub interleave: InterleaveParams,
}

model::params! {
    pub struct InterleaveParams {
        /// The gaits interleaved with search, by library name (missing ones
        /// are skipped and named in the notes).
        gaits: Vec<String> = GAIT_NAMES.map(String::from).to_vec();
        /// The search that steps back toward a gait's start (a name in
        /// `[searches]`; its goal is replaced by the start posture).
        search: String = "gaitfarm".into();
        /// The tolerances Θ tried (distance in the inner state space). Each
        /// gait also gets a trial that only executes the gait (Θ = ∞).
        thetas: Vec<f64> = (0..=10).map(|i| f64::from(i) * 0.01).collect();
        /// Actions per trial (the thesis: 40 steps or gait executions).
        max_steps: u64 = 40, count(1, 100_000);
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("no search `{}` in [searches]", p.search),
        );
        c.count("thetas", p.thetas.len() as u64, 1, 1000);
        for (i, t) in p.thetas.iter().enumerate() {
            c.real(&format!("thetas[{i}]"), *t, 0.0, 100.0);
        }
        c.count("gaits", p.gaits.len() as u64, 0, 100);
    }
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
        let max = c.params.max_steps as usize;
        let per_trial = tables::trials_table(c, &trials);
        let drift = tables::drift_table(c, &trials);
        let summary = tables::summary_table(c, &trials);
        if !c.missing.is_empty() {
            out.notes.push(notes::missing(&c.missing));
        }
        if c.gaits.is_empty() {
            out.notes.push(notes::NO_GAITS.into());
        } else {
            out.notes.extend(notes::findings(c, &trials, max));
        }
        let n_theta = c.params.thetas.len();
        for (g, gait) in c.gaits.iter().enumerate() {
            let first = g * c.per_gait();
            out.figures.push(figures::figure_6_15(
                gait,
                &c.params.thetas,
                &trials[first..first + n_theta],
                max,
            ));
        }
        out.tables.push(summary);
        out.tables.push(per_trial);
        out.tables.push(drift);
    }
}

/// A tolerance as the tables write it (`gait-only`: the gait alone).
fn theta_label(t: f64) -> String {
    if t.is_finite() {
        format!("{t}")
    } else {
        "gait-only".to_owned()
    }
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
    use skills::gaits;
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
