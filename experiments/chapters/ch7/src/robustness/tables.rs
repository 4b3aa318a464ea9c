//! The experiment's tables: every unit (`robustness`) and each
//! controller's tolerances (`robustness-tolerance`).

use stage::Table;

use super::{Change, Outcome, Tolerance};

/// One row per unit: controller `u / n` under change `u % n`.
pub(super) fn runs(labels: &[&str], changes: &[Change], outputs: &[Outcome]) -> Table {
    let n = changes.len();
    let mut t = Table::new(
        "robustness",
        &[
            "controller",
            "change",
            "value",
            "repeats",
            "corrected_slices",
            "clamped_slices",
            "failure",
        ],
    );
    for (u, o) in outputs.iter().enumerate() {
        let change = changes[u % n];
        t.push(vec![
            labels[u / n].into(),
            change.kind().into(),
            change.value().into(),
            o.repeats.into(),
            o.corrected_slices.into(),
            o.clamped_slices.into(),
            o.failure.clone().unwrap_or("none".into()).into(),
        ]);
    }
    t
}

/// One row per controller, open loop first.
pub(super) fn tolerance(tolerances: &[Tolerance]) -> Table {
    let mut tol = Table::new(
        "robustness-tolerance",
        &[
            "controller",
            "undisturbed_repeats",
            "tolerated_velocity_error",
            "tolerated_perception_offset_rad",
            "velocity_error_keeping_undisturbed",
            "perception_offset_keeping_undisturbed_rad",
        ],
    );
    for t in tolerances {
        tol.push(vec![
            t.name.into(),
            t.undisturbed.into(),
            t.held_velocity.into(),
            t.held_perception.into(),
            t.kept_velocity.into(),
            t.kept_perception.into(),
        ]);
    }
    tol
}
