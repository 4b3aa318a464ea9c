//! Virtual evaluation functions (9.1): how a successful obstacle crossing
//! chose its successors differently from normal walking, and how to choose
//! a successor the same way in a similar state.
//!
//! The *standard state transition* of a state is the successor the normal
//! search would choose if no obstacle were there. The *qualitative
//! difference* S ⊖ S' of two states is, per parameter, `+`, `-` or `0` as
//! the difference exceeds a threshold θ, falls below −θ, or neither. The
//! virtual evaluation function (VEF) of a state S_i of a crossing is
//! S_{i+1} ⊖ S'_{i+1}: the actual successor against the standard one.
//!
//! In a state that should behave like S_i, the successor is chosen among
//! the candidate successors (one per command) whose difference from the
//! standard successor equals S_i's VEF: the one furthest, in Euclidean
//! distance, from the standard successor (9.1.2).
//!
//! Everything here works on plain parameter vectors; which parameters (the
//! inner state η, ζ, θ, ψ, φ in the thesis's order) and which threshold are
//! the caller's choice.

use std::fmt;

use serde::{Deserialize, Serialize};

/// One parameter's qualitative difference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Qual {
    Minus,
    Zero,
    Plus,
}

impl Qual {
    /// Δθ(a, b) of 9.1. The thesis leaves |a − b| = θ undefined; it reads
    /// as `0` here (a difference must exceed the threshold to count).
    pub fn of(a: f64, b: f64, theta: f64) -> Qual {
        let d = a - b;
        if d > theta {
            Qual::Plus
        } else if d < -theta {
            Qual::Minus
        } else {
            Qual::Zero
        }
    }

    fn symbol(self) -> char {
        match self {
            Qual::Minus => '-',
            Qual::Zero => '0',
            Qual::Plus => '+',
        }
    }
}

/// A qualitative difference list, which as the label of a state is its
/// virtual evaluation function. Printed as the thesis writes it, e.g.
/// `(000+0)`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Vef(pub Vec<Qual>);

impl Vef {
    /// S ⊖ S' with threshold θ on every parameter.
    pub fn difference(s: &[f64], standard: &[f64], theta: f64) -> Vef {
        assert_eq!(s.len(), standard.len(), "states of one space");
        Vef(s
            .iter()
            .zip(standard)
            .map(|(&a, &b)| Qual::of(a, b, theta))
            .collect())
    }

    /// The normal evaluation function: no parameter differs.
    pub fn is_normal(&self) -> bool {
        self.0.iter().all(|&q| q == Qual::Zero)
    }
}

impl fmt::Display for Vef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s: String = self.0.iter().map(|q| q.symbol()).collect();
        write!(f, "({s})")
    }
}

/// The VEF of every state of a crossing but the last: `states[i]` gets
/// `states[i + 1] ⊖ standard(states[i])`.
pub fn annotate<S>(
    states: &[S],
    params: impl Fn(&S) -> Vec<f64>,
    standard: impl Fn(&S) -> Vec<f64>,
    theta: f64,
) -> Vec<Vef> {
    states
        .windows(2)
        .map(|w| Vef::difference(&params(&w[1]), &standard(&w[0]), theta))
        .collect()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// 9.1.2's successor rule: among `candidates` (the parameters of each
/// command's successor), those whose difference from `standard` equals
/// `vef`, the one furthest from `standard`; the first of equals wins.
/// `None` when no candidate matches.
pub fn successor(
    vef: &Vef,
    candidates: &[Vec<f64>],
    standard: &[f64],
    theta: f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, c) in candidates.iter().enumerate() {
        if Vef::difference(c, standard, theta) != *vef {
            continue;
        }
        let d = distance(c, standard);
        if best.is_none_or(|(_, b)| d > b) {
            best = Some((k, d));
        }
    }
    best.map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use Qual::{Minus as M, Plus as P, Zero as Z};

    /// 9.1.1's standard transition: (φ, ψ, χ) → (φ + 5, ψ − 5, χ).
    fn standard(s: &[f64; 3]) -> Vec<f64> {
        vec![s[0] + 5.0, s[1] - 5.0, s[2]]
    }

    #[test]
    fn the_worked_example_of_9_1_1_gives_its_virtual_evaluation_functions() {
        let states = [
            [20.0, 30.0, 40.0],
            [26.0, 24.0, 40.0],
            [31.0, 24.0, 45.0],
            [35.0, 24.0, 50.0],
            [40.0, 20.0, 40.0],
            [45.0, 15.0, 30.0],
        ];
        let vefs = annotate(&states, |s| s.to_vec(), standard, 2.0);
        // S6 has no VEF: its successor S7 is unknown.
        assert_eq!(
            vefs,
            [
                Vef(vec![Z, Z, Z]),
                Vef(vec![Z, P, P]),
                Vef(vec![Z, P, P]),
                Vef(vec![Z, Z, M]),
                Vef(vec![Z, Z, M]),
            ]
        );
        assert!(vefs[0].is_normal());
        assert_eq!(vefs[1].to_string(), "(0++)");
        assert_eq!(vefs[3].to_string(), "(00-)");
    }

    #[test]
    fn the_worked_example_of_9_1_2_chooses_op3() {
        let s2 = [26.0, 24.0, 40.0];
        let ops: [[f64; 3]; 5] = [
            [5.0, -5.0, 0.0],
            [5.0, 5.0, 3.0],
            [5.0, 5.0, 7.0],
            [0.0, -5.0, 0.0],
            [5.0, -5.0, -8.0],
        ];
        let candidates: Vec<Vec<f64>> = ops
            .iter()
            .map(|o| (0..3).map(|i| s2[i] + o[i]).collect())
            .collect();
        assert_eq!(candidates[2], [31.0, 29.0, 47.0]);
        let standard = &candidates[0];
        let diffs: Vec<String> = candidates
            .iter()
            .map(|c| Vef::difference(c, standard, 2.0).to_string())
            .collect();
        assert_eq!(diffs, ["(000)", "(0++)", "(0++)", "(-00)", "(00-)"]);
        let chosen = successor(&Vef(vec![Z, P, P]), &candidates, standard, 2.0);
        assert_eq!(chosen, Some(2), "op3");
        // No operator matches (+00): the rule gives no successor.
        assert_eq!(
            successor(&Vef(vec![P, Z, Z]), &candidates, standard, 2.0),
            None
        );
    }

    #[test]
    fn a_difference_equal_to_the_threshold_does_not_count() {
        assert_eq!(Qual::of(2.0, 0.0, 2.0), Z);
        assert_eq!(Qual::of(0.0, 2.0, 2.0), Z);
        assert_eq!(Qual::of(2.5, 0.0, 2.0), P);
        assert_eq!(Qual::of(0.0, 2.5, 2.0), M);
    }
}
