//! The experiment's tables: the typical ranges (`survival-time-ranges`),
//! the parameters above each threshold after n tests (`survival-time`)
//! and the weights (`survival-time-weights`).

use model::space::{BASE, NAMES};
use skills::weights::Ranges;
use stage::Table;

use super::{Curve, PERTURBED};

/// Each base parameter's ranges, and the perturbation drawn from them.
pub(super) fn ranges(ranges: &Ranges) -> Table {
    let mut table = Table::new(
        "survival-time-ranges",
        &[
            "parameter",
            "within_test_range",
            "across_starts_range",
            "perturbation_range",
        ],
    );
    for &d in &BASE {
        table.push(vec![
            NAMES[d].into(),
            ranges.within_test[d].into(),
            ranges.across_starts[d].into(),
            ranges.perturbation(d).into(),
        ]);
    }
    table
}

/// One row per threshold and number of tests.
pub(super) fn curves(curves: &[Curve]) -> Table {
    let mut curve = Table::new(
        "survival-time",
        &[
            "threshold_slices",
            "tests",
            "min_params",
            "avg_params",
            "max_params",
        ],
    );
    for c in curves {
        for (n, &(lo, avg, hi)) in c.points.iter().enumerate() {
            curve.push(vec![
                c.threshold.into(),
                (n + 1).into(),
                lo.into(),
                avg.into(),
                hi.into(),
            ]);
        }
    }
    curve
}

/// Each perturbed parameter's weight (`by_dim`, by dimension) and whether
/// it is above each of the `thresholds`.
pub(super) fn weights(thresholds: &[f64], by_dim: &[f64]) -> Table {
    let mut cols = vec!["parameter", "weight_slices"];
    let above: Vec<String> = thresholds.iter().map(|t| format!("above_{t}")).collect();
    cols.extend(above.iter().map(String::as_str));
    let mut weights = Table::new("survival-time-weights", &cols);
    for &d in &PERTURBED {
        let mut row = vec![NAMES[d].into(), by_dim[d].into()];
        row.extend(thresholds.iter().map(|t| i64::from(by_dim[d] > *t).into()));
        weights.push(row);
    }
    weights
}
