//! What gathering a stage produces: tables, headline metrics, figures,
//! notes and whole documents; the coordinator renders and writes them.

use std::fmt;

use model::base::table::Table;

pub use crate::figure::{Figure, Series, SeriesStyle};

/// A number the thesis reports: a value or a range `lo..hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThesisValue {
    Value(f64),
    Range(f64, f64),
}

impl fmt::Display for ThesisValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ThesisValue::Value(v) => write!(f, "{v}"),
            ThesisValue::Range(lo, hi) => write!(f, "{lo}..{hi}"),
        }
    }
}

/// A headline number beside the thesis's.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub experiment: &'static str,
    /// The part of the metric key after `experiment/` (see [`super::thesis`]).
    pub metric: &'static str,
    pub thesis: ThesisValue,
    pub measured: f64,
    /// The count behind it when it is a rate (`measured` = hits / of).
    pub count: Option<super::readout::Count>,
}

impl Metric {
    /// The metric with the count behind its rate.
    #[must_use]
    pub fn with_count(self, hits: usize, of: usize) -> Metric {
        Metric {
            count: Some(super::readout::Count::new(hits, of)),
            ..self
        }
    }
}

/// What gathering a stage produces for the output directory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageOutput {
    pub tables: Vec<Table>,
    pub metrics: Vec<Metric>,
    pub figures: Vec<Figure>,
    /// Paragraphs for report.md about what this run found.
    pub notes: Vec<String>,
    /// Whole files for the run directory (the gait library); a later
    /// stage's document replaces an earlier one of the same name.
    pub documents: Vec<Document>,
    /// Headline numbers of gaitfarm's departures from the thesis (they
    /// have no thesis value; `summary.csv` lists them after the metrics).
    pub departures: Vec<super::readout::Departure>,
    /// Walks as data for the report's animated views.
    pub animations: Vec<super::readout::Animation>,
}

/// A file of the run directory that is neither a table nor a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// A plain file name, e.g. `gaits.toml`.
    pub name: String,
    pub text: String,
}
