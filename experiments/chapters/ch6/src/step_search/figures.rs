//! The experiment's figures: each search's footsteps (the thesis's figures
//! 6.3-6.5), and the most regular long walker of the best search as stick
//! figures (figure 6.2) and animated.

use model::{BipedState, Model, ModelParams, Terrain, Walker};
use skills::search::SearchParams;
use skills::walks::{WalkLibrary, WalkRecord};
use stage::readout::{Animation, stick_strip};
use stage::{Figure, Series, SeriesStyle};

/// Footstep plots (the thesis's figures 6.3-6.5): per search, the first
/// `plots` cells' footsteps, one row each.
pub(super) fn footsteps(
    searches: &[(String, SearchParams)],
    walks: &[WalkRecord],
    plots: u64,
) -> Vec<Figure> {
    let mut figures = Vec::new();
    for (si, (name, _)) in searches.iter().enumerate() {
        // The longest walkers (then the first cells), as the thesis
        // shows its successful walks.
        let mut mine: Vec<&WalkRecord> = walks.iter().filter(|w| w.search as usize == si).collect();
        mine.sort_by_key(|w| (std::cmp::Reverse(w.steps), w.cell));
        let mut series: Vec<Series> = mine
            .iter()
            .take(plots as usize)
            .enumerate()
            .map(|(row, w)| Series {
                label: format!("cell {} ({} steps)", w.cell, w.steps),
                style: SeriesStyle::Points,
                points: w
                    .footsteps
                    .iter()
                    .take(40)
                    .map(|f| (1000.0 * f.0, row as f64))
                    .collect(),
            })
            .collect();
        // The ground under each row of dots (these walks are on flat
        // ground, so it is a level line).
        let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
        let (lo, hi) = xs.fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
        let ground = stage::readout::profile(&Terrain::flat(), lo / 1000.0, hi / 1000.0);
        for row in 0..series.len() {
            series.push(Series {
                label: if row == 0 {
                    "ground (flat)".into()
                } else {
                    String::new()
                },
                style: SeriesStyle::Terrain,
                points: ground
                    .iter()
                    .filter_map(|&(x, h)| h.map(|_| (1000.0 * x, row as f64 - 0.2)))
                    .collect(),
            });
        }
        figures.push(Figure {
            name: format!("step-search-footsteps-{name}"),
            title: format!("Footsteps of `{name}`: its longest walks, first 40 steps"),
            x_label: "forward position of the support foot (mm)".into(),
            y_label: "walk (the dots stop at failure)".into(),
            series,
        });
    }
    figures
}

/// Figure 6.2: the most regular walker of the best search, 3 steps, and
/// the whole of that walk, slice by slice, animated (`starts`: the cells'
/// start postures); `None` when no search walked.
pub(super) fn longest_walk(
    params: ModelParams,
    searches: &[(String, SearchParams)],
    starts: &[(u64, [f64; 5])],
    lib: &WalkLibrary,
) -> Option<([Figure; 2], Animation)> {
    let best = lib.best_search()?;
    let regularity =
        |w: &WalkRecord| w.evaluations.iter().sum::<f64>() / w.evaluations.len().max(1) as f64;
    let walker = lib.of(best).filter(|w| w.steps > 0).max_by(|a, b| {
        a.steps
            .cmp(&b.steps)
            .then(regularity(b).total_cmp(&regularity(a)))
    });
    let search = searches.iter().find(|(n, _)| n == best);
    let start = walker.and_then(|w| starts.iter().find(|s| s.0 == w.cell));
    let (Some(w), Some((_, search)), Some((_, q))) = (walker, search, start) else {
        return None;
    };
    let model = Model::new(params);
    let mut torques = params.torques;
    if let Some(n) = search.neutral_nm {
        torques.neutral_nm = n;
    }
    let commands = model::Command::all(&torques);
    let f = w.replay(
        &model,
        &commands,
        Walker::at_origin(BipedState::at_rest(*q)),
        3,
    );
    let caption = format!("the first 3 steps of `{best}` from cell {}", w.cell);
    let figures = stick_figures(&model, &f, "step-search-walk", &caption);
    // The whole of that walk, slice by slice, animated.
    let all = w.replay(
        &model,
        &commands,
        Walker::at_origin(BipedState::at_rest(*q)),
        w.commands.len(),
    );
    let animation = Animation::of_walk(
        &model,
        &Terrain::flat(),
        "step-search-longest".into(),
        format!(
            "The longest walk of `{best}`: {} steps from cell {} on flat ground (its first 3 \
             steps are figure 6.2)",
            w.steps, w.cell
        ),
        &all,
    );
    Some((figures, animation))
}

/// Figure 6.2: a stick-figure strip of a walk in pitch (side) and roll
/// (front) view, one frame per 0.04 s slice, frames side by side.
fn stick_figures(model: &Model, frames: &[Walker], name: &str, caption: &str) -> [Figure; 2] {
    stick_strip(model, frames, name, "Figure 6.2", caption, "0.04 s apart")
}
