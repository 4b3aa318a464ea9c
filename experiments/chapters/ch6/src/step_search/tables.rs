//! The experiment's tables: every walk (`step-search`), each search's
//! summary (`step-search-summary`) and how its walks ended
//! (`step-search-failures`).

use skills::search::SearchParams;
use skills::walks::WalkRecord;
use stage::Table;

use super::summary::SearchSummary;

/// One row per walk, search by search (`dt`: the slice, s; `short`: the
/// shorter milestone, steps).
pub(super) fn per_walk(
    searches: &[(String, SearchParams)],
    walks: &[WalkRecord],
    dt: f64,
    short: u64,
) -> Table {
    let mut per_walk = Table::new(
        "step-search",
        &[
            "search",
            "cell",
            "steps",
            "failure",
            "forward_short_mm",
            "forward_mm",
            "mean_step_s",
            "mean_step_length_mm",
            "mean_end_evaluation",
        ],
    );
    for (si, (name, _)) in searches.iter().enumerate() {
        let mine: Vec<&WalkRecord> = walks.iter().filter(|w| w.search as usize == si).collect();
        for w in &mine {
            let n = w.steps as usize;
            let step_s = w.slices.iter().map(|&s| f64::from(s)).sum::<f64>() * dt / n.max(1) as f64;
            let lengths = w.step_lengths();
            let len_mm =
                1000.0 * lengths.iter().map(|d| d.abs()).sum::<f64>() / lengths.len().max(1) as f64;
            let e = w.evaluations.iter().sum::<f64>() / n.max(1) as f64;
            per_walk.push(vec![
                name.as_str().into(),
                w.cell.into(),
                w.steps.into(),
                w.failure.map_or("none".into(), |f| f.name()).into(),
                (1000.0 * w.forward(short as usize)).into(),
                (1000.0 * w.forward(n)).into(),
                step_s.into(),
                len_mm.into(),
                e.into(),
            ]);
        }
    }
    per_walk
}

/// One row per search.
pub(super) fn summary(summaries: &[SearchSummary]) -> Table {
    let mut summary = Table::new(
        "step-search-summary",
        &[
            "search",
            "walks",
            "success_short",
            "success_long",
            "rate_short_of_cells",
            "rate_long_of_cells",
            "mean_step_s",
            "mean_step_length_mm",
            "net_forward_per_step_mm",
        ],
    );
    for s in summaries {
        summary.push(vec![
            s.name.as_str().into(),
            s.walks.into(),
            s.ok_short.into(),
            s.ok_long.into(),
            s.rate_short.into(),
            s.rate_long.into(),
            s.step_s.into(),
            s.length_mm.into(),
            s.forward_mm.into(),
        ]);
    }
    summary
}

/// One row per search and way its walks ended.
pub(super) fn failures(summaries: &[SearchSummary]) -> Table {
    let mut failures = Table::new("step-search-failures", &["search", "failure", "walks"]);
    for s in summaries {
        for (f, n) in &s.failures {
            failures.push(vec![s.name.as_str().into(), f.as_str().into(), (*n).into()]);
        }
    }
    failures
}
