//! `--workers 0`: the same units on rayon in this process. The reference for
//! correctness and the performance baseline.

use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::Context;
use experiments::pipeline::{Prepared, Stage};
use rayon::prelude::*;

use super::{Executor, WorkerRecord};

#[derive(Debug, Default)]
pub struct InProcess {
    units_done: u64,
    batches_done: u64,
}

impl InProcess {
    pub fn new() -> Self {
        Self::default()
    }
}

impl Executor for InProcess {
    fn run_stage(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        progress: &mut dyn FnMut(u64),
    ) -> anyhow::Result<Vec<Vec<u8>>> {
        let runner = stage
            .load(&prepared.context, seed)
            .context("loading stage context")?;
        let done = AtomicU64::new(0);
        // Chunks keep progress reports cheap; results stay in unit order.
        let chunk = (prepared.units / 64).max(1);
        let mut outputs = Vec::with_capacity(prepared.units as usize);
        let mut start = 0;
        while start < prepared.units {
            let end = (start + chunk * 8).min(prepared.units);
            let part: Vec<Vec<u8>> = (start..end)
                .into_par_iter()
                .map(|u| runner.run(u))
                .collect();
            outputs.extend(part);
            done.fetch_add(end - start, Ordering::Relaxed);
            progress(done.load(Ordering::Relaxed));
            start = end;
        }
        self.units_done += prepared.units;
        self.batches_done += 1;
        Ok(outputs)
    }

    fn workers(&self) -> Vec<WorkerRecord> {
        vec![WorkerRecord {
            index: 0,
            pid: std::process::id(),
            units_done: self.units_done,
            batches_done: self.batches_done,
            restarts: 0,
        }]
    }

    fn shutdown(&mut self) -> anyhow::Result<()> {
        Ok(())
    }
}
