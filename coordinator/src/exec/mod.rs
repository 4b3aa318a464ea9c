//! Executors compute a stage's units: in-process on rayon, or on a farm of
//! worker processes over iceoryx2. Both return the same bytes.

use experiments::pipeline::{Prepared, Stage};

pub mod farm;
pub mod inprocess;

/// One worker's share of a run, for `workers.csv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorkerRecord {
    /// 0-based slot.
    pub index: usize,
    /// Process id (the coordinator's own for in-process work).
    pub pid: u32,
    pub units_done: u64,
    pub batches_done: u64,
    /// Times this slot's process was replaced after dying.
    pub restarts: u32,
}

/// Computes units of stages.
pub trait Executor {
    /// Computes units `0..prepared.units` of `stage` and returns their
    /// outputs in unit order. `progress` is called with the number of units
    /// completed so far, whenever some complete.
    fn run_stage(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        progress: &mut dyn FnMut(u64),
    ) -> anyhow::Result<Vec<Vec<u8>>>;

    /// Per-worker statistics so far.
    fn workers(&self) -> Vec<WorkerRecord>;

    /// Stops workers and releases shared memory.
    fn shutdown(&mut self) -> anyhow::Result<()>;
}
