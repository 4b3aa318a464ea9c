//! Each search's walks summed up: the success counts and rates over the
//! cells, the step statistics, how the walks ended; and what of that is a
//! thesis metric or a departure.

use std::collections::BTreeMap;

use skills::search::Algorithm;
use skills::walks::WalkRecord;
use stage::readout::{Count, Departure};
use stage::{Metric, thesis};

use super::Context;

/// One search's walks, summed up.
#[derive(Debug, Clone)]
pub(super) struct SearchSummary {
    pub name: String,
    /// Whether the search is a beam search (gaitfarm's).
    pub beam: bool,
    pub walks: usize,
    /// Walks that reached the short and the long milestone.
    pub ok_short: usize,
    pub ok_long: usize,
    /// The same over all cells.
    pub rate_short: f64,
    pub rate_long: f64,
    /// Step statistics over the walks that managed the short milestone:
    /// mean duration (s), mean length and net forward displacement (mm).
    pub step_s: f64,
    pub length_mm: f64,
    pub forward_mm: f64,
    /// Walks per way a walk ended (`none`: it did not).
    pub failures: BTreeMap<String, usize>,
}

/// Search `si`'s walks among `walks`, summed up.
pub(super) fn summarise(c: &Context, si: usize, walks: &[WalkRecord]) -> SearchSummary {
    let dt = c.model.dt_s;
    let (short, long) = (c.params.short_steps, c.params.max_steps);
    let (name, params) = &c.searches[si];
    let mine: Vec<&WalkRecord> = walks.iter().filter(|w| w.search as usize == si).collect();
    let ok_short: Vec<&&WalkRecord> = mine.iter().filter(|w| w.steps >= short).collect();
    let ok_long = mine.iter().filter(|w| w.steps >= long).count();
    // Step statistics over the walks that managed the short milestone.
    let (mut slices, mut steps, mut len, mut fwd) = (0.0, 0usize, 0.0, 0.0);
    for w in &ok_short {
        slices += w.slices.iter().map(|&s| f64::from(s)).sum::<f64>();
        steps += w.steps as usize;
        let l = w.step_lengths();
        len += l.iter().map(|d| d.abs()).sum::<f64>();
        fwd += l.iter().sum::<f64>();
    }
    let per = |x: f64| {
        if steps == 0 {
            f64::NAN
        } else {
            x / steps as f64
        }
    };
    let mut failures: BTreeMap<String, usize> = BTreeMap::new();
    for w in &mine {
        *failures
            .entry(w.failure.map_or("none".into(), |f| f.name()))
            .or_default() += 1;
    }
    SearchSummary {
        name: name.clone(),
        beam: params.algorithm == Algorithm::Beam,
        walks: mine.len(),
        ok_short: ok_short.len(),
        ok_long,
        rate_short: ok_short.len() as f64 / c.cells as f64,
        rate_long: ok_long as f64 / c.cells as f64,
        step_s: per(slices * dt),
        length_mm: 1000.0 * per(len),
        forward_mm: 1000.0 * per(fwd),
        failures,
    }
}

/// A beam search's headline numbers: its success counts at the `long` and
/// `short` milestones over the `cells`, and its step statistics.
pub(super) fn departures(s: &SearchSummary, short: u64, long: u64, cells: usize) -> Vec<Departure> {
    let name = &s.name;
    let by = format!("gaitfarm's search `{name}`");
    let mut d = Vec::new();
    d.push(Departure::rate(
        "step-search",
        format!("{name}.success_{long}_steps"),
        by.clone(),
        Count::new(s.ok_long, cells),
    ));
    d.push(Departure::rate(
        "step-search",
        format!("{name}.success_{short}_steps"),
        by.clone(),
        Count::new(s.ok_short, cells),
    ));
    for (key, v) in [
        ("net_forward_mm_per_step", s.forward_mm),
        ("mean_step_length_mm", s.length_mm),
        ("mean_step_duration_s", s.step_s),
    ] {
        d.push(Departure::new(
            "step-search",
            format!("{name}.{key}"),
            by.clone(),
            v,
        ));
    }
    d
}

/// The search that walks best over the long walk (then the short one).
pub(super) fn best(summaries: &[SearchSummary]) -> Option<&SearchSummary> {
    summaries.iter().max_by(|a, b| {
        a.rate_long
            .total_cmp(&b.rate_long)
            .then(a.rate_short.total_cmp(&b.rate_short))
    })
}

/// The thesis's metrics: the thesis searches' success at the short
/// milestone over the `cells`, and the step statistics of the [`best`]
/// search.
pub(super) fn metrics(summaries: &[SearchSummary], cells: usize) -> Vec<Metric> {
    let mut metrics = Vec::new();
    let find = |n: &str| summaries.iter().find(|s| s.name == n);
    if let Some(s) = find("thesis") {
        metrics.push(
            thesis::metric("step-search", "success_20_steps_plain", s.rate_short)
                .with_count(s.ok_short, cells),
        );
    }
    if let Some(s) = find("thesis-backtrack") {
        metrics.push(
            thesis::metric("step-search", "success_20_steps_backtrack", s.rate_short)
                .with_count(s.ok_short, cells),
        );
    }
    if let Some(best) = best(summaries) {
        metrics.push(thesis::metric(
            "step-search",
            "mean_step_duration_s",
            best.step_s,
        ));
        metrics.push(thesis::metric(
            "step-search",
            "mean_step_length_mm",
            best.length_mm,
        ));
    }
    metrics
}
