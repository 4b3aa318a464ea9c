//! The model's parameters: the thesis's constants and every unprinted
//! detail as a named option.

use serde::{Deserialize, Serialize};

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

crate::params! {
    /// When the free foot counts as on the ground.
    #[derive(Copy)]
    pub struct ContactParams {
        /// A support exchange needs the free foot at most this high, m (5 mm).
        exchange_window_m: f64 = 0.005, real(0.0, 0.1);
        /// The free foot may be this far below the ground before it counts as
        /// stepping into it, m (10 mm; the thesis: "1-2 mm below" in plots).
        max_sink_m: f64 = 0.010, real(0.0, 0.1);
        /// Wherever obstacles are crossed (chapters 8-10) the free foot may
        /// pass below the ground by at most this, m (the thesis's 2 mm, 9.4).
        crossing_max_sink_m: f64 = 0.002, real(0.0, 0.1);
    }
}

/// The highest motor code (8.1.2: signals are integers 0 to 9).
pub const MAX_CODE: u8 = 9;

crate::params! {
    /// How the motors' integer signals (8.1.2) map to torques.
    #[derive(Copy, Eq)]
    pub struct TorqueCodes {
        /// The codes of the search's levels -1, 0, +1 (equally spaced): the
        /// middle one is the search's neutral torque, one code step is the
        /// torque step divided by the codes between two levels.
        search_codes: [u8; 3] = [3, 5, 7];
    }
    check(p, c) {
        let [lo, mid, hi] = p.search_codes;
        c.custom(
            "search-codes",
            lo < mid && mid < hi && hi <= MAX_CODE && mid - lo == hi - mid,
            "must be three equally spaced codes lo < mid < hi within 0..9",
        );
    }
}

crate::params! {
    /// When the biped has failed.
    #[derive(Copy)]
    pub struct FailureParams {
        /// Falling: |θ| or |η| beyond this, rad.
        fall_rad: f64 = 0.5, real(0.01, 1.5);
        /// Legs spread too far in roll: |θ - φ| beyond this, rad (Fig. 6.14).
        roll_spread_rad: f64 = 0.5, real(0.01, 3.0);
        /// Free leg pitched beyond this, rad.
        free_leg_rad: f64 = 0.8, real(0.01, 1.5);
    }
}

crate::params! {
    /// Everything the simulator reads.
    #[derive(Copy)]
    pub struct ModelParams {
        /// Time slice, s: 0.04 (thesis 4.2, 6.2.1).
        dt_s: f64 = 0.04, real(1e-4, 1.0);
        /// Leg length P_r + Q_r, m: 0.308 (Fig. 4.2).
        leg_length_m: f64 = 0.308, real(0.01, 10.0);
        /// Half the hip width r, m: 0.0375 (Fig. 4.2).
        hip_half_width_m: f64 = 0.0375, real(0.0, 1.0);
        integrator: Integrator = Integrator::SemiImplicitEuler;
        psi_reading: PsiReading = PsiReading::HipHolds;
        psi_at_exchange: PsiAtExchange = PsiAtExchange::Mirror;
        torques: Torques = Torques::default();
        contact: ContactParams = ContactParams::default(), section;
        failure: FailureParams = FailureParams::default(), section;
        codes: TorqueCodes = TorqueCodes::default(), section;
    }
    check(p, c) {
        for (i, v) in p.torques.neutral_nm.iter().enumerate() {
            c.real(&format!("torques.neutral-nm[{i}]"), *v, -10.0, 10.0);
        }
        for (i, v) in p.torques.step_nm.iter().enumerate() {
            c.real(&format!("torques.step-nm[{i}]"), *v, 0.0, 10.0);
        }
    }
}

impl ModelParams {
    /// The model of record with the crossing sink limit
    /// (`contact.crossing-max-sink-m`): wherever obstacles are crossed
    /// (chapters 8-10) the free foot may pass at most that far below the
    /// ground.
    pub fn crossing(&self) -> ModelParams {
        let mut p = *self;
        p.contact.max_sink_m = p.contact.crossing_max_sink_m;
        p
    }
}

impl ModelParams {
    /// The model of record as a table for the report: every unprinted
    /// detail, its value in this run, and why.
    pub fn record_table(&self) -> crate::base::table::Table {
        let mut t = crate::base::table::Table::new(
            "model-of-record",
            &["option", "value", "thesis", "reading"],
        );
        let [lo, mid, hi] = self.codes.search_codes;
        let per_code = self
            .torques
            .step_nm
            .map(|s| s / f64::from(mid.saturating_sub(lo).max(1)));
        let codes_reading = format!(
            "the thesis's example gait (9.7.3, 7.7.7, ...) uses odd codes only: the levels -1, 0, +1 \
             are {lo}, {mid}, {hi} and code {mid} is the neutral torque of the search that found the gait"
        );
        let per_code_reading = format!(
            "derived, not an option of its own: the torque step (`torques.step-nm`) divided by the \
             {} codes between two levels ({lo}, {mid}, {hi}), linear from 0 to {MAX_CODE}",
            mid.saturating_sub(lo).max(1)
        );
        let rows: [(&str, String, &str, &str); 12] = [
            (
                "integrator",
                format!("{:?}", self.integrator),
                "\"recomputed the position every 0.04 s\"",
                "semi-implicit Euler walked better than the exact step in the prototypes and here (see model-sweep)",
            ),
            (
                "psi-reading",
                format!("{:?}", self.psi_reading),
                "ψ'' = 201 u3 - 201 u2 - 132",
                "as printed ψ sags at every allowed torque; rederived from Fig. 4.2 the support-hip motor holds the body up",
            ),
            (
                "psi-at-exchange",
                format!("{:?}", self.psi_at_exchange),
                "not stated (assumption 7 relaxed)",
                "mirroring keeps the hip geometrically continuous across the exchange",
            ),
            (
                "contact.exchange-window-m",
                format!("{}", self.contact.exchange_window_m),
                "\"both feet touch the ground\"",
                "5 mm: the window all 392 start cells need; a 0.04 s slice moves the foot ~4 mm",
            ),
            (
                "contact.max-sink-m",
                format!("{}", self.contact.max_sink_m),
                "the foot ends 1-2 mm below the surface in plots",
                "10 mm: random command sequences survive long enough for weights above 1.5 (figures 5.2-5.5)",
            ),
            (
                "contact.crossing-max-sink-m",
                format!("{}", self.contact.crossing_max_sink_m),
                "feet end \"slightly (1mm or 2mm) under the surface\" (9.4)",
                "2 mm: wherever obstacles are crossed (chapters 8-10) the free foot may pass at most this far below the ground",
            ),
            (
                "codes.search-codes",
                format!("{lo}, {mid}, {hi}"),
                "signals are integers 0-9 (8.1.2); which codes the search's levels are is not printed",
                &codes_reading,
            ),
            (
                "codes.torque-per-code-nm (derived)",
                format!("{per_code:?}"),
                "\"translated into specific torques\"; \"one unit\" (8.1.1) not printed",
                &per_code_reading,
            ),
            (
                "failure.fall-rad",
                format!("{}", self.failure.fall_rad),
                "falling",
                "|θ| or |η| beyond 0.5 rad",
            ),
            (
                "failure.roll-spread-rad",
                format!("{}", self.failure.roll_spread_rad),
                "legs spread too far in roll (Fig. 6.14)",
                "|θ - φ| beyond 0.5 rad",
            ),
            (
                "failure.free-leg-rad",
                format!("{}", self.failure.free_leg_rad),
                "not stated",
                "|ζ| beyond 0.8 rad",
            ),
            (
                "torques",
                format!(
                    "neutral {:?}, step {:?}",
                    self.torques.neutral_nm, self.torques.step_nm
                ),
                "u1 0.1±0.05, u2 0.6±0.15, u3 0±0.05 N m",
                "as printed; gaitfarm's search may centre them (its own option)",
            ),
        ];
        for (o, v, th, why) in rows {
            t.push(vec![o.into(), v.into(), th.into(), why.into()]);
        }
        t
    }
}
