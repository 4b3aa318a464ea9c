//! The experiment's figures 6.9-6.12: the footsteps of each turn.

use skills::gaits::Gait;
use stage::{Figure, Series, SeriesStyle};

use super::phases::{Phase, TurnRecord};
use super::{TurnUnit, TurningParams};

/// The footstep plots: per turn, the support foot's x over the steps; the
/// from-gait's own cell by phase, the other cells as lines (`units` and
/// their `walks`; the units index the `gaits`).
pub(super) fn footsteps(
    p: &TurningParams,
    gaits: &[Gait],
    units: &[TurnUnit],
    walks: &[TurnRecord],
) -> Vec<Figure> {
    let mut figures = Vec::new();
    for [fname, tname] in &p.turns {
        let mine: Vec<(&TurnUnit, &TurnRecord)> = units
            .iter()
            .zip(walks)
            .filter(|(u, _)| gaits[u.from].name == *fname && gaits[u.to].name == *tname)
            .collect();
        let Some(((first, r0), others)) = mine.split_first().map(|(f, o)| (*f, o)) else {
            continue;
        };
        let mut series: Vec<Series> = [Phase::Walk, Phase::Approach, Phase::After]
            .iter()
            .map(|&ph| Series {
                label: format!(
                    "cell {}: {}",
                    first.cell,
                    match ph {
                        Phase::Walk => "walking",
                        Phase::Approach => "approaching",
                        Phase::After => "walking back",
                    }
                ),
                style: SeriesStyle::Points,
                points: r0
                    .steps
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| s.phase == ph)
                    .map(|(i, s)| ((i + 1) as f64, 1000.0 * s.foot[0]))
                    .collect(),
            })
            .collect();
        for (u, r) in others {
            series.push(Series {
                label: format!("cell {}", u.cell),
                style: SeriesStyle::Line,
                points: r
                    .steps
                    .iter()
                    .enumerate()
                    .map(|(i, s)| ((i + 1) as f64, 1000.0 * s.foot[0]))
                    .collect(),
            });
        }
        figures.push(Figure {
            name: format!("turning-footsteps-{fname}-to-{tname}"),
            title: format!("Figures 6.9-6.12: turning from `{fname}` to `{tname}`"),
            x_label: format!(
                "step ({} walking, up to {} approaching `{tname}`'s start, {} walking back)",
                p.walk_steps, p.approach_steps, p.after_steps
            ),
            y_label: "forward position of the support foot (mm)".into(),
            series,
        });
    }
    figures
}
