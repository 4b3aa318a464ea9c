//! Where the feet and the hip are, in the support leg's frame: the support
//! foot at the origin, x forward (pitch), y from the support hip toward the
//! free hip (roll), z up. Angles are absolute (from the vertical); the
//! dynamics (φ'' = 50.9 θ - 50 φ: a leg hanging from an accelerating hip)
//! point to that reading.

use super::params::ModelParams;
use super::state::BipedState;

/// Positions of interest, m, in the support leg's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Support hip above the support foot: L cos θ cos η.
    pub hip_height: f64,
    /// Support hip ahead of the support foot: L sin η.
    pub hip_x: f64,
    /// Support hip toward the free side: L sin θ.
    pub hip_y: f64,
    /// Free foot ahead of the support foot: L (sin η - sin ζ).
    pub foot_x: f64,
    /// Free foot toward the free side: L sin θ + 2r cos ψ - L sin φ.
    pub foot_y: f64,
    /// Free foot above the support foot:
    /// L (cos θ cos η - cos φ cos ζ) + 2r sin ψ.
    pub foot_z: f64,
}

impl Kinematics {
    pub fn of(p: &ModelParams, s: &BipedState) -> Kinematics {
        Self::of_sin_cos(p, s.q.map(f64::sin_cos))
    }

    /// [`Kinematics::of`] from the (sin, cos) of the five angles.
    pub fn of_sin_cos(p: &ModelParams, sin_cos: [(f64, f64); 5]) -> Kinematics {
        let l = p.leg_length_m;
        let r2 = 2.0 * p.hip_half_width_m;
        let [theta, psi, phi, eta, zeta] = sin_cos;
        let hip_height = l * theta.1 * eta.1;
        Kinematics {
            hip_height,
            hip_x: l * eta.0,
            hip_y: l * theta.0,
            foot_x: l * (eta.0 - zeta.0),
            foot_y: l * theta.0 + r2 * psi.1 - l * phi.0,
            foot_z: hip_height + r2 * psi.0 - l * phi.1 * zeta.1,
        }
    }
}

/// The (sin, cos) of the angles of states that share most of them, each
/// distinct angle computed once. The 27 successors of one state share θ
/// and η (no motor moves them, 4.1 and 4.4); φ and ζ take three values
/// and ψ nine, so 17 `sin_cos` serve where 135 were called. A repeated
/// angle is found by its bits, so the result is exactly `f64::sin_cos`'s.
#[derive(Debug, Clone)]
pub struct SinCosMemo {
    seen: [[(u64, (f64, f64)); SinCosMemo::SLOTS]; 5],
    len: [usize; 5],
}

impl Default for SinCosMemo {
    fn default() -> Self {
        SinCosMemo {
            seen: [[(0, (0.0, 0.0)); Self::SLOTS]; 5],
            len: [0; 5],
        }
    }
}

impl SinCosMemo {
    /// Distinct values kept per angle; beyond them an angle is computed
    /// every time.
    const SLOTS: usize = 9;

    /// (sin, cos) of each of `q`'s angles.
    pub fn of(&mut self, q: &[f64; 5]) -> [(f64, f64); 5] {
        std::array::from_fn(|i| {
            let bits = q[i].to_bits();
            let seen = &mut self.seen[i];
            let len = &mut self.len[i];
            if let Some((_, sc)) = seen[..*len].iter().find(|(b, _)| *b == bits) {
                return *sc;
            }
            let sc = q[i].sin_cos();
            if *len < Self::SLOTS {
                seen[*len] = (bits, sc);
                *len += 1;
            }
            sc
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_symmetric_stance_has_both_feet_on_the_ground() {
        let p = ModelParams::default();
        // Legs parallel in roll, scissored symmetrically in pitch.
        let s = BipedState::at_rest([0.05, 0.0, 0.05, 0.1, -0.1]);
        let k = Kinematics::of(&p, &s);
        assert!(k.foot_z.abs() < 1e-12, "{}", k.foot_z);
        assert!((k.foot_y - 2.0 * p.hip_half_width_m).abs() < 1e-12);
        assert!((k.foot_x - 2.0 * p.leg_length_m * 0.1f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn raising_the_free_hip_raises_the_free_foot() {
        let p = ModelParams::default();
        let lo = Kinematics::of(&p, &BipedState::at_rest([0.0; 5]));
        let hi = Kinematics::of(&p, &BipedState::at_rest([0.0, 0.1, 0.0, 0.0, 0.0]));
        assert!(hi.foot_z > lo.foot_z + 0.007);
    }

    #[test]
    fn the_memo_gives_exactly_what_sin_cos_gives() {
        let mut m = SinCosMemo::default();
        // More distinct values than slots, repeats among them.
        for k in 0..40 {
            let q = [
                0.1,
                0.01 * f64::from(k % 13),
                -0.2,
                0.3 * f64::from(k),
                0.05,
            ];
            let want = q.map(f64::sin_cos);
            assert_eq!(m.of(&q), want);
        }
    }
}
