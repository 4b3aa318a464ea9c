//! gaitfarm's state estimator (a departure from chapter 7): a Kalman
//! filter on the slices, so that the step-to-step controller acts on
//! estimates of the angles and rates, not on raw readings.
//!
//! A slice (4.1-4.5) and the exchange (4.6-4.9) are linear in the angles
//! and rates, so the filter predicts each slice with the model itself
//! under the torques applied, and its covariance with the slice's and the
//! exchange's Jacobians. Every reading (one per slice, and one before each
//! exchange) is taken with the periodic steady-state gain of that point of
//! the execution: the covariance cycle is iterated until its gains
//! converge, once per walk. The readings' noise is taken as uniform in
//! ± `angle-noise-rad` and ± `rate-noise-rad-s` (variance a²/3), the
//! model's per slice as Gaussian of standard deviation
//! `process-angle-rad` and `process-rate-rad-s` (what the model does not
//! know: the robot's responsiveness error, for one).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use model::{BipedState, Command, Model};

type M10 = SMatrix<f64, 10, 10>;
type V10 = SVector<f64, 10>;

/// What the estimator assumes of the readings and of the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct EstimatorParams {
    /// Each reading's angles are off by up to ± this, rad ...
    pub angle_noise_rad: f64,
    /// ... and its rates by up to ± this, rad/s.
    pub rate_noise_rad_s: f64,
    /// The model's error per slice: angles, rad, and rates, rad/s (one
    /// standard deviation).
    pub process_angle_rad: f64,
    pub process_rate_rad_s: f64,
}

/// The filter of one walk: its gains and its estimate.
#[derive(Debug, Clone)]
pub struct Estimator {
    /// The gain of the reading before each exchange ...
    before: M10,
    /// ... and of the reading before each slice.
    slices: Vec<M10>,
    estimate: Option<V10>,
}

/// The Jacobian of a linear map of the 10 angles and rates (exact up to
/// rounding), by central differences at rest.
fn jacobian(f: impl Fn(&BipedState) -> BipedState) -> M10 {
    let h = 1e-6;
    let mut j = M10::zeros();
    for c in 0..10 {
        let (mut p, mut m) = ([0.0; 10], [0.0; 10]);
        p[c] = h;
        m[c] = -h;
        let (fp, fm) = (
            f(&BipedState::from_array(p)).to_array(),
            f(&BipedState::from_array(m)).to_array(),
        );
        for r in 0..10 {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j
}

fn vector(s: &BipedState) -> V10 {
    V10::from_column_slice(&s.to_array())
}

fn state(v: &V10) -> BipedState {
    let mut a = [0.0; 10];
    a.copy_from_slice(v.as_slice());
    BipedState::from_array(a)
}

impl Estimator {
    /// The filter for executions of `slices` slices on `model`.
    pub fn design(model: &Model, slices: usize, p: &EstimatorParams) -> Estimator {
        let step = jacobian(|s| model.step(s, Command { u: [0.0; 3] }));
        let exchange = jacobian(|s| model.exchange(s));
        let diagonal = |angle: f64, rate: f64| {
            M10::from_diagonal(&V10::from_fn(|i, _| if i < 5 { angle } else { rate }))
        };
        let r = diagonal(
            p.angle_noise_rad.powi(2) / 3.0,
            p.rate_noise_rad_s.powi(2) / 3.0,
        );
        let q = diagonal(p.process_angle_rad.powi(2), p.process_rate_rad_s.powi(2));
        // A reading's gain and the covariance after it (Joseph form, for
        // symmetry).
        let read = |c: &M10| -> (M10, M10) {
            let k = match (c + r).try_inverse() {
                Some(inv) => c * inv,
                None => M10::zeros(),
            };
            let i = M10::identity() - k;
            (k, i * c * i.transpose() + k * r * k.transpose())
        };
        let mut c = r;
        let mut before = M10::zeros();
        let mut gains = vec![M10::zeros(); slices];
        for _ in 0..10_000 {
            let last = before;
            let (k, after) = read(&c);
            before = k;
            c = exchange * after * exchange.transpose();
            for g in &mut gains {
                let (k, after) = read(&c);
                *g = k;
                c = step * after * step.transpose() + q;
            }
            if (before - last).norm() <= 1e-12 {
                break;
            }
        }
        Estimator {
            before,
            slices: gains,
            estimate: None,
        }
    }

    /// The estimate after the reading `y` before an exchange (the first
    /// reading is taken as it is).
    pub fn read_before_exchange(&mut self, y: &BipedState) -> BipedState {
        let gain = self.before;
        self.update(&gain, y)
    }

    /// The estimate after the reading `y` before slice `k`.
    pub fn read_slice(&mut self, k: usize, y: &BipedState) -> BipedState {
        let gain = self.slices.get(k).copied().unwrap_or_else(M10::identity);
        self.update(&gain, y)
    }

    fn update(&mut self, gain: &M10, y: &BipedState) -> BipedState {
        let y = vector(y);
        let x = match self.estimate {
            Some(x) => x + gain * (y - x),
            None => y,
        };
        self.estimate = Some(x);
        state(&x)
    }

    /// The estimate through the exchange.
    pub fn exchange(&mut self, model: &Model) {
        if let Some(x) = self.estimate {
            self.estimate = Some(vector(&model.exchange(&state(&x))));
        }
    }

    /// The estimate through one slice under torques `u`.
    pub fn predict(&mut self, model: &Model, u: Command) {
        if let Some(x) = self.estimate {
            self.estimate = Some(vector(&model.step(&state(&x), u)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> EstimatorParams {
        EstimatorParams {
            angle_noise_rad: 0.01,
            rate_noise_rad_s: 0.1,
            process_angle_rad: 1e-4,
            process_rate_rad_s: 1e-3,
        }
    }

    /// Noise-free readings of a state the model predicts exactly leave the
    /// estimate on the state: the filter adds no error of its own.
    #[test]
    fn exact_readings_of_a_predicted_walk_are_kept() {
        let model = Model::new(model::ModelParams::default());
        let mut e = Estimator::design(&model, 5, &params());
        let mut s = BipedState::at_rest([0.05, 0.0, -0.05, 0.02, -0.02]);
        let u = Command {
            u: [0.01, -0.02, 0.0],
        };
        e.read_before_exchange(&s);
        e.exchange(&model);
        s = model.exchange(&s);
        for k in 0..5 {
            let x = e.read_slice(k, &s);
            for (a, b) in x.to_array().iter().zip(s.to_array()) {
                assert!((a - b).abs() < 1e-12, "{x:?} {s:?}");
            }
            e.predict(&model, u);
            s = model.step(&s, u);
        }
    }

    /// The gains weigh a reading less than fully and more than not at all,
    /// and a noisy reading moves the estimate less than the noise.
    #[test]
    fn a_noisy_reading_moves_the_estimate_by_part_of_its_error() {
        let model = Model::new(model::ModelParams::default());
        let e = Estimator::design(&model, 5, &params());
        for g in std::iter::once(&e.before).chain(&e.slices) {
            for i in 0..10 {
                assert!(g[(i, i)] > 0.0 && g[(i, i)] < 1.0, "{g}");
            }
        }
        let mut e = e;
        let s = BipedState::at_rest([0.05, 0.0, -0.05, 0.02, -0.02]);
        e.read_slice(0, &s);
        let mut y = s;
        y.q[0] += 0.01;
        let x = e.read_slice(1, &y);
        assert!(x.q[0] > s.q[0] && x.q[0] < y.q[0], "{x:?}");
    }
}
