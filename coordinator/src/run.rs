//! A run: the selected experiments' stages in pipeline order, each fanned
//! out over an executor and gathered into artifacts for the next.

use std::path::PathBuf;

use anyhow::Context;
use experiments::pipeline::{self, Artifacts, StageOutput};

use crate::exec::{Executor, WorkerRecord, farm::Farm, inprocess::InProcess};
use crate::manifest_file::LoadedManifest;
use crate::output::{self, ExperimentResult, Progress, RunRecord};

/// What the user asked for, validated.
#[derive(Debug)]
pub struct RunPlan {
    pub manifest: LoadedManifest,
    pub experiments: Vec<&'static experiments::Experiment>,
    pub out: PathBuf,
    /// 0: in-process on rayon.
    pub workers: usize,
    pub force: bool,
    pub quiet: bool,
}

/// Bad input, found before anything runs (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

impl RunPlan {
    /// Resolves `--only` (or the manifest's `experiments`) against the
    /// catalogue; prerequisites are added.
    pub fn new(
        manifest: LoadedManifest,
        only: &[String],
        out: PathBuf,
        workers: usize,
        force: bool,
        quiet: bool,
    ) -> Result<RunPlan, BadInput> {
        let (names, source) = if only.is_empty() {
            (
                manifest.manifest.experiments.clone(),
                format!("{}: field `experiments`", manifest.origin),
            )
        } else {
            (only.to_vec(), "--only".to_owned())
        };
        let experiments = pipeline::select(&names).map_err(|bad| {
            let known: Vec<&str> = pipeline::catalog().iter().map(|e| e.name).collect();
            BadInput(format!(
                "{source}: unknown experiment `{bad}` (known: {})",
                known.join(", ")
            ))
        })?;
        if experiments.is_empty() {
            return Err(BadInput(format!("{source}: selects no experiment")));
        }
        Ok(RunPlan {
            manifest,
            experiments,
            out,
            workers,
            force,
            quiet,
        })
    }
}

/// Runs the plan and writes its directory.
pub fn run(plan: RunPlan) -> anyhow::Result<()> {
    let mut exec: Box<dyn Executor> = if plan.workers == 0 {
        Box::new(InProcess::new())
    } else {
        Box::new(
            Farm::start(plan.workers, &plan.manifest.manifest.farm)
                .context("starting the workers")?,
        )
    };
    let result = run_stages(&plan, exec.as_mut());
    let stopped = exec.shutdown();
    let (results, workers) = result?;
    stopped.context("stopping the workers")?;
    let record = RunRecord {
        manifest: plan.manifest,
        results,
        workers,
    };
    output::write_run(&plan.out, &record)
        .with_context(|| format!("writing results to {}", plan.out.display()))?;
    if !plan.quiet {
        eprintln!("results in {}", plan.out.display());
    }
    Ok(())
}

fn run_stages(
    plan: &RunPlan,
    exec: &mut dyn Executor,
) -> anyhow::Result<(Vec<ExperimentResult>, Vec<WorkerRecord>)> {
    let manifest = &plan.manifest.manifest;
    let progress = Progress::new(plan.quiet);
    let mut artifacts = Artifacts::default();
    let mut results = Vec::new();
    for experiment in &plan.experiments {
        let mut output = StageOutput::default();
        for stage in experiment.stages {
            let key = stage.key();
            let prepared = stage.prepare(manifest, &artifacts);
            let bar = progress.stage(&key.to_string(), prepared.units);
            let outputs = exec
                .run_stage(*stage, &prepared, manifest.seed, &mut |done| bar.set(done))
                .with_context(|| format!("running stage {key}"))?;
            bar.finish();
            stage
                .gather(&prepared.context, &outputs, &mut artifacts, &mut output)
                .with_context(|| format!("gathering stage {key}"))?;
        }
        results.push(ExperimentResult { experiment, output });
    }
    Ok((results, exec.workers()))
}
