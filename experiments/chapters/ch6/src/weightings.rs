//! Figures 6.3-6.5: does the survival-time weighting matter?
//!
//! From one start position the same search walks with different weights of
//! its evaluation: the survival-time weights, 0/1 weightings (all ones, and
//! each inner dimension switched off in turn), random normal weightings of
//! the inner state space, and random weightings over angles *and* rates.

use rand::Rng;
use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Model, Terrain, Walker};
use skills::gaits::INNER_NAMES as INNER;
use skills::search::{SearchParams, Searcher, walk};
use skills::walks::{WalkRecord, record};
use stage::thesis;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `weightings` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub weightings: WeightingsParams,
}

model::params! {
    pub struct WeightingsParams {
        /// The search whose evaluation is reweighted (a name in `[searches]`;
        /// empty: the one that walked best in step-search).
        search: String = String::new();
        /// Steps per walk (the thesis: the first 200).
        steps: u64 = 200, count(1, 100_000);
        /// Random normal weightings of the inner state space (the thesis: 50).
        random_inner: u64 = 50, count(0, 100_000);
        /// Random weightings over the angles and their rates.
        random_dynamic: u64 = 10, count(0, 100_000);
        /// The start cell; none: the search's most regular 200-step walker.
        start_cell: Option<u64> = None;
        /// A walk is comparable to the survival weighting's when it walks as
        /// many steps and its forward displacement is within this fraction.
        comparable_within: f64 = 0.5, real(0.0, 100.0);
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            p.search.is_empty() || searches.contains_key(&p.search),
            &format!("no search `{}` in [searches]", p.search),
        );
    }
}

/// How a weighting was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    Survival,
    ZeroOne,
    RandomInner,
    RandomDynamic,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Survival => "survival",
            Kind::ZeroOne => "zero-one",
            Kind::RandomInner => "random-inner",
            Kind::RandomDynamic => "random-dynamic",
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: WeightingsParams,
    search_name: String,
    search: SearchParams,
    model: model::ModelParams,
    survival: [f64; 7],
    cell: u64,
    posture: [f64; 5],
    /// The fixed weightings: survival, all ones, each dimension off.
    fixed: Vec<(Kind, String, [f64; 7])>,
}

/// One walk with one weighting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub kind: Kind,
    pub label: String,
    pub weights: [f64; 7],
    pub rate_weights: [f64; 5],
    pub walk: WalkRecord,
}

#[derive(Debug)]
pub struct Walks;

impl TypedStage for Walks {
    type Inputs = Inputs;
    type Context = Context;
    type Output = Outcome;
    const KEY: StageKey = StageKey {
        experiment: "weightings",
        stage: "walks",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let lib = a
            .walks
            .as_ref()
            .expect("step-search runs before weightings");
        let starts = a
            .start_positions
            .as_ref()
            .expect("start-positions runs before weightings");
        let p = m.weightings.clone();
        let search_name = if p.search.is_empty() {
            lib.best_search().unwrap_or("thesis").to_owned()
        } else {
            p.search.clone()
        };
        // The most regular long walker: most steps, then lowest mean E.
        let regularity =
            |w: &WalkRecord| w.evaluations.iter().sum::<f64>() / w.evaluations.len().max(1) as f64;
        let cell = p.start_cell.unwrap_or_else(|| {
            lib.of(&search_name)
                .max_by(|a, b| {
                    a.steps
                        .cmp(&b.steps)
                        .then(regularity(b).total_cmp(&regularity(a)))
                })
                .map_or(0, |w| w.cell)
        });
        let posture = starts
            .cells
            .iter()
            .find(|c| c.cell == cell)
            .and_then(|c| c.posture)
            .unwrap_or([0.0; 5]);
        let survival = a
            .weights
            .as_ref()
            .expect("survival-time runs before weightings")
            .inner7();
        let mut fixed = vec![
            (Kind::Survival, "survival".to_owned(), survival),
            (Kind::ZeroOne, "ones".into(), [1.0; 7]),
        ];
        for (i, name) in INNER.iter().enumerate() {
            let mut w = [1.0; 7];
            w[i] = 0.0;
            fixed.push((Kind::ZeroOne, format!("no {name}"), w));
        }
        Context {
            search: m.searches[&search_name].clone(),
            search_name,
            params: p,
            model: m.model,
            survival,
            cell,
            posture,
            fixed,
        }
    }
    fn units(c: &Context) -> u64 {
        c.fixed.len() as u64 + c.params.random_inner + c.params.random_dynamic
    }
    fn run_unit(c: &Context, unit: u64, rng: &mut UnitRng) -> Outcome {
        let n_fixed = c.fixed.len() as u64;
        let normal = |rng: &mut UnitRng| -> f64 {
            // Box-Muller; weights are magnitudes.
            let (u1, u2): (f64, f64) = (rng.random_range(f64::EPSILON..1.0), rng.random());
            ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()).abs()
        };
        let (kind, label, weights, rate_weights) = if unit < n_fixed {
            let (k, l, w) = c.fixed[unit as usize].clone();
            (k, l, w, [0.0; 5])
        } else if unit < n_fixed + c.params.random_inner {
            let w: [f64; 7] = std::array::from_fn(|_| normal(rng));
            (
                Kind::RandomInner,
                format!("random {}", unit - n_fixed + 1),
                w,
                [0.0; 5],
            )
        } else {
            let mut w: [f64; 7] = std::array::from_fn(|_| normal(rng));
            w[5] = 0.0;
            w[6] = 0.0;
            let r: [f64; 5] = std::array::from_fn(|_| normal(rng));
            (
                Kind::RandomDynamic,
                format!("dynamic {}", unit - n_fixed - c.params.random_inner + 1),
                w,
                r,
            )
        };
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let start = Walker::at_origin(BipedState::at_rest(c.posture));
        let mut searcher = Searcher::new(&model, &terrain, &c.search, weights, &start);
        searcher.eval.rate_weights = rate_weights;
        let w = walk(&searcher, start, c.params.steps);
        Outcome {
            kind,
            label,
            weights,
            rate_weights,
            walk: record(&model, start, 0, c.cell, &w),
        }
    }
    fn gather(c: &Context, outcomes: Vec<Outcome>, _: &mut Artifacts, out: &mut StageOutput) {
        let full = c.params.steps;
        let reference = outcomes
            .iter()
            .find(|o| o.kind == Kind::Survival)
            .map(|o| &o.walk);
        let fwd = |w: &WalkRecord| w.forward(w.steps as usize);
        let comparable = |w: &WalkRecord| {
            reference.is_some_and(|r| {
                w.steps >= r.steps
                    && (fwd(w) - fwd(r)).abs()
                        <= c.params.comparable_within * fwd(r).abs().max(1e-3)
            })
        };
        let mut cols = vec!["weighting", "kind"];
        cols.extend(INNER);
        cols.extend([
            "theta_rate",
            "psi_rate",
            "phi_rate",
            "eta_rate",
            "zeta_rate",
        ]);
        cols.extend([
            "steps",
            "failure",
            "forward_mm",
            "net_per_step_mm",
            "comparable",
        ]);
        let mut t = Table::new("weightings", &cols);
        for o in &outcomes {
            let mut row = vec![o.label.as_str().into(), o.kind.name().into()];
            row.extend(o.weights.iter().map(|&w| w.into()));
            row.extend(o.rate_weights.iter().map(|&w| w.into()));
            let l = o.walk.step_lengths();
            row.extend([
                o.walk.steps.into(),
                o.walk.failure.map_or("none".into(), |f| f.name()).into(),
                (1000.0 * fwd(&o.walk)).into(),
                (1000.0 * l.iter().sum::<f64>() / l.len().max(1) as f64).into(),
                i64::from(comparable(&o.walk)).into(),
            ]);
            t.push(row);
        }
        out.tables.push(t);
        let of = |k: Kind| outcomes.iter().filter(move |o| o.kind == k);
        let inner_failed = of(Kind::RandomInner)
            .filter(|o| o.walk.steps < full)
            .count();
        let inner_comparable = of(Kind::RandomInner)
            .filter(|o| comparable(&o.walk))
            .count();
        let dynamic_ok = of(Kind::RandomDynamic)
            .filter(|o| o.walk.steps >= full)
            .count();
        out.metrics.push(thesis::metric(
            "weightings",
            "random_inner_failed_of_50",
            inner_failed as f64,
        ));
        out.metrics.push(thesis::metric(
            "weightings",
            "random_inner_comparable_of_50",
            inner_comparable as f64,
        ));
        out.metrics.push(thesis::metric(
            "weightings",
            "random_dynamic_succeeded",
            dynamic_ok as f64,
        ));
        let ref_steps = reference.map_or(0, |r| r.steps);
        out.notes.push(format!(
            "Search `{}` from cell {} (its most regular long walker). With the survival-time weights it \
             walked {ref_steps} of {full} steps. Of {} random inner weightings {inner_failed} failed within \
             {full} steps and {inner_comparable} behaved comparably (as many steps, forward displacement \
             within {:.0}%); {dynamic_ok} of {} weightings over angles and rates walked all {full} steps.",
            c.search_name,
            c.cell,
            c.params.random_inner,
            100.0 * c.params.comparable_within,
            c.params.random_dynamic,
        ));
        for (kind, fig) in [
            (Kind::ZeroOne, "6.3"),
            (Kind::RandomInner, "6.4"),
            (Kind::RandomDynamic, "6.5"),
        ] {
            let rows: Vec<&Outcome> = outcomes
                .iter()
                .filter(|o| o.kind == kind || (o.kind == Kind::Survival && kind == Kind::ZeroOne))
                .take(12)
                .collect();
            out.figures.push(Figure {
                name: format!("weightings-{}", kind.name()),
                title: format!(
                    "Figure {fig}: footsteps, {} weightings (first 40 steps)",
                    kind.name()
                ),
                x_label: "forward position of the support foot (mm)".into(),
                y_label: "weighting".into(),
                series: rows
                    .iter()
                    .enumerate()
                    .map(|(row, o)| Series {
                        label: format!("{} ({} steps)", o.label, o.walk.steps),
                        style: SeriesStyle::Points,
                        points: o
                            .walk
                            .footsteps
                            .iter()
                            .take(40)
                            .map(|f| (1000.0 * f.0, row as f64))
                            .collect(),
                    })
                    .collect(),
            });
        }
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "weightings",
    section: "6.2.4, figures 6.3-6.5",
    requires: &["step-search"],
    stages: &[erase::<Walks>()],
    method: "From one start position (the walking search's most regular 200-step walker) the search \
             walks 200 steps with each weighting of its evaluation: the run's survival-time weights, \
             all ones and each inner dimension switched off in turn (0/1 weightings), 50 random \
             weightings with |N(0,1)| weights on the inner state space, and 10 with |N(0,1)| weights \
             on the five angles and their rates. The study uses the search that walks (the thesis's \
             own search walks from no start position on this model, which would make the study \
             vacuous); \"comparable\" — the thesis does not define it — is read as walking as many \
             steps as the survival weighting with a forward displacement within 50% of its. \
             Why far more random weightings succeed than in the thesis: the beam search and its \
             continuation check make the walk robust to the evaluation's weights as long as the \
             foot-placement terms (φ, ζ) keep some weight; the thesis's greedy search depended on \
             them much more. Weightings that include the rates fail here as in the thesis.",
};
