//! The experiment's tables: the long walks (`gait-discovery-walks`) and the
//! named gaits (`gaits`).

use model::Model;
use skills::gaits::Gait;
use stage::Table;

use super::WalkStats;

/// One row per replayed walk (`searches`: the searches' names and their
/// commands' torques).
pub(super) fn walks_table(searches: &[(String, Vec<[f64; 3]>)], walks: &[WalkStats]) -> Table {
    let mut table = Table::new(
        "gait-discovery-walks",
        &[
            "search",
            "cell",
            "steps",
            "mean_end_evaluation",
            "forward_per_step_mm",
            "mean_step_distance",
            "most_linear_step",
            "most_linear_distance",
        ],
    );
    for w in walks {
        let best = w.best.first();
        table.push(vec![
            searches[w.search as usize].0.as_str().into(),
            w.cell.into(),
            w.steps.into(),
            w.mean_end_evaluation.into(),
            (1000.0 * w.forward_per_step_m).into(),
            w.mean_step_distance.into(),
            best.map_or("".into(), |b| b.step.to_string()).into(),
            best.map_or(f64::NAN, |b| b.distance).into(),
        ]);
    }
    table
}

/// One row per named gait, with the start-to-end distance of its walk's
/// most linear step among the `usable` walks.
pub(super) fn gaits_table(
    model: &Model,
    searches: &[(String, Vec<[f64; 3]>)],
    usable: &[&WalkStats],
    gaits: &[Gait],
) -> Table {
    let mut gait_table = Table::new(
        "gaits",
        &[
            "gait",
            "direction",
            "search",
            "cell",
            "step",
            "slices",
            "duration_s",
            "step_length_mm",
            "start_to_end_distance",
            "selection",
        ],
    );
    for g in gaits {
        let s = usable
            .iter()
            .find(|w| w.cell == g.cell && searches[w.search as usize].0 == g.search)
            .and_then(|w| w.best.first());
        gait_table.push(vec![
            g.name.as_str().into(),
            g.direction.name().into(),
            g.search.as_str().into(),
            g.cell.into(),
            g.step.into(),
            g.commands.len().into(),
            g.duration_s(model).into(),
            (1000.0 * g.step_length_m).into(),
            s.map_or(f64::NAN, |s| s.distance).into(),
            g.selection.as_str().into(),
        ]);
    }
    gait_table
}
