//! `--workers N`: the units of each stage on N `gaitfarm-worker` processes,
//! over iceoryx2 shared memory (channels in `protocol::channel`).
//!
//! Scheduling is dynamic: each worker holds at most `batches_in_flight`
//! batches; the next batch goes to whichever worker returns one. Workers
//! stream each batch's outputs as they compute them (see
//! `protocol::FromWorker::Results`), and each output is handed to the run
//! loop, which journals it, as soon as it arrives. Outputs are placed by
//! unit index, so the result does not depend on who computed what.
//!
//! Faults (see [`faults`]):
//! - a worker that dies, or that holds work and has sent nothing for
//!   `unit-deadline-s` (it is hung: stopped, deadlocked, or stuck in a
//!   unit), is reaped (killed first if hung), the unfinished units of its
//!   in-flight batches go back to the queue and its slot gets a fresh
//!   process on fresh channels;
//! - the unfinished rest of the batch it was computing (the oldest in
//!   flight: workers are FIFO) is *charged*: split in half while it has
//!   several units, and retried as a single unit at most [`MAX_ATTEMPTS`]
//!   times, on another worker where there is one; a unit that panicked
//!   (the worker names it) is charged alone and the rest of its batch goes
//!   back uncharged;
//! - a unit that fails every attempt becomes a [`UnitFailure`]; every other
//!   unit still completes, and `run_units` then returns [`UnitsFailed`].
//!
//! Here: the farm, its stage state (`Batch`, `Progress`) and the
//! [`Executor`]; in `workers` starting, greeting and replacing worker
//! processes; in `schedule` cutting batches and the loop that hands them
//! out; in `results` what workers send back; in `faults` charging a failed
//! batch and the units given up on.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail};
use experiments::manifest::FarmParams;
use experiments::stage::{Prepared, Stage};
use protocol::ToWorker;
use protocol::channel::{ChannelParams, CoordinatorLink, RunNode};
use protocol::run::{Run, RunId, cleanup_dead_runs, init_logging, remove_run_files};
use protocol::state::StateDir;

use super::{Executor, WorkerRecord};

mod faults;
mod results;
mod schedule;
mod workers;

pub use faults::{FAILURES_CSV_HEADER, UnitFailure, UnitsFailed, failures_csv};
use workers::Slot;

/// Environment variable naming the worker binary (default: `gaitfarm-worker`
/// next to the running executable).
pub const WORKER_ENV: &str = "GAITFARM_WORKER";
/// Attempts at a single unit before it is recorded as failed.
pub const MAX_ATTEMPTS: u32 = 3;
/// Deaths of one slot's workers in a row that no batch can be blamed for
/// (died idle) before the run fails.
pub const MAX_IDLE_DEATHS: u32 = 3;
/// Worker deaths (and hangs) in one `run_units` call before the run fails:
/// a stage whose every unit kills workers is not worth finishing.
pub const MAX_DEATHS_PER_STAGE: u32 = 200;
/// How long a started worker has to say hello.
const HELLO_TIMEOUT: Duration = Duration::from_secs(20);
/// Longest block on the WaitSet; children and deadlines are checked at least
/// this often.
const WAIT: Duration = Duration::from_millis(100);
/// How long workers have to exit after `Shutdown` before they are killed.
const EXIT_TIMEOUT: Duration = Duration::from_secs(5);

/// A batch of units `first..first + count`.
#[derive(Debug, Clone)]
struct Batch {
    id: u64,
    first: u64,
    count: u64,
    /// Units `first..first + done` have arrived.
    done: u64,
    /// Failed attempts at this batch as a single unit.
    attempts: u32,
    /// Slots whose workers failed on it (or on the batch it was split from).
    tried: Vec<usize>,
}

impl Batch {
    /// The units not yet delivered, as a batch of their own (same id).
    fn rest(&self) -> Batch {
        Batch {
            first: self.first + self.done,
            count: self.count - self.done,
            done: 0,
            ..self.clone()
        }
    }
}

/// The iceoryx2 farm executor.
#[derive(Debug)]
pub struct Farm {
    run: Run,
    worker_exe: PathBuf,
    channels: ChannelParams,
    batch_size: u64,
    in_flight: usize,
    unit_deadline: Duration,
    slots: Vec<Slot>,
    /// One per slot, same index.
    links: Vec<CoordinatorLink>,
    /// Dropped last, after every port.
    node: Option<RunNode>,
    stage_seq: u64,
    failures: Vec<UnitFailure>,
}

/// The stage being run: its queue and where its outputs go.
struct Progress<'p> {
    stage_seq: u64,
    key: String,
    stage_msg: ToWorker,
    pending: VecDeque<Batch>,
    next_id: u64,
    /// Units neither delivered nor given up on.
    remaining: u64,
    deaths: u32,
    failures: Vec<UnitFailure>,
    on_output: &'p mut dyn FnMut(u64, Vec<u8>),
}

impl Farm {
    /// Starts `workers` worker processes and waits for each one's hello.
    /// First removes what crashed earlier runs left in shared memory.
    pub fn start(workers: usize, params: &FarmParams) -> anyhow::Result<Farm> {
        Farm::start_with_worker(workers, params, super::find_worker()?)
    }

    /// [`Farm::start`] with an explicit worker binary.
    pub fn start_with_worker(
        workers: usize,
        params: &FarmParams,
        worker_exe: PathBuf,
    ) -> anyhow::Result<Farm> {
        let state = StateDir::for_current_user()?;
        Farm::start_in(workers, params, worker_exe, state)
    }

    /// [`Farm::start_with_worker`] with the user's state directory already
    /// checked (`StateDir::for_current_user`).
    pub fn start_in(
        workers: usize,
        params: &FarmParams,
        worker_exe: PathBuf,
        state: StateDir,
    ) -> anyhow::Result<Farm> {
        if workers == 0 {
            bail!("a farm needs at least one worker");
        }
        init_logging();
        cleanup_dead_runs(&state);
        protocol::diagnose::check_shm_room(workers).map_err(|e| anyhow!(e))?;
        let run = Run::new(RunId::generate(), state);
        let node = RunNode::new(&run, "gaitfarm-coordinator")?;
        let in_flight = params.batches_in_flight.clamp(1, 64) as usize;
        let unit_deadline = Duration::try_from_secs_f64(params.unit_deadline_s)
            .ok()
            .filter(|d| !d.is_zero())
            .ok_or_else(|| anyhow!("invalid unit deadline {} s", params.unit_deadline_s))?;
        let mut farm = Farm {
            run,
            worker_exe,
            channels: ChannelParams { in_flight },
            batch_size: params.batch_size,
            in_flight,
            unit_deadline,
            slots: Vec::with_capacity(workers),
            links: Vec::with_capacity(workers),
            node: Some(node),
            stage_seq: 0,
            failures: Vec::new(),
        };
        let mut started = Vec::with_capacity(workers);
        for slot in 0..workers {
            started.push(farm.spawn(slot, 0)?);
        }
        for (slot, (child, link)) in started.into_iter().enumerate() {
            let (child, pid) = farm.await_hello(slot, child, &link)?;
            farm.slots.push(Slot {
                generation: 0,
                child: Some(child),
                pid,
                in_flight: VecDeque::new(),
                last_heard: Instant::now(),
                units_done: 0,
                batches_done: 0,
                restarts: 0,
                idle_deaths: 0,
            });
            farm.links.push(link);
        }
        Ok(farm)
    }

    /// The run (its files are named `gf_<uid>_<run-id>_*`).
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// Every unit given up on so far, over all stages: stage by stage in
    /// the order they ran, by unit within a stage.
    pub fn failures(&self) -> &[UnitFailure] {
        &self.failures
    }

    fn node(&self) -> anyhow::Result<&RunNode> {
        self.node
            .as_ref()
            .ok_or_else(|| anyhow!("the farm was shut down"))
    }
}

impl Executor for Farm {
    fn run_units(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        units: &[u64],
        on_output: &mut dyn FnMut(u64, Vec<u8>),
    ) -> anyhow::Result<()> {
        self.node()?;
        let mut units = units.to_vec();
        units.sort_unstable();
        units.dedup();
        if let Some(&bad) = units.last().filter(|&&u| u >= prepared.units) {
            bail!(
                "unit {bad} of stage {} does not exist (it has {} units)",
                stage.key(),
                prepared.units
            );
        }
        self.stage_seq += 1;
        let key = stage.key().to_string();
        let mut run = Progress {
            stage_seq: self.stage_seq,
            key: key.clone(),
            stage_msg: ToWorker::Stage {
                stage_seq: self.stage_seq,
                key,
                seed,
                context: prepared.context.clone(),
            },
            pending: VecDeque::new(),
            next_id: 0,
            remaining: units.len() as u64,
            deaths: 0,
            failures: Vec::new(),
            on_output,
        };
        // Maximal runs of consecutive units, cut into batches.
        let mut rest = units.as_slice();
        while let Some(&start) = rest.first() {
            let size = self.batch_size(rest.len() as u64);
            let len = rest
                .iter()
                .zip(start..)
                .take_while(|(u, want)| **u == *want)
                .count()
                .min(size as usize);
            let batch = run.new_batch(start, len as u64, Vec::new());
            run.pending.push_back(batch);
            rest = &rest[len..];
        }
        if units.is_empty() {
            return Ok(());
        }
        if let Err(e) = self.drive(&mut run) {
            // After a stop request `shutdown` stops the workers gently.
            if e.downcast_ref::<crate::interrupt::Interrupted>().is_none() {
                self.kill_all();
            }
            return Err(e);
        }
        if run.failures.is_empty() {
            return Ok(());
        }
        run.failures.sort_by_key(|f| f.unit);
        self.failures.extend(run.failures.iter().cloned());
        Err(UnitsFailed {
            stage: run.key,
            failures: run.failures,
        }
        .into())
    }

    fn workers(&self) -> Vec<WorkerRecord> {
        self.slots
            .iter()
            .enumerate()
            .map(|(index, s)| WorkerRecord {
                index,
                pid: s.pid,
                units_done: s.units_done,
                batches_done: s.batches_done,
                restarts: s.restarts,
            })
            .collect()
    }

    fn shutdown(&mut self) -> anyhow::Result<()> {
        if self.node.is_none() {
            return Ok(());
        }
        for (link, slot) in self.links.iter().zip(&self.slots) {
            if slot.child.is_some() {
                let _ = link.jobs.send(&ToWorker::Shutdown);
            }
        }
        let deadline = Instant::now() + EXIT_TIMEOUT;
        let mut stragglers = Vec::new();
        for (k, slot) in self.slots.iter_mut().enumerate() {
            let Some(mut child) = slot.child.take() else {
                continue;
            };
            loop {
                match child.try_wait()? {
                    Some(_) => break,
                    None if Instant::now() > deadline => {
                        let _ = child.kill();
                        child.wait()?;
                        stragglers.push(k);
                        break;
                    }
                    None => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        }
        self.links.clear();
        if let Some(node) = self.node.take() {
            // Killed stragglers leave dead nodes behind.
            node.cleanup_dead_nodes();
        }
        // Every process of the run is gone: delete what iceoryx2 keeps.
        remove_run_files(&self.run);
        if !stragglers.is_empty() {
            bail!("workers {stragglers:?} did not exit within {EXIT_TIMEOUT:?} and were killed");
        }
        Ok(())
    }
}

impl Drop for Farm {
    fn drop(&mut self) {
        if let Err(e) = self.shutdown() {
            eprintln!("gaitfarm: shutting down the farm: {e:#}");
        }
    }
}
