//! 8.1.1: gait modifications that preserve qualitative equivalence.
//!
//! On a gait's codes (one triplet per slice; the start posture is kept):
//! `add(G,i)` and `sub(G,i)` raise or lower motor i's code in every slice by
//! one, `shorten(G)` drops the last slice, `lengthen(G)` appends the
//! average of the commands (each motor's mean, rounded to the nearest code,
//! halves away from zero), and `amplify(G,i)` raises motor i in the first
//! half and lowers it in the second (`amplify-up`) or the reverse
//! (`amplify-down`). A gait of odd length n splits after ⌊n/2⌋ slices: the
//! middle slice belongs to the second half (n/2 in integer arithmetic).
//! Codes clamp to 0..9; a modification that leaves the gait unchanged, or
//! would leave it empty or longer than the length limit, is no successor.
//! These are 14 modifications (the thesis counts 16 without listing them).

use serde::{Deserialize, Serialize};

use super::codes::{Codes, MAX_CODE};

/// One gait modification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Modification {
    Add(u8),
    Sub(u8),
    Shorten,
    Lengthen,
    /// First half up, second half down.
    AmplifyUp(u8),
    /// First half down, second half up.
    AmplifyDown(u8),
}

impl Modification {
    /// Every modification, in the order the search generates successors.
    pub const ALL: [Modification; 14] = [
        Modification::Add(0),
        Modification::Add(1),
        Modification::Add(2),
        Modification::Sub(0),
        Modification::Sub(1),
        Modification::Sub(2),
        Modification::Shorten,
        Modification::Lengthen,
        Modification::AmplifyUp(0),
        Modification::AmplifyUp(1),
        Modification::AmplifyUp(2),
        Modification::AmplifyDown(0),
        Modification::AmplifyDown(1),
        Modification::AmplifyDown(2),
    ];

    /// Its index in [`Modification::ALL`].
    pub fn index(self) -> usize {
        Self::ALL.iter().position(|&m| m == self).expect("in ALL")
    }

    /// The thesis's notation, motors numbered from 1: `add(G,1)`, `shorten(G)`.
    pub fn name(self) -> String {
        match self {
            Modification::Add(i) => format!("add(G,{})", i + 1),
            Modification::Sub(i) => format!("sub(G,{})", i + 1),
            Modification::Shorten => "shorten(G)".into(),
            Modification::Lengthen => "lengthen(G)".into(),
            Modification::AmplifyUp(i) => format!("amplify-up(G,{})", i + 1),
            Modification::AmplifyDown(i) => format!("amplify-down(G,{})", i + 1),
        }
    }

    /// The modified gait, or `None` when it is no successor (unchanged,
    /// empty, or longer than `max_slices`).
    pub fn apply(self, g: &[Codes], max_slices: usize) -> Option<Vec<Codes>> {
        let bump = |c: u8, up: bool| {
            if up {
                (c + 1).min(MAX_CODE)
            } else {
                c.saturating_sub(1)
            }
        };
        let n = g.len();
        let out: Vec<Codes> = match self {
            Modification::Add(i) | Modification::Sub(i) => {
                let up = matches!(self, Modification::Add(_));
                g.iter()
                    .map(|&c| {
                        let mut c = c;
                        c[i as usize] = bump(c[i as usize], up);
                        c
                    })
                    .collect()
            }
            Modification::Shorten => {
                if n <= 1 {
                    return None;
                }
                g[..n - 1].to_vec()
            }
            Modification::Lengthen => {
                if n == 0 || n + 1 > max_slices {
                    return None;
                }
                let mut avg = [0u8; 3];
                for (m, a) in avg.iter_mut().enumerate() {
                    let sum: u32 = g.iter().map(|c| u32::from(c[m])).sum();
                    *a = (f64::from(sum) / n as f64).round() as u8;
                }
                let mut v = g.to_vec();
                v.push(avg);
                v
            }
            Modification::AmplifyUp(i) | Modification::AmplifyDown(i) => {
                let first_up = matches!(self, Modification::AmplifyUp(_));
                g.iter()
                    .enumerate()
                    .map(|(k, &c)| {
                        let mut c = c;
                        let up = if k < n / 2 { first_up } else { !first_up };
                        c[i as usize] = bump(c[i as usize], up);
                        c
                    })
                    .collect()
            }
        };
        (out != g && !out.is_empty() && out.len() <= max_slices).then_some(out)
    }
}

/// Every successor of `g`: (modification, modified gait), in
/// [`Modification::ALL`]'s order.
pub fn successors(g: &[Codes], max_slices: usize) -> Vec<(Modification, Vec<Codes>)> {
    Modification::ALL
        .iter()
        .filter_map(|&m| m.apply(g, max_slices).map(|s| (m, s)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::codes::{parse_triplets, triplets};
    use super::*;

    fn example() -> Vec<Codes> {
        parse_triplets("(9.7.3, 7.7.7, 5.5.7, 9.5.7, 7.5.7, 3.3.7, 3.3.7)").unwrap()
    }

    fn applied(m: Modification) -> String {
        triplets(&m.apply(&example(), 12).expect("a successor"))
    }

    #[test]
    fn add_raises_one_motor_in_every_slice_and_clamps_at_9() {
        // Motor 1 is at 9 in two slices: those stay 9.
        assert_eq!(
            applied(Modification::Add(0)),
            "(9.7.3, 8.7.7, 6.5.7, 9.5.7, 8.5.7, 4.3.7, 4.3.7)"
        );
        assert_eq!(
            applied(Modification::Add(2)),
            "(9.7.4, 7.7.8, 5.5.8, 9.5.8, 7.5.8, 3.3.8, 3.3.8)"
        );
        let all_nine = vec![[9, 1, 1]; 3];
        assert_eq!(Modification::Add(0).apply(&all_nine, 12), None);
    }

    #[test]
    fn sub_lowers_one_motor_in_every_slice_and_clamps_at_0() {
        assert_eq!(
            applied(Modification::Sub(1)),
            "(9.6.3, 7.6.7, 5.4.7, 9.4.7, 7.4.7, 3.2.7, 3.2.7)"
        );
        let zeros = vec![[1, 0, 1]; 2];
        assert_eq!(Modification::Sub(1).apply(&zeros, 12), None);
        assert_eq!(
            Modification::Sub(0).apply(&[[0, 0, 0], [1, 0, 0]], 12),
            Some(vec![[0, 0, 0], [0, 0, 0]])
        );
    }

    #[test]
    fn shorten_drops_the_last_slice_but_never_the_only_one() {
        assert_eq!(
            applied(Modification::Shorten),
            "(9.7.3, 7.7.7, 5.5.7, 9.5.7, 7.5.7, 3.3.7)"
        );
        assert_eq!(Modification::Shorten.apply(&[[5, 5, 5]], 12), None);
    }

    #[test]
    fn lengthen_appends_the_rounded_average_within_the_length_limit() {
        // Means 43/7 = 6.14, 35/7 = 5, 45/7 = 6.43.
        assert_eq!(
            applied(Modification::Lengthen),
            "(9.7.3, 7.7.7, 5.5.7, 9.5.7, 7.5.7, 3.3.7, 3.3.7, 6.5.6)"
        );
        assert_eq!(Modification::Lengthen.apply(&example(), 7), None);
        // Halves round away from zero: (4 + 5) / 2 = 4.5 -> 5.
        assert_eq!(
            Modification::Lengthen.apply(&[[4, 0, 0], [5, 1, 0]], 12),
            Some(vec![[4, 0, 0], [5, 1, 0], [5, 1, 0]])
        );
    }

    #[test]
    fn amplify_splits_an_odd_gait_after_its_first_three_of_seven_slices() {
        assert_eq!(
            applied(Modification::AmplifyUp(0)),
            "(9.7.3, 8.7.7, 6.5.7, 8.5.7, 6.5.7, 2.3.7, 2.3.7)"
        );
        assert_eq!(
            applied(Modification::AmplifyDown(0)),
            "(8.7.3, 6.7.7, 4.5.7, 9.5.7, 8.5.7, 4.3.7, 4.3.7)"
        );
        assert_eq!(
            applied(Modification::AmplifyUp(2)),
            "(9.7.4, 7.7.8, 5.5.8, 9.5.6, 7.5.6, 3.3.6, 3.3.6)"
        );
        assert_eq!(
            applied(Modification::AmplifyDown(1)),
            "(9.6.3, 7.6.7, 5.4.7, 9.6.7, 7.6.7, 3.4.7, 3.4.7)"
        );
    }

    #[test]
    fn the_example_gait_has_all_14_successors_and_none_is_the_gait() {
        let s = successors(&example(), 12);
        assert_eq!(s.len(), 14);
        assert!(s.iter().all(|(_, g)| *g != example()));
        for (i, m) in Modification::ALL.iter().enumerate() {
            assert_eq!(m.index(), i);
        }
    }
}
