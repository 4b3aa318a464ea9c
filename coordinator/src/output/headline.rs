//! The headline numbers of a run, one list for `summary.csv`, the report
//! and the terminal: the thesis's metrics first, then gaitfarm's
//! departures from the thesis (its own search, controller, teacher…),
//! which have no thesis value.

use std::fmt::Write;

use experiments::stage::Count;
use experiments::stage::thesis::ThesisValue;

use super::ExperimentResult;
use super::numbers;
use super::numbers::comparison;

/// What a headline row is (`summary.csv`'s `kind` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A metric the thesis reports.
    Thesis,
    /// A number of one of gaitfarm's departures from the thesis.
    Departure,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Thesis => "thesis",
            Kind::Departure => "departure",
        }
    }
}

/// One headline number.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub kind: Kind,
    pub experiment: &'static str,
    pub metric: String,
    /// Whose departure it is, in words (empty for the thesis's metrics).
    pub by: String,
    /// `None` for a departure.
    pub thesis: Option<ThesisValue>,
    pub measured: f64,
    pub count: Option<Count>,
}

impl Row {
    /// The measured value as a person reads it.
    pub fn measured_text(&self) -> String {
        numbers::measured(self.measured, self.count)
    }
    /// The thesis's value as a person reads it (empty for a departure).
    pub fn thesis_text(&self) -> String {
        self.thesis
            .map(|t| numbers::thesis(t, self.count.is_some()))
            .unwrap_or_default()
    }
    /// How the measurement compares with the thesis (empty for a departure).
    pub fn comparison_text(&self) -> String {
        self.thesis
            .map(|t| comparison(t, self.measured))
            .unwrap_or_default()
    }
}

/// Every headline row of the results: the thesis's metrics in pipeline
/// order, then the departures in pipeline order.
pub fn rows(results: &[ExperimentResult]) -> Vec<Row> {
    let thesis = results.iter().flat_map(|r| &r.output.metrics).map(|m| Row {
        kind: Kind::Thesis,
        experiment: m.experiment,
        metric: m.metric.to_owned(),
        by: String::new(),
        thesis: Some(m.thesis),
        measured: m.measured,
        count: m.count,
    });
    let departures = results
        .iter()
        .flat_map(|r| &r.output.departures)
        .map(|d| Row {
            kind: Kind::Departure,
            experiment: d.experiment,
            metric: d.metric.clone(),
            by: d.by.clone(),
            thesis: None,
            measured: d.measured,
            count: d.count,
        });
    thesis.chain(departures).collect()
}

/// The headline as plain text for a terminal: two aligned tables, the
/// thesis's metrics and the departures.
pub fn text(rows: &[Row]) -> String {
    let mut out = String::new();
    let thesis: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| r.kind == Kind::Thesis)
        .map(|r| {
            vec![
                r.experiment.to_owned(),
                r.metric.clone(),
                r.thesis_text(),
                r.measured_text(),
                r.comparison_text(),
            ]
        })
        .collect();
    let departures: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| r.kind == Kind::Departure)
        .map(|r| {
            vec![
                r.experiment.to_owned(),
                r.metric.clone(),
                r.measured_text(),
                r.by.clone(),
            ]
        })
        .collect();
    if !thesis.is_empty() {
        out.push_str("The thesis beside this run:\n");
        aligned(
            &mut out,
            &["experiment", "metric", "thesis", "measured", "vs thesis"],
            &thesis,
            &[false, false, true, true, false],
        );
    }
    if !departures.is_empty() {
        if !out.is_empty() {
            out.push('\n');
        }
        out.push_str("gaitfarm's departures from the thesis:\n");
        aligned(
            &mut out,
            &["experiment", "metric", "measured", "by"],
            &departures,
            &[false, false, true, false],
        );
    }
    out
}

/// Columns padded to their widest cell (`right`: right-aligned).
fn aligned(out: &mut String, header: &[&str], rows: &[Vec<String>], right: &[bool]) {
    let width = |i: usize| {
        rows.iter()
            .map(|r| r[i].chars().count())
            .chain([header[i].chars().count()])
            .max()
            .unwrap_or(0)
    };
    let widths: Vec<usize> = (0..header.len()).map(width).collect();
    let line = |out: &mut String, cells: Vec<&str>| {
        let mut l = String::from(" ");
        for (i, c) in cells.iter().enumerate() {
            let pad = widths[i].saturating_sub(c.chars().count());
            l.push(' ');
            if right[i] {
                l.push_str(&" ".repeat(pad));
                l.push_str(c);
            } else {
                l.push_str(c);
                if i + 1 < cells.len() {
                    l.push_str(&" ".repeat(pad));
                }
            }
            l.push(' ');
        }
        let _ = writeln!(out, "{}", l.trim_end());
    };
    line(out, header.to_vec());
    for r in rows {
        line(out, r.iter().map(String::as_str).collect());
    }
}
