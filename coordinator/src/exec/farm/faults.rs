//! A failed batch is charged: bisected, retried, or its single unit given
//! up on. Units given up on, and how they are reported (`failures.csv`).

use super::{Batch, MAX_ATTEMPTS, Progress};

/// A unit that failed [`super::MAX_ATTEMPTS`] times (its worker panicked,
/// died or hung on it each time) and was given up on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnitFailure {
    /// `experiment/stage`.
    pub stage: String,
    pub unit: u64,
    pub attempts: u32,
    /// What happened on the last attempt.
    pub error: String,
}

/// The error `run_units` returns when some units were given up on, after
/// every other unit of the call was delivered. Find it with
/// `err.downcast_ref::<UnitsFailed>()`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{} unit(s) of stage {stage} failed on every attempt (first: {})", failures.len(), first(failures))]
pub struct UnitsFailed {
    pub stage: String,
    /// Never empty; by unit.
    pub failures: Vec<UnitFailure>,
}

fn first(failures: &[UnitFailure]) -> String {
    failures.first().map_or(String::new(), |f| {
        format!("unit {} after {} attempts: {}", f.unit, f.attempts, f.error)
    })
}

/// The header of `failures.csv`.
pub const FAILURES_CSV_HEADER: [&str; 4] = ["stage", "unit", "attempts", "error"];

/// `failures.csv`: the header, then one row per failure, in the order given.
pub fn failures_csv(failures: &[UnitFailure]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing records to a Vec cannot fail.
    w.write_record(FAILURES_CSV_HEADER)
        .expect("csv into memory");
    for f in failures {
        w.write_record([
            f.stage.as_str(),
            &f.unit.to_string(),
            &f.attempts.to_string(),
            &f.error,
        ])
        .expect("csv into memory");
    }
    w.into_inner().expect("csv into memory")
}

impl Progress<'_> {
    /// A batch failed on slot `k` with `error`: bisect it, retry it, or give
    /// its single unit up.
    pub(super) fn charge(&mut self, mut batch: Batch, k: usize, error: String) {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failures_csv_quotes_errors() {
        let csv = failures_csv(&[UnitFailure {
            stage: "diagnostics/faulty".into(),
            unit: 5,
            attempts: 3,
            error: "unit 5 panicked: a, \"b\"".into(),
        }]);
        assert_eq!(
            String::from_utf8(csv).unwrap(),
            "stage,unit,attempts,error\ndiagnostics/faulty,5,3,\"unit 5 panicked: a, \"\"b\"\"\"\n"
        );
    }
}
