//! The experiment's tables: each turning walk (`turning`) and its steps
//! (`turning-steps`).

use skills::gaits::Gait;
use stage::Table;

use super::phases::{Phase, TurnRecord, turned};
use super::{TurnUnit, TurningParams};

/// One row per turning walk (`units` and their `walks`; the units index
/// the `gaits`).
pub(super) fn summary_table(
    p: &TurningParams,
    gaits: &[Gait],
    units: &[TurnUnit],
    walks: &[TurnRecord],
) -> Table {
    let mut summary = Table::new(
        "turning",
        &[
            "from",
            "to",
            "cell",
            "walk_steps",
            "approach_steps",
            "reached",
            "after_steps",
            "failure",
            "walk_mm",
            "approach_mm",
            "after_mm",
            "turned",
        ],
    );
    for (u, r) in units.iter().zip(walks) {
        let (from, to) = (&gaits[u.from], &gaits[u.to]);
        let d = |ph| r.displacement(ph, 0.0);
        let turned = turned(r, from, to, p);
        summary.push(vec![
            from.name.as_str().into(),
            to.name.as_str().into(),
            u.cell.into(),
            r.count(Phase::Walk).into(),
            r.count(Phase::Approach).into(),
            r.reached_after.is_some().to_string().into(),
            r.count(Phase::After).into(),
            r.failure
                .as_ref()
                .map_or("none".to_owned(), |f| format!("{}:{}", f.0.name(), f.1))
                .into(),
            (1000.0 * d(Phase::Walk)).into(),
            (1000.0 * d(Phase::Approach)).into(),
            (1000.0 * d(Phase::After)).into(),
            turned.to_string().into(),
        ]);
    }
    summary
}

/// One row per step of each turning walk.
pub(super) fn steps_table(gaits: &[Gait], units: &[TurnUnit], walks: &[TurnRecord]) -> Table {
    let mut steps = Table::new(
        "turning-steps",
        &[
            "from",
            "to",
            "cell",
            "step",
            "phase",
            "support_x_mm",
            "support_y_mm",
            "distance_to_target",
        ],
    );
    for (u, r) in units.iter().zip(walks) {
        let (from, to) = (&gaits[u.from], &gaits[u.to]);
        for (i, s) in r.steps.iter().enumerate() {
            steps.push(vec![
                from.name.as_str().into(),
                to.name.as_str().into(),
                u.cell.into(),
                (i + 1).into(),
                s.phase.name().into(),
                (1000.0 * s.foot[0]).into(),
                (1000.0 * s.foot[1]).into(),
                s.distance.into(),
            ]);
        }
    }
    steps
}
