//! Figures as data: series of points and how each is drawn; the
//! coordinator renders them as SVG.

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
