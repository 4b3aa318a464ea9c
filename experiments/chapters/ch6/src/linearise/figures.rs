//! The `gaits` stage's figures 6.13 and 6.14: the linearised named gait
//! that repeats longest, its posture after each execution.

use model::{Model, Terrain};
use skills::gaits::{Gait, repeat};
use stage::Figure;
use stage::readout::stick_strip;

/// Figures 6.13, 6.14: of the linearised `named` gaits the one that repeats
/// longest (up to `max_repeats`), its first `strip_steps` executions and,
/// when it fails, its last ones; none when `strip_steps` is 0.
pub(super) fn strips(
    model: &Model,
    named: &[Gait],
    strip_steps: u64,
    max_repeats: u64,
) -> Vec<Figure> {
    let mut figures = Vec::new();
    if let Some(g) = named
        .iter()
        .max_by_key(|g| (g.repeats, std::cmp::Reverse(g.name.clone())))
        .filter(|_| strip_steps > 0)
    {
        let terrain = Terrain::flat();
        let r = repeat(model, &terrain, g.walker(), &g.commands(), max_repeats);
        let k = strip_steps as usize;
        let mut first = vec![g.walker()];
        first.extend(r.ends.iter().take(k).copied());
        figures.extend(stick_strip(
            model,
            &first,
            "linearise-strip",
            "Figure 6.13",
            &format!(
                "linearised gait `{}` from its start, posture after each of its first {} executions",
                g.name,
                first.len() - 1
            ),
            "one execution apart",
        ));
        if r.failure.is_some() && !r.ends.is_empty() {
            let last: Vec<_> = r.ends[r.ends.len().saturating_sub(14)..].to_vec();
            figures.extend(stick_strip(
                model,
                &last,
                "linearise-failure",
                "Figure 6.14",
                &format!(
                    "linearised gait `{}`: its last {} executions before it {}",
                    g.name,
                    last.len(),
                    r.failure.map_or("reached the cap".into(), |f| format!(
                        "failed ({})",
                        f.name()
                    ))
                ),
                "one execution apart",
            ));
        }
    }
    figures
}
