//! 10.1's figures: 9.1 (the backtracks the courses needed) and
//! 10.1-10.11 (the courses' profiles with the free foot's dots).

use std::collections::BTreeMap;

use crate::common::{CourseOutput, LaidWalk};
use stage::{Figure, Series, SeriesStyle};

/// Figure 9.1: the courses crossed `mm` apart by the backtracks they
/// needed, and at 21 the `not_crossed` courses not crossed with 20.
pub(crate) fn backtracks(outputs: &[CourseOutput], not_crossed: usize, mm: i64) -> Figure {
    let mut crossed_bt: BTreeMap<u64, usize> = BTreeMap::new();
    for o in outputs {
        let w = &o.walks[0].2;
        if w.crossed() {
            *crossed_bt.entry(w.backtracks).or_default() += 1;
        }
    }
    let mut points: Vec<(f64, f64)> = crossed_bt
        .iter()
        .map(|(&b, &c)| (b as f64, c as f64))
        .collect();
    points.push((21.0, not_crossed as f64));
    Figure {
        name: "random-courses-backtracks".into(),
        title: format!(
            "Figure 9.1: backtracks needed per course ({mm} mm apart); at 21: not crossed with 20"
        ),
        x_label: "backtracks (count)".into(),
        y_label: "courses (count)".into(),
        series: vec![Series {
            label: "courses".into(),
            style: SeriesStyle::Squares,
            points,
        }],
    }
}

/// Figures 10.1-10.11: the first courses' profiles with the free foot's
/// dots at 90 mm, one above the other, the end of a failed walk marked;
/// then 10.8 and 10.9: the first courses not crossed at 90 mm, and the
/// same courses 120 mm apart.
pub(crate) fn course_figures(outputs: &[CourseOutput], mm: [i64; 2]) -> Vec<Figure> {
    const PER_FIGURE: usize = 5;
    let mut figures: Vec<Figure> = outputs
        .chunks(PER_FIGURE)
        .take(2)
        .enumerate()
        .map(|(f, chunk)| {
            let first = f * PER_FIGURE;
            stacked(
                format!("random-courses-{}", f + 1),
                format!(
                    "Figures 10.1-10.11: courses {first}-{} ({} mm apart), one per row from the bottom",
                    first + chunk.len() - 1,
                    mm[0]
                ),
                chunk.iter().map(|o| &o.walks[0]).collect(),
            )
        })
        .collect();
    let failed: Vec<(usize, &CourseOutput)> = outputs
        .iter()
        .enumerate()
        .filter(|(_, o)| !o.walks[0].2.crossed())
        .take(PER_FIGURE)
        .collect();
    if !failed.is_empty() {
        let which = failed
            .iter()
            .map(|(i, _)| i.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        for (s, spacing) in mm.into_iter().enumerate() {
            figures.push(stacked(
                format!("random-courses-failed-at-{}mm-{spacing}mm", mm[0]),
                format!(
                    "Figure 10.{}: courses {which} (not crossed {} mm apart), {spacing} mm apart",
                    8 + s,
                    mm[0]
                ),
                failed.iter().map(|(_, o)| &o.walks[s]).collect(),
            ));
        }
    }
    figures
}

/// Courses one above the other, each its profile with the free foot's
/// dots and, where the walk failed, its end marked.
fn stacked(name: String, title: String, walks: Vec<&LaidWalk>) -> Figure {
    const STACK_MM: f64 = 60.0;
    let mut series = Vec::new();
    let mut dots = Vec::new();
    let mut ends = Vec::new();
    let right = walks
        .iter()
        .filter_map(|(_, marks, _)| marks.last())
        .map(|m| (1000.0 * m.1).ceil() as i32 + 40)
        .max()
        .unwrap_or(520)
        .max(520);
    for (i, (terrain, _, w)) in walks.iter().enumerate() {
        let lift = i as f64 * STACK_MM;
        series.push(Series {
            label: String::new(),
            style: SeriesStyle::Terrain,
            points: (-20..=right)
                .step_by(2)
                .map(|mm| {
                    let x = f64::from(mm) / 1000.0;
                    (f64::from(mm), 1000.0 * terrain.surface(x).height + lift)
                })
                .collect(),
        });
        dots.extend(
            w.dots
                .iter()
                .map(|d| (d.free[0] * 1000.0, d.free[2] * 1000.0 + lift)),
        );
        if !w.crossed()
            && let Some(d) = w.dots.last()
        {
            ends.push((d.free[0] * 1000.0, d.free[2] * 1000.0 + lift));
        }
    }
    series.push(Series {
        label: "free foot".into(),
        style: SeriesStyle::Points,
        points: dots,
    });
    series.push(Series {
        label: "where the walk failed".into(),
        style: SeriesStyle::Squares,
        points: ends,
    });
    Figure {
        name,
        title,
        x_label: "x, mm".into(),
        y_label: format!("height, mm (courses {STACK_MM} mm apart)"),
        series,
    }
}
