//! `--workers 0`: the same units on rayon in this process. The reference for
//! correctness and the performance baseline.

use std::sync::mpsc;
use std::time::Duration;

use anyhow::Context;
use experiments::stage::{Prepared, Stage};
use rayon::prelude::*;

use super::{Executor, WorkerRecord};
use crate::interrupt;

/// Outputs waiting for the caller; bounds memory when the caller is slow.
const QUEUE: usize = 4096;
/// How often a stop request is looked for while no output arrives.
const POLL: Duration = Duration::from_millis(50);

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
    /// Units run on rayon's pool; each output is handed to `on_output` on
    /// this thread as soon as it is computed. On a stop request no further
    /// unit starts; those running finish first.
    fn run_units(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        units: &[u64],
        on_output: &mut dyn FnMut(u64, Vec<u8>),
    ) -> anyhow::Result<()> {
        if units.is_empty() {
            return Ok(());
        }
        let runner = stage
            .load(&prepared.context, seed)
            .context("loading stage context")?;
        let (tx, rx) = mpsc::sync_channel::<(u64, Vec<u8>)>(QUEUE);
        let mut delivered = 0u64;
        std::thread::scope(|scope| {
            scope.spawn(|| {
                units.par_iter().for_each_with(tx, |tx, &unit| {
                    if interrupt::requested() {
                        return;
                    }
                    // The receiver outlives the senders.
                    let _ = tx.send((unit, runner.run(unit)));
                });
            });
            loop {
                match rx.recv_timeout(POLL) {
                    Ok((unit, output)) => {
                        on_output(unit, output);
                        delivered += 1;
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
                if interrupt::requested() {
                    // Units already running finish; no new one starts.
                    interrupt::acknowledge();
                }
            }
        });
        self.units_done += delivered;
        self.batches_done += 1;
        if delivered < units.len() as u64 {
            interrupt::check()?;
            anyhow::bail!(
                "{} of {} units were not computed",
                units.len() as u64 - delivered,
                units.len()
            );
        }
        Ok(())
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
