//! `--workers N`: the units of each stage on N `gaitfarm-worker` processes,
//! over iceoryx2 shared memory (channels in `protocol::channel`).
//!
//! Scheduling is dynamic: each worker holds at most `batches_in_flight`
//! batches; the next batch goes to whichever worker returns one. Outputs are
//! placed by unit index, so the result does not depend on who computed what.
//!
//! A worker that dies is reaped, its in-flight batches go back to the front
//! of the queue, and its slot gets a fresh process on fresh channels, at most
//! [`MAX_RESTARTS`] times per slot; after that the run fails naming the slot.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow, bail};
use experiments::manifest::FarmParams;
use experiments::pipeline::{Prepared, Stage};
use protocol::channel::{ChannelParams, CoordinatorLink, RunNode, coordinator_link, with_waiter};
use protocol::run::{RunId, cleanup_dead_runs, init_logging, remove_run_files};
use protocol::{FromWorker, PROTOCOL_VERSION, Role, ToWorker};

use super::{Executor, WorkerRecord};

/// Environment variable naming the worker binary (default: `gaitfarm-worker`
/// next to the running executable).
pub const WORKER_ENV: &str = "GAITFARM_WORKER";
/// Restarts per slot before the run fails.
pub const MAX_RESTARTS: u32 = 3;
/// How long a started worker has to say hello.
const HELLO_TIMEOUT: Duration = Duration::from_secs(20);
/// Longest block on the WaitSet; children are checked at least this often.
const WAIT: Duration = Duration::from_millis(100);
/// How long workers have to exit after `Shutdown` before they are killed.
const EXIT_TIMEOUT: Duration = Duration::from_secs(5);

/// A batch of units `first..first + count`.
#[derive(Debug, Clone, Copy)]
struct Batch {
    id: u64,
    first: u64,
    count: u64,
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
    units_done: u64,
    batches_done: u64,
    restarts: u32,
}

/// The iceoryx2 farm executor.
#[derive(Debug)]
pub struct Farm {
    run: RunId,
    worker_exe: PathBuf,
    channels: ChannelParams,
    batch_size: u64,
    in_flight: usize,
    slots: Vec<Slot>,
    /// One per slot, same index.
    links: Vec<CoordinatorLink>,
    /// Dropped last, after every port.
    node: Option<RunNode>,
    stage_seq: u64,
    next_batch_id: u64,
}

/// What ended a stretch of waiting.
enum Outcome {
    Done,
    Died(usize, ExitStatus),
}

impl Farm {
    /// Starts `workers` worker processes and waits for each one's hello.
    /// First removes what crashed earlier runs left in shared memory.
    pub fn start(workers: usize, params: &FarmParams) -> anyhow::Result<Farm> {
        Farm::start_with_worker(workers, params, worker_exe()?)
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
        let mut farm = Farm {
            run,
            worker_exe,
            channels: ChannelParams { in_flight },
            batch_size: params.batch_size,
            in_flight,
            slots: Vec::with_capacity(workers),
            links: Vec::with_capacity(workers),
            node: Some(node),
            stage_seq: 0,
            next_batch_id: 0,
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
                units_done: 0,
                batches_done: 0,
                restarts: 0,
            });
            farm.links.push(link);
        }
        Ok(farm)
    }

    /// The run id (names the shared-memory files: `gf_<run-id>_*`).
    pub fn run_id(&self) -> &RunId {
        &self.run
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

    fn batch_size(&self, units: u64) -> u64 {
        match self.batch_size {
            0 => (units / (self.slots.len() as u64 * 8)).clamp(1, 4096),
            n => n,
        }
    }

    /// Replaces the dead worker of `slot`: its batches go back to the queue.
    fn replace(
        &mut self,
        slot: usize,
        status: ExitStatus,
        pending: &mut VecDeque<Batch>,
        stage: &ToWorker,
    ) -> anyhow::Result<()> {
        let s = &mut self.slots[slot];
        s.child = None;
        for batch in s.in_flight.drain(..).rev() {
            pending.push_front(batch);
        }
        if s.restarts >= MAX_RESTARTS {
            bail!(
                "worker {slot} (pid {}) died ({status}) after {} restarts; giving up",
                s.pid,
                s.restarts
            );
        }
        eprintln!(
            "gaitfarm: worker {slot} (pid {}) died ({status}); restarting it",
            s.pid
        );
        s.restarts += 1;
        s.generation += 1;
        let generation = s.generation;
        // The dead worker was reaped, so iceoryx2 sees its node as dead.
        self.node()?.cleanup_dead_nodes();
        let (child, link) = self.spawn(slot, generation)?;
        let (child, pid) = self.await_hello(slot, child, &link)?;
        link.jobs
            .send(stage)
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
}

/// The stage being run: its queue and its outputs by unit.
struct Progress<'p> {
    stage_seq: u64,
    key: String,
    pending: VecDeque<Batch>,
    outputs: Vec<Vec<u8>>,
    done: u64,
    report: &'p mut dyn FnMut(u64),
}

impl Progress<'_> {
    /// Takes one message from worker `k`.
    fn accept(&mut self, k: usize, slot: &mut Slot, message: FromWorker) -> anyhow::Result<()> {
        match message {
            FromWorker::Results {
                stage_seq,
                batch_id,
                first,
                outputs,
            } => {
                let at = slot.in_flight.iter().position(|b| b.id == batch_id);
                let Some(at) = at.filter(|_| stage_seq == self.stage_seq) else {
                    bail!(
                        "worker {k} returned batch {batch_id} of stage {stage_seq}, which it was not sent"
                    );
                };
                let batch = slot.in_flight.remove(at).expect("position is in range");
                if first != batch.first || outputs.len() as u64 != batch.count {
                    bail!(
                        "worker {k} returned units {first}+{} for batch {batch_id} of units {}+{}",
                        outputs.len(),
                        batch.first,
                        batch.count
                    );
                }
                let start = first as usize;
                for (place, output) in self.outputs[start..].iter_mut().zip(outputs) {
                    *place = output;
                }
                slot.units_done += batch.count;
                slot.batches_done += 1;
                self.done += batch.count;
                (self.report)(self.done);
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
    fn run_stage(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        progress: &mut dyn FnMut(u64),
    ) -> anyhow::Result<Vec<Vec<u8>>> {
        self.node()?;
        let units = prepared.units;
        self.stage_seq += 1;
        let batch = self.batch_size(units);
        let mut run = Progress {
            stage_seq: self.stage_seq,
            key: stage.key().to_string(),
            pending: VecDeque::new(),
            outputs: vec![Vec::new(); units as usize],
            done: 0,
            report: progress,
        };
        let mut first = 0;
        while first < units {
            let count = batch.min(units - first);
            run.pending.push_back(Batch {
                id: self.next_batch_id,
                first,
                count,
            });
            self.next_batch_id += 1;
            first += count;
        }
        if units == 0 {
            return Ok(run.outputs);
        }
        let stage_msg = ToWorker::Stage {
            stage_seq: self.stage_seq,
            key: run.key.clone(),
            seed,
            context: prepared.context.clone(),
        };
        for (k, link) in self.links.iter().enumerate() {
            link.jobs
                .send(&stage_msg)
                .with_context(|| format!("sending the stage to worker {k}"))?;
        }

        loop {
            let outcome = {
                let Farm {
                    links,
                    slots,
                    in_flight,
                    ..
                } = &mut *self;
                let receivers: Vec<_> = links.iter().map(|l| &l.results).collect();
                with_waiter(&receivers, |waiter| -> anyhow::Result<Outcome> {
                    let mut checked = Instant::now();
                    loop {
                        for (k, (link, slot)) in links.iter().zip(slots.iter_mut()).enumerate() {
                            for message in link
                                .results
                                .drain()
                                .with_context(|| format!("worker {k}"))?
                            {
                                run.accept(k, slot, message)?;
                            }
                        }
                        if run.done == units {
                            return Ok(Outcome::Done);
                        }
                        for (k, (link, slot)) in links.iter().zip(slots.iter_mut()).enumerate() {
                            while slot.in_flight.len() < *in_flight {
                                let Some(b) = run.pending.pop_front() else {
                                    break;
                                };
                                let message = ToWorker::Batch {
                                    stage_seq: run.stage_seq,
                                    batch_id: b.id,
                                    first: b.first,
                                    count: b.count,
                                };
                                slot.in_flight.push_back(b);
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
                                    return Ok(Outcome::Died(k, status));
                                }
                            }
                        }
                    }
                })??
            };
            match outcome {
                Outcome::Done => break,
                Outcome::Died(k, status) => {
                    if let Err(e) = self.replace(k, status, &mut run.pending, &stage_msg) {
                        self.kill_all();
                        return Err(e);
                    }
                }
            }
        }
        Ok(run.outputs)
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

/// `$GAITFARM_WORKER`, else `gaitfarm-worker` next to this executable or one
/// directory up (where cargo puts binaries beside `deps/` of test binaries).
fn worker_exe() -> anyhow::Result<PathBuf> {
    if let Some(path) = std::env::var_os(WORKER_ENV) {
        let path = PathBuf::from(path);
        if !path.is_file() {
            bail!("{WORKER_ENV}={} is not a file", path.display());
        }
        return Ok(path);
    }
    let exe = std::env::current_exe().context("finding the running executable")?;
    let name = format!("gaitfarm-worker{}", std::env::consts::EXE_SUFFIX);
    let candidates: Vec<PathBuf> = exe
        .ancestors()
        .skip(1)
        .take(2)
        .map(|dir| dir.join(&name))
        .collect();
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            anyhow!(
                "cannot find the worker binary: none of {candidates:?} exists; build it \
             (cargo build -p worker) or set {WORKER_ENV}"
            )
        })
}
