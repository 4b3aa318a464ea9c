//! What gathering a stage produces: tables, headline metrics, figures,
//! notes and whole documents; the coordinator renders and writes them.

use super::thesis::ThesisValue;
use model::base::table::Table;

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

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    Line,
    Dashed,
    /// Filled circles.
    Points,
    /// Filled squares (figure 6.15's boxes).
    Squares,
    /// The ground's profile: drawn first, under everything else.
    Terrain,
    /// Vertical error bars: the points in pairs, (x, low) then (x, high).
    ErrorBars,
    /// The label written at each point (no legend entry): a panel's or a
    /// step's name.
    Text,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's entry; an empty label has none.
    pub label: String,
    pub style: SeriesStyle,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// The ground's profile around world x `ox` (m), `mm` millimetres either
    /// way: x in mm from `ox`, height in mm.
    pub fn ground(terrain: &model::Terrain, ox: f64, mm: std::ops::RangeInclusive<i32>) -> Series {
        Series {
            label: String::new(),
            style: SeriesStyle::Terrain,
            points: mm
                .map(|i| {
                    let dx = f64::from(i);
                    (dx, 1000.0 * terrain.surface(ox + dx / 1000.0).height)
                })
                .collect(),
        }
    }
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
