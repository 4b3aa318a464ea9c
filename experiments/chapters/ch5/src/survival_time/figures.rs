//! The experiment's figures: 5.2-5.5, the parameters above each threshold
//! against the number of tests.

use stage::{Figure, Series, SeriesStyle};

use super::Curve;

/// The figure of the `t`-th threshold's curve.
pub(super) fn threshold(t: usize, curve: &Curve) -> Figure {
    let th = curve.threshold;
    let mut lo_pts = Vec::new();
    let mut avg_pts = Vec::new();
    let mut hi_pts = Vec::new();
    for (n, &(lo, avg, hi)) in curve.points.iter().enumerate() {
        let x = (n + 1) as f64;
        lo_pts.push((x, lo as f64));
        avg_pts.push((x, avg));
        hi_pts.push((x, hi as f64));
    }
    let fig = ["5.2", "5.3", "5.4", "5.5"]
        .get(t)
        .copied()
        .unwrap_or("5.x");
    Figure {
        name: format!("survival-time-threshold-{th}"),
        title: format!("Figure {fig}: parameters above θ = {th} against the number of tests"),
        x_label: "tests (n)".into(),
        y_label: "parameters above threshold (count)".into(),
        series: vec![
            Series {
                label: "max".into(),
                style: SeriesStyle::Dashed,
                points: hi_pts,
            },
            Series {
                label: "average".into(),
                style: SeriesStyle::Line,
                points: avg_pts,
            },
            Series {
                label: "min".into(),
                style: SeriesStyle::Dashed,
                points: lo_pts,
            },
        ],
    }
}
