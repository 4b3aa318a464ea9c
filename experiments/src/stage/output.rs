//! What gathering a stage produces: tables, headline metrics, figures,
//! notes and whole documents; the coordinator renders and writes them.

use super::thesis::ThesisValue;
use crate::base::table::Table;

/// A headline number beside the thesis's.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub experiment: &'static str,
    /// The part of the metric key after `experiment/` (see [`super::thesis`]).
    pub metric: &'static str,
    pub thesis: ThesisValue,
    pub measured: f64,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    Line,
    Dashed,
    /// Filled circles.
    Points,
    /// Filled squares (figure 6.15's boxes).
    Squares,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's entry; an empty label has none.
    pub label: String,
    pub style: SeriesStyle,
    pub points: Vec<(f64, f64)>,
}

/// A figure to draw (the coordinator renders it as SVG).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem: written as `figures/<name>.svg`.
    pub name: String,
    /// Caption, naming the thesis figure it reproduces.
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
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
}

/// A file of the run directory that is neither a table nor a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// A plain file name, e.g. `gaits.toml`.
    pub name: String,
    pub text: String,
}
