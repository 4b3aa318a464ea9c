//! The `gaits` stage's tables: each gait before and after linearisation
//! (`linearise`) and how the distinct gaits failed (`linearise-failures`).

use std::collections::BTreeMap;

use skills::gaits::{Gait, INNER_NAMES as INNER};
use stage::Table;

use super::{Outcome, failure_name};

/// One row per gait and its outcome; the first `named` gaits are the
/// library's, the rest candidates.
pub(super) fn gaits_table(gaits: &[Gait], named: usize, outcomes: &[Outcome]) -> Table {
    let mut columns = vec![
        "gait",
        "kind",
        "slices",
        "step_length_mm",
        "distance_before",
        "distance_after",
        "rounds",
        "sequences_tried",
        "recorded_repeats",
        "recorded_failure",
        "repeats",
        "failure",
        "growth_per_repeat",
    ];
    let residual_cols: Vec<String> = INNER.iter().map(|n| format!("residual_{n}")).collect();
    columns.extend(residual_cols.iter().map(String::as_str));
    let mut table = Table::new("linearise", &columns);
    for (i, (g, o)) in gaits.iter().zip(outcomes).enumerate() {
        let mut row = vec![
            g.name.as_str().into(),
            (if i < named { "named" } else { "candidate" }).into(),
            g.commands.len().into(),
            (1000.0 * g.step_length_m).into(),
            o.linearised.distance_before.into(),
            o.linearised.distance_after.into(),
            o.linearised.rounds.into(),
            o.linearised.tried.into(),
            o.recorded_repeats.into(),
            failure_name(o.recorded_failure).into(),
            o.repeats.into(),
            failure_name(o.failure).into(),
            o.growth.into(),
        ];
        row.extend(o.residual.iter().map(|&r| r.into()));
        table.push(row);
    }
    table
}

/// One row per way of failing: (recorded, linearised) counts.
pub(super) fn failures_table(failures: &BTreeMap<String, (u64, u64)>) -> Table {
    let mut failure_table =
        Table::new("linearise-failures", &["failure", "recorded", "linearised"]);
    for (f, (a, b)) in failures {
        failure_table.push(vec![f.as_str().into(), (*a).into(), (*b).into()]);
    }
    failure_table
}
