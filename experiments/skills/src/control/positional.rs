//! 7.2's positional controller: the free foot's height and forward position
//! and the hip's sideways position, corrected from a look-up table of their
//! own (measured by chapter 7's `positional-control` experiment).

use serde::{Deserialize, Serialize};

use super::{Action, Controller, Quantity, Rule};

/// A tolerance per position, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct PositionTolerances {
    pub foot_height: f64,
    pub hip_y: f64,
    pub foot_x: f64,
}

model::params! {
    pub struct PositionalControlParams {
        /// Θ per position (7.2: 2 mm foot height, 1 mm hip y, 1.5 mm foot x).
        tolerance_m: PositionTolerances = PositionTolerances { foot_height: 0.002, hip_y: 0.001, foot_x: 0.0015, };
        /// The fixed correction (7.2: ±0.01 N m).
        correction_nm: f64 = 0.01, real(0.0, 1.0);
        /// Random states the positional look-up table is measured in.
        lookup_states: u64 = 400, count(1, 10_000_000);
        /// A motor whose mean effect on a position is below this (m per N m
        /// over one slice) does not move it.
        min_effect_m_per_nm: f64 = 1e-6, real(0.0, 1.0);
    }
    check(p, c) {
        let t = &p.tolerance_m;
        for (name, v) in [
            ("foot-height", t.foot_height),
            ("hip-y", t.hip_y),
            ("foot-x", t.foot_x),
        ] {
            c.real(&format!("tolerance-m.{name}"), v, 0.0, 1.0);
        }
    }
}

impl PositionalControlParams {
    fn tolerance(&self, q: Quantity) -> f64 {
        match q {
            Quantity::FootHeight => self.tolerance_m.foot_height,
            Quantity::HipY => self.tolerance_m.hip_y,
            _ => self.tolerance_m.foot_x,
        }
    }
}

/// One entry of the positional look-up table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionalEntry {
    pub quantity: Quantity,
    pub increase: bool,
    pub motor: usize,
    /// -1 or +1 step from neutral.
    pub level: i8,
    /// Share of states in which this level moved the quantity this way.
    pub agreement: f64,
    /// Mean |effect| of the motor per N m over one slice, m.
    pub effect_m_per_nm: f64,
}

/// look_up(position, ±) for the positional controller.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PositionalTable {
    pub entries: Vec<PositionalEntry>,
}

impl PositionalTable {
    pub fn look_up(&self, q: Quantity, increase: bool) -> Option<&PositionalEntry> {
        self.entries
            .iter()
            .find(|e| e.quantity == q && e.increase == increase)
    }
}

impl Controller {
    /// 7.2's positional controller.
    pub fn positional(table: &PositionalTable, p: &PositionalControlParams) -> Controller {
        let action = |q, increase| {
            table.look_up(q, increase).map(|e| Action {
                motor: e.motor,
                sign: e.level.signum(),
            })
        };
        Controller {
            name: "positional".into(),
            correction_nm: p.correction_nm,
            rules: Quantity::POSITIONS
                .iter()
                .map(|&quantity| Rule {
                    quantity,
                    tolerance: p.tolerance(quantity),
                    raise: action(quantity, true),
                    lower: action(quantity, false),
                })
                .collect(),
            step: None,
        }
    }
}
