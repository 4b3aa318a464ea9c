//! The experiment's tables: every walk (`model-sweep`) and each reading's
//! walks summed up (`model-sweep-ablation`).

use stage::Table;

use super::{Context, SweepWalk};

/// One row per (reading, cell) walk.
pub(super) fn walks_table(c: &Context, walks: &[SweepWalk]) -> Table {
    let mut per = Table::new(
        "model-sweep",
        &["reading", "cell", "steps", "failure", "forward_mm"],
    );
    for w in walks {
        per.push(vec![
            c.readings[w.reading as usize].0.as_str().into(),
            w.cell.into(),
            w.steps.into(),
            w.failure.as_str().into(),
            (1000.0 * w.forward_m).into(),
        ]);
    }
    per
}

/// One row per reading: the walks that completed the steps, and their
/// steps.
pub(super) fn ablation_table(c: &Context, walks: &[SweepWalk]) -> Table {
    let mut ablation = Table::new(
        "model-sweep-ablation",
        &[
            "reading",
            "walked_all_steps",
            "share_of_cells",
            "mean_steps",
            "mean_step_s",
            "net_forward_per_step_mm",
        ],
    );
    for (i, (name, model, _)) in c.readings.iter().enumerate() {
        let mine: Vec<&SweepWalk> = walks.iter().filter(|w| w.reading as usize == i).collect();
        let ok: Vec<&&SweepWalk> = mine.iter().filter(|w| w.steps >= c.steps).collect();
        let steps: u64 = ok.iter().map(|w| w.steps).sum();
        let slices: u64 = ok.iter().map(|w| w.slices).sum();
        let fwd: f64 = ok.iter().map(|w| w.forward_m).sum();
        let per_step = |x: f64| {
            if steps == 0 {
                f64::NAN
            } else {
                x / steps as f64
            }
        };
        ablation.push(vec![
            name.as_str().into(),
            ok.len().into(),
            (ok.len() as f64 / c.cells as f64).into(),
            (mine.iter().map(|w| w.steps).sum::<u64>() as f64 / mine.len().max(1) as f64).into(),
            per_step(slices as f64 * model.dt_s).into(),
            (1000.0 * per_step(fwd)).into(),
        ]);
    }
    ablation
}
