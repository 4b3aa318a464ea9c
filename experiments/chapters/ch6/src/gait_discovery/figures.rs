//! The experiment's figures: each named gait's animation, the named gaits'
//! walks (figures 6.6-6.8), and the ranking of the long walks.

use model::{BipedState, Command, Model, Terrain, Walker};
use skills::gaits::Gait;
use skills::walks::WalkRecord;
use stage::readout::{Animation, repeated_gait, stick_strip};
use stage::{Figure, Series, SeriesStyle};

use super::{ANIMATED_EXECUTIONS, WalkStats};

/// Each named gait executed again and again until it fails, animated.
pub(super) fn animations(model: &Model, gaits: &[Gait]) -> Vec<Animation> {
    let mut animations = Vec::new();
    for g in gaits {
        let frames = repeated_gait(
            model,
            &Terrain::flat(),
            g.walker(),
            &g.commands(),
            ANIMATED_EXECUTIONS,
        );
        animations.push(Animation::of_walk(
            model,
            &Terrain::flat(),
            format!("gait-discovery-{}", g.name),
            format!(
                "Gait `{}` as cut from the walk of `{}` from cell {} (before linearisation), \
                 executed again and again until it fails (at most {ANIMATED_EXECUTIONS} times)",
                g.name, g.search, g.cell
            ),
            &frames,
        ));
    }
    animations
}

/// Figures 6.6-6.8: the named gaits' walks from their start cells, the
/// first `figure_steps` steps of each (`searches`: names and torques;
/// `walks`: index into `searches`, start posture, record).
pub(super) fn walk_strips(
    model: &Model,
    searches: &[(String, Vec<[f64; 3]>)],
    walks: &[(usize, [f64; 5], WalkRecord)],
    figure_steps: u64,
    gaits: &[Gait],
) -> Vec<Figure> {
    let mut figures = Vec::new();
    for g in gaits {
        let Some((si, q, record)) = walks
            .iter()
            .find(|(si, _, r)| r.cell == g.cell && searches[*si].0 == g.search)
        else {
            continue;
        };
        if figure_steps == 0 {
            break;
        }
        let torques = &searches[*si].1;
        let mut w = record.first(model, Walker::at_origin(BipedState::at_rest(*q)));
        let mut frames = vec![w];
        for step in record.commands.iter().take(figure_steps as usize) {
            w = w.exchange(model);
            frames.push(w);
            for &i in step {
                w = Walker {
                    state: model.step(
                        &w.state,
                        Command {
                            u: torques[i as usize],
                        },
                    ),
                    ..w
                };
                frames.push(w);
            }
        }
        figures.extend(stick_strip(
            model,
            &frames,
            &format!("gait-discovery-{}", g.name),
            "Figures 6.6-6.8",
            &format!(
                "the first {} steps of `{}` from the start cell of gait `{}` (cell {})",
                figure_steps, g.search, g.name, g.cell
            ),
            "0.04 s apart",
        ));
    }
    figures
}

/// Regularity against displacement: the ranking the selection reads, a
/// series per search (`names`).
pub(super) fn ranking<'a>(names: impl Iterator<Item = &'a String>, walks: &[WalkStats]) -> Figure {
    let series = names
        .enumerate()
        .map(|(si, name)| Series {
            label: name.clone(),
            style: SeriesStyle::Points,
            points: walks
                .iter()
                .filter(|w| w.search as usize == si)
                .map(|w| (1000.0 * w.forward_per_step_m, w.mean_end_evaluation))
                .collect(),
        })
        .collect();
    Figure {
        name: "gait-discovery-ranking".into(),
        title: "Long walks: displacement against regularity (the ranking of 6.3)".into(),
        x_label: "net forward displacement per step (mm)".into(),
        y_label: "mean evaluation E at the step ends (dimensionless)".into(),
        series,
    }
}
