//! 5.4 and 5.5.3: the survival-time heuristic.
//!
//! A test applies a random command sequence of fixed length k to a random
//! start state; its survival time is the number of slices until failure.
//! Each base parameter of the start state is then perturbed by a random
//! fraction of its typical range and the test rerun with the same commands;
//! the average change of survival time is the parameter's weight.
//!
//! Two stages: `ranges` measures how much each parameter changes during a
//! random test (the thesis: "if during an average random test a parameter
//! changes its value from 0 to 10, Δ is a random value from this
//! interval"), and `tests` runs the 10 test series.
//!
//! This file holds the parameters ([`SurvivalTimeParams`]), what the
//! experiment reads ([`Inputs`]), a test ([`survive`]), the two stages with
//! their units and what their gathers measure, and [`EXPERIMENT`];
//! `tables`, `figures` and `notes` write what the gathers report, and
//! import only this file.

mod figures;
mod notes;
mod tables;

use rand::Rng;
use serde::{Deserialize, Serialize};
use skills::weights::{Ranges, Weights};

use model::base::rng::UnitRng;
use model::space::{self, BASE, DIMS, Scene};
use model::{Command, Failure, Model};
use stage::thesis;
use stage::{Artifacts, Experiment, Metric, StageKey, StageOutput, TypedStage, erase};

/// What `survival-time` reads of the manifest (the catalogue builds it); its
/// default is the thesis's manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub random_states: model::space::RandomStateParams,
    pub environment: model::space::EnvironmentParams,
    pub survival_time: SurvivalTimeParams,
}

/// When a random command sequence exchanges the support leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExchangeRule {
    /// When the descending free foot reaches the exchange window over solid
    /// ground, it lands: the support exchange happens.
    OnContact,
    /// Never: the test only ever stands on one leg.
    Never,
}

model::params! {
    pub struct SurvivalTimeParams {
        /// Test series (the thesis: 10).
        series: u64 = 10, count(1, 10_000);
        /// Tests per series.
        tests_per_series: u64 = 40, count(1, 1_000_000);
        /// Length k of every random command sequence, slices.
        command_length: u64 = 60, count(1, 100_000);
        /// Random tests measuring each parameter's typical range.
        range_tests: u64 = 400, count(1, 10_000_000);
        /// Δ is drawn from ±(this × the parameter's range).
        perturbation_scale: f64 = 1.0, real(0.0, 100.0);
        /// Thresholds θ of figures 5.2-5.5, slices.
        thresholds: Vec<f64> = vec![0.0, 0.5, 1.0, 1.5];
        exchange: ExchangeRule = ExchangeRule::OnContact;
    }
    check(p, c) {
        c.custom(
            "tests-per-series",
            p.series.saturating_mul(p.tests_per_series) <= 10_000_000,
            "series × tests-per-series must be at most 10,000,000",
        );
        c.custom(
            "thresholds",
            !p.thresholds.is_empty() && p.thresholds.len() <= 64,
            "1 to 64 thresholds",
        );
        for (i, t) in p.thresholds.iter().enumerate() {
            c.real(&format!("thresholds[{i}]"), *t, 0.0, 1e6);
        }
    }
}

/// What one test run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Survival {
    /// Slices survived (k when the whole sequence ran).
    pub slices: u64,
    pub failure: Option<Failure>,
    pub exchanges: u64,
}

/// Runs `commands` from `scene`; `track` sees every state reached (the
/// start state included).
pub fn survive(
    model: &Model,
    scene: &Scene,
    commands: &[Command],
    rule: ExchangeRule,
    mut track: impl FnMut(&Scene),
) -> Survival {
    let terrain = &scene.terrain;
    let mut s = scene.clone();
    track(&s);
    if let Some(f) = s.walker.posture_failure(model, terrain) {
        return Survival {
            slices: 0,
            failure: Some(f),
            exchanges: 0,
        };
    }
    let mut exchanges = 0;
    for (i, &u) in commands.iter().enumerate() {
        let before = s.walker.clearance(model, terrain);
        match s.walker.advance(model, terrain, u) {
            Ok(w) => s.walker = w,
            Err(f) => {
                return Survival {
                    slices: i as u64,
                    failure: Some(f),
                    exchanges,
                };
            }
        }
        if rule == ExchangeRule::OnContact
            && s.walker.clearance(model, terrain) < before
            && s.walker.can_exchange(model, terrain).is_ok()
        {
            s.walker = s.walker.exchange(model);
            exchanges += 1;
            if let Some(f) = s.walker.posture_failure(model, terrain) {
                return Survival {
                    slices: i as u64 + 1,
                    failure: Some(f),
                    exchanges,
                };
            }
        }
        track(&s);
    }
    Survival {
        slices: commands.len() as u64,
        failure: None,
        exchanges,
    }
}

/// A random command sequence over the 27 commands.
pub fn random_commands(rng: &mut impl Rng, model: &Model, k: u64) -> Vec<Command> {
    let all = model.commands();
    (0..k)
        .map(|_| all[rng.random_range(0..all.len())])
        .collect()
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: SurvivalTimeParams,
    model: model::ModelParams,
    states: space::RandomStateParams,
    env: space::EnvironmentParams,
    ranges: Option<Ranges>,
}

fn context(m: &Inputs, a: &Artifacts) -> Context {
    Context {
        params: m.survival_time.clone(),
        model: m.model,
        states: m.random_states.clone(),
        env: m.environment.clone(),
        ranges: a.ranges.clone(),
    }
}

/// Stage 1: typical ranges.
#[derive(Debug)]
pub struct RangesStage;

/// One random test: (min, max) per dimension, start-state vector.
type RangeOutput = (Vec<(f64, f64)>, Vec<f64>);

impl TypedStage for RangesStage {
    type Inputs = Inputs;
    type Context = Context;
    type Output = RangeOutput;
    const KEY: StageKey = StageKey {
        experiment: "survival-time",
        stage: "ranges",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        context(m, a)
    }
    fn units(c: &Context) -> u64 {
        c.params.range_tests
    }
    fn run_unit(c: &Context, _: u64, rng: &mut UnitRng) -> RangeOutput {
        let model = Model::new(c.model);
        let scene = space::random_scene(rng, &model, &c.states, &c.env);
        let commands = random_commands(rng, &model, c.params.command_length);
        let start = scene.vector(&model).to_vec();
        let mut mm = vec![(f64::INFINITY, f64::NEG_INFINITY); DIMS];
        survive(&model, &scene, &commands, c.params.exchange, |s| {
            for (m, v) in mm.iter_mut().zip(s.vector(&model)) {
                *m = (m.0.min(v), m.1.max(v));
            }
        });
        (mm, start)
    }
    fn gather(
        _: &Context,
        outputs: Vec<RangeOutput>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let n = outputs.len() as f64;
        let within: Vec<f64> = (0..DIMS)
            .map(|d| outputs.iter().map(|(mm, _)| mm[d].1 - mm[d].0).sum::<f64>() / n)
            .collect();
        let across: Vec<f64> = (0..DIMS)
            .map(|d| {
                let (lo, hi) = outputs
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, s)| {
                        (lo.min(s[d]), hi.max(s[d]))
                    });
                hi - lo
            })
            .collect();
        let ranges = Ranges {
            within_test: within,
            across_starts: across,
        };
        out.tables.push(tables::ranges(&ranges));
        artifacts.ranges = Some(ranges);
    }
}

/// Stage 2: the test series. Unit `i` is test `i % tests_per_series` of
/// series `i / tests_per_series`.
#[derive(Debug)]
pub struct TestsStage;

/// Baseline survival and |change| per perturbed parameter: the base
/// parameters in [`BASE`] order, then foot and hip height.
type TestOutput = (u64, Vec<u32>);

/// The dimensions a test perturbs, in output order.
const PERTURBED: [usize; 24] = {
    let mut p = [0; 24];
    let mut i = 0;
    while i < 22 {
        p[i] = BASE[i];
        i += 1;
    }
    p[22] = space::FOOT_HEIGHT;
    p[23] = space::HIP_HEIGHT;
    p
};

impl TypedStage for TestsStage {
    type Inputs = Inputs;
    type Context = Context;
    type Output = TestOutput;
    const KEY: StageKey = StageKey {
        experiment: "survival-time",
        stage: "tests",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        assert!(
            a.ranges.is_some(),
            "survival-time/ranges runs before survival-time/tests"
        );
        context(m, a)
    }
    fn units(c: &Context) -> u64 {
        c.params.series * c.params.tests_per_series
    }
    fn run_unit(c: &Context, _: u64, rng: &mut UnitRng) -> TestOutput {
        let model = Model::new(c.model);
        let ranges = c.ranges.as_ref().expect("checked in prepare");
        let scene = space::random_scene(rng, &model, &c.states, &c.env);
        let commands = random_commands(rng, &model, c.params.command_length);
        let g = survive(&model, &scene, &commands, c.params.exchange, |_| ()).slices;
        let start = scene.vector(&model);
        let changes = PERTURBED
            .iter()
            .map(|&d| {
                let r = c.params.perturbation_scale * ranges.perturbation(d);
                let delta = if r > 0.0 {
                    rng.random_range(-r..=r)
                } else {
                    0.0
                };
                let mut s = scene.clone();
                if d == space::FOOT_HEIGHT || d == space::HIP_HEIGHT {
                    s.set_derived(&model, d, start[d] + delta);
                } else {
                    s.set(d, start[d] + delta);
                }
                let f = survive(&model, &s, &commands, c.params.exchange, |_| ()).slices;
                f.abs_diff(g) as u32
            })
            .collect();
        (g, changes)
    }
    fn gather(
        c: &Context,
        outputs: Vec<TestOutput>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let p = &c.params;
        let per = p.tests_per_series as usize;
        let counts = threshold_counts(&p.thresholds, &outputs, per);
        let curves: Vec<Curve> = p
            .thresholds
            .iter()
            .enumerate()
            .map(|(t, &th)| Curve::of(&counts, t, th, per))
            .collect();
        for (t, curve) in curves.iter().enumerate() {
            out.figures.push(figures::threshold(t, curve));
            out.metrics.extend(metric(curve));
        }
        out.tables.push(tables::curves(&curves));

        // Weights over every test of every series.
        let n = outputs.len() as f64;
        let by_dim = weights_by_dim(&outputs, n);
        let top = p
            .thresholds
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let inner: Vec<usize> = BASE.iter().copied().filter(|&d| by_dim[d] > top).collect();
        out.tables.push(tables::weights(&p.thresholds, &by_dim));

        let mean_survival = outputs.iter().map(|(g, _)| *g as f64).sum::<f64>() / n;
        out.notes
            .push(notes::tests(p.command_length, mean_survival, top, &inner));
        artifacts.weights = Some(Weights { by_dim, inner });
    }
}

/// `counts[series][threshold][n-1]`: the parameters whose mean over the
/// first n tests of the series exceeds the threshold.
fn threshold_counts(
    thresholds: &[f64],
    outputs: &[TestOutput],
    per: usize,
) -> Vec<Vec<Vec<usize>>> {
    let series: Vec<&[TestOutput]> = outputs.chunks(per).collect();
    series
        .iter()
        .map(|tests| {
            // The figures count base parameters only, as the thesis's do.
            let mut sums = vec![0.0; BASE.len()];
            let mut by_t = vec![Vec::with_capacity(per); thresholds.len()];
            for (n, (_, ch)) in tests.iter().enumerate() {
                for (s, &x) in sums.iter_mut().zip(ch) {
                    *s += f64::from(x);
                }
                for (t, th) in thresholds.iter().enumerate() {
                    by_t[t].push(sums.iter().filter(|&&s| s / (n + 1) as f64 > *th).count());
                }
            }
            by_t
        })
        .collect()
}

/// One threshold's curve over the test series (a figure of 5.2-5.5).
#[derive(Debug, Clone)]
struct Curve {
    threshold: f64,
    /// Per number of tests n = 1..: the min, average and max count over
    /// the series.
    points: Vec<(usize, f64, usize)>,
    /// The average count after every test of a series.
    last: f64,
}

impl Curve {
    /// Threshold `t`, `th`, over `per` tests.
    fn of(counts: &[Vec<Vec<usize>>], t: usize, th: f64, per: usize) -> Curve {
        let points = (0..per)
            .map(|n| {
                let v: Vec<usize> = counts.iter().map(|c| c[t][n]).collect();
                let (lo, hi) = (*v.iter().min().unwrap_or(&0), *v.iter().max().unwrap_or(&0));
                let avg = v.iter().sum::<usize>() as f64 / v.len() as f64;
                (lo, avg, hi)
            })
            .collect();
        let last: f64 =
            counts.iter().map(|c| c[t][per - 1] as f64).sum::<f64>() / counts.len() as f64;
        Curve {
            threshold: th,
            points,
            last,
        }
    }
}

/// The thesis's metric of a curve, for the thesis's thresholds.
fn metric(curve: &Curve) -> Option<Metric> {
    let key = match curve.threshold {
        0.0 => Some("params_at_0"),
        0.5 => Some("params_at_0.5"),
        1.0 => Some("params_at_1"),
        1.5 => Some("params_at_1.5"),
        _ => None,
    };
    key.map(|key| thesis::metric("survival-time", key, curve.last))
}

/// Each perturbed dimension's weight: its mean |change of survival time|
/// over the `n` tests; NaN for the dimensions no test perturbs.
fn weights_by_dim(outputs: &[TestOutput], n: f64) -> Vec<f64> {
    let mut by_dim = vec![f64::NAN; DIMS];
    for (b, &d) in PERTURBED.iter().enumerate() {
        by_dim[d] = outputs.iter().map(|(_, ch)| f64::from(ch[b])).sum::<f64>() / n;
    }
    by_dim
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "survival-time",
    section: "5.4, 5.5.3",
    requires: &[],
    stages: &[erase::<RangesStage>(), erase::<TestsStage>()],
    method: "Each test draws a random start state (as in operator-subspaces, in an environment with \
             one wall, ditch, step and slope ahead) and a random sequence of k = 60 of the 27 \
             commands; the free foot lands (support exchange) when it descends into the 5 mm \
             exchange window over solid ground. Survival time is the number of slices before \
             failure. Each of the 22 base parameters is perturbed by Δ drawn uniformly from ±its \
             typical range — its mean change within a random test, or for the obstacles' heights and \
             widths, which no test changes, their spread across start states (the thesis does not \
             say how it perturbed constant parameters) — and the test rerun with the same commands. A \
             parameter's weight is the mean |change of survival time| over the tests so far; the \
             figures count the parameters above each threshold after n tests, min/avg/max over the \
             test series. Foot and hip height are derived from the angles, and they are perturbed \
             through them, as 5.2.2 describes: foot height through the free leg's roll φ and hip \
             height through the support leg's pitch η, each set so that the derived height moves \
             by Δ (clamped to what the leg can reach). \
             Why more parameters pass the higher thresholds than in the thesis: here the rates \
             matter too (ψ' and η' above 1.5). Random commands change ψ' by up to 8 rad/s in one \
             slice, so a rate's typical range, and with it its perturbation, is large; the thesis's \
             \"velocities were not high enough to bring the robot into immediate danger\" (5.4) is \
             not reproduced by any reading of the model tried (see model-sweep's ablation).",
};

#[cfg(test)]
mod tests {
    use super::*;
    use model::space::index;

    fn run_small() -> (Weights, StageOutput) {
        let mut m = Inputs::default();
        m.survival_time.series = 2;
        m.survival_time.tests_per_series = 30;
        m.survival_time.range_tests = 100;
        let mut arts = Artifacts::default();
        let mut out = StageOutput::default();
        let c = RangesStage::prepare(&m, &arts);
        let o = (0..RangesStage::units(&c))
            .map(|u| RangesStage::run_unit(&c, u, &mut model::base::rng::unit_rng(1, "st", "r", u)))
            .collect();
        RangesStage::gather(&c, o, &mut arts, &mut out);
        let c = TestsStage::prepare(&m, &arts);
        let o = (0..TestsStage::units(&c))
            .map(|u| TestsStage::run_unit(&c, u, &mut model::base::rng::unit_rng(1, "st", "t", u)))
            .collect();
        TestsStage::gather(&c, o, &mut arts, &mut out);
        (arts.weights.unwrap(), out)
    }

    #[test]
    fn parameters_the_simulator_never_reads_get_weight_zero() {
        let (w, _) = run_small();
        for name in ["wall_w", "ditch_h", "slope_w"] {
            assert_eq!(w.by_dim[index(name).unwrap()], 0.0, "{name}");
        }
        // The angles matter.
        assert!(w.by_dim[index("theta").unwrap()] > 0.0);
    }

    #[test]
    fn all_four_thesis_metrics_are_reported() {
        let (_, out) = run_small();
        let keys: Vec<&str> = out.metrics.iter().map(|m| m.metric).collect();
        assert_eq!(
            keys,
            [
                "params_at_0",
                "params_at_0.5",
                "params_at_1",
                "params_at_1.5"
            ]
        );
        assert_eq!(out.figures.len(), 4);
    }
}
