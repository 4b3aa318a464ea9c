//! The run directory: what a run leaves behind for its user.
//!
//! ```text
//! DIR/
//!   manifest.toml      the resolved manifest (every default filled in)
//!   summary.csv        experiment,metric,thesis,measured,kind
//!   <table>.csv        one per results table
//!   workers.csv        slot,pid,units_done,batches_done,restarts
//!   figures/<name>.svg one per figure
//!   gaits.toml         the gait library (when gait-discovery ran)
//!   report.md          the thesis beside this run, with method and notes
//!   report.html        the same, self-contained: figures inline, walks animated
//!   run-complete       marker, written last; lists the run's files
//! ```
//!
//! Everything but `workers.csv` depends only on the manifest and the
//! results, so it is byte-identical for any number of workers.
//! Files are rendered in memory, written to a staging directory and only
//! then moved into `DIR` (see [`rundir`]).

use std::path::Path;

use experiments::stage::StageOutput;

use crate::exec::WorkerRecord;
use crate::manifest_file::{LoadedManifest, resolved_file};

pub mod figures;
pub mod headline;
pub mod html;
pub mod numbers;
pub mod progress;
pub mod report;
pub mod rundir;
pub mod tables;

pub use progress::{Progress, StageProgress};
pub use rundir::{COMPLETE_MARKER, OutDirError, check_out_dir};

/// One experiment's results: the outputs of all its stages, merged in
/// stage order.
#[derive(Debug, Clone)]
pub struct ExperimentResult {
    pub experiment: &'static experiments::Experiment,
    pub output: StageOutput,
    /// Its stages that ran in rounds, with the rounds each took.
    pub rounds: Vec<(experiments::StageKey, u32)>,
}

/// Everything a run directory is written from.
#[derive(Debug, Clone)]
pub struct RunRecord {
    pub manifest: LoadedManifest,
    /// In pipeline order.
    pub results: Vec<ExperimentResult>,
    pub workers: Vec<WorkerRecord>,
}

/// A file of the run directory, rendered: its path relative to the
/// directory (`/`-separated) and its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderedFile {
    pub path: String,
    pub bytes: Vec<u8>,
}

/// Names the run directory itself uses; tables and figures may not.
const RESERVED_STEMS: &[&str] = &[
    "summary",
    "workers",
    "manifest",
    "report",
    "model-of-record",
    COMPLETE_MARKER,
];

/// Renders every file of the run directory, in a fixed order.
pub fn render(run: &RunRecord) -> anyhow::Result<Vec<RenderedFile>> {
    let mut files = Vec::new();
    let mut add = |path: String, bytes: Vec<u8>| {
        if files.iter().any(|f: &RenderedFile| f.path == path) {
            anyhow::bail!("two outputs are both named `{path}`");
        }
        files.push(RenderedFile { path, bytes });
        Ok(())
    };
    add(
        "manifest.toml".into(),
        resolved_file(&run.manifest).into_bytes(),
    )?;
    add("summary.csv".into(), tables::summary_csv(&run.results)?)?;
    let palette = figures::Palette::of(&run.manifest.manifest);
    let mut svgs = std::collections::BTreeMap::new();
    let mut animations = std::collections::BTreeSet::new();
    let record = run.manifest.manifest.model.record_table();
    add(format!("{}.csv", record.name), tables::table_csv(&record)?)?;
    for r in &run.results {
        for table in &r.output.tables {
            check_stem(&table.name)?;
            add(format!("{}.csv", table.name), tables::table_csv(table)?)?;
        }
        for figure in &r.output.figures {
            check_stem(&figure.name)?;
            let svg = figures::svg_with(figure, &palette)?;
            add(
                format!("figures/{}.svg", figure.name),
                svg.clone().into_bytes(),
            )?;
            svgs.insert(figure.name.clone(), svg);
        }
        for a in &r.output.animations {
            check_stem(&a.name)?;
            anyhow::ensure!(
                animations.insert(a.name.as_str()),
                "two animations are both named `{}`",
                a.name
            );
        }
    }
    // Documents: the last of each name wins (a later stage refines it).
    let mut documents: Vec<&experiments::stage::Document> = Vec::new();
    for d in run.results.iter().flat_map(|r| &r.output.documents) {
        documents.retain(|o| o.name != d.name);
        documents.push(d);
    }
    documents.sort_by(|a, b| a.name.cmp(&b.name));
    for d in documents {
        let stem = d.name.split('.').next().unwrap_or_default();
        check_stem(stem)?;
        add(d.name.clone(), d.text.clone().into_bytes())?;
    }
    add("workers.csv".into(), tables::workers_csv(&run.workers)?)?;
    add("report.md".into(), report::markdown(run).into_bytes())?;
    add("report.html".into(), html::page(run, &svgs).into_bytes())?;
    Ok(files)
}

/// Writes the run directory `dir` (see the module docs). Call
/// [`check_out_dir`] before the run; nothing in `dir` is touched unless
/// every file was rendered and written in full beside it first.
pub fn write_run(dir: &Path, run: &RunRecord) -> anyhow::Result<()> {
    let files = render(run)?;
    rundir::commit(dir, &files)
}

/// A table or figure name must be a plain file stem.
fn check_stem(name: &str) -> anyhow::Result<()> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    anyhow::ensure!(
        plain,
        "output name `{name}` is not a plain file stem ([A-Za-z0-9._-])"
    );
    anyhow::ensure!(
        !RESERVED_STEMS.contains(&name),
        "output name `{name}` is reserved"
    );
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests;
