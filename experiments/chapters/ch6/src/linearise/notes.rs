//! The `gaits` stage's notes, over the distinct gaits: how often they
//! repeat before and after linearisation, what linearisation leaves, why
//! they do not repeat longer, and how they fail.

use std::collections::BTreeMap;

use skills::gaits::INNER_NAMES as INNER;

use super::{Outcome, mean};

/// There was nothing to linearise.
pub(super) const NO_GAITS: &str = "No gaits to linearise: gait discovery found no usable step.";

/// The repeats of the `outcomes` (the first `named` of them the library's):
/// `raw` and `lin` the mean repeats as recorded and linearised, capped at
/// `max_repeats`.
pub(super) fn repeats(
    outcomes: &[Outcome],
    named: usize,
    raw: f64,
    lin: f64,
    max_repeats: u64,
) -> String {
    let n = outcomes.len();
    let best = outcomes.iter().map(|o| o.repeats).max().unwrap_or(0);
    let better = outcomes
        .iter()
        .filter(|o| o.repeats > o.recorded_repeats)
        .count();
    let worse = outcomes
        .iter()
        .filter(|o| o.repeats < o.recorded_repeats)
        .count();
    format!(
        "Over {n} distinct gaits ({} named, {} candidates): the recorded commands repeat {raw:.1} \
         times on average before failing, the linearised ones {lin:.1} times (best {best}, \
         capped at {}); linearisation helped {better} gaits and hurt {worse}. Mean \
         start-to-result distance {:.4} before, {:.4} after.",
        named,
        n - named,
        max_repeats,
        mean(outcomes, &|o| o.linearised.distance_before),
        mean(outcomes, &|o| o.linearised.distance_after),
    )
}

/// Which dimensions linearisation could not bring back.
pub(super) fn residuals(outcomes: &[Outcome]) -> String {
    let rms: Vec<(usize, f64)> = (0..7)
        .map(|d| (d, mean(outcomes, &|o| o.residual[d] * o.residual[d]).sqrt()))
        .collect();
    let mut sorted = rms.clone();
    sorted.sort_by(|a, b| b.1.total_cmp(&a.1));
    // θ (0) and η (3) are driven by no motor (chapter 5's subspaces).
    let unactuated_lead = sorted.iter().take(2).all(|(d, _)| [0, 3].contains(d));
    format!(
        "What is left after linearisation, root mean square over the gaits: {}.{}",
        sorted
            .iter()
            .map(|(d, r)| format!("{} {r:.4}", INNER[*d]))
            .collect::<Vec<_>>()
            .join(", "),
        if unactuated_lead {
            " The largest are θ and η, which no motor drives directly (chapter 5's \
             subspaces), so a search over the command sequence alone cannot close them."
        } else {
            ""
        }
    )
}

/// How a linearised gait's distance from its start grows per execution,
/// and what that means for how long it repeats; `None` without a growth
/// or a failed gait to read.
pub(super) fn growth(outcomes: &[Outcome]) -> Option<String> {
    let mut growth: Vec<f64> = outcomes
        .iter()
        .map(|o| o.growth)
        .filter(|g| g.is_finite())
        .collect();
    growth.sort_by(f64::total_cmp);
    let mut last: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.failure.is_some())
        .map(|o| o.last_distance)
        .filter(|d| d.is_finite())
        .collect();
    last.sort_by(f64::total_cmp);
    let (Some(&median), Some(&limit)) = (growth.get(growth.len() / 2), last.get(last.len() / 2))
    else {
        return None;
    };
    let after = mean(outcomes, &|o| o.linearised.distance_after);
    Some(if median > 1.0 {
        format!(
            "Why the gaits do not repeat longer: executed again and again, a \
             linearised gait's distance from its start grows by a median factor of \
             {median:.2} per execution ({} gaits with two or more executions). The \
             open-loop step is unstable, as the unactuated support leg is an \
             inverted pendulum: a residual of {after:.4} reaches the distance at \
             which the gaits failed (median {limit:.2}) in roughly {:.0} executions, \
             and 30 executions would need a residual near {:.0e}. Only feedback can \
             hold such a gait, which is what chapter 7's controllers add.",
            growth.len(),
            (limit / after).ln() / median.ln(),
            limit / median.powi(30),
        )
    } else {
        format!(
            "Executed again and again, a linearised gait's distance from its start \
             changes by a median factor of {median:.2} per execution ({} gaits): the \
             open-loop step does not amplify its errors.",
            growth.len()
        )
    })
}

/// The commonest way the `n` linearised gaits fail (`failures`: recorded
/// and linearised counts per way); `None` when none failed.
pub(super) fn commonest_failure(
    failures: &BTreeMap<String, (u64, u64)>,
    n: usize,
) -> Option<String> {
    failures
        .iter()
        .filter(|(f, _)| *f != "none")
        .max_by_key(|(_, (_, k))| *k)
        .map(|(f, (_, k))| {
            format!(
                "The linearised gaits fail most often by `{f}` ({k} of {n}); the thesis's \
                 linearised gait failed with the legs spread too far in roll."
            )
        })
}
