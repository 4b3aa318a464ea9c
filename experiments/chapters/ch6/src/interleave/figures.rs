//! The experiment's figure 6.15, one per gait.

use skills::gaits::Gait;
use stage::{Figure, Series, SeriesStyle};

use super::trial::{Action, Trial};

/// Figure 6.15 for `gait`, whose trials at the tolerances `thetas` are
/// `trials` (`max`: the actions a trial is given): a row per Θ, squares
/// for search, circles for gait executions, a mark after the last action
/// where the next one failed.
pub(super) fn figure_6_15(gait: &Gait, thetas: &[f64], trials: &[Trial], max: usize) -> Figure {
    let (mut search, mut exec, mut fail) = (Vec::new(), Vec::new(), Vec::new());
    for (t, &y) in trials.iter().zip(thetas) {
        for (i, a) in t.actions.iter().enumerate() {
            let p = ((i + 1) as f64, y);
            match a {
                Action::Search => search.push(p),
                Action::Gait => exec.push(p),
            }
        }
        if t.failure.is_some() {
            fail.push(((t.actions.len() + 1) as f64, y));
        }
    }
    Figure {
        name: format!("interleave-fig-6-15-{}", gait.name),
        title: format!(
            "Figure 6.15: interleaving search and `{}` (trials end after {max})",
            gait.name
        ),
        x_label: "step or gait execution (n)".into(),
        y_label: "tolerance Θ (distance in the inner state space)".into(),
        series: vec![
            Series {
                label: "search".into(),
                style: SeriesStyle::Squares,
                points: search,
            },
            Series {
                label: "gait execution".into(),
                style: SeriesStyle::Points,
                points: exec,
            },
            Series {
                label: "failure".into(),
                style: SeriesStyle::Points,
                points: fail,
            },
        ],
    }
}
