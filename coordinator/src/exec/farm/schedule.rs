//! Scheduling the batches of a stage: cutting them (guided
//! self-scheduling), handing each to a worker with room for it, and waiting
//! for results, deaths and hangs.

use std::time::Instant;

use anyhow::Context;
use protocol::ToWorker;
use protocol::channel::with_waiter;

use super::workers::{Death, exited};
use super::{Batch, Farm, Progress, WAIT};

/// What ended a stretch of waiting.
enum Outcome {
    Done,
    Died(usize, Death),
}

impl Farm {
    /// The size of the next batch when `remaining` units are still to be
    /// cut. Automatic sizing is guided self-scheduling: each batch takes a
    /// quarter of a worker's fair share of what remains (at most 4096), so
    /// early batches amortise dispatch and the last ones are single units
    /// that even out the tail when units differ in cost.
    pub(super) fn batch_size(&self, remaining: u64) -> u64 {
        match self.batch_size {
            0 => remaining
                .div_ceil(self.slots.len() as u64 * 4)
                .clamp(1, 4096),
            n => n,
        }
    }

    /// The scheduling loop of one stage; returns when every unit is done or
    /// given up on.
    pub(super) fn drive(&mut self, run: &mut Progress<'_>) -> anyhow::Result<()> {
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
                                if let Some(silent) = slot.silent_for()
                                    && silent > unit_deadline
                                {
                                    return Ok(Outcome::Died(k, Death::Hung(silent)));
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

impl Progress<'_> {
    pub(super) fn new_batch(&mut self, first: u64, count: u64, tried: Vec<usize>) -> Batch {
        self.next_id += 1;
        Batch {
            id: self.next_id,
            first,
            count,
            done: 0,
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
}
