//! 7.3's faults as parameters: the sweeps of responsiveness and
//! perception error, and the tolerance a sweep shows. Shared by
//! `robustness` (the thesis's controllers) and `gaitfarm_control`'s
//! `hold` (gaitfarm's controller, per gait).

use serde::{Deserialize, Serialize};

use model::base::check::Checker;

/// Evenly spaced values from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Sweep {
    pub from: f64,
    pub to: f64,
    pub points: u64,
}

impl Sweep {
    pub fn values(&self) -> Vec<f64> {
        let n = self.points.max(1);
        (0..n)
            .map(|i| {
                if n == 1 {
                    self.from
                } else {
                    self.from + (self.to - self.from) * i as f64 / (n - 1) as f64
                }
            })
            .collect()
    }
    fn check(&self, c: &mut Checker, field: &str, limit: f64) {
        c.interval(field, [self.from, self.to], -limit, limit);
        c.count(&format!("{field}.points"), self.points, 1, 1000);
    }
}

model::params! {
    pub struct RobustnessParams {
        /// X: all rates are scaled by 1 + X after every slice (7.3: -20%..20%).
        responsiveness: Sweep = Sweep { from: -0.2, to: 0.2, points: 21, };
        /// Offsets added to every perceived angle, rad.
        perception_offset_rad: Sweep = Sweep { from: -0.05, to: 0.05, points: 21, };
        /// gaitfarm's controllers, per gait: noisy senses, at every slice
        /// every perceived angle offset by an independent uniform draw in
        /// ± x rad, and every rate in ± `rate-noise-per-angle` × x rad/s.
        sense_noise_rad: Sweep = Sweep { from: 0.0025, to: 0.02, points: 8, };
        rate_noise_per_angle: f64 = 10.0, real(0.0, 1000.0);
        /// gaitfarm's controllers, per gait: the responsiveness error drawn
        /// anew at every slice, uniform in ± x.
        random_responsiveness: Sweep = Sweep { from: 0.02, to: 0.2, points: 10, };
        /// Trials (seeds) per point of the two random sweeps.
        noise_seeds: u64 = 20, count(1, 1000);
        /// The noisy senses every gait is held under for
        /// `[gaitfarm-control] hold-repetitions` executions, each of those
        /// seeds (angles ± this, rad; rates ± `rate-noise-per-angle` × this).
        held_noise_rad: f64 = 0.01, real(0.0, 0.5);
    }
    check(p, c) {
        p.responsiveness.check(c, "responsiveness", 0.9);
        p.perception_offset_rad
            .check(c, "perception-offset-rad", 0.5);
        p.sense_noise_rad.check(c, "sense-noise-rad", 0.5);
        p.random_responsiveness
            .check(c, "random-responsiveness", 0.9);
    }
}

/// The largest |x| such that every swept point with |x'| <= |x| survived
/// at least `base` executions; 0 when the smallest fails.
pub fn tolerance(points: &[(f64, u64)], base: u64) -> f64 {
    // Sizes to 1e-9, so that +x and -x of a computed sweep meet.
    let mut by_size: Vec<(f64, u64)> = points
        .iter()
        .map(|&(x, r)| ((x.abs() * 1e9).round() / 1e9, r))
        .collect();
    by_size.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = 0.0;
    let mut i = 0;
    while i < by_size.len() {
        // All points of one size must pass together.
        let size = by_size[i].0;
        let mut j = i;
        let mut ok = true;
        while j < by_size.len() && by_size[j].0 == size {
            ok &= by_size[j].1 >= base;
            j += 1;
        }
        if !ok {
            break;
        }
        best = size;
        i = j;
    }
    best
}
