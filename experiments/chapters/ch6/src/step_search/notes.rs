//! The experiment's notes: how each search's walks most often ended, whose
//! step statistics the metrics are, and each search's rates and steps.

use super::summary::SearchSummary;

/// The commonest way a walk of search `s` ended; `None` when every walk
/// completed.
pub(super) fn commonest_failure(s: &SearchSummary) -> Option<String> {
    let name = &s.name;
    s.failures
        .iter()
        .filter(|(f, _)| *f != "none")
        .max_by_key(|(_, n)| **n)
        .map(|(f, n)| {
            format!(
                "`{name}`: the most common way a walk ended was `{f}` ({n} of {} walks; all reasons \
                 in the failures table).",
                s.walks
            )
        })
}

/// Whose step statistics the metrics are: `best`'s, which walked `long`
/// steps from the most cells.
pub(super) fn best(best: &str, long: u64) -> String {
    format!(
        "Step duration and length are those of `{best}`, the search that walked {long} steps from \
         the most cells."
    )
}

/// Search `s`'s rates at the `short` and `long` milestones over the
/// `cells`, and its steps.
pub(super) fn rates(s: &SearchSummary, short: u64, long: u64, cells: u64) -> String {
    format!(
        "`{}`: {short} steps from {:.1}% and {long} steps from {:.1}% of the {} cells; steps of \
         {:.3} s, {:.1} mm long, net {:+.1} mm forward per step.",
        s.name,
        100.0 * s.rate_short,
        100.0 * s.rate_long,
        cells,
        s.step_s,
        s.length_mm,
        s.forward_mm
    )
}
