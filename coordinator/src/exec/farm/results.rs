//! Receiving a worker's messages: its streamed outputs, handed on as they
//! arrive, and the failures it reports.

use std::time::Instant;

use anyhow::bail;
use protocol::FromWorker;

use super::workers::Slot;
use super::{Batch, Progress};

impl Progress<'_> {
    /// Takes one message from worker `k`.
    pub(super) fn accept(
        &mut self,
        k: usize,
        slot: &mut Slot,
        message: FromWorker,
    ) -> anyhow::Result<()> {
        slot.last_heard = Instant::now();
        match message {
            FromWorker::Results {
                stage_seq,
                batch_id,
                first,
                outputs,
            } => {
                let at = (stage_seq == self.stage_seq)
                    .then(|| slot.in_flight.iter().position(|b| b.id == batch_id))
                    .flatten();
                let Some(at) = at else {
                    bail!(
                        "worker {k} returned batch {batch_id} of stage {stage_seq}, which it was not sent"
                    );
                };
                let batch = &mut slot.in_flight[at];
                let n = outputs.len() as u64;
                if first != batch.first + batch.done || n == 0 || n > batch.count - batch.done {
                    bail!(
                        "worker {k} returned units {first}+{n} for batch {batch_id} of units {}+{}, {} of them already received",
                        batch.first,
                        batch.count,
                        batch.done
                    );
                }
                for (unit, output) in (first..).zip(outputs) {
                    (self.on_output)(unit, output);
                }
                batch.done += n;
                let complete = batch.done == batch.count;
                if complete {
                    slot.in_flight.remove(at);
                    slot.batches_done += 1;
                }
                slot.units_done += n;
                slot.idle_deaths = 0;
                self.remaining -= n;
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
                // The worker names the unit: the first it had not sent. It
                // alone is charged; the rest goes back as it was.
                let rest = batch.rest();
                if rest.count > 1 {
                    let after = self.new_batch(rest.first + 1, rest.count - 1, Vec::new());
                    self.pending.push_front(after);
                }
                let unit = Batch { count: 1, ..rest };
                self.charge(unit, k, message);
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
