//! The return map of a gait (gaitfarm's analysis of 6.3.1, a skill: the
//! `linearise` experiment's `return-map` stage and gaitfarm's controller use it).
//!
//! One execution of a gait maps the state before its exchange — the five
//! angles, their rates and the height of the support foot — to the state
//! before the next exchange. Between the exchanges equations 4.1-4.5 are
//! linear and the exchange (4.6-4.9, assumption 8) is a linear renaming, so
//! the angles and rates at the end are an affine function of the angles
//! and rates at the start and of the torques; only the support foot's new
//! height (the free foot's height at the exchange) depends on the angles
//! through the kinematics. Central differences therefore give the map's
//! Jacobian to rounding.
//!
//! What it explains:
//! * its eigenvalues, and their largest modulus ρ: an error of the start
//!   grows by about ρ per execution, so a gait whose end misses its start by
//!   `r` lasts about log(tolerance / r) / log ρ executions;
//! * equations 4.1 and 4.4 contain no torque: θ, η and their rates during a
//!   step depend only on the step's start, so the torques of one execution
//!   cannot change their residual ([`unactuated`]). 6.3.1's linearisation,
//!   which changes only torques, is bounded by that residual;
//! * a gait that is a fixed point of the map ([`fixed_point`], start posture,
//!   rates and torques solved together) closes to rounding instead.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::gaits::{self, Linearised};
use model::{BipedState, Command, Model, Terrain, Walker};

/// The return map's state: θ ψ φ η ζ, their rates, and the support foot's
/// height above the ground (m).
pub const DIM: usize = 11;
/// The index of the support foot's height.
pub const HEIGHT: usize = 10;
/// The indices of θ, η, θ' and η': the support leg, which no motor drives.
pub const UNACTUATED: [usize; 4] = [0, 3, 5, 8];
/// Names of the state's dimensions, in order.
pub const NAMES: [&str; DIM] = [
    "theta",
    "psi",
    "phi",
    "eta",
    "zeta",
    "theta_rate",
    "psi_rate",
    "phi_rate",
    "eta_rate",
    "zeta_rate",
    "height",
];

/// A point of the return map: the state before an exchange.
pub type Point = [f64; DIM];

/// The point of a walker on flat ground at height 0.
pub fn point_of(w: &Walker) -> Point {
    let mut x = [0.0; DIM];
    x[..10].copy_from_slice(&w.state.to_array());
    x[HEIGHT] = w.foot[2];
    x
}

/// The walker at a point (support foot above the origin).
pub fn walker_at(x: &Point) -> Walker {
    let mut a = [0.0; 10];
    a.copy_from_slice(&x[..10]);
    Walker {
        state: BipedState::from_array(a),
        foot: [0.0, 0.0, x[HEIGHT]],
        side: 1.0,
    }
}

/// One execution without failure checks: the exchange, then one slice per
/// torque triple.
pub fn execute_free(model: &Model, x: &Point, commands: &[[f64; 3]]) -> Point {
    let mut w = walker_at(x).exchange(model);
    for &u in commands {
        w.state = model.step(&w.state, Command { u });
    }
    point_of(&w)
}

/// The forward displacement of one execution from `x` (exchange, then the
/// slices) on the flat, m: where its support foot stands at its end.
pub fn step_of(model: &Model, x: &Point, commands: &[[f64; 3]]) -> f64 {
    let mut w = walker_at(x).exchange(model);
    for &u in commands {
        w.state = model.step(&w.state, Command { u });
    }
    w.foot[0]
}

/// The map linearised at a point and a torque sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    /// ∂ end / ∂ start, DIM × DIM.
    pub a: DMatrix<f64>,
    /// ∂ end / ∂ torques, DIM × 3n (slice i, motor m at column 3i + m).
    pub b: DMatrix<f64>,
    /// The end of the execution from the point.
    pub end: Point,
}

/// The step of the central differences.
pub const EPSILON: f64 = 1e-6;

/// Central differences of [`execute_free`] at `x` and `commands`.
pub fn linearise(model: &Model, x: &Point, commands: &[[f64; 3]]) -> Linear {
    let n = commands.len();
    let mut a = DMatrix::zeros(DIM, DIM);
    let mut b = DMatrix::zeros(DIM, 3 * n);
    for j in 0..DIM {
        let (mut p, mut m) = (*x, *x);
        p[j] += EPSILON;
        m[j] -= EPSILON;
        let (fp, fm) = (
            execute_free(model, &p, commands),
            execute_free(model, &m, commands),
        );
        for i in 0..DIM {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * EPSILON);
        }
    }
    for j in 0..3 * n {
        let (mut p, mut m) = (commands.to_vec(), commands.to_vec());
        p[j / 3][j % 3] += EPSILON;
        m[j / 3][j % 3] -= EPSILON;
        let (fp, fm) = (execute_free(model, x, &p), execute_free(model, x, &m));
        for i in 0..DIM {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * EPSILON);
        }
    }
    Linear {
        a,
        b,
        end: execute_free(model, x, commands),
    }
}

/// Eigenvalues (re, im) of a square matrix, largest modulus first.
pub fn eigenvalues(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    let mut e: Vec<(f64, f64)> = m
        .clone()
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    e.sort_by(|x, y| (y.0.hypot(y.1)).total_cmp(&x.0.hypot(x.1)));
    e
}

/// The largest modulus of a square matrix's eigenvalues.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    eigenvalues(m).first().map_or(0.0, |e| e.0.hypot(e.1))
}

/// The angles-and-rates block (10 × 10) of a state Jacobian.
pub fn inner_block(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.view((0, 0), (10, 10)).into_owned()
}

/// Executions predicted before an error of size `residual`, growing by `rho`
/// per execution, reaches `tolerance`: log(tolerance / residual) / log ρ;
/// infinite when ρ ≤ 1 or the residual is zero.
pub fn predicted_repeats(rho: f64, residual: f64, tolerance: f64) -> f64 {
    if rho <= 1.0 || residual <= 0.0 {
        return f64::INFINITY;
    }
    ((tolerance / residual).ln() / rho.ln()).max(0.0)
}

/// The dimensions an execution's end passes on to the next: the angles,
/// θ', ψ' and η' (φ' and ζ' are overwritten at the exchange by assumption 8).
pub const CARRIED: [usize; 8] = [0, 1, 2, 3, 4, 5, 6, 8];

/// Euclidean norm of end minus start over the carried angles and rates.
pub fn closure(start: &Point, end: &Point) -> f64 {
    CARRIED
        .iter()
        .map(|&i| (end[i] - start[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The part of the closure residual no torque of the execution changes:
/// θ, η, θ', η'.
pub fn unactuated(start: &Point, end: &Point) -> f64 {
    UNACTUATED
        .iter()
        .map(|&i| (end[i] - start[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The largest |∂(θ, η, θ', η')_end / ∂ torque| of a linearisation: zero
/// when 4.1 and 4.4 hold (no torque in them).
pub fn unactuated_torque_gain(l: &Linear) -> f64 {
    UNACTUATED
        .iter()
        .flat_map(|&i| (0..l.b.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| l.b[(i, j)].abs())
        .fold(0.0, f64::max)
}

/// A gait closed by Gauss-Newton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Closed {
    pub start: Point,
    pub commands: Vec<[f64; 3]>,
    /// Closure of angles and rates after solving, and the support foot's
    /// height change per execution (m).
    pub residual: f64,
    pub height_change_m: f64,
    /// Gauss-Newton iterations done.
    pub iterations: u64,
}

fn pseudo_solve(j: &DMatrix<f64>, g: &DVector<f64>) -> DVector<f64> {
    // The least-squares, least-norm step; singular values below 1e-12 of the
    // largest are dropped.
    let svd = j.clone().svd(true, true);
    let tol = 1e-12 * svd.singular_values.max();
    svd.solve(g, tol)
        .unwrap_or_else(|_| DVector::zeros(j.ncols()))
}

/// 6.3.1 solved exactly: with the start fixed, the torques that bring the
/// end of one execution nearest (least squares over the angles and rates)
/// to the start. The map is affine in the torques, so Gauss-Newton is done
/// after its first step; a few more only polish rounding.
pub fn close_by_torques(
    model: &Model,
    start: &Point,
    commands: &[[f64; 3]],
    iterations: u64,
) -> Closed {
    let mut u = commands.to_vec();
    let mut done = 0;
    for _ in 0..iterations {
        let l = linearise(model, start, &u);
        let g = DVector::from_iterator(10, (0..10).map(|i| l.end[i] - start[i]));
        let b = l.b.rows(0, 10).into_owned();
        let du = pseudo_solve(&b, &g);
        for (k, d) in du.iter().enumerate() {
            u[k / 3][k % 3] -= d;
        }
        done += 1;
    }
    let end = execute_free(model, start, &u);
    Closed {
        start: *start,
        residual: closure(start, &end),
        height_change_m: end[HEIGHT] - start[HEIGHT],
        commands: u,
        iterations: done,
    }
}

/// Linearisation as a fixed point of the return map: the start's angles
/// and rates and the torques solved together (Gauss-Newton, least-norm
/// steps from the stored gait) so that one execution ends where it began
/// and the support foot stays at ground height (the start has both feet on
/// the ground). Stops when the residual is below `tolerance`.
pub fn fixed_point(
    model: &Model,
    start: &Point,
    commands: &[[f64; 3]],
    iterations: u64,
    tolerance: f64,
) -> Closed {
    fixed_point_within(
        model,
        start,
        commands,
        iterations,
        tolerance,
        &Bounds::default(),
    )
}

/// What a fixed point must also keep.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bounds {
    /// Each motor's (low, high) torque, N m: a torque that leaves it is
    /// held at the bound and no longer solved for.
    pub torque_range_nm: Option<[[f64; 2]; 3]>,
    /// One execution's step ([`step_of`]), m: an extra equation.
    pub step_m: Option<f64>,
}

/// [`fixed_point`] under `bounds`: torques kept within the motors' range
/// (an active set: a torque that leaves it is fixed at the bound), and the
/// step held at a length as an extra equation of the least-norm steps.
pub fn fixed_point_within(
    model: &Model,
    start: &Point,
    commands: &[[f64; 3]],
    iterations: u64,
    tolerance: f64,
    bounds: &Bounds,
) -> Closed {
    let n = commands.len();
    let mut x = *start;
    x[HEIGHT] = 0.0;
    let mut u = commands.to_vec();
    let mut fixed = vec![false; 3 * n];
    let clamp = |u: &mut Vec<[f64; 3]>, fixed: &mut Vec<bool>| {
        if let Some(r) = &bounds.torque_range_nm {
            for (c, f) in fixed.iter_mut().enumerate() {
                let v = &mut u[c / 3][c % 3];
                let lim = v.clamp(r[c % 3][0], r[c % 3][1]);
                if lim != *v {
                    *v = lim;
                    *f = true;
                }
            }
        }
    };
    clamp(&mut u, &mut fixed);
    let rows = DIM + usize::from(bounds.step_m.is_some());
    let mut done = 0;
    for _ in 0..iterations {
        let l = linearise(model, &x, &u);
        let mut g = DVector::zeros(rows);
        for i in 0..DIM {
            g[i] = l.end[i] - x[i];
        }
        if let Some(target) = bounds.step_m {
            g[DIM] = step_of(model, &x, &u) - target;
        }
        if g.norm() < tolerance {
            break;
        }
        // Unknowns: the ten angles and rates, then the torques not held at
        // a bound; the height is held at the ground.
        let free: Vec<usize> = (0..3 * n).filter(|&c| !fixed[c]).collect();
        let mut j = DMatrix::zeros(rows, 10 + free.len());
        for r in 0..DIM {
            for c in 0..10 {
                j[(r, c)] = l.a[(r, c)] - if r == c { 1.0 } else { 0.0 };
            }
            for (k, &c) in free.iter().enumerate() {
                j[(r, 10 + k)] = l.b[(r, c)];
            }
        }
        if bounds.step_m.is_some() {
            // The step depends on the start's posture only (where the free
            // foot stands at the exchange).
            for c in 0..10 {
                let (mut p, mut m) = (x, x);
                p[c] += EPSILON;
                m[c] -= EPSILON;
                j[(DIM, c)] = (step_of(model, &p, &u) - step_of(model, &m, &u)) / (2.0 * EPSILON);
            }
        }
        let dz = pseudo_solve(&j, &g);
        for c in 0..10 {
            x[c] -= dz[c];
        }
        for (k, &c) in free.iter().enumerate() {
            u[c / 3][c % 3] -= dz[10 + k];
        }
        clamp(&mut u, &mut fixed);
        done += 1;
    }
    let end = execute_free(model, &x, &u);
    Closed {
        start: x,
        residual: closure(&x, &end),
        height_change_m: end[HEIGHT] - x[HEIGHT],
        commands: u,
        iterations: done,
    }
}

/// 6.3.1's hill climb with a Δ that halves whenever the climb stalls,
/// from `delta_nm` down to `min_delta_nm`.
pub fn linearise_halving(
    model: &Model,
    terrain: &Terrain,
    start: &Walker,
    commands: &[[f64; 3]],
    delta_nm: f64,
    min_delta_nm: f64,
    max_rounds: u64,
) -> Linearised {
    let mut delta = delta_nm;
    let mut c = commands.to_vec();
    let mut all: Option<Linearised> = None;
    loop {
        let l = gaits::linearise(model, terrain, start, &c, delta, max_rounds);
        c.clone_from(&l.commands);
        all = Some(match all {
            None => l,
            Some(a) => Linearised {
                commands: l.commands,
                distance_before: a.distance_before,
                distance_after: l.distance_after,
                rounds: a.rounds + l.rounds,
                tried: a.tried + l.tried,
            },
        });
        delta /= 2.0;
        if delta < min_delta_nm {
            break;
        }
    }
    all.expect("at least one climb")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaits::testing::gait_from_walk;
    use crate::gaits::{Gait, repeat};
    use model::{Integrator, ModelParams};

    fn models() -> [Model; 2] {
        [Integrator::SemiImplicitEuler, Integrator::Exact].map(|integrator| {
            Model::new(ModelParams {
                integrator,
                ..ModelParams::default()
            })
        })
    }

    #[test]
    fn no_torque_of_a_step_moves_the_support_legs_angles_or_rates_at_its_end() {
        let g = gait_from_walk(189, 3);
        for model in models() {
            let l = linearise(&model, &point_of(&g.walker()), &g.commands);
            // 4.1 and 4.4 have no torque: the derivatives are exactly zero.
            assert_eq!(unactuated_torque_gain(&l), 0.0);
            // While the other angles do move with the torques.
            let actuated = (0..l.b.ncols())
                .map(|j| l.b[(4, j)].abs())
                .fold(0.0, f64::max);
            assert!(actuated > 1e-4, "{actuated}");
        }
    }

    #[test]
    fn the_map_is_affine_in_the_angles_rates_and_torques() {
        // A finite step of the linearisation predicts the end to rounding.
        let g = gait_from_walk(189, 3);
        let model = &models()[0];
        let x = point_of(&g.walker());
        let l = linearise(model, &x, &g.commands);
        let mut y = x;
        y[0] += 0.01;
        y[8] -= 0.05;
        let mut u = g.commands.clone();
        u[1][2] += 0.02;
        let end = execute_free(model, &y, &u);
        for (i, e) in end.iter().enumerate().take(10) {
            let predicted = l.end[i] + 0.01 * l.a[(i, 0)] - 0.05 * l.a[(i, 8)] + 0.02 * l.b[(i, 5)];
            assert!((e - predicted).abs() < 1e-8, "{i}: {e} vs {predicted}");
        }
    }

    #[test]
    fn a_prediction_is_the_log_of_the_margin_over_the_log_of_the_growth() {
        assert!((predicted_repeats(2.0, 0.01, 0.64) - 6.0).abs() < 1e-12);
        assert_eq!(predicted_repeats(0.5, 0.01, 0.64), f64::INFINITY);
        assert_eq!(predicted_repeats(2.0, 1.0, 0.5), 0.0);
    }

    #[test]
    fn the_fixed_point_closes_and_repeats_longer_than_torques_alone_can() {
        let model = &models()[0];
        let terrain = Terrain::flat();
        let g = gait_from_walk(189, 3);
        let x = point_of(&g.walker());
        let by_torques = close_by_torques(model, &x, &g.commands, 3);
        let raw = execute_free(model, &x, &g.commands);
        // Torques cannot touch the support leg's residual.
        let left = unactuated(&x, &execute_free(model, &x, &by_torques.commands));
        assert!((left - unactuated(&x, &raw)).abs() < 1e-12);
        assert!(by_torques.residual >= left - 1e-12);
        let f = fixed_point(model, &x, &g.commands, 30, 1e-13);
        assert!(f.residual < 1e-10, "{f:?}");
        assert!(f.height_change_m.abs() < 1e-10);
        let spun = |start: &Point, commands: &[[f64; 3]]| {
            let gait = Gait {
                start: walker_at(start).state,
                commands: commands.to_vec(),
                ..g.clone()
            };
            repeat(model, &terrain, gait.walker(), &gait.commands(), 500).repeats
        };
        assert!(spun(&f.start, &f.commands) > spun(&x, &g.commands));
    }
}
