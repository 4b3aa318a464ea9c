//! The model's parameters: the thesis's constants and every unprinted
//! detail as a named option.

use serde::{Deserialize, Serialize};

use crate::manifest::Checker;

/// How a 0.04 s slice is integrated with the command held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// v += a(q) dt, then q += v dt. The thesis only says it "recomputed
    /// the position every 0.04 s".
    SemiImplicitEuler,
    /// The exact zero-order-hold discretisation (matrix exponential).
    Exact,
}

/// The sign reading of equation 4.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PsiReading {
    /// ψ'' = 201 u2 - 201 u3 - 132: the support-hip motor holds the body up.
    HipHolds,
    /// ψ'' = 201 u3 - 201 u2 - 132, as printed.
    AsPrinted,
}

/// What happens to ψ at a support exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PsiAtExchange {
    /// ψ := -ψ, ψ' := -ψ' (the hip seen from the new support leg).
    Mirror,
    /// ψ and ψ' unchanged.
    Keep,
}

/// Neutral torque and step per motor (thesis 6.2.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Torques {
    /// Neutral torques of u1, u2, u3 in N m: 0.1, 0.6, 0.0.
    pub neutral_nm: [f64; 3],
    /// Change per motor in N m: 0.05, 0.15, 0.05.
    pub step_nm: [f64; 3],
}

impl Default for Torques {
    fn default() -> Self {
        Torques {
            neutral_nm: [0.1, 0.6, 0.0],
            step_nm: [0.05, 0.15, 0.05],
        }
    }
}

/// When the free foot counts as on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ContactParams {
    /// A support exchange needs the free foot at most this high, m (5 mm).
    pub exchange_window_m: f64,
    /// The free foot may be this far below the ground before it counts as
    /// stepping into it, m (10 mm; the thesis: "1-2 mm below" in plots).
    pub max_sink_m: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            exchange_window_m: 0.005,
            max_sink_m: 0.010,
        }
    }
}

/// When the biped has failed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct FailureParams {
    /// Falling: |θ| or |η| beyond this, rad.
    pub fall_rad: f64,
    /// Legs spread too far in roll: |θ - φ| beyond this, rad (Fig. 6.14).
    pub roll_spread_rad: f64,
    /// Free leg pitched beyond this, rad.
    pub free_leg_rad: f64,
}

impl Default for FailureParams {
    fn default() -> Self {
        FailureParams {
            fall_rad: 0.5,
            roll_spread_rad: 0.5,
            free_leg_rad: 0.8,
        }
    }
}

/// Everything the simulator reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ModelParams {
    /// Time slice, s: 0.04 (thesis 4.2, 6.2.1).
    pub dt_s: f64,
    /// Leg length P_r + Q_r, m: 0.308 (Fig. 4.2).
    pub leg_length_m: f64,
    /// Half the hip width r, m: 0.0375 (Fig. 4.2).
    pub hip_half_width_m: f64,
    pub integrator: Integrator,
    pub psi_reading: PsiReading,
    pub psi_at_exchange: PsiAtExchange,
    pub torques: Torques,
    pub contact: ContactParams,
    pub failure: FailureParams,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            dt_s: 0.04,
            leg_length_m: 0.308,
            hip_half_width_m: 0.0375,
            integrator: Integrator::SemiImplicitEuler,
            psi_reading: PsiReading::HipHolds,
            psi_at_exchange: PsiAtExchange::Mirror,
            torques: Torques::default(),
            contact: ContactParams::default(),
            failure: FailureParams::default(),
        }
    }
}

impl ModelParams {
    pub(crate) fn check(&self, c: &mut Checker) {
        c.real("dt-s", self.dt_s, 1e-4, 1.0);
        c.real("leg-length-m", self.leg_length_m, 0.01, 10.0);
        c.real("hip-half-width-m", self.hip_half_width_m, 0.0, 1.0);
        for (i, v) in self.torques.neutral_nm.iter().enumerate() {
            c.real(&format!("torques.neutral-nm[{i}]"), *v, -10.0, 10.0);
        }
        for (i, v) in self.torques.step_nm.iter().enumerate() {
            c.real(&format!("torques.step-nm[{i}]"), *v, 0.0, 10.0);
        }
        c.real(
            "contact.exchange-window-m",
            self.contact.exchange_window_m,
            0.0,
            0.1,
        );
        c.real("contact.max-sink-m", self.contact.max_sink_m, 0.0, 0.1);
        c.real("failure.fall-rad", self.failure.fall_rad, 0.01, 1.5);
        c.real(
            "failure.roll-spread-rad",
            self.failure.roll_spread_rad,
            0.01,
            3.0,
        );
        c.real("failure.free-leg-rad", self.failure.free_leg_rad, 0.01, 1.5);
    }
}
