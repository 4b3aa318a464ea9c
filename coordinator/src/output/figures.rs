//! Figures as SVG line charts. plotters' SVG backend writes text as
//! `<text>` elements, so no system fonts are needed.

use std::ops::Range;

use experiments::stage::{Figure, SeriesStyle};
use plotters::prelude::*;

const SIZE: (u32, u32) = (800, 500);

/// Series colours, in order (colour-blind safe, after Okabe and Ito).
const COLOURS: &[RGBColor] = &[
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Renders `figure` as a standalone SVG document.
pub fn svg(figure: &Figure) -> anyhow::Result<String> {
    let mut out = String::new();
    draw(figure, &mut out).map_err(|e| anyhow::anyhow!("drawing figure `{}`: {e}", figure.name))?;
    Ok(out)
}

fn draw(figure: &Figure, out: &mut String) -> Result<(), Box<dyn std::error::Error>> {
    let points = || {
        figure
            .series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let x_range = padded(points().map(|p| p.0));
    let y_range = padded(points().map(|p| p.1));

    let root = SVGBackend::with_string(out, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&figure.title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range)?;
    chart
        .configure_mesh()
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;

    for (i, series) in figure.series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let data = series
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let line = colour.stroke_width(2);
        let annotation = match series.style {
            SeriesStyle::Line => chart.draw_series(LineSeries::new(data, line))?,
            SeriesStyle::Dashed => chart.draw_series(DashedLineSeries::new(data, 8, 5, line))?,
            SeriesStyle::Points => {
                chart.draw_series(data.map(|p| Circle::new(p, 3, colour.filled())))?
            }
            SeriesStyle::Squares => chart.draw_series(data.map(|p| {
                EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], colour.filled())
            }))?,
        };
        if series.label.is_empty() {
            continue; // no legend entry
        }
        let style = series.style;
        annotation
            .label(&series.label)
            .legend(move |(x, y)| -> DynElement<'static, _, _> {
                match style {
                    SeriesStyle::Points => Circle::new((x + 10, y), 3, colour.filled()).into_dyn(),
                    SeriesStyle::Squares => {
                        Rectangle::new([(x + 7, y - 3), (x + 13, y + 3)], colour.filled())
                            .into_dyn()
                    }
                    SeriesStyle::Line | SeriesStyle::Dashed => {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                            .into_dyn()
                    }
                }
            });
    }
    if figure.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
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
