//! `--workers N`: the units of each stage on N `gaitfarm-worker` processes,
//! over iceoryx2 shared memory (channels in `protocol::channel`).
//!
//! Scheduling is dynamic: each worker holds at most `batches_in_flight`
//! batches; the next batch goes to whichever worker returns one. Outputs are
//! placed by unit index, so the result does not depend on who computed what.
//!
//! Faults (see [`faults`]):
//! - a worker that dies or exceeds its deadline (`unit-deadline-s` per unit
//!   of its batch) is reaped (killed first if hung), its in-flight batches go
//!   back to the queue and its slot gets a fresh process on fresh channels;
//! - the batch it was computing (the oldest in flight: workers are FIFO), or
//!   a batch it reported as failed (a caught panic), is *charged*: split in
//!   half while it has several units, and retried as a single unit at most
//!   [`MAX_ATTEMPTS`] times, on another worker where there is one;
//! - a unit that fails every attempt becomes a [`UnitFailure`]; every other
//!   unit still completes, and `run_units` then returns [`UnitsFailed`].

use std::collections::VecDeque;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow, bail};
use experiments::manifest::FarmParams;
use experiments::stage::{Prepared, Stage};
use protocol::channel::{ChannelParams, CoordinatorLink, RunNode, coordinator_link, with_waiter};
use protocol::run::{RunId, cleanup_dead_runs, init_logging, remove_run_files};
use protocol::{FromWorker, PROTOCOL_VERSION, Role, ToWorker};

use super::{Executor, WorkerRecord};

mod faults;

pub use faults::{FAILURES_CSV_HEADER, UnitFailure, UnitsFailed, failures_csv};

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
    /// Failed attempts at this batch as a single unit.
    attempts: u32,
    /// Slots whose workers failed on it (or on the batch it was split from).
    tried: Vec<usize>,
}

/// One worker slot: its process and bookkeeping (its channels live in
/// `Farm::links`, so that they can be borrowed while this is mutated).
#[derive(Debug)]
struct Slot {
    generation: u32,
    /// `None` once reaped.
    child: Option<Child>,
    pid: u32,
    in_flight: VecDeque<Batch>,
    /// Since when the worker has been computing the oldest in-flight batch.
    front_since: Option<Instant>,
    units_done: u64,
    batches_done: u64,
    restarts: u32,
    /// Deaths in a row with nothing in flight to blame.
    idle_deaths: u32,
}

impl Slot {
    fn push(&mut self, batch: Batch) {
        if self.in_flight.is_empty() {
            self.front_since = Some(Instant::now());
        }
        self.in_flight.push_back(batch);
    }

    /// Takes in-flight batch `id` out (after its result or failure).
    fn take(&mut self, id: u64) -> Option<Batch> {
        let at = self.in_flight.iter().position(|b| b.id == id)?;
        let batch = self.in_flight.remove(at);
        if at == 0 {
            self.front_since = (!self.in_flight.is_empty()).then(Instant::now);
        }
        batch
    }
}

/// The iceoryx2 farm executor.
#[derive(Debug)]
pub struct Farm {
    run: RunId,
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

/// Why a worker is being replaced.
#[derive(Debug)]
enum Death {
    Exited(ExitStatus),
    /// Killed after computing its oldest batch for longer than this.
    Hung(Duration),
}

impl std::fmt::Display for Death {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Death::Exited(status) => write!(f, "died ({status})"),
            Death::Hung(d) => write!(
                f,
                "hung (no result after {:.1} s, past its unit-deadline-s) and was killed",
                d.as_secs_f64()
            ),
        }
    }
}

/// What ended a stretch of waiting.
enum Outcome {
    Done,
    Died(usize, Death),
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
        if workers == 0 {
            bail!("a farm needs at least one worker");
        }
        init_logging();
        cleanup_dead_runs();
        let run = RunId::generate();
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
                front_since: None,
                units_done: 0,
                batches_done: 0,
                restarts: 0,
                idle_deaths: 0,
            });
            farm.links.push(link);
        }
        Ok(farm)
    }

    /// The run id (names the shared-memory files: `gf_<run-id>_*`).
    pub fn run_id(&self) -> &RunId {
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

    /// Creates the channels of `slot` and starts its worker.
    fn spawn(&self, slot: usize, generation: u32) -> anyhow::Result<(Child, CoordinatorLink)> {
        let link = coordinator_link(self.node()?, slot as u32, generation, self.channels)
            .with_context(|| format!("creating the channels of worker {slot}"))?;
        let child = Command::new(&self.worker_exe)
            .arg("--run-id")
            .arg(self.run.as_str())
            .arg("--slot")
            .arg(slot.to_string())
            .arg("--generation")
            .arg(generation.to_string())
            .arg("--parent")
            .arg(std::process::id().to_string())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .with_context(|| format!("starting worker {slot} ({})", self.worker_exe.display()))?;
        Ok((child, link))
    }

    /// Waits for the hello of a just-started worker and answers it.
    fn await_hello(
        &self,
        slot: usize,
        mut child: Child,
        link: &CoordinatorLink,
    ) -> anyhow::Result<(Child, u32)> {
        let deadline = Instant::now() + HELLO_TIMEOUT;
        let greeted = with_waiter(&[&link.results], |waiter| -> anyhow::Result<u32> {
            loop {
                // A worker sends nothing else before the coordinator's hello.
                if let Some(message) = link.results.drain()?.into_iter().next() {
                    match message {
                        FromWorker::Hello {
                            pid, slot: theirs, ..
                        } if theirs as usize == slot => return Ok(pid),
                        other => bail!("expected a hello, got {other:?}"),
                    }
                }
                if let Some(status) = child.try_wait()? {
                    bail!("exited ({status}) before saying hello");
                }
                if Instant::now() > deadline {
                    bail!("no hello within {HELLO_TIMEOUT:?}");
                }
                waiter.wait(WAIT)?;
            }
        });
        let pid = match greeted.map_err(anyhow::Error::from).and_then(|r| r) {
            Ok(pid) => pid,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(e.context(format!(
                    "worker {slot} (pid {}, {})",
                    child.id(),
                    self.worker_exe.display()
                )));
            }
        };
        link.jobs
            .send(&ToWorker::Hello {
                version: PROTOCOL_VERSION,
                role: Role::Coordinator,
                run_id: self.run.as_str().to_owned(),
            })
            .with_context(|| format!("answering the hello of worker {slot}"))?;
        Ok((child, pid))
    }

    /// The size of the next batch when `remaining` units are still to be
    /// cut. Automatic sizing is guided self-scheduling: each batch takes a
    /// quarter of a worker's fair share of what remains (at most 4096), so
    /// early batches amortise dispatch and the last ones are single units
    /// that even out the tail when units differ in cost.
    fn batch_size(&self, remaining: u64) -> u64 {
        match self.batch_size {
            0 => remaining
                .div_ceil(self.slots.len() as u64 * 4)
                .clamp(1, 4096),
            n => n,
        }
    }

    /// Replaces the dead (or hung, then killed) worker of `slot`: its
    /// oldest batch is charged with the death, the others go back to the
    /// queue as they were.
    fn replace(&mut self, slot: usize, death: Death, run: &mut Progress<'_>) -> anyhow::Result<()> {
        let unit_deadline = self.unit_deadline;
        let s = &mut self.slots[slot];
        let pid = s.pid;
        if let Some(mut child) = s.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        let blamed = s.in_flight.pop_front();
        for batch in s.in_flight.drain(..).rev() {
            run.pending.push_front(batch);
        }
        s.front_since = None;
        run.deaths += 1;
        match blamed {
            Some(batch) => {
                s.idle_deaths = 0;
                eprintln!(
                    "gaitfarm: worker {slot} (pid {pid}) {death} on units {}..{} of {}; restarting it",
                    batch.first,
                    batch.first + batch.count,
                    run.key
                );
                let error = match &death {
                    Death::Exited(status) => format!("the worker computing it died ({status})"),
                    Death::Hung(_) => format!(
                        "the worker computing it hung past the deadline ({} s per unit) and was killed",
                        unit_deadline.as_secs_f64()
                    ),
                };
                run.charge(batch, slot, error);
            }
            None => {
                s.idle_deaths += 1;
                eprintln!("gaitfarm: worker {slot} (pid {pid}) {death} while idle; restarting it");
                if s.idle_deaths >= MAX_IDLE_DEATHS {
                    bail!(
                        "worker {slot} died {} times in a row without a batch to blame; giving up",
                        s.idle_deaths
                    );
                }
            }
        }
        if run.deaths > MAX_DEATHS_PER_STAGE {
            bail!(
                "workers died or hung {} times in stage {}; giving up",
                run.deaths,
                run.key
            );
        }
        s.restarts += 1;
        s.generation += 1;
        let generation = s.generation;
        // The dead worker was reaped, so iceoryx2 sees its node as dead.
        self.node()?.cleanup_dead_nodes();
        let (child, link) = self.spawn(slot, generation)?;
        let (child, pid) = self.await_hello(slot, child, &link)?;
        link.jobs
            .send(&run.stage_msg)
            .with_context(|| format!("sending the stage to worker {slot}"))?;
        self.links[slot] = link;
        let s = &mut self.slots[slot];
        s.child = Some(child);
        s.pid = pid;
        Ok(())
    }

    fn kill_all(&mut self) {
        for slot in &mut self.slots {
            if let Some(mut child) = slot.child.take() {
                let _ = child.kill();
                let _ = child.wait();
            }
        }
    }

    /// The scheduling loop of one stage; returns when every unit is done or
    /// given up on.
    fn drive(&mut self, run: &mut Progress<'_>) -> anyhow::Result<()> {
        for (k, (link, slot)) in self.links.iter().zip(self.slots.iter_mut()).enumerate() {
            if let Err(e) = link.jobs.send(&run.stage_msg) {
                // A dead worker is found and replaced by the loop below.
                if !exited(slot) {
                    return Err(e).context(format!("sending the stage to worker {k}"));
                }
            }
        }
        loop {
            let outcome = {
                let Farm {
                    links,
                    slots,
                    in_flight,
                    unit_deadline,
                    ..
                } = &mut *self;
                let (in_flight, unit_deadline) = (*in_flight, *unit_deadline);
                let receivers: Vec<_> = links.iter().map(|l| &l.results).collect();
                with_waiter(&receivers, |waiter| -> anyhow::Result<Outcome> {
                    let mut checked = Instant::now();
                    loop {
                        crate::interrupt::check()?;
                        for (k, (link, slot)) in links.iter().zip(slots.iter_mut()).enumerate() {
                            for message in link
                                .results
                                .drain()
                                .with_context(|| format!("worker {k}"))?
                            {
                                run.accept(k, slot, message)?;
                            }
                        }
                        if run.remaining == 0 {
                            return Ok(Outcome::Done);
                        }
                        let n = slots.len();
                        for (k, (link, slot)) in links.iter().zip(slots.iter_mut()).enumerate() {
                            while slot.child.is_some() && slot.in_flight.len() < in_flight {
                                let Some(b) = run.next_for(k, n) else {
                                    break;
                                };
                                let message = ToWorker::Batch {
                                    stage_seq: run.stage_seq,
                                    batch_id: b.id,
                                    first: b.first,
                                    count: b.count,
                                };
                                slot.push(b);
                                if let Err(e) = link.jobs.send(&message) {
                                    // A dead worker is found below; anything
                                    // else is an error.
                                    if !exited(slot) {
                                        return Err(e)
                                            .context(format!("sending a batch to worker {k}"));
                                    }
                                    break;
                                }
                            }
                        }
                        let woken = waiter.wait(WAIT)?;
                        if !woken || checked.elapsed() >= WAIT {
                            checked = Instant::now();
                            for (k, (link, slot)) in links.iter().zip(slots.iter_mut()).enumerate()
                            {
                                let Some(child) = slot.child.as_mut() else {
                                    continue;
                                };
                                if let Some(status) = child.try_wait()? {
                                    // Take what it sent before dying.
                                    for message in link.results.drain().unwrap_or_default() {
                                        run.accept(k, slot, message)?;
                                    }
                                    return Ok(Outcome::Died(k, Death::Exited(status)));
                                }
                                if let (Some(since), Some(front)) =
                                    (slot.front_since, slot.in_flight.front())
                                {
                                    let limit = unit_deadline.saturating_mul(
                                        u32::try_from(front.count).unwrap_or(u32::MAX),
                                    );
                                    if since.elapsed() > limit {
                                        return Ok(Outcome::Died(k, Death::Hung(since.elapsed())));
                                    }
                                }
                            }
                        }
                    }
                })??
            };
            match outcome {
                Outcome::Done => return Ok(()),
                Outcome::Died(k, death) => {
                    // Ctrl-C reaches the workers' process group too: stop,
                    // do not restart.
                    crate::interrupt::check()?;
                    self.replace(k, death, run)?;
                }
            }
        }
    }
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

impl Progress<'_> {
    fn new_batch(&mut self, first: u64, count: u64, tried: Vec<usize>) -> Batch {
        self.next_id += 1;
        Batch {
            id: self.next_id,
            first,
            count,
            attempts: 0,
            tried,
        }
    }

    /// The next pending batch for slot `k` of `n`: the first one that `k`
    /// has not failed on, or that every slot has failed on.
    fn next_for(&mut self, k: usize, n: usize) -> Option<Batch> {
        let at = self
            .pending
            .iter()
            .position(|b| !b.tried.contains(&k) || (0..n).all(|j| b.tried.contains(&j)))?;
        self.pending.remove(at)
    }

    /// A batch failed on slot `k` with `error`: bisect it, retry it, or give
    /// its single unit up.
    fn charge(&mut self, mut batch: Batch, k: usize, error: String) {
        if !batch.tried.contains(&k) {
            batch.tried.push(k);
        }
        if batch.count > 1 {
            // Halves run as new batches; splitting costs no attempt.
            let half = batch.count / 2;
            let second =
                self.new_batch(batch.first + half, batch.count - half, batch.tried.clone());
            let first = self.new_batch(batch.first, half, batch.tried);
            self.pending.push_front(second);
            self.pending.push_front(first);
            return;
        }
        batch.attempts += 1;
        if batch.attempts >= MAX_ATTEMPTS {
            eprintln!(
                "gaitfarm: unit {} of {} failed {} times; giving up on it: {error}",
                batch.first, self.key, batch.attempts
            );
            self.failures.push(UnitFailure {
                stage: self.key.clone(),
                unit: batch.first,
                attempts: batch.attempts,
                error,
            });
            self.remaining -= 1;
        } else {
            self.pending.push_front(batch);
        }
    }

    /// Takes one message from worker `k`.
    fn accept(&mut self, k: usize, slot: &mut Slot, message: FromWorker) -> anyhow::Result<()> {
        match message {
            FromWorker::Results {
                stage_seq,
                batch_id,
                first,
                outputs,
            } => {
                let batch = (stage_seq == self.stage_seq)
                    .then(|| slot.take(batch_id))
                    .flatten();
                let Some(batch) = batch else {
                    bail!(
                        "worker {k} returned batch {batch_id} of stage {stage_seq}, which it was not sent"
                    );
                };
                if first != batch.first || outputs.len() as u64 != batch.count {
                    bail!(
                        "worker {k} returned units {first}+{} for batch {batch_id} of units {}+{}",
                        outputs.len(),
                        batch.first,
                        batch.count
                    );
                }
                for (unit, output) in (first..).zip(outputs) {
                    (self.on_output)(unit, output);
                }
                slot.units_done += batch.count;
                slot.batches_done += 1;
                slot.idle_deaths = 0;
                self.remaining -= batch.count;
                Ok(())
            }
            FromWorker::Failed {
                stage_seq,
                batch_id: Some(batch_id),
                message,
            } if stage_seq == self.stage_seq => {
                let Some(batch) = slot.take(batch_id) else {
                    bail!(
                        "worker {k} reported a failure of batch {batch_id}, which it was not sent"
                    );
                };
                eprintln!("gaitfarm: worker {k} (pid {}): {message}", slot.pid);
                self.charge(batch, k, message);
                Ok(())
            }
            FromWorker::Failed {
                batch_id, message, ..
            } => {
                let what =
                    batch_id.map_or("loading the stage".to_owned(), |b| format!("batch {b}"));
                bail!(
                    "worker {k} (pid {}) failed on {what} of {}: {message}",
                    slot.pid,
                    self.key
                )
            }
            FromWorker::Hello { .. } => bail!("worker {k} said hello twice"),
        }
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

/// Whether the slot's process has exited (without reaping it in the
/// caller's view: the status is found again by the regular check).
fn exited(slot: &mut Slot) -> bool {
    slot.child
        .as_mut()
        .is_none_or(|c| matches!(c.try_wait(), Ok(Some(_))))
}
