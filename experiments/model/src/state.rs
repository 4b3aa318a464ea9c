//! The biped's state and commands.

use serde::{Deserialize, Serialize};

use super::params::Torques;

/// The five angles of Fig. 4.1, in the thesis's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Joint {
    /// θ: support-leg roll.
    Theta = 0,
    /// ψ: hip roll (about the support hip; ψ > 0 raises the free hip).
    Psi = 1,
    /// φ: free-leg roll.
    Phi = 2,
    /// η: support-leg pitch (> 0: the hip is ahead of the support foot).
    Eta = 3,
    /// ζ: free-leg pitch (> 0: the hip is ahead of the free foot).
    Zeta = 4,
}

impl Joint {
    pub const ALL: [Joint; 5] = [
        Joint::Theta,
        Joint::Psi,
        Joint::Phi,
        Joint::Eta,
        Joint::Zeta,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Joint::Theta => "theta",
            Joint::Psi => "psi",
            Joint::Phi => "phi",
            Joint::Eta => "eta",
            Joint::Zeta => "zeta",
        }
    }
}

/// Angles (rad) and rates (rad/s) of the biped, in the support leg's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BipedState {
    /// θ, ψ, φ, η, ζ in rad.
    pub q: [f64; 5],
    /// Their rates in rad/s.
    pub v: [f64; 5],
}

impl BipedState {
    /// A posture at rest.
    pub const fn at_rest(q: [f64; 5]) -> Self {
        BipedState { q, v: [0.0; 5] }
    }
    pub fn angle(&self, j: Joint) -> f64 {
        self.q[j as usize]
    }
    pub fn rate(&self, j: Joint) -> f64 {
        self.v[j as usize]
    }
    /// The 10 numbers in the order θ ψ φ η ζ θ' ψ' φ' η' ζ'.
    pub fn to_array(&self) -> [f64; 10] {
        let mut a = [0.0; 10];
        a[..5].copy_from_slice(&self.q);
        a[5..].copy_from_slice(&self.v);
        a
    }
    pub fn from_array(a: [f64; 10]) -> Self {
        let mut s = BipedState::default();
        s.q.copy_from_slice(&a[..5]);
        s.v.copy_from_slice(&a[5..]);
        s
    }
}

/// Motor torques u1 (free-leg pitch), u2 (hip roll), u3 (free-leg roll), N m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    pub u: [f64; 3],
}

impl Command {
    /// The command of levels `l` (each -1, 0 or +1) around the neutral torques.
    pub fn from_levels(t: &Torques, l: [i8; 3]) -> Self {
        let mut u = [0.0; 3];
        for m in 0..3 {
            u[m] = t.neutral_nm[m] + f64::from(l[m]) * t.step_nm[m];
        }
        Command { u }
    }

    /// The neutral command (0.1, 0.6, 0.0 N m in the thesis).
    pub fn neutral(t: &Torques) -> Self {
        Command { u: t.neutral_nm }
    }

    /// The 27 commands of thesis 6.2.1, in a fixed order (u1 slowest).
    pub fn all(t: &Torques) -> [Command; 27] {
        let mut out = [Command::default(); 27];
        let mut i = 0;
        for a in -1..=1 {
            for b in -1..=1 {
                for c in -1..=1 {
                    out[i] = Command::from_levels(t, [a, b, c]);
                    i += 1;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_27_distinct_commands_including_neutral() {
        let t = Torques::default();
        let all = Command::all(&t);
        assert!(all.contains(&Command::neutral(&t)));
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a, b);
            }
        }
        for (a, b) in all[0].u.iter().zip([0.05, 0.45, -0.05]) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
