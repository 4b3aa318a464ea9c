//! The thesis's headline numbers, each under its metric key
//! (`experiment/metric`), as `summary.csv` reports them.

pub use crate::output::ThesisValue;

use ThesisValue::{Range, Value};

/// Every headline metric of the thesis: `(experiment, metric, thesis)`.
pub const METRICS: &[(&str, &str, ThesisValue)] = &[
    (
        "operator-subspaces",
        "detect_rate_per_test",
        Range(0.4, 0.8),
    ),
    (
        "operator-subspaces",
        "detect_rate_after_10_tests",
        Value(0.99),
    ),
    ("survival-time", "params_at_0", Value(19.0)),
    ("survival-time", "params_at_0.5", Value(10.0)),
    ("survival-time", "params_at_1", Value(6.0)),
    ("survival-time", "params_at_1.5", Value(5.0)),
    ("start-positions", "count", Value(392.0)),
    ("step-search", "success_20_steps_plain", Value(0.35)),
    ("step-search", "success_20_steps_backtrack", Value(0.58)),
    ("step-search", "mean_step_duration_s", Value(0.2)),
    ("step-search", "mean_step_length_mm", Value(12.0)),
    ("weightings", "random_inner_failed_of_50", Value(27.0)),
    ("weightings", "random_inner_comparable_of_50", Value(11.0)),
    ("weightings", "random_dynamic_succeeded", Value(0.0)),
    ("linearise", "repeats_before_failure", Range(30.0, 36.0)),
    ("linearise", "raw_gait_repeats", Value(2.0)),
    ("inertial-control", "candidates", Value(171.0)),
    ("inertial-control", "success_rate", Value(0.84)),
    ("positional-control", "success_rate_2_steps", Value(0.83)),
    ("robustness", "tolerated_velocity_error", Value(0.10)),
    ("qualitative", "strong_no_training", Value(16.0)),
    ("qualitative", "strong_training", Value(18.0)),
    ("qualitative", "weak_no_training", Value(10.0)),
    ("qualitative", "weak_closer_5mm", Value(12.0)),
    ("qualitative", "weak_further_5mm", Value(4.0)),
    ("qualitative", "strong_further_5mm", Value(14.0)),
    ("qualitative", "strong_transfer", Range(8.0, 14.0)),
    ("qualitative", "weak_transfer", Value(4.0)),
    ("virtual-evaluation", "functions_found", Value(2.0)),
    ("virtual-evaluation", "steps_up_crossed", Value(5.0)),
    ("virtual-evaluation", "steps_down_crossed", Value(5.0)),
    ("virtual-evaluation", "fences_crossed", Value(5.0)),
    ("virtual-evaluation", "trenches_crossed", Value(5.0)),
    ("virtual-evaluation", "slope_limit", Value(1.2)),
    ("random-courses", "failure_rate_90mm", Value(0.16)),
    ("random-courses", "failure_rate_120mm", Value(0.0)),
    ("random-courses", "backtracks_0", Value(79.0)),
    ("random-courses", "backtracks_1", Value(29.0)),
    ("random-courses", "backtracks_2", Value(9.0)),
    ("random-courses", "backtracks_3", Value(5.0)),
    ("random-courses", "not_crossed_under_20", Value(29.0)),
    ("rough-terrain", "failure_rate", Value(0.0)),
];

/// The thesis's value for `experiment/metric`.
///
/// # Panics
/// When the key is not listed here: a programming error caught by tests.
pub fn value(experiment: &str, metric: &str) -> ThesisValue {
    METRICS
        .iter()
        .find(|(e, m, _)| *e == experiment && *m == metric)
        .map(|(_, _, v)| *v)
        .unwrap_or_else(|| panic!("{experiment}/{metric} is not a thesis metric"))
}

/// A measured metric beside the thesis's value.
pub fn metric(
    experiment: &'static str,
    metric: &'static str,
    measured: f64,
) -> crate::output::Metric {
    crate::output::Metric {
        experiment,
        metric,
        thesis: value(experiment, metric),
        measured,
        count: None,
    }
}
