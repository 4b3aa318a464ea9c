//! The experiment's figures: figures 7.12 (inertial) and 7.13
//! (positional), and the same for gaitfarm's controller, each beside open
//! loop.

use stage::{Figure, Series, SeriesStyle};

use super::Swept;

/// The parts of each controller's figure: (a) responsiveness, (b)
/// perception.
const PARTS: [(&str, &str, &str); 2] = [
    (
        "a",
        "responsiveness",
        "X: rates scaled by 1 + X every slice",
    ),
    ("b", "perception", "offset of every perceived angle, rad"),
];

/// Two figures per controller (`swept[0]`, open loop, is the dashed line
/// of each).
pub(super) fn sweeps(swept: &[Swept]) -> Vec<Figure> {
    let mut figures = Vec::new();
    for (k, s) in swept.iter().enumerate().skip(1) {
        let name = s.name;
        let figure = match name {
            "inertial" => "7.12",
            "positional" => "7.13",
            other => other,
        };
        for (part, kind, x_label) in PARTS {
            let series = |j: usize, style| {
                let points = match kind {
                    "responsiveness" => &swept[j].responsiveness,
                    _ => &swept[j].perception,
                };
                Series {
                    label: swept[j].name.to_owned(),
                    style,
                    points: points.iter().map(|&(x, r)| (x, r as f64)).collect(),
                }
            };
            figures.push(Figure {
                name: if figure == name {
                    format!("robustness-{name}-{part}")
                } else {
                    format!("robustness-fig{}{part}", figure.replace('.', "-"))
                },
                title: if figure == name {
                    format!("{name} control (as Fig. 7.13{part}), {kind}")
                } else {
                    format!("Fig. {figure}{part}: {name} control, {kind}")
                },
                x_label: x_label.into(),
                y_label: "gait executions survived (count)".into(),
                series: vec![series(k, SeriesStyle::Line), series(0, SeriesStyle::Dashed)],
            });
        }
    }
    figures
}
