//! Figures as SVG charts. plotters' SVG backend writes text as `<text>`
//! elements, so no system fonts are needed.
//!
//! A series named after a search, a gait or a controller has that one's
//! colour in every figure ([`Palette`]); other series take the generic
//! colours in order. The legend sits beside the plot, never over its data.

use std::ops::Range;

use experiments::Manifest;
use experiments::stage::{Figure, SeriesStyle};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// The plot's size; a legend adds its own width on the right.
const SIZE: (u32, u32) = (800, 500);

/// Generic series colours, in order (colour-blind safe, after Okabe and Ito).
const COLOURS: &[RGBColor] = &[
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Colours of named things (searches, gaits, controllers), in the order
/// the names are registered; distinct from each other.
const NAMED: &[RGBColor] = &[
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(57, 59, 121),
    RGBColor(173, 73, 74),
    RGBColor(99, 121, 57),
    RGBColor(140, 109, 49),
];

/// The controllers of chapter 7 as the figures name them.
pub const CONTROLLERS: [&str; 3] = ["inertial", "positional", "open loop"];

/// One colour per search, gait and controller of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    names: Vec<String>,
}

impl Palette {
    /// The manifest's searches (in its order), the named gaits and the
    /// controllers.
    pub fn of(manifest: &Manifest) -> Palette {
        Palette::with_searches(manifest.searches.keys().cloned())
    }

    /// The given searches, the named gaits and the controllers.
    pub fn with_searches(searches: impl Iterator<Item = String>) -> Palette {
        let names = searches
            .chain(
                experiments::commands::gait_names()
                    .iter()
                    .map(|s| (*s).to_owned()),
            )
            .chain(CONTROLLERS.iter().map(|s| (*s).to_owned()))
            .collect();
        Palette { names }
    }

    /// The colour of the thing a series label names: the label is the name,
    /// or starts with it (plain or in backticks) followed by a space, a
    /// parenthesis, a colon or a comma.
    pub fn colour(&self, label: &str) -> Option<RGBColor> {
        let label = label.trim_start_matches('`');
        // The longest match wins: `thesis-backtrack` over `thesis`.
        let mut best: Option<(usize, usize)> = None;
        for (i, name) in self.names.iter().enumerate() {
            let Some(rest) = label.strip_prefix(name.as_str()) else {
                continue;
            };
            let rest = rest.trim_start_matches('`');
            let bounded = rest.is_empty() || rest.starts_with([' ', '(', ':', ',']);
            if bounded && best.is_none_or(|(_, len)| name.len() > len) {
                best = Some((i, name.len()));
            }
        }
        best.map(|(i, _)| NAMED[i % NAMED.len()])
    }
}

impl Default for Palette {
    fn default() -> Self {
        Palette::with_searches(experiments::commands::default_search_names().into_iter())
    }
}

/// Renders `figure` as a standalone SVG document, with the default
/// manifest's palette.
pub fn svg(figure: &Figure) -> anyhow::Result<String> {
    svg_with(figure, &Palette::default())
}

/// Renders `figure` as a standalone SVG document.
pub fn svg_with(figure: &Figure, palette: &Palette) -> anyhow::Result<String> {
    let mut out = String::new();
    draw(figure, palette, &mut out)
        .map_err(|e| anyhow::anyhow!("drawing figure `{}`: {e}", figure.name))?;
    Ok(out)
}

/// Each series' colour: its name's, else the next generic one.
fn colours(figure: &Figure, palette: &Palette) -> Vec<RGBColor> {
    let mut next = 0;
    figure
        .series
        .iter()
        .map(|s| {
            if s.style == SeriesStyle::Terrain {
                return RGBColor(122, 106, 85);
            }
            if s.style == SeriesStyle::Text {
                return RGBColor(40, 40, 40);
            }
            palette.colour(&s.label).unwrap_or_else(|| {
                let c = COLOURS[next % COLOURS.len()];
                next += 1;
                c
            })
        })
        .collect()
}

/// Legend entries are cut to this many characters.
const LEGEND_CHARS: usize = 44;

fn draw(
    figure: &Figure,
    palette: &Palette,
    out: &mut String,
) -> Result<(), Box<dyn std::error::Error>> {
    let points = || {
        figure
            .series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let x_range = padded(points().map(|p| p.0));
    let y_range = padded(points().map(|p| p.1));
    let colours = colours(figure, palette);
    let legend = legend_entries(figure);
    let legend_width = legend
        .iter()
        .map(|(_, l)| l.chars().count())
        .max()
        .map_or(0, |c| 50 + 8 * c as u32);

    let root = SVGBackend::with_string(out, (SIZE.0 + legend_width, SIZE.1)).into_drawing_area();
    root.fill(&WHITE)?;
    let (plot, side) = root.split_horizontally(SIZE.0);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&figure.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range, y_range.clone())?;
    chart
        .configure_mesh()
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;

    draw_series(&mut chart, figure, &colours)?;
    // The legend, beside the plot.
    draw_legend(&side, figure, &legend, &colours)?;
    let _ = y_range;
    root.present()?;
    Ok(())
}

/// The legend's entries: each labelled series (text series aside) by
/// index, its label cut to [`LEGEND_CHARS`].
fn legend_entries(figure: &Figure) -> Vec<(usize, String)> {
    figure
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty() && s.style != SeriesStyle::Text)
        .map(|(i, s)| {
            let mut l: String = s.label.chars().take(LEGEND_CHARS).collect();
            if s.label.chars().count() > LEGEND_CHARS {
                l.push('…');
            }
            (i, l)
        })
        .collect()
}

/// The chart `draw` builds: f64 axes on the SVG backend.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws every series of `figure` on `chart`, each in its style.
fn draw_series(
    chart: &mut Chart<'_, '_>,
    figure: &Figure,
    colours: &[RGBColor],
) -> Result<(), Box<dyn std::error::Error>> {
    // Terrain first, so that everything else is drawn over it.
    let order = figure
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| s.style == SeriesStyle::Terrain)
        .chain(
            figure
                .series
                .iter()
                .enumerate()
                .filter(|(_, s)| s.style != SeriesStyle::Terrain),
        );
    for (i, series) in order {
        let colour = colours[i];
        let data = series
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let line = colour.stroke_width(2);
        match series.style {
            SeriesStyle::Line => {
                chart.draw_series(LineSeries::new(data, line))?;
            }
            SeriesStyle::Dashed => {
                chart.draw_series(DashedLineSeries::new(data, 8, 5, line))?;
            }
            SeriesStyle::Points => {
                chart.draw_series(data.map(|p| Circle::new(p, 3, colour.filled())))?;
            }
            SeriesStyle::Squares => {
                chart.draw_series(data.map(|p| {
                    EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], colour.filled())
                }))?;
            }
            SeriesStyle::Terrain => {
                chart.draw_series(LineSeries::new(data, colour.mix(0.6).stroke_width(3)))?;
            }
            SeriesStyle::ErrorBars => {
                let ends: Vec<(f64, f64)> = data.collect();
                chart
                    .draw_series(ends.chunks_exact(2).map(|bar| {
                        PathElement::new(vec![bar[0], bar[1]], colour.stroke_width(1))
                    }))?;
                // Caps: short horizontal strokes at both ends.
                chart.draw_series(ends.iter().map(|&p| {
                    EmptyElement::at(p) + PathElement::new(vec![(-4, 0), (4, 0)], colour)
                }))?;
            }
            SeriesStyle::Text => {
                let font = ("sans-serif", 11).into_font().color(&colour);
                chart
                    .draw_series(data.map(|p| Text::new(series.label.clone(), p, font.clone())))?;
            }
        }
    }
    Ok(())
}

/// Draws the legend's entries on `side`, one row each: the series' mark,
/// then its label.
fn draw_legend(
    side: &DrawingArea<SVGBackend<'_>, Shift>,
    figure: &Figure,
    legend: &[(usize, String)],
    colours: &[RGBColor],
) -> Result<(), Box<dyn std::error::Error>> {
    for (row, (i, label)) in legend.iter().enumerate() {
        let y = 60 + 24 * row as i32;
        let colour = colours[*i];
        let x = 10;
        match figure.series[*i].style {
            SeriesStyle::Points => {
                side.draw(&Circle::new((x + 10, y), 4, colour.filled()))?;
            }
            SeriesStyle::Squares => {
                side.draw(&Rectangle::new(
                    [(x + 6, y - 4), (x + 14, y + 4)],
                    colour.filled(),
                ))?;
            }
            SeriesStyle::ErrorBars => {
                side.draw(&PathElement::new(
                    vec![(x + 11, y - 7), (x + 11, y + 7)],
                    colour.stroke_width(1),
                ))?;
            }
            SeriesStyle::Text => {}
            SeriesStyle::Line | SeriesStyle::Terrain => {
                side.draw(&PathElement::new(
                    vec![(x, y), (x + 22, y)],
                    colour.stroke_width(2),
                ))?;
            }
            SeriesStyle::Dashed => {
                side.draw(&PathElement::new(
                    vec![(x, y), (x + 8, y)],
                    colour.stroke_width(2),
                ))?;
                side.draw(&PathElement::new(
                    vec![(x + 13, y), (x + 22, y)],
                    colour.stroke_width(2),
                ))?;
            }
        }
        side.draw(&Text::new(
            label.clone(),
            (x + 30, y - 8),
            ("sans-serif", 15).into_font(),
        ))?;
    }
    Ok(())
}

/// The range of `values` with a 5 % margin; a unit range when empty, and
/// widened around a single value.
fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        (hi - lo) * 0.05
    } else {
        lo.abs().max(1.0) * 0.5
    };
    (lo - pad)..(hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_keeps_its_colour_and_the_longest_name_wins() {
        let p = Palette::default();
        let thesis = p.colour("thesis").unwrap();
        let backtrack = p.colour("thesis-backtrack").unwrap();
        assert_ne!(thesis, backtrack);
        assert_eq!(p.colour("`thesis-backtrack` (20 steps)"), Some(backtrack));
        assert_eq!(
            p.colour("fast-forward"),
            p.colour("fast-forward: 3 repeats")
        );
        assert_eq!(p.colour("cell 12 (40 steps)"), None);
        assert_eq!(p.colour("thesisx"), None);
        assert!(p.colour("inertial").is_some());
    }

    #[test]
    fn a_text_series_writes_its_label_at_each_point_and_has_no_legend_entry() {
        use experiments::stage::Series;
        let f = Figure {
            name: "t".into(),
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![
                Series {
                    label: "dots".into(),
                    style: SeriesStyle::Points,
                    points: vec![(0.0, 0.0), (1.0, 1.0)],
                },
                Series {
                    label: "fence 8 mm".into(),
                    style: SeriesStyle::Text,
                    points: vec![(0.5, 0.5), (0.8, 0.2)],
                },
            ],
        };
        let svg = svg(&f).unwrap();
        assert_eq!(svg.matches("fence 8 mm").count(), 2);
        // The legend holds only the dots: the plot is as wide as with
        // them alone.
        let mut alone = f.clone();
        alone.series.pop();
        let width = |s: &str| s[..s.find('>').unwrap()].to_string();
        assert_eq!(width(&svg), width(&super::svg(&alone).unwrap()));
    }
}
