//! The CSV files: results tables, `summary.csv` and `workers.csv`.

use experiments::stage::Table;

use super::ExperimentResult;
use crate::exec::WorkerRecord;

/// The header of `summary.csv`.
pub const SUMMARY_HEADER: [&str; 4] = ["experiment", "metric", "thesis", "measured"];

/// The header of `workers.csv`.
pub const WORKERS_HEADER: [&str; 5] = ["slot", "pid", "units_done", "batches_done", "restarts"];

fn write<I, R>(header: &[&str], rows: I) -> anyhow::Result<Vec<u8>>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = String>,
{
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(header)?;
    for row in rows {
        w.write_record(row.into_iter().collect::<Vec<_>>())?;
    }
    Ok(w.into_inner().map_err(|e| e.into_error())?)
}

/// `<table.name>.csv`: a header row, then cells by `Value`'s Display.
pub fn table_csv(table: &Table) -> anyhow::Result<Vec<u8>> {
    let header: Vec<&str> = table.columns.iter().map(String::as_str).collect();
    for (i, row) in table.rows.iter().enumerate() {
        anyhow::ensure!(
            row.len() == header.len(),
            "table `{}`: row {i} has {} cells for {} columns",
            table.name,
            row.len(),
            header.len()
        );
    }
    write(
        &header,
        table
            .rows
            .iter()
            .map(|row| row.iter().map(ToString::to_string)),
    )
}

/// `summary.csv`: one row per metric; ranges read `lo..hi` and numbers are
/// Rust's shortest round-tripping form.
pub fn summary_csv(results: &[ExperimentResult]) -> anyhow::Result<Vec<u8>> {
    let rows = results.iter().flat_map(|r| &r.output.metrics).map(|m| {
        [
            m.experiment.to_owned(),
            m.metric.to_owned(),
            m.thesis.to_string(),
            m.measured.to_string(),
        ]
    });
    write(&SUMMARY_HEADER, rows)
}

/// `workers.csv`: each worker slot's share of the run.
pub fn workers_csv(workers: &[WorkerRecord]) -> anyhow::Result<Vec<u8>> {
    let rows = workers.iter().map(|w| {
        [
            w.index.to_string(),
            w.pid.to_string(),
            w.units_done.to_string(),
            w.batches_done.to_string(),
            w.restarts.to_string(),
        ]
    });
    write(&WORKERS_HEADER, rows)
}
