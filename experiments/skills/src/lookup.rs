//! The look-up table look_up(parameter, ±) → command (5.3.2), read by the
//! inertial controller. The experiment that measures it is chapter 5's
//! `lookup-table`.

use serde::{Deserialize, Serialize};

/// One entry: to move `param` up (`increase`) or down, set `motor` to
/// its neutral torque plus `level` steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LookupEntry {
    /// Dimension index in the 24-D space.
    pub param: usize,
    pub increase: bool,
    /// 0, 1, 2 for u1, u2, u3.
    pub motor: usize,
    /// -1 or +1 step from neutral.
    pub level: i8,
    pub torque_nm: f64,
    /// Share of states in which this torque moved the parameter this way.
    pub agreement: f64,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LookupTable {
    pub entries: Vec<LookupEntry>,
}

impl LookupTable {
    /// look_up(P, Δ) of 5.3.2.
    pub fn look_up(&self, param: usize, increase: bool) -> Option<&LookupEntry> {
        self.entries
            .iter()
            .find(|e| e.param == param && e.increase == increase)
    }
}
