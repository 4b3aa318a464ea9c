//! Equations 4.1-4.5, time slices and the support exchange 4.6-4.9.

use nalgebra::{SMatrix, SVector};
use rand::Rng;

use super::params::{Integrator, ModelParams, PsiAtExchange, PsiReading};
use super::state::{BipedState, Command};

/// Small disturbances of the ideal model (thesis 4.2, 7.3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbance {
    /// Each motor's torque is offset by a uniform draw in ±this, N m.
    pub command_noise_nm: f64,
    /// Each angle is offset by a uniform draw in ±this after a slice, rad.
    pub joint_noise_rad: f64,
    /// The robot is this much "more responsive": after every slice all
    /// rates are scaled by 1 + responsiveness (7.3; -0.2..0.2).
    pub responsiveness: f64,
}

/// Faulty perception (7.3): what a controller sees is the true state plus
/// fixed offsets of the angles (rad) and rates (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Perception {
    pub angle_offsets: [f64; 5],
    pub rate_offsets: [f64; 5],
}

impl Perception {
    /// The state as perceived.
    pub fn perceive(&self, s: &BipedState) -> BipedState {
        let mut p = *s;
        for (q, o) in p.q.iter_mut().zip(&self.angle_offsets) {
            *q += o;
        }
        for (v, o) in p.v.iter_mut().zip(&self.rate_offsets) {
            *v += o;
        }
        p
    }
}

/// The Biper3 model: parameters plus the precomputed exact discretisation.
#[derive(Debug, Clone)]
pub struct Model {
    params: ModelParams,
    /// q'' = K q + B u + c.
    k: SMatrix<f64, 5, 5>,
    b: SMatrix<f64, 5, 3>,
    c: SVector<f64, 5>,
    /// Exact step: x' = phi x + gamma [u; 1].
    phi: SMatrix<f64, 10, 10>,
    gamma: SMatrix<f64, 10, 4>,
}

impl Model {
    pub fn new(params: ModelParams) -> Model {
        let mut k = SMatrix::<f64, 5, 5>::zeros();
        let mut b = SMatrix::<f64, 5, 3>::zeros();
        let mut c = SVector::<f64, 5>::zeros();
        // 4.1: θ'' = 34 θ
        k[(0, 0)] = 34.0;
        // 4.2: ψ'' = ±201 (u2 - u3) - 132
        let s = match params.psi_reading {
            PsiReading::HipHolds => 1.0,
            PsiReading::AsPrinted => -1.0,
        };
        b[(1, 1)] = 201.0 * s;
        b[(1, 2)] = -201.0 * s;
        c[1] = -132.0;
        // 4.3: φ'' = 50.9 θ - 50 φ + 203 u3
        k[(2, 0)] = 50.9;
        k[(2, 2)] = -50.0;
        b[(2, 2)] = 203.0;
        // 4.4: η'' = 37.4 η
        k[(3, 3)] = 37.4;
        // 4.5: ζ'' = 57.7 η - 56.1 ζ + 131 u1
        k[(4, 3)] = 57.7;
        k[(4, 4)] = -56.1;
        b[(4, 0)] = 131.0;

        let mut m = SMatrix::<f64, 14, 14>::zeros();
        for i in 0..5 {
            m[(i, 5 + i)] = 1.0;
            for j in 0..5 {
                m[(5 + i, j)] = k[(i, j)];
            }
            for j in 0..3 {
                m[(5 + i, 10 + j)] = b[(i, j)];
            }
            m[(5 + i, 13)] = c[i];
        }
        let e = (m * params.dt_s).exp();
        let phi = e.fixed_view::<10, 10>(0, 0).into_owned();
        let gamma = e.fixed_view::<10, 4>(0, 10).into_owned();
        Model {
            params,
            k,
            b,
            c,
            phi,
            gamma,
        }
    }

    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// The 27 commands of this model's torques.
    pub fn commands(&self) -> [Command; 27] {
        Command::all(&self.params.torques)
    }

    pub fn neutral(&self) -> Command {
        Command::neutral(&self.params.torques)
    }

    /// The angular accelerations at `s` under `u`, rad/s².
    pub fn acceleration(&self, s: &BipedState, u: Command) -> [f64; 5] {
        let q = SVector::<f64, 5>::from(s.q);
        let u = SVector::<f64, 3>::from(u.u);
        (self.k * q + self.b * u + self.c).into()
    }

    /// One time slice with the command held.
    pub fn step(&self, s: &BipedState, u: Command) -> BipedState {
        match self.params.integrator {
            Integrator::SemiImplicitEuler => {
                let a = self.acceleration(s, u);
                let dt = self.params.dt_s;
                let mut n = *s;
                for ((q, v), a) in n.q.iter_mut().zip(&mut n.v).zip(a) {
                    *v += a * dt;
                    *q += *v * dt;
                }
                n
            }
            Integrator::Exact => {
                let x = SVector::<f64, 10>::from(s.to_array());
                let w = SVector::<f64, 4>::new(u.u[0], u.u[1], u.u[2], 1.0);
                BipedState::from_array((self.phi * x + self.gamma * w).into())
            }
        }
    }

    /// One slice under a disturbance; `rng` supplies the noise.
    pub fn step_disturbed(
        &self,
        s: &BipedState,
        mut u: Command,
        d: &Disturbance,
        rng: &mut impl Rng,
    ) -> BipedState {
        if d.command_noise_nm > 0.0 {
            for m in &mut u.u {
                *m += rng.random_range(-d.command_noise_nm..=d.command_noise_nm);
            }
        }
        let mut n = self.step(s, u);
        if d.joint_noise_rad > 0.0 {
            for q in &mut n.q {
                *q += rng.random_range(-d.joint_noise_rad..=d.joint_noise_rad);
            }
        }
        if d.responsiveness != 0.0 {
            for v in &mut n.v {
                *v *= 1.0 + d.responsiveness;
            }
        }
        n
    }

    /// The support exchange (4.6-4.9, assumption 8 for the rates; ψ as
    /// [`PsiAtExchange`] says).
    pub fn exchange(&self, s: &BipedState) -> BipedState {
        let [theta, psi, phi, eta, zeta] = s.q;
        let [dtheta, dpsi, _dphi, deta, _dzeta] = s.v;
        let (psi, dpsi) = match self.params.psi_at_exchange {
            PsiAtExchange::Mirror => (-psi, -dpsi),
            PsiAtExchange::Keep => (psi, dpsi),
        };
        BipedState {
            q: [-phi, psi, -theta, zeta, eta],
            v: [-dtheta, dpsi, -dtheta, deta, deta],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(integrator: Integrator) -> Model {
        Model::new(ModelParams {
            integrator,
            ..ModelParams::default()
        })
    }

    #[test]
    fn theta_alone_grows_as_cosh_sqrt34_t() {
        let m = model(Integrator::Exact);
        let mut s = BipedState::at_rest([0.01, 0.0, 0.0, 0.0, 0.0]);
        for n in 1..=10 {
            s = m.step(&s, m.neutral());
            let t = 0.04 * f64::from(n);
            let expected = 0.01 * (34f64.sqrt() * t).cosh();
            assert!(
                (s.q[0] - expected).abs() < 1e-12,
                "slice {n}: {} vs {expected}",
                s.q[0]
            );
        }
    }

    #[test]
    fn semi_implicit_euler_tracks_the_exact_step_over_one_slice() {
        let e = model(Integrator::Exact);
        let s = model(Integrator::SemiImplicitEuler);
        let x = BipedState {
            q: [0.05, 0.1, -0.1, 0.05, -0.05],
            v: [0.1, -0.2, 0.3, 0.1, 0.0],
        };
        let (a, b) = (e.step(&x, e.neutral()), s.step(&x, s.neutral()));
        let acc = e.acceleration(&x, e.neutral());
        for (i, acc) in acc.iter().enumerate() {
            // Semi-implicit Euler overshoots the exact step by about a dt²/2.
            let bound = 0.6 * acc.abs() * 0.04f64.powi(2) + 1e-6;
            assert!(
                (a.q[i] - b.q[i]).abs() < bound,
                "joint {i}: {} vs {}",
                a.q[i],
                b.q[i]
            );
        }
    }

    #[test]
    fn the_neutral_command_keeps_psi_acceleration_small() {
        let m = model(Integrator::Exact);
        let a = m.acceleration(&BipedState::default(), m.neutral());
        // 201 * 0.6 - 132 = -11.4 rad/s², against ±30..50 of the other commands.
        assert!(a[1].abs() < 12.0, "{}", a[1]);
        let extremes: Vec<f64> = m
            .commands()
            .iter()
            .map(|&u| m.acceleration(&BipedState::default(), u)[1])
            .collect();
        let spread = extremes.iter().cloned().fold(f64::MIN, f64::max)
            - extremes.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 7.0 * a[1].abs());
    }

    #[test]
    fn responsiveness_scales_every_rate_and_perception_offsets_only_what_is_seen() {
        let m = model(Integrator::Exact);
        let s = BipedState {
            q: [0.05, 0.1, -0.1, 0.05, -0.07],
            v: [0.1, -0.2, 0.3, 0.4, 0.0],
        };
        let mut rng = crate::base::rng::unit_rng(1, "dyn", "t", 0);
        let plain = m.step(&s, m.neutral());
        let d = Disturbance {
            responsiveness: 0.1,
            ..Disturbance::default()
        };
        let fast = m.step_disturbed(&s, m.neutral(), &d, &mut rng);
        for i in 0..5 {
            assert!((fast.v[i] - 1.1 * plain.v[i]).abs() < 1e-12);
            assert_eq!(fast.q[i], plain.q[i]);
        }
        let p = Perception {
            angle_offsets: [0.01; 5],
            rate_offsets: [0.0; 5],
        };
        let seen = p.perceive(&s);
        assert!((seen.q[0] - 0.06).abs() < 1e-12);
        assert_eq!(seen.v, s.v);
    }

    #[test]
    fn the_exchange_applied_twice_restores_the_angles() {
        let m = model(Integrator::Exact);
        let s = BipedState {
            q: [0.05, 0.1, -0.1, 0.05, -0.07],
            v: [0.1, -0.2, 0.3, 0.4, 0.0],
        };
        let twice = m.exchange(&m.exchange(&s));
        assert_eq!(twice.q, s.q);
        // Rates follow assumption 8: renaming, so only the support leg's survive.
        assert_eq!(twice.v[0], s.v[0]);
        assert_eq!(twice.v[3], s.v[3]);
    }

    #[test]
    fn the_exchange_renames_as_equations_4_6_to_4_9() {
        let m = model(Integrator::Exact);
        let s = BipedState {
            q: [0.05, 0.1, -0.1, 0.05, -0.07],
            v: [0.1, -0.2, 0.3, 0.4, 0.0],
        };
        let n = m.exchange(&s);
        assert_eq!(n.q, [0.1, -0.1, -0.05, -0.07, 0.05]);
        assert_eq!(n.v, [-0.1, 0.2, -0.1, 0.4, 0.4]);
    }
}
