//! The experiment's notes: what each reading walked, and how the thesis's
//! own search fared under the readings.

/// Each reading walked `steps` steps from `starts` of the `cells` cells.
pub(super) fn walked(steps: u64, starts: usize, cells: u64) -> String {
    format!(
        "Each reading walked {} steps from {} start cells; `walked_all_steps` counts the cells that \
         completed them (rates over all {} cells, infeasible ones counting as failures).",
        steps, starts, cells
    )
}

/// The thesis's own search under every reading tried (`thesis`: each such
/// reading and the cells of the `cells` whose walk completed the `steps`);
/// `None` when there was none.
pub(super) fn thesis(thesis: &[(&str, usize)], cells: u64, steps: u64) -> Option<String> {
    if thesis.is_empty() {
        return None;
    }
    let walking: Vec<String> = thesis
        .iter()
        .filter(|(_, ok)| *ok > 0)
        .map(|(name, ok)| format!("{name} {ok}/{}", cells))
        .collect();
    Some(format!(
        "The thesis's own greedy search ran under {} readings (the model of record, every model \
         reading of the ablation, and readings of its evaluation: unit weights, the heights in \
         m or mm instead of leg lengths, a step ended only by a local minimum after 0.2 s, \
         centred torques), plain and with backtracking. {}",
        thesis.len(),
        if walking.is_empty() {
            format!(
                "It walks {} steps from no start cell under any of them (thesis 35% and 58%).",
                steps
            )
        } else {
            format!(
                "It walks {} steps from some cells under: {} (thesis 35% and 58%); under the \
                 others from none.",
                steps,
                walking.join(", ")
            )
        }
    ))
}
