//! The experiment's notes: the gaits the library lacks, and what the
//! trials show beside the thesis's finding.

use super::Context;
use super::trial::{Action, Failed, Trial};

/// The named gaits the library has not (`missing`, not empty).
pub(super) fn missing(missing: &[String]) -> String {
    format!(
        "The gait library has no {}: no trials for {}.",
        missing
            .iter()
            .map(|m| format!("`{m}`"))
            .collect::<Vec<_>>()
            .join(", "),
        if missing.len() == 1 { "it" } else { "them" }
    )
}

/// There were no gaits to interleave.
pub(super) const NO_GAITS: &str = "No gaits to interleave: the tables are empty.";

/// The notes on what the trials show, beside the thesis's finding.
pub(super) fn findings(c: &Context, trials: &[Trial], max: usize) -> Vec<String> {
    let mut notes = Vec::new();
    let n_theta = c.params.thetas.len();
    let at = |g: usize, ti: usize| &trials[g * c.per_gait() + ti];
    // Per gait: the gait alone, search alone (Θ = 0 when listed), and the
    // largest Θ at which the trial still survived.
    for (g, gait) in c.gaits.iter().enumerate() {
        let alone = at(g, n_theta);
        let survived: Vec<f64> = (0..n_theta)
            .filter(|&ti| at(g, ti).failure.is_none())
            .map(|ti| c.theta(ti))
            .collect();
        let best_share = (0..n_theta)
            .filter(|&ti| at(g, ti).failure.is_none())
            .map(|ti| {
                let t = at(g, ti);
                t.actions.iter().filter(|a| **a == Action::Gait).count()
            })
            .max();
        notes.push(format!(
            "`{}`: executed alone it {}; the trial survives {max} actions at {} of the {n_theta} \
             tolerances{}.",
            gait.name,
            match &alone.failure {
                Some(f) => format!(
                    "completes {} executions and fails with `{}`",
                    alone.actions.len(),
                    f.reason
                ),
                None => format!("completes all {max} executions"),
            },
            survived.len(),
            match (survived.iter().copied().reduce(f64::max), best_share) {
                (Some(t), Some(k)) => format!(
                    " (the largest Θ = {t}); a surviving trial executes the gait at most {k} of \
                     {max} times"
                ),
                _ => String::new(),
            }
        ));
    }
    let failures: Vec<&Failed> = (0..c.gaits.len())
        .flat_map(|g| (0..n_theta).map(move |ti| (g, ti)))
        .filter_map(|(g, ti)| at(g, ti).failure.as_ref())
        .collect();
    let due = |a: Action| failures.iter().filter(|f| f.due_to == Some(a)).count();
    let after_gait = failures
        .iter()
        .filter(|f| f.attempted == Action::Search && f.due_to == Some(Action::Gait))
        .count();
    notes.push(format!(
        "Of the {} interleaved trials {} failed: {} because of a gait execution the tolerance had \
         allowed ({after_gait} of them at the exchange that started the following search), {} \
         because of a search step. The thesis: \"the system often considered the robot close \
         enough ... and failed nevertheless\"; the summary table gives, per Θ, the trials that \
         survived and the share of actions that executed the stored commands.",
        c.gaits.len() * n_theta,
        failures.len(),
        due(Action::Gait),
        due(Action::Search),
    ));
    notes
}
