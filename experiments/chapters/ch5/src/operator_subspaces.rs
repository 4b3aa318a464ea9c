//! 5.3.1: operator-specific subspaces R(u_j).
//!
//! From a random reproducible state a random control vector is held for up
//! to `slices` slices; then the same test is rerun with control u_j alone
//! replaced by random values. Every parameter whose trajectory differs by
//! more than `threshold` at some common slice joins R(u_j). The union over
//! all tests is the subspace; a single test "detects" R(u_j) when it finds
//! all of it.

use rand::Rng;
use serde::{Deserialize, Serialize};
use skills::subspaces::Subspaces;

use model::base::rng::UnitRng;
use model::space::{self, BASE, NAMES, Scene};
use model::{Command, Model};
use stage::thesis;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `operator-subspaces` reads of the manifest (the catalogue builds it); its
/// default is the thesis's manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub random_states: model::space::RandomStateParams,
    pub environment: model::space::EnvironmentParams,
    pub operator_subspaces: OperatorSubspacesParams,
}

/// A system whose control parameters can be probed (5.3.1).
pub trait Probe {
    type State: Clone;
    /// Number of observed (reference) parameters, at most 64.
    fn dims(&self) -> usize;
    /// One step under control vector `u`; `None` when the system crashed.
    fn step(&self, s: &Self::State, u: &[f64]) -> Option<Self::State>;
    fn observe(&self, s: &Self::State, out: &mut [f64]);
}

/// The states a test goes through from `s0` under `u` held (at most `k`).
fn trajectory<P: Probe>(p: &P, s0: &P::State, u: &[f64], k: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(k);
    let mut s = s0.clone();
    for _ in 0..k {
        match p.step(&s, u) {
            Some(n) => s = n,
            None => break,
        }
        let mut obs = vec![0.0; p.dims()];
        p.observe(&s, &mut obs);
        out.push(obs);
    }
    out
}

/// One test: the parameters (as a bit mask) that behave differently when
/// control `j` of `u` is replaced by each of `alternatives`.
pub fn probe<P: Probe>(
    p: &P,
    s0: &P::State,
    u: &[f64],
    j: usize,
    alternatives: &[f64],
    k: usize,
    threshold: f64,
) -> u64 {
    let base = trajectory(p, s0, u, k);
    let mut mask = 0u64;
    let mut alt = u.to_vec();
    for &a in alternatives {
        alt[j] = a;
        let other = trajectory(p, s0, &alt, k);
        for (x, y) in base.iter().zip(&other) {
            for d in 0..p.dims() {
                if (x[d] - y[d]).abs() > threshold {
                    mask |= 1 << d;
                }
            }
        }
    }
    mask
}

/// The biped in its environment, observed on the 22 base parameters.
struct Biped<'a> {
    model: &'a Model,
}

impl Probe for Biped<'_> {
    type State = Scene;
    fn dims(&self) -> usize {
        BASE.len()
    }
    fn step(&self, s: &Scene, u: &[f64]) -> Option<Scene> {
        let u = Command {
            u: [u[0], u[1], u[2]],
        };
        let walker = s.walker.advance(self.model, &s.terrain, u).ok()?;
        Some(Scene {
            walker,
            terrain: s.terrain.clone(),
        })
    }
    fn observe(&self, s: &Scene, out: &mut [f64]) {
        let v = s.vector(self.model);
        for (o, &d) in out.iter_mut().zip(&BASE) {
            *o = v[d];
        }
    }
}

model::params! {
    pub struct OperatorSubspacesParams {
        /// Random start states, one test each (all three motors are probed).
        tests: u64 = 400, count(1, 10_000_000);
        /// Slices a test runs at most (the thesis's car example: 10 steps).
        slices: u64 = 10, count(1, 10_000);
        /// Random replacement values of u_j per test.
        alternatives: u64 = 3, count(1, 1000);
        /// A parameter changed when two runs differ by more than this
        /// (rad, rad/s or m).
        threshold: f64 = 1e-4, real(0.0, 1e3);
        /// Tests per series for `detect_rate_after_10_tests`.
        series_length: u64 = 10;
    }
    check(p, c) {
        c.count("series-length", p.series_length, 1, p.tests.max(1));
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: OperatorSubspacesParams,
    model: model::ModelParams,
    states: space::RandomStateParams,
    env: space::EnvironmentParams,
}

/// The single stage: one unit per test.
#[derive(Debug)]
pub struct Tests;

impl TypedStage for Tests {
    type Inputs = Inputs;
    type Context = Context;
    /// The bit mask (over [`BASE`]) found for each motor.
    type Output = [u64; 3];
    const KEY: StageKey = StageKey {
        experiment: "operator-subspaces",
        stage: "tests",
    };

    fn prepare(m: &Inputs, _: &Artifacts) -> Context {
        Context {
            params: m.operator_subspaces.clone(),
            model: m.model,
            states: m.random_states.clone(),
            env: m.environment.clone(),
        }
    }
    fn units(c: &Context) -> u64 {
        c.params.tests
    }
    fn run_unit(c: &Context, _unit: u64, rng: &mut UnitRng) -> [u64; 3] {
        let model = Model::new(c.model);
        let scene = space::random_scene(rng, &model, &c.states, &c.env);
        let t = c.model.torques;
        let range = |m: usize| (t.neutral_nm[m] - t.step_nm[m])..=(t.neutral_nm[m] + t.step_nm[m]);
        let u: Vec<f64> = (0..3).map(|m| rng.random_range(range(m))).collect();
        let probe_sys = Biped { model: &model };
        let mut out = [0; 3];
        for (j, o) in out.iter_mut().enumerate() {
            let alts: Vec<f64> = (0..c.params.alternatives)
                .map(|_| rng.random_range(range(j)))
                .collect();
            *o = probe(
                &probe_sys,
                &scene,
                &u,
                j,
                &alts,
                c.params.slices as usize,
                c.params.threshold,
            );
        }
        out
    }
    fn gather(
        c: &Context,
        outputs: Vec<[u64; 3]>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let full: [u64; 3] = std::array::from_fn(|j| outputs.iter().fold(0, |acc, o| acc | o[j]));
        let n = outputs.len() as f64;
        let per_test_hits = outputs
            .iter()
            .map(|o| (0..3).filter(|&j| o[j] == full[j]).count())
            .sum::<usize>();
        let per_test = per_test_hits as f64 / (3.0 * n);
        // Detection after a series of n tests: disjoint runs of n tests;
        // (rate, motors detected, motor-series tried).
        let after = |len: usize| -> (f64, usize, usize) {
            let groups: Vec<&[[u64; 3]]> = outputs.chunks_exact(len).collect();
            if groups.is_empty() {
                return (f64::NAN, 0, 0);
            }
            let hits: usize = groups
                .iter()
                .map(|g| {
                    (0..3)
                        .filter(|&j| g.iter().fold(0, |a, o| a | o[j]) == full[j])
                        .count()
                })
                .sum();
            (
                hits as f64 / (3.0 * groups.len() as f64),
                hits,
                3 * groups.len(),
            )
        };
        let series = c.params.series_length as usize;
        out.metrics.push(
            thesis::metric("operator-subspaces", "detect_rate_per_test", per_test)
                .with_count(per_test_hits, 3 * outputs.len()),
        );
        let (rate, hits, tried) = after(series);
        out.metrics.push(
            thesis::metric("operator-subspaces", "detect_rate_after_10_tests", rate)
                .with_count(hits, tried),
        );

        let mut table = Table::new(
            "operator-subspaces",
            &[
                "motor",
                "parameter",
                "in_subspace",
                "share_of_tests_detecting",
            ],
        );
        let mut subspaces = Subspaces::default();
        for j in 0..3 {
            for (b, &d) in BASE.iter().enumerate() {
                let inside = full[j] >> b & 1 == 1;
                if inside {
                    subspaces.motors[j].push(d);
                }
                let share = outputs.iter().filter(|o| o[j] >> b & 1 == 1).count() as f64 / n;
                table.push(vec![
                    format!("u{}", j + 1).into(),
                    NAMES[d].into(),
                    (inside as i64).into(),
                    share.into(),
                ]);
            }
        }
        out.tables.push(table);

        let mut curve = Table::new("operator-subspaces-series", &["tests", "detect_rate"]);
        let mut points = Vec::new();
        for len in 1..=(2 * series).min(outputs.len()) {
            let r = after(len).0;
            curve.push(vec![len.into(), r.into()]);
            points.push((len as f64, r));
        }
        out.tables.push(curve);
        out.figures.push(Figure {
            name: "operator-subspaces-detection".into(),
            title: "5.3.1: share of test series that find all of R(u), by series length".into(),
            x_label: "tests in the series (n)".into(),
            y_label: "share finding the whole subspace (fraction)".into(),
            series: vec![Series {
                label: "measured".into(),
                style: SeriesStyle::Line,
                points,
            }],
        });
        let names = |j: usize| {
            subspaces.motors[j]
                .iter()
                .map(|&d| NAMES[d])
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.notes.push(format!(
            "Found R(u1) = {{{}}}, R(u2) = {{{}}}, R(u3) = {{{}}} over {} tests of up to {} slices \
             (threshold {}). A single test found the whole subspace in {:.0}% of cases, a series of \
             {} tests in {:.0}%.",
            names(0),
            names(1),
            names(2),
            outputs.len(),
            c.params.slices,
            c.params.threshold,
            100.0 * per_test,
            series,
            100.0 * rate,
        ));
        artifacts.subspaces = Some(subspaces);
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "operator-subspaces",
    section: "5.3.1",
    requires: &[],
    stages: &[erase::<Tests>()],
    method: "Each test draws a random state of the biped (angles in the start-cell ranges of 6.2.2, \
             rates within ±0.5 rad/s) in an environment with one obstacle of each kind, and a random \
             control vector held for up to 10 slices without support exchange; the test ends early \
             when the biped fails. Each motor's torque is then replaced by random values from its \
             allowed range and the 22 base parameters' trajectories compared slice by slice. \
             A test detects R(u) when it finds every parameter of the union over all tests; the \
             thesis does not say how it knew the complete set, so the union stands in for it.",
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The car of 5.3.1: speed, orientation, x and y; accelerate and turn.
    struct Car;

    impl Probe for Car {
        type State = [f64; 4];
        fn dims(&self) -> usize {
            4
        }
        fn step(&self, s: &[f64; 4], u: &[f64]) -> Option<[f64; 4]> {
            let [v, a, x, y] = *s;
            let (v, a) = (v + u[0], a + u[1]);
            Some([v, a, x + v * a.cos(), y + v * a.sin()])
        }
        fn observe(&self, s: &[f64; 4], out: &mut [f64]) {
            out.copy_from_slice(s);
        }
    }

    const V: u64 = 1;
    const ALPHA: u64 = 2;
    const X: u64 = 4;
    const Y: u64 = 8;

    #[test]
    fn the_car_example_of_5_3_1() {
        let s0 = [1.0, 0.3, 0.0, 0.0];
        let u = [0.1, 0.05];
        assert_eq!(
            probe(&Car, &s0, &u, 0, &[0.3, -0.2], 10, 1e-9),
            V | X | Y,
            "R(accelerate)"
        );
        assert_eq!(
            probe(&Car, &s0, &u, 1, &[0.2, -0.1], 10, 1e-9),
            ALPHA | X | Y,
            "R(turn)"
        );
    }

    #[test]
    fn the_biped_motors_move_exactly_their_joints() {
        let m = Inputs::default();
        let ctx = Tests::prepare(&m, &Artifacts::default());
        let outputs: Vec<[u64; 3]> = (0..60)
            .map(|u| Tests::run_unit(&ctx, u, &mut model::base::rng::unit_rng(5, "os", "t", u)))
            .collect();
        let mut arts = Artifacts::default();
        Tests::gather(&ctx, outputs, &mut arts, &mut StageOutput::default());
        let s = arts.subspaces.unwrap();
        let names = |j: usize| s.motors[j].iter().map(|&d| NAMES[d]).collect::<Vec<_>>();
        assert_eq!(names(0), ["zeta", "zeta_rate"]);
        assert_eq!(names(1), ["psi", "psi_rate"]);
        assert_eq!(names(2), ["psi", "phi", "psi_rate", "phi_rate"]);
    }
}
