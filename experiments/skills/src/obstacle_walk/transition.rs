//! 9.1's transitions: the standard transition of a state, and 9.1.2's
//! successor under a VEF.

use model::Walker;

use super::space::inner;
use crate::search::Searcher;
use crate::vef::Vef;

/// The standard transition of `w` (9.1): the successor the normal search
/// chooses on flat ground. `flat` searches on [`Terrain::flat`](model::Terrain::flat).
pub fn standard_successor(flat: &Searcher<'_>, w: &Walker) -> Option<Walker> {
    let mut at = *w;
    at.foot[2] = 0.0;
    let first = match flat.plan(at) {
        Ok(step) => step.commands[0],
        Err(_) => flat.best_successor(&at)?.0,
    };
    Some(Walker {
        state: flat.model.step(&w.state, flat.commands[first as usize]),
        ..*w
    })
}

/// 9.1.2's successor under `vef`: among the commands whose successors
/// (on the real terrain) have not failed, the one whose difference from the
/// standard successor is `vef` and furthest from it; when none matches,
/// the fewest mismatched parameters first. Returns the command index and
/// whether it matched.
pub fn vef_successor(
    real: &Searcher<'_>,
    flat: &Searcher<'_>,
    w: &Walker,
    vef: &Vef,
    theta: f64,
) -> Option<(u8, Walker, bool)> {
    let standard = inner(&standard_successor(flat, w)?);
    let mut best: Option<(usize, f64, u8, Walker)> = None;
    for (i, &u) in real.commands.iter().enumerate() {
        let Ok(n) = w.advance(real.model, real.terrain, u) else {
            continue;
        };
        let x = inner(&n);
        let diff = Vef::difference(&x, &standard, theta);
        let mismatched = diff.0.iter().zip(&vef.0).filter(|(a, b)| a != b).count();
        let d: f64 = x
            .iter()
            .zip(&standard)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        if best
            .as_ref()
            .is_none_or(|&(m, bd, ..)| mismatched < m || (mismatched == m && d > bd))
        {
            best = Some((mismatched, d, i as u8, n));
        }
    }
    best.map(|(m, _, u, n)| (u, n, m == 0))
}
