//! 8.1.2: torque codes. Each motor's signal is an integer from 0 to 9,
//! translated into a torque; a gait prints as the thesis's triplets
//! `(9.7.3, 7.7.7, ...)`, one per slice, motors in the order u1 (free-leg
//! pitch), u2 (hip roll), u3 (free-leg roll).
//!
//! The thesis prints neither which codes the search's three levels are nor
//! the torque of a code. Both are the model's named option
//! `model.codes.search-codes` ([`TorqueCodes`]): the three levels (-1, 0, +1
//! of 6.2.1) are codes 3, 5, 7 by default (the thesis's example gait uses
//! odd codes only); the middle code is the neutral torque of the search that
//! found the gait (its `neutral-nm`, else the model's), and one code step
//! ("one unit" of 8.1.1) is the model's torque step divided by the codes
//! between two levels (2 by default: half a search step).

use serde::{Deserialize, Serialize};

use model::{Command, ModelParams, TorqueCodes};

pub use model::params::MAX_CODE;

/// One slice's codes, u1 u2 u3.
pub type Codes = [u8; 3];

/// The thesis's example gait (8.1.2, figure 8.1).
pub const EXAMPLE_GAIT: [Codes; 7] = [
    [9, 7, 3],
    [7, 7, 7],
    [5, 5, 7],
    [9, 5, 7],
    [7, 5, 7],
    [3, 3, 7],
    [3, 3, 7],
];

/// The mapping between codes and torques.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CodeTable {
    /// Torque of the middle search code per motor, N m.
    pub neutral_nm: [f64; 3],
    /// Torque of one code step per motor, N m.
    pub per_code_nm: [f64; 3],
    /// The middle search code.
    pub neutral_code: u8,
}

impl CodeTable {
    /// The table for the model's torque steps around `neutral_nm` (the
    /// neutral search's torques, or the model's when it has none).
    pub fn new(model: &ModelParams, neutral_nm: Option<[f64; 3]>) -> Self {
        let p: TorqueCodes = model.codes;
        let spacing = f64::from(p.search_codes[1] - p.search_codes[0]);
        CodeTable {
            neutral_nm: neutral_nm.unwrap_or(model.torques.neutral_nm),
            per_code_nm: model.torques.step_nm.map(|s| s / spacing),
            neutral_code: p.search_codes[1],
        }
    }

    /// The torque of code `c` on motor `m`, N m.
    pub fn torque(&self, m: usize, c: u8) -> f64 {
        self.neutral_nm[m] + (f64::from(c) - f64::from(self.neutral_code)) * self.per_code_nm[m]
    }

    pub fn command(&self, c: Codes) -> Command {
        Command {
            u: [
                self.torque(0, c[0]),
                self.torque(1, c[1]),
                self.torque(2, c[2]),
            ],
        }
    }

    /// Each motor's torques of codes 0 and 9 (8.1.2): the motors' range,
    /// N m (low, high).
    pub fn range(&self) -> [[f64; 2]; 3] {
        std::array::from_fn(|m| [self.torque(m, 0), self.torque(m, MAX_CODE)])
    }

    pub fn commands(&self, codes: &[Codes]) -> Vec<Command> {
        codes.iter().map(|&c| self.command(c)).collect()
    }

    /// The code of torque `u` on motor `m`, when it is one (within 1e-9 N m).
    pub fn code(&self, m: usize, u: f64) -> Option<u8> {
        let k = (u - self.neutral_nm[m]) / self.per_code_nm[m] + f64::from(self.neutral_code);
        let r = k.round();
        ((k - r).abs() * self.per_code_nm[m] < 1e-9 && (0.0..=f64::from(MAX_CODE)).contains(&r))
            .then_some(r as u8)
    }

    /// The codes of a torque sequence, when every torque is a code.
    pub fn codes(&self, torques: &[[f64; 3]]) -> Option<Vec<Codes>> {
        torques
            .iter()
            .map(|u| {
                Some([
                    self.code(0, u[0])?,
                    self.code(1, u[1])?,
                    self.code(2, u[2])?,
                ])
            })
            .collect()
    }
}

/// A gait's commands as the thesis prints them: `(9.7.3, 7.7.7, ...)`.
pub fn triplets(codes: &[Codes]) -> String {
    let parts: Vec<String> = codes
        .iter()
        .map(|c| format!("{}.{}.{}", c[0], c[1], c[2]))
        .collect();
    format!("({})", parts.join(", "))
}

/// Parses `(9.7.3, 7.7.7)` (the inverse of [`triplets`]).
pub fn parse_triplets(text: &str) -> Option<Vec<Codes>> {
    let inner = text.trim().strip_prefix('(')?.strip_suffix(')')?;
    if inner.trim().is_empty() {
        return Some(Vec::new());
    }
    inner
        .split(',')
        .map(|t| {
            let mut it = t
                .trim()
                .split('.')
                .map(|d| d.parse::<u8>().ok().filter(|&d| d <= MAX_CODE));
            let c = [it.next()??, it.next()??, it.next()??];
            it.next().is_none().then_some(c)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: [Codes; 7] = EXAMPLE_GAIT;

    #[test]
    fn a_gait_prints_as_the_thesis_triplets_and_parses_back() {
        let t = triplets(&EXAMPLE);
        assert_eq!(t, "(9.7.3, 7.7.7, 5.5.7, 9.5.7, 7.5.7, 3.3.7, 3.3.7)");
        assert_eq!(parse_triplets(&t).unwrap(), EXAMPLE.to_vec());
        assert_eq!(parse_triplets("(9.7)"), None);
        assert_eq!(parse_triplets("(9.7.10)"), None);
    }

    #[test]
    fn the_search_levels_are_codes_and_one_code_is_half_a_level() {
        let m = ModelParams::default();
        let t = CodeTable::new(&m, Some([0.0, 0.657, 0.0]));
        // Levels -1, 0, +1 of u2 are codes 3, 5, 7.
        assert_eq!(t.code(1, 0.657 - 0.15), Some(3));
        assert_eq!(t.code(1, 0.657), Some(5));
        assert_eq!(t.code(1, 0.807), Some(7));
        assert!((t.torque(1, 6) - 0.732).abs() < 1e-12);
        assert!((t.torque(0, 9) - 0.1).abs() < 1e-12);
        // Off the grid: no code.
        assert_eq!(t.code(0, 0.01), None);
        let c = t.codes(&[[-0.05, 0.657, 0.05]]).unwrap();
        assert_eq!(c, vec![[3, 5, 7]]);
        assert_eq!(t.command([3, 5, 7]).u, [-0.05, 0.657, 0.05]);
    }
}
