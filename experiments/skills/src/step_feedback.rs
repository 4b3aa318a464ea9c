//! gaitfarm's controller (a departure from chapter 7): linear step-to-step
//! feedback on the next execution's torques.
//!
//! The thesis's controllers correct torques slice by slice from the angles
//! alone. θ and η have no motor (4.1, 4.4), but at the exchange the free leg
//! becomes the support leg: the new θ is -φ and the new η is ζ (4.6-4.9),
//! and the motors drive both. So where one execution puts the free leg
//! steers the support leg of the next — the mechanism of foot placement.
//!
//! This controller holds a gait's fixed point (the start posture, rates
//! and torques that close one execution exactly,
//! [`return_map::fixed_point`]). Before each exchange it perceives the
//! state and the support foot's height, and offsets all of the execution's
//! torques at once: δu = -K (x - x̄), clamped to ±`max-offset-nm`. K is the
//! discrete LQR gain of the return map linearised at the fixed point, with
//! the support foot's height as an extra state so that the biped does not
//! sink step by step.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::estimator::EstimatorParams;
use crate::gaits::Gait;
use crate::return_map::{
    self, Bounds, DIM, HEIGHT, Point, fixed_point_within, inner_block, point_of, spectral_radius,
};
use model::{BipedState, Command, Model};

/// The feedback a gaitfarm controller applies once per execution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct StepFeedback {
    /// The fixed point held: the state before the exchange (θ ψ φ η ζ, their
    /// rates, the support foot's height in m).
    pub start: Vec<f64>,
    /// The fixed point's torques, one triple per slice, N m.
    pub commands: Vec<[f64; 3]>,
    /// K, one row per torque (slice i, motor m: row 3i + m), one column per
    /// state dimension.
    pub gain: Vec<Vec<f64>>,
    /// Each offset is clamped to ± this, N m.
    pub max_offset_nm: f64,
    /// The return map linearised at the fixed point (A: DIM × DIM, B:
    /// DIM × 3n), for the one-execution prediction.
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    /// The least-norm shift of the held orbit (10 angles and rates, then
    /// the 3n torques) per unit of estimated disturbance: a pseudo-inverse
    /// of [A - I | B] with the height held at the ground. Rows: 10 + 3n.
    pub target: Vec<Vec<f64>>,
    /// How much of each execution's prediction error enters the estimated
    /// disturbance (0: none, the plain LQR; 1: all of the last one).
    pub estimate_gain: f64,
    /// Feedback within the execution (empty: none): for slice k, a 3 × 10
    /// gain from the perceived state's deviation from the execution's own
    /// prediction (angles and rates; the angles' columns are 0) to that
    /// slice's extra torque offsets.
    #[serde(default)]
    pub within: Vec<Vec<Vec<f64>>>,
    /// The motors' range, N m per motor (low, high): the torques of codes
    /// 0 and 9 (8.1.2) of the gait's code table. Every torque it plans is
    /// clamped to it (none: unlimited).
    #[serde(default)]
    pub torque_range_nm: Option<TorqueRange>,
    /// The state estimator it acts through (none: the raw readings).
    #[serde(default)]
    pub estimator: Option<EstimatorParams>,
}

/// Each motor's (low, high) torque, N m.
pub type TorqueRange = [[f64; 2]; 3];

/// `u` clamped to `range` (unchanged without one), and whether it changed.
pub fn limit(range: Option<&TorqueRange>, u: [f64; 3]) -> ([f64; 3], bool) {
    let Some(r) = range else {
        return (u, false);
    };
    let c: [f64; 3] = std::array::from_fn(|m| u[m].clamp(r[m][0], r[m][1]));
    (c, c != u)
}

/// What gaitfarm's controller remembers from one execution to the next:
/// the state and offsets it last acted on, and the disturbance estimate.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Memory {
    last: Option<(Point, Vec<f64>)>,
    disturbance: [f64; DIM],
    /// Per slice of the last plan: whether the motors' range clamped it.
    pub clamped: Vec<bool>,
}

impl StepFeedback {
    pub fn point(&self) -> Point {
        let mut x = [0.0; DIM];
        x.copy_from_slice(&self.start);
        x
    }

    /// The torques of the next execution from the (perceived) state before
    /// its exchange, without memory (no disturbance estimate).
    pub fn commands_for(&self, x: &Point) -> Vec<Command> {
        self.commands_with(&mut Memory::default(), x)
    }

    /// The torques of the next execution from the (perceived) state before
    /// its exchange. The prediction error of the last execution updates a
    /// constant-disturbance estimate d; the held orbit is shifted by the
    /// least-norm (Δx, Δu) with (A - I) Δx + B Δu = -d, so that a constant
    /// error of the model or of perception leaves no offset (offset-free
    /// regulation); then δu = Δu - K (x - x̄ - Δx).
    pub fn commands_with(&self, memory: &mut Memory, x: &Point) -> Vec<Command> {
        let s = self.point();
        let n = 3 * self.commands.len();
        if let Some((last, du)) = &memory.last {
            for i in 0..DIM {
                let mut predicted = s[i] + memory.disturbance[i];
                for j in 0..DIM {
                    predicted += self.a[i][j] * (last[j] - s[j]);
                }
                for (j, d) in du.iter().enumerate() {
                    predicted += self.b[i][j] * d;
                }
                memory.disturbance[i] += self.estimate_gain * (x[i] - predicted);
            }
        }
        let shift: Vec<f64> = self
            .target
            .iter()
            .map(|row| {
                -row.iter()
                    .zip(&memory.disturbance)
                    .map(|(m, d)| m * d)
                    .sum::<f64>()
            })
            .collect();
        let mut goal = s;
        for i in 0..10 {
            goal[i] += shift[i];
        }
        let du: Vec<f64> = (0..n)
            .map(|r| {
                let k: f64 = self.gain[r]
                    .iter()
                    .zip(x)
                    .zip(&goal)
                    .map(|((k, x), g)| k * (x - g))
                    .sum();
                (shift[10 + r] - k).clamp(-self.max_offset_nm, self.max_offset_nm)
            })
            .collect();
        memory.clamped.clear();
        let planned: Vec<Command> = self
            .commands
            .iter()
            .enumerate()
            .map(|(i, u)| {
                let wanted = [u[0] + du[3 * i], u[1] + du[3 * i + 1], u[2] + du[3 * i + 2]];
                let (u, clamped) = limit(self.torque_range_nm.as_ref(), wanted);
                memory.clamped.push(clamped);
                Command { u }
            })
            .collect();
        // The prediction of the next execution uses the offsets applied.
        let applied: Vec<f64> = planned
            .iter()
            .zip(&self.commands)
            .flat_map(|(p, h)| (0..3).map(move |m| p.u[m] - h[m]))
            .collect();
        memory.last = Some((*x, applied));
        planned
    }

    /// Slice `k`'s torques from the `planned` ones and the perceived
    /// state's deviation `d` (angles and rates) from the execution's
    /// prediction: the within-step offsets added, the slice's whole offset
    /// from the fixed point's torques clamped to ± `max-offset-nm` (the
    /// planned torques unchanged without within-step gains).
    pub fn within_command(&self, k: usize, planned: Command, d: &[f64; 10]) -> Command {
        self.within_command_limited(k, planned, d).0
    }

    /// [`Self::within_command`], and whether the motors' range clamped it.
    pub fn within_command_limited(
        &self,
        k: usize,
        planned: Command,
        d: &[f64; 10],
    ) -> (Command, bool) {
        let Some(g) = self.within.get(k) else {
            return (planned, false);
        };
        let (held, max) = (self.commands[k], self.max_offset_nm);
        let wanted = std::array::from_fn(|m| {
            let extra: f64 = g[m].iter().zip(d).map(|(g, d)| g * d).sum();
            // The planned torque is the held one plus an offset within
            // ± max, and rounded addition is monotone, so without a
            // deviation this is the planned torque bit for bit (and, being
            // within the range already, stays so).
            (planned.u[m] - extra).clamp(held[m] - max, held[m] + max)
        });
        let (u, clamped) = limit(self.torque_range_nm.as_ref(), wanted);
        (Command { u }, clamped)
    }

    /// The fixed point's orbit: after the exchange, then after each slice
    /// but the last (the reference the deviations are measured from).
    pub fn reference(&self, model: &Model) -> Vec<BipedState> {
        let mut w = return_map::walker_at(&self.point()).exchange(model);
        let mut out = vec![w.state];
        for &u in &self.commands[..self.commands.len().saturating_sub(1)] {
            w.state = model.step(&w.state, Command { u });
            out.push(w.state);
        }
        out
    }
}

model::params! {
    /// `[gaitfarm-control]`: the design of gaitfarm's controller.
    pub struct GaitfarmControlParams {
        /// LQR state weights: per rad² of each angle, per (rad/s)² of each
        /// rate, per leg length² of the support foot's height.
        angle_weight: f64 = 1.0, real(0.0, 1e6);
        rate_weight: f64 = 100.0, real(0.0, 1e6);
        height_weight: f64 = 1.0, real(0.0, 1e6);
        /// LQR weight per (N m)² of each torque offset.
        torque_weight: f64 = 1.0, real(1e-9, 1e6);
        /// Each offset is clamped to ± this, N m.
        max_offset_nm: f64 = 0.15, real(0.0, 10.0);
        /// The share of each execution's prediction error taken into the
        /// disturbance estimate (0: plain LQR).
        estimate_gain: f64 = 0.5, real(0.0, 1.0);
        /// Gauss-Newton iterations for the fixed point at most.
        fixed_point_iterations: u64 = 30, count(1, 1000);
        /// The fixed point keeps the stored gait's step (an extra equation of
        /// the Gauss-Newton steps): the held gait is the named gait. Where
        /// no such fixed point executes, the nearest one without it.
        hold_step: bool = true;
        /// Act on a Kalman filter's estimates of the angles and rates
        /// ([`crate::estimator`]), not on the raw readings; the filter
        /// assumes readings off by up to ± `estimator-angle-noise-rad` and
        /// ± `estimator-rate-noise-rad-s`, and a model off per slice by
        /// `estimator-process-angle-rad` and `-rate-rad-s` (one standard
        /// deviation).
        estimate_state: bool = false;
        estimator_angle_noise_rad: f64 = 0.01, real(1e-9, 1.0);
        estimator_rate_noise_rad_s: f64 = 0.1, real(1e-9, 100.0);
        estimator_process_angle_rad: f64 = 0.001, real(1e-12, 1.0);
        estimator_process_rate_rad_s: f64 = 0.01, real(1e-12, 100.0);
        /// Feedback within the execution as well, on the rates: at every slice
        /// the rest of the execution's offsets are re-planned against the same
        /// end cost from the rates' deviation from the execution's prediction,
        /// and this share of the slice's re-planned offsets applied (0: none).
        within_step_gain: f64 = 0.5, real(0.0, 1.0);
        /// Executions from a gait's own start counted at most when a gait is
        /// held open loop and under each controller.
        hold_repetitions: u64 = 1000, count(1, 1_000_000);
    }
}

/// A designed controller and what its design found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    pub feedback: StepFeedback,
    /// The fixed point's closure (angles and rates) and Gauss-Newton
    /// iterations.
    pub closure: f64,
    pub iterations: u64,
    /// ρ of the angles-and-rates return map at the fixed point, open loop,
    /// and of the whole closed loop (with the height).
    pub open_loop_radius: f64,
    pub closed_loop_radius: f64,
    /// The fixed point's distance from the stored gait: start (angles and
    /// rates) and the largest torque change, N m.
    pub start_shift: f64,
    pub torque_shift_nm: f64,
    /// One execution of the fixed point: its step, m.
    pub held_step_m: f64,
    /// Whether the fixed point was solved at the stored step (`hold-step`);
    /// otherwise it is the nearest fixed point without that equation.
    pub step_held: bool,
}

impl GaitfarmControlParams {
    /// The state estimator these parameters describe.
    pub fn estimator(&self) -> EstimatorParams {
        EstimatorParams {
            angle_noise_rad: self.estimator_angle_noise_rad,
            rate_noise_rad_s: self.estimator_rate_noise_rad_s,
            process_angle_rad: self.estimator_process_angle_rad,
            process_rate_rad_s: self.estimator_process_rate_rad_s,
        }
    }
}

/// The name of gaitfarm's controller (and its file's stem).
pub const NAME: &str = "gaitfarm";

/// The discrete LQR gain K for x' = A x + B u, cost Σ x'Qx + u'Ru, by
/// iterating the Riccati equation; `None` when it does not converge.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    lqr_with_cost(a, b, q, r).map(|(k, _)| k)
}

/// [`lqr`] and the cost-to-go P of the converged Riccati equation (the
/// cost of a state x is x'Px).
pub fn lqr_with_cost(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let mut p = q.clone();
    for _ in 0..100_000 {
        let bp = b.transpose() * &p;
        let s = r + &bp * b;
        let k = s.clone().lu().solve(&(&bp * a))?;
        let next = q + a.transpose() * &p * a - a.transpose() * &p * b * &k;
        let change = (&next - &p).norm();
        p = next;
        if change <= 1e-12 * p.norm().max(1.0) {
            let bp = b.transpose() * &p;
            return (r + &bp * b).lu().solve(&(&bp * a)).map(|k| (k, p));
        }
        if !p.norm().is_finite() {
            return None;
        }
    }
    None
}

/// The within-step gains: at slice k, the state after the exchange and k
/// slices deviates by d from the execution's prediction; with the rest of
/// the slices' torque offsets δu the end deviates by M_k d + B_k δu (M_k
/// the slices' own linear map, B_k the columns of the return map's B of
/// slices k onward), and the least (M_k d + B_k δu)' P (…) + δu' R δu,
/// P the step-to-step cost-to-go, gives δu = -(B_k'PB_k + R)⁻¹ B_k'P M_k d;
/// slice k applies `share` of its own three rows, to the rates' deviation.
fn within_gains(
    model: &Model,
    start: &Point,
    b: &DMatrix<f64>,
    cost: &DMatrix<f64>,
    r: &DMatrix<f64>,
    share: f64,
) -> Option<Vec<DMatrix<f64>>> {
    let n = b.ncols() / 3;
    // The slice map's Jacobian (10 × 10, exact up to rounding: 4.1-4.5 are
    // linear), by central differences at the orbit's first state.
    let z0 = return_map::walker_at(start)
        .exchange(model)
        .state
        .to_array();
    let mut slice = DMatrix::zeros(10, 10);
    let u = Command { u: [0.0, 0.0, 0.0] };
    for j in 0..10 {
        let (mut p, mut m) = (z0, z0);
        p[j] += return_map::EPSILON;
        m[j] -= return_map::EPSILON;
        let fp = model.step(&BipedState::from_array(p), u).to_array();
        let fm = model.step(&BipedState::from_array(m), u).to_array();
        for i in 0..10 {
            slice[(i, j)] = (fp[i] - fm[i]) / (2.0 * return_map::EPSILON);
        }
    }
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        // M_k: the rest of the slices, into the end point (the height row
        // stays 0: the support foot does not move during the step).
        let mut rest = DMatrix::identity(10, 10);
        for _ in k..n {
            rest = &slice * rest;
        }
        let mut m = DMatrix::zeros(DIM, 10);
        m.view_mut((0, 0), (10, 10)).copy_from(&rest);
        let bk = b.columns(3 * k, 3 * (n - k)).into_owned();
        let rk = r
            .view((3 * k, 3 * k), (3 * (n - k), 3 * (n - k)))
            .into_owned();
        let bp = bk.transpose() * cost;
        let g = (rk + &bp * &bk).lu().solve(&(&bp * &m))?;
        // The rates only: 7.3's perception fault offsets the angles, which
        // would enter the deviation directly; the predicted rates feel an
        // offset angle only through 4.1-4.5.
        let mut w = g.rows(0, 3) * share;
        w.columns_mut(0, 5).fill(0.0);
        out.push(w);
    }
    Some(out)
}

/// Whether a solved fixed point closes, meets its step and executes once
/// on the flat without failure (the posture it starts from is a real one).
fn holds(model: &Model, f: &return_map::Closed, step: Option<f64>) -> bool {
    let closes = f.residual.is_finite() && f.residual <= 1e-9 && f.height_change_m.abs() <= 1e-9;
    let steps =
        step.is_none_or(|s| (return_map::step_of(model, &f.start, &f.commands) - s).abs() <= 1e-9);
    let commands: Vec<Command> = f.commands.iter().map(|&u| Command { u }).collect();
    closes
        && steps
        && crate::gaits::repeat(
            model,
            &model::Terrain::flat(),
            return_map::walker_at(&f.start),
            &commands,
            2,
        )
        .repeats
            == 2
}

/// gaitfarm's controller for `gait`, every torque within `range` (the
/// motors' range of the gait's code table; none: unlimited). With
/// `hold-step` the fixed point keeps the stored step as well; where no
/// such fixed point holds, the nearest one without that equation.
pub fn design(
    model: &Model,
    gait: &Gait,
    p: &GaitfarmControlParams,
    range: Option<TorqueRange>,
) -> Result<Design, String> {
    let x0 = point_of(&gait.walker());
    let solve = |step_m: Option<f64>| {
        let bounds = Bounds {
            torque_range_nm: range,
            step_m,
        };
        fixed_point_within(
            model,
            &x0,
            &gait.commands,
            p.fixed_point_iterations,
            1e-13,
            &bounds,
        )
    };
    let at_step = p.hold_step.then(|| solve(Some(gait.step_length_m)));
    let (f, step_held) = match at_step {
        Some(f) if holds(model, &f, Some(gait.step_length_m)) => (f, true),
        _ => (solve(None), false),
    };
    if !f.residual.is_finite() || f.residual > 1e-9 {
        return Err(format!(
            "gait `{}` has no fixed point near its start within the motors' range (closure {:.1e})",
            gait.name, f.residual
        ));
    }
    let l = return_map::linearise(model, &f.start, &f.commands);
    let n = 3 * f.commands.len();
    let leg = model.params().leg_length_m;
    let mut q = DMatrix::zeros(DIM, DIM);
    for i in 0..DIM {
        q[(i, i)] = match i {
            0..5 => p.angle_weight,
            HEIGHT => p.height_weight / (leg * leg),
            _ => p.rate_weight,
        };
    }
    let r = DMatrix::identity(n, n) * p.torque_weight;
    let (k, cost) = lqr_with_cost(&l.a, &l.b, &q, &r)
        .ok_or_else(|| format!("gait `{}`: the Riccati iteration diverged", gait.name))?;
    let closed = &l.a - &l.b * &k;
    let mut j = DMatrix::zeros(DIM, 10 + n);
    for r in 0..DIM {
        for c in 0..10 {
            j[(r, c)] = l.a[(r, c)] - if r == c { 1.0 } else { 0.0 };
        }
        for c in 0..n {
            j[(r, 10 + c)] = l.b[(r, c)];
        }
    }
    let target = j
        .pseudo_inverse(1e-12)
        .map_err(|e| format!("gait `{}`: {e}", gait.name))?;
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect()
    };
    let within = if p.within_step_gain > 0.0 {
        within_gains(model, &f.start, &l.b, &cost, &r, p.within_step_gain)
            .ok_or_else(|| format!("gait `{}`: a within-step gain is singular", gait.name))?
            .iter()
            .map(&rows)
            .collect()
    } else {
        Vec::new()
    };
    let feedback = StepFeedback {
        within,
        start: f.start.to_vec(),
        commands: f.commands.clone(),
        gain: rows(&k),
        max_offset_nm: p.max_offset_nm,
        a: rows(&l.a),
        b: rows(&l.b),
        target: rows(&target),
        estimate_gain: p.estimate_gain,
        torque_range_nm: range,
        estimator: p.estimate_state.then(|| p.estimator()),
    };
    Ok(Design {
        closure: f.residual,
        iterations: f.iterations,
        open_loop_radius: spectral_radius(&inner_block(&l.a)),
        closed_loop_radius: spectral_radius(&closed),
        start_shift: return_map::closure(&x0, &f.start),
        torque_shift_nm: f
            .commands
            .iter()
            .zip(&gait.commands)
            .flat_map(|(a, b)| (0..3).map(move |m| (a[m] - b[m]).abs()))
            .fold(0.0, f64::max),
        held_step_m: return_map::step_of(model, &f.start, &f.commands),
        step_held,
        feedback,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaits::testing::gait_from_walk;

    #[test]
    fn lqr_stabilises_an_unstable_scalar_system_with_the_textbook_gain() {
        // x' = 2x + u, q = r = 1: P = 2 + sqrt(5) ... K = 2P / (1 + P).
        let a = DMatrix::from_element(1, 1, 2.0);
        let b = DMatrix::from_element(1, 1, 1.0);
        let one = DMatrix::from_element(1, 1, 1.0);
        let k = lqr(&a, &b, &one, &one).unwrap()[(0, 0)];
        // Riccati: P = 1 + 4P - 4P²/(1+P)  =>  P² - 4P - 1 = 0.
        let p = 2.0 + 5f64.sqrt();
        assert!((k - 2.0 * p / (1.0 + p)).abs() < 1e-9, "{k}");
        assert!((2.0 - k).abs() < 1.0);
    }

    #[test]
    fn the_controller_holds_a_gait_that_fails_open_loop_and_round_trips_its_file() {
        use crate::control::{Controller, Plant, Track, run_controlled};
        use model::Terrain;
        let model = Model::new(model::ModelParams::default());
        let g = gait_from_walk(189, 3);
        let (c, _) =
            crate::control::gaitfarm(&model, &g, &GaitfarmControlParams::default(), None).unwrap();
        let track = Track::of(&model, &g);
        let run = |c: Option<&Controller>| {
            run_controlled(
                &model,
                &Terrain::flat(),
                &track,
                c,
                &Plant::default(),
                g.walker(),
                300,
                false,
            )
        };
        assert!(run(None).repeats < 50);
        let held = run(Some(&c));
        assert_eq!((held.repeats, held.failure), (300, None));
        assert_eq!(Controller::from_toml(&c.to_toml()).unwrap(), c);
    }

    /// The within-step feedback holds the test gait on a 12% and a 14%
    /// more responsive robot, where the step-to-step feedback alone falls
    /// after 21 and 6 executions; undisturbed, the prediction it compares
    /// with is exact, so it changes no torque and the run is the same.
    #[test]
    fn within_step_feedback_holds_a_more_responsive_robot_and_is_idle_without_a_fault() {
        use crate::control::{ControlledRun, Plant, Track, run_controlled};
        use model::Terrain;
        let model = Model::new(model::ModelParams::default());
        let g = gait_from_walk(189, 3);
        let track = Track::of(&model, &g);
        let run = |share: f64, responsiveness: f64| -> ControlledRun {
            let p = GaitfarmControlParams {
                within_step_gain: share,
                ..Default::default()
            };
            let (c, _) = crate::control::gaitfarm(&model, &g, &p, None).unwrap();
            let plant = Plant {
                responsiveness,
                ..Plant::default()
            };
            run_controlled(
                &model,
                &Terrain::flat(),
                &track,
                Some(&c),
                &plant,
                g.walker(),
                50,
                false,
            )
        };
        for r in [0.12, 0.14] {
            assert!(run(0.0, r).repeats < 50, "{r}");
            assert_eq!(run(0.5, r).repeats, 50, "{r}");
        }
        let (plain, within) = (run(0.0, 0.0), run(0.5, 0.0));
        assert_eq!(within, plain);
        assert_eq!(within.repeats, 50);
    }

    #[test]
    fn the_designed_feedback_is_stable_and_does_nothing_at_its_fixed_point() {
        let model = Model::new(model::ModelParams::default());
        let g = gait_from_walk(189, 3);
        let d = design(&model, &g, &GaitfarmControlParams::default(), None).unwrap();
        assert!(d.open_loop_radius > 1.0, "{d:?}");
        assert!(d.closed_loop_radius < 1.0, "{d:?}");
        let at = d.feedback.commands_for(&d.feedback.point());
        for (c, u) in at.iter().zip(&d.feedback.commands) {
            assert_eq!(c.u, *u);
        }
    }

    /// With `hold-step` the fixed point steps the stored gait's step; without
    /// it, the nearest fixed point steps what it steps.
    #[test]
    fn the_held_fixed_point_keeps_the_stored_step_when_asked_to() {
        let model = Model::new(model::ModelParams::default());
        let g = gait_from_walk(189, 3);
        assert!(g.step_length_m > 0.005, "{}", g.step_length_m);
        let held = design(&model, &g, &GaitfarmControlParams::default(), None).unwrap();
        assert!(held.step_held, "{held:?}");
        assert!(
            (held.held_step_m - g.step_length_m).abs() < 1e-9,
            "{held:?}"
        );
        assert!(
            held.closure < 1e-9 && held.closed_loop_radius < 1.0,
            "{held:?}"
        );
        let free = GaitfarmControlParams {
            hold_step: false,
            ..Default::default()
        };
        let nearest = design(&model, &g, &free, None).unwrap();
        assert!(!nearest.step_held);
        assert!(
            (nearest.held_step_m
                - return_map::step_of(
                    &model,
                    &nearest.feedback.point(),
                    &nearest.feedback.commands
                ))
            .abs()
                < 1e-15
        );
    }

    /// Every torque the controller applies is within the motors' range: a
    /// range narrower than the fixed point's torques is clamped, and the
    /// slices it clamps are counted; a range wide enough clamps none.
    #[test]
    fn the_motors_range_clamps_and_counts_the_slices_outside_it() {
        use crate::control::{Plant, Track, run_controlled};
        use model::Terrain;
        let model = Model::new(model::ModelParams::default());
        let g = gait_from_walk(189, 3);
        let run = |range: TorqueRange| {
            let d = design(&model, &g, &GaitfarmControlParams::default(), Some(range)).unwrap();
            for u in &d.feedback.commands {
                for m in 0..3 {
                    assert!(
                        u[m] >= range[m][0] && u[m] <= range[m][1],
                        "{u:?} {range:?}"
                    );
                }
            }
            let (c, _) = crate::control::gaitfarm(
                &model,
                &g,
                &GaitfarmControlParams::default(),
                Some(range),
            )
            .unwrap();
            let plant = Plant {
                responsiveness: 0.1,
                ..Plant::default()
            };
            run_controlled(
                &model,
                &Terrain::flat(),
                &Track::of(&model, &g),
                Some(&c),
                &plant,
                g.walker(),
                50,
                false,
            )
        };
        let wide = run([[-10.0, 10.0]; 3]);
        assert_eq!(wide.clamped_slices, 0);
        assert!(wide.corrected_slices > 0);
        // u2 (the hip) limited to 0.005 N m above the unlimited fixed point's
        // lowest torque: the fixed point holds that torque at the bound, so
        // every offset below it is clamped.
        let d = design(&model, &g, &GaitfarmControlParams::default(), None).unwrap();
        let low = d
            .feedback
            .commands
            .iter()
            .map(|u| u[1])
            .fold(f64::INFINITY, f64::min);
        let narrow = run([[-10.0, 10.0], [low + 0.005, 10.0], [-10.0, 10.0]]);
        assert!(narrow.clamped_slices > 0, "{narrow:?}");
        assert!(
            narrow.clamped_slices
                <= narrow.repeats * g.commands.len() as u64 + g.commands.len() as u64
        );
        assert_eq!(
            limit(Some(&[[0.0, 1.0]; 3]), [-1.0, 0.5, 2.0]),
            ([0.0, 0.5, 1.0], true)
        );
        assert_eq!(limit(None, [-1.0, 0.5, 2.0]), ([-1.0, 0.5, 2.0], false));
    }
}
