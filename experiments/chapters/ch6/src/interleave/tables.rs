//! The experiment's tables: every trial (`interleave-trials`), each gait's
//! drift executed alone (`interleave-gait-drift`), and each tolerance's
//! trials summed up (`interleave-summary`).

use stage::Table;

use super::trial::{Action, Trial};
use super::{Context, theta_label};

/// One row per trial, gait by gait and tolerance by tolerance.
pub(super) fn trials_table(c: &Context, trials: &[Trial]) -> Table {
    let dt = c.model.dt_s;
    let mut per_trial = Table::new(
        "interleave-trials",
        &[
            "gait",
            "theta",
            "actions_done",
            "gait_executions",
            "searches",
            "survived_s",
            "outcome",
            "attempted_action",
            "failure_due_to",
            "forward_mm",
            "sequence",
        ],
    );
    for (g, gait) in c.gaits.iter().enumerate() {
        for ti in 0..c.per_gait() {
            let t = &trials[g * c.per_gait() + ti];
            let n_gait = t.actions.iter().filter(|a| **a == Action::Gait).count();
            per_trial.push(vec![
                gait.name.as_str().into(),
                theta_label(c.theta(ti)).into(),
                t.actions.len().into(),
                n_gait.into(),
                (t.actions.len() - n_gait).into(),
                (t.slices as f64 * dt).into(),
                t.failure
                    .as_ref()
                    .map_or("survived".to_owned(), |f| f.reason.clone())
                    .into(),
                t.failure
                    .as_ref()
                    .map_or("none", |f| f.attempted.name())
                    .into(),
                t.failure
                    .as_ref()
                    .map_or("none", |f| f.due_to.map_or("start", Action::name))
                    .into(),
                (1000.0 * t.forward_m).into(),
                t.actions
                    .iter()
                    .map(|a| a.letter())
                    .collect::<String>()
                    .into(),
            ]);
        }
    }
    per_trial
}

/// The gait alone: how far each execution ends from the start.
pub(super) fn drift_table(c: &Context, trials: &[Trial]) -> Table {
    let mut drift = Table::new(
        "interleave-gait-drift",
        &["gait", "execution", "distance_from_start"],
    );
    for (g, gait) in c.gaits.iter().enumerate() {
        let alone = &trials[g * c.per_gait() + c.params.thetas.len()];
        for (i, d) in alone.distances.iter().enumerate().skip(1) {
            drift.push(vec![gait.name.as_str().into(), i.into(), (*d).into()]);
        }
    }
    drift
}

/// One row per tolerance (and the gait alone): the trials summed up.
pub(super) fn summary_table(c: &Context, trials: &[Trial]) -> Table {
    let mut summary = Table::new(
        "interleave-summary",
        &[
            "theta",
            "trials",
            "survived",
            "mean_actions_done",
            "gait_share",
            "failures_due_to_gait",
            "failures_due_to_search",
        ],
    );
    for ti in 0..c.per_gait() {
        let mine: Vec<&Trial> = (0..c.gaits.len())
            .map(|g| &trials[g * c.per_gait() + ti])
            .collect();
        let done: usize = mine.iter().map(|t| t.actions.len()).sum();
        let gait: usize = mine
            .iter()
            .map(|t| t.actions.iter().filter(|a| **a == Action::Gait).count())
            .sum();
        let failed = |a: Action| {
            mine.iter()
                .filter(|t| t.failure.as_ref().is_some_and(|f| f.due_to == Some(a)))
                .count()
        };
        let n = mine.len().max(1) as f64;
        summary.push(vec![
            theta_label(c.theta(ti)).into(),
            mine.len().into(),
            mine.iter().filter(|t| t.failure.is_none()).count().into(),
            (done as f64 / n).into(),
            (gait as f64 / done.max(1) as f64).into(),
            failed(Action::Gait).into(),
            failed(Action::Search).into(),
        ]);
    }
    summary
}
