//! The worker processes: starting one and greeting it, replacing one that
//! died or hung, and killing them all.

use std::collections::VecDeque;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use protocol::channel::{CoordinatorLink, coordinator_link, with_waiter};
use protocol::{FromWorker, PROTOCOL_VERSION, Role, ToWorker};

use super::{Batch, Farm, HELLO_TIMEOUT, MAX_DEATHS_PER_STAGE, MAX_IDLE_DEATHS, Progress, WAIT};

/// One worker slot: its process and bookkeeping (its channels live in
/// `Farm::links`, so that they can be borrowed while this is mutated).
#[derive(Debug)]
pub(super) struct Slot {
    pub(super) generation: u32,
    /// `None` once reaped.
    pub(super) child: Option<Child>,
    pub(super) pid: u32,
    pub(super) in_flight: VecDeque<Batch>,
    /// When the worker last sent anything, or was given work while idle.
    pub(super) last_heard: Instant,
    pub(super) units_done: u64,
    pub(super) batches_done: u64,
    pub(super) restarts: u32,
    /// Deaths in a row with nothing in flight to blame.
    pub(super) idle_deaths: u32,
}

impl Slot {
    pub(super) fn push(&mut self, batch: Batch) {
        if self.in_flight.is_empty() {
            // Idle until now: silence counts from here.
            self.last_heard = Instant::now();
        }
        self.in_flight.push_back(batch);
    }

    /// Takes in-flight batch `id` out (after its failure, or once done).
    pub(super) fn take(&mut self, id: u64) -> Option<Batch> {
        let at = self.in_flight.iter().position(|b| b.id == id)?;
        self.in_flight.remove(at)
    }

    /// How long a worker holding work has been silent, if it holds any.
    pub(super) fn silent_for(&self) -> Option<Duration> {
        (!self.in_flight.is_empty()).then(|| self.last_heard.elapsed())
    }
}

/// Why a worker is being replaced.
#[derive(Debug)]
pub(super) enum Death {
    Exited(ExitStatus),
    /// Killed after holding work and sending nothing for this long.
    Hung(Duration),
}

impl std::fmt::Display for Death {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Death::Exited(status) => write!(f, "died ({status})"),
            Death::Hung(d) => write!(
                f,
                "hung (sent nothing for {:.1} s while holding work, past its unit-deadline-s) and was killed",
                d.as_secs_f64()
            ),
        }
    }
}

impl Farm {
    /// Creates the channels of `slot` and starts its worker.
    pub(super) fn spawn(
        &self,
        slot: usize,
        generation: u32,
    ) -> anyhow::Result<(Child, CoordinatorLink)> {
        let link = coordinator_link(self.node()?, slot as u32, generation, self.channels)
            .with_context(|| format!("creating the channels of worker {slot}"))?;
        let child = Command::new(&self.worker_exe)
            .arg("--run-id")
            .arg(self.run.id().as_str())
            .arg("--state-dir")
            .arg(self.run.state().path())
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
    pub(super) fn await_hello(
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
                run_id: self.run.id().as_str().to_owned(),
            })
            .with_context(|| format!("answering the hello of worker {slot}"))?;
        Ok((child, pid))
    }

    /// Replaces the dead (or hung, then killed) worker of `slot`: its
    /// oldest batch is charged with the death, the others go back to the
    /// queue as they were.
    pub(super) fn replace(
        &mut self,
        slot: usize,
        death: Death,
        run: &mut Progress<'_>,
    ) -> anyhow::Result<()> {
        let unit_deadline = self.unit_deadline;
        let s = &mut self.slots[slot];
        let pid = s.pid;
        if let Some(mut child) = s.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        // Only what has not arrived goes back.
        let blamed = s.in_flight.pop_front().map(|b| b.rest());
        for batch in s.in_flight.drain(..).rev() {
            run.pending.push_front(batch.rest());
        }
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
                        "the worker computing it sent nothing for its unit-deadline-s ({} s) and was killed",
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

    pub(super) fn kill_all(&mut self) {
        for slot in &mut self.slots {
            if let Some(mut child) = slot.child.take() {
                let _ = child.kill();
                let _ = child.wait();
            }
        }
    }
}

/// Whether the slot's process has exited (without reaping it in the
/// caller's view: the status is found again by the regular check).
pub(super) fn exited(slot: &mut Slot) -> bool {
    slot.child
        .as_mut()
        .is_none_or(|c| matches!(c.try_wait(), Ok(Some(_))))
}
