//! 6.3.1: turning steps into gaits by linearising them.
//!
//! Units are the named gaits and the candidate pool of gait discovery. Each
//! is repeated as recorded until it fails, then linearised
//! ([`gaits::linearise`]: per motor, the best of the 3^n changes of its
//! torques by +Δ, 0 or -Δ, hill-climbing over the motors) and repeated
//! again. The library's gaits carry their linearised commands on to
//! chapter 7.

//!
//! Its files: this one holds the parameters ([`LineariseParams`]), what the
//! experiment reads of the manifest ([`Inputs`]), the stage [`Linearise`]
//! and [`EXPERIMENT`]; `tables`, `figures` and `notes` are what its gather
//! writes; [`return_map`] is the `return-map` stage, with its own writers.

mod figures;
mod notes;
pub mod return_map;
mod tables;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Command, Model, ModelParams, Terrain};
use skills::gaits::{
    self, Gait, GaitFailure, GaitLibrary, LIBRARY_FILE, Linearised, inner, repeat, result_state,
};
use stage::thesis;
use stage::{Artifacts, Document, Experiment, StageKey, StageOutput, TypedStage, erase};

/// What `linearise` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub linearise: LineariseParams,
}

model::params! {
    pub struct LineariseParams {
        /// Δ, the change of one motor's torque in one slice, N m (the thesis:
        /// "some small amount"; a fifth of the commands' step of u1 and u3).
        delta_nm: f64 = 0.01, real(0.0, 1.0);
        /// Hill-climbing rounds over the three motors at most.
        max_rounds: u64 = 50, count(1, 10_000);
        /// Executions in a row counted at most.
        max_repeats: u64 = 200, count(1, 100_000);
        /// Step ends drawn in the strip of figure 6.13 (and the last ones in 6.14).
        strip_steps: u64 = 16, count(0, 200);
        /// The return map's readings (gaitfarm's analysis).
        return_map: return_map::ReturnMapParams = return_map::ReturnMapParams::default(), section;
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: LineariseParams,
    model: ModelParams,
    /// The named gaits, then the candidates.
    gaits: Vec<Gait>,
    named: usize,
}

/// One gait before and after linearisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub linearised: Linearised,
    pub recorded_repeats: u64,
    pub recorded_failure: Option<GaitFailure>,
    pub repeats: u64,
    pub failure: Option<GaitFailure>,
    /// Result minus start in the inner state space after linearisation.
    pub residual: [f64; 7],
    /// How much the distance from the start grows per execution of the
    /// linearised gait (geometric mean; NaN with fewer than two executions).
    pub growth: f64,
    /// The distance from the start after the last execution before failure.
    pub last_distance: f64,
}

/// The geometric mean of `d[k+1] / d[k]`: how fast a gait's deviation from
/// its start grows from one execution to the next.
pub fn growth_per_repeat(d: &[f64]) -> f64 {
    let ratios: Vec<f64> = d
        .windows(2)
        .filter(|w| w[0] > 0.0 && w[1] > 0.0)
        .map(|w| (w[1] / w[0]).ln())
        .collect();
    if ratios.is_empty() {
        return f64::NAN;
    }
    (ratios.iter().sum::<f64>() / ratios.len() as f64).exp()
}

#[derive(Debug)]
pub struct Linearise;

fn failure_name(f: Option<GaitFailure>) -> String {
    f.map_or("none".into(), GaitFailure::name)
}

impl TypedStage for Linearise {
    type Inputs = Inputs;
    type Context = Context;
    type Output = Outcome;
    const KEY: StageKey = StageKey {
        experiment: "linearise",
        stage: "gaits",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let lib = a.gaits.as_ref().expect("gait-discovery runs first");
        let pool = a.gait_candidates.as_deref().unwrap_or_default();
        Context {
            params: m.linearise.clone(),
            model: m.model,
            gaits: lib.gaits.iter().chain(pool).cloned().collect(),
            named: lib.gaits.len(),
        }
    }
    fn units(c: &Context) -> u64 {
        c.gaits.len() as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> Outcome {
        let g = &c.gaits[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let p = &c.params;
        let raw = repeat(&model, &terrain, g.walker(), &g.commands(), p.max_repeats);
        let l = gaits::linearise(
            &model,
            &terrain,
            &g.walker(),
            &g.recorded,
            p.delta_nm,
            p.max_rounds,
        );
        let commands: Vec<Command> = l.commands.iter().map(|&u| Command { u }).collect();
        let lin = repeat(&model, &terrain, g.walker(), &commands, p.max_repeats);
        let (s, r) = (
            inner(&model, &terrain, &g.walker()),
            inner(
                &model,
                &terrain,
                &result_state(&model, &g.walker(), &commands),
            ),
        );
        let mut residual = [0.0; 7];
        for i in 0..7 {
            residual[i] = r[i] - s[i];
        }
        let d: Vec<f64> = lin
            .ends
            .iter()
            .map(|e| gaits::distance(&s, &inner(&model, &terrain, e)))
            .collect();
        Outcome {
            growth: growth_per_repeat(&d),
            last_distance: d.last().copied().unwrap_or(f64::NAN),
            linearised: l,
            recorded_repeats: raw.repeats,
            recorded_failure: raw.failure,
            repeats: lin.repeats,
            failure: lin.failure,
            residual,
        }
    }
    fn gather(
        c: &Context,
        outcomes: Vec<Outcome>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let table = tables::gaits_table(&c.gaits, c.named, &outcomes);
        let (distinct, distinct_named) = distinct(&c.gaits, c.named, &outcomes);
        let failures = failure_counts(&distinct);
        let failure_table = tables::failures_table(&failures);
        if distinct.is_empty() {
            out.notes.push(notes::NO_GAITS.into());
        } else {
            let raw = mean(&distinct, &|o| o.recorded_repeats as f64);
            let lin = mean(&distinct, &|o| o.repeats as f64);
            out.metrics
                .push(thesis::metric("linearise", "raw_gait_repeats", raw));
            out.metrics
                .push(thesis::metric("linearise", "repeats_before_failure", lin));
            out.notes.push(notes::repeats(
                &distinct,
                distinct_named,
                raw,
                lin,
                c.params.max_repeats,
            ));
            out.notes.push(notes::residuals(&distinct));
            out.notes.extend(notes::growth(&distinct));
            out.notes
                .extend(notes::commonest_failure(&failures, distinct.len()));
        }
        out.tables.push(table);
        out.tables.push(failure_table);
        let named = linearised(c, &outcomes);
        let model = Model::new(c.model);
        out.figures.extend(figures::strips(
            &model,
            &named,
            c.params.strip_steps,
            c.params.max_repeats,
        ));
        let lib = GaitLibrary::new(c.model.dt_s, named);
        out.documents.push(Document {
            name: LIBRARY_FILE.into(),
            text: lib.to_toml(),
        });
        artifacts.gaits = Some(lib);
    }
}

/// The mean of `f` over the `outcomes` (0 over none).
fn mean(outcomes: &[Outcome], f: &dyn Fn(&Outcome) -> f64) -> f64 {
    outcomes.iter().map(f).sum::<f64>() / outcomes.len().max(1) as f64
}

/// The outcomes of the distinct steps among the `gaits` (two named gaits
/// can be the same step of the same walk), and how many of them are among
/// the first `named`.
fn distinct(gaits: &[Gait], named: usize, all: &[Outcome]) -> (Vec<Outcome>, usize) {
    let mut seen = Vec::new();
    let outcomes: Vec<Outcome> = gaits
        .iter()
        .zip(all)
        .filter(|(g, _)| {
            let key = (g.search.as_str(), g.cell, g.step);
            let new = !seen.contains(&key);
            seen.push(key);
            new
        })
        .map(|(_, o)| o.clone())
        .collect();
    let distinct_named = seen[..named.min(seen.len())]
        .iter()
        .enumerate()
        .filter(|(i, k)| !seen[..*i].contains(k))
        .count();
    (outcomes, distinct_named)
}

/// Per way of failing, the outcomes that failed so as recorded and as
/// linearised.
fn failure_counts(outcomes: &[Outcome]) -> BTreeMap<String, (u64, u64)> {
    let mut failures: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    for o in outcomes {
        failures
            .entry(failure_name(o.recorded_failure))
            .or_default()
            .0 += 1;
        failures.entry(failure_name(o.failure)).or_default().1 += 1;
    }
    failures
}

/// The library's gaits, linearised.
fn linearised(c: &Context, outcomes: &[Outcome]) -> Vec<Gait> {
    let mut named: Vec<Gait> = c.gaits[..c.named].to_vec();
    for (g, o) in named.iter_mut().zip(outcomes) {
        g.commands = o.linearised.commands.clone();
        g.linearised = true;
        g.recorded_repeats = o.recorded_repeats;
        g.repeats = o.repeats;
    }
    named
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "linearise",
    section: "6.3.1",
    requires: &["gait-discovery"],
    stages: &[erase::<Linearise>(), erase::<return_map::ReturnMapStage>()],
    method: "Each named gait and each candidate of the pool is executed again and again from its \
             start as recorded (exchange, then its commands) until it fails, up to `max-repeats` \
             times. Then 6.3.1's search: for each motor in turn all 3^n changes of its torque by \
             +Δ, 0 or -Δ in each of the n slices are applied to the start, and the sequence whose \
             result state is closest to the start (Euclidean over the 7-D inner state space) is \
             kept; the three motors are repeated until none improves. The linearised gait is \
             executed again until it fails. The metrics are means over all gaits linearised; the \
             thesis reports one gait (36 and 30 executions) and says the recorded gaits fail after \
             about two. Δ is not printed in the thesis: 0.01 N m, a fifth of the step between the \
             commands of u1 and u3, is gaitfarm's choice. Steps longer than \
             `gait-discovery.max-slices` are not linearised (3^n sequences per motor). The \
             `return-map` stage (gaitfarm's analysis) linearises each named gait's one-execution \
             map (angles, rates and the support foot's height before an exchange to the same \
             before the next) by central differences, reports its eigenvalues and spectral \
             radius ρ and predicts log(0.5 rad / closure residual) / log ρ executions beside the \
             measured ones for six readings of the commands: as recorded; linearised with Δ of \
             record; with a smaller Δ; with a Δ that halves whenever the climb stalls; the exact \
             least-squares torques for the fixed start; and the fixed point of the return map, \
             start posture, rates and torques solved together by Gauss-Newton.",
};

#[cfg(test)]
mod tests {
    use super::growth_per_repeat;

    #[test]
    fn growth_is_the_geometric_mean_ratio_of_successive_distances() {
        let g = growth_per_repeat(&[0.001, 0.002, 0.008]);
        assert!((g - 8f64.sqrt()).abs() < 1e-12, "{g}");
        assert!(growth_per_repeat(&[0.1]).is_nan());
        assert!(growth_per_repeat(&[]).is_nan());
    }
}
