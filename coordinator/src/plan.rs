//! From what the user typed to what a run needs: the manifest, the
//! selected experiments and stages, where results go and how they are
//! computed. Everything here is checked before anything is written.

use std::path::PathBuf;

use experiments::catalog;
use experiments::stage::{Artifacts, Prepared, Stage, diagnostics};

use crate::exec::WorkerNotFound;
use crate::manifest_file::{LoadedManifest, ManifestError};
use crate::output::OutDirError;
use crate::shard::{BadShard, Shard};
use crate::state::StateError;

/// The most worker processes a run may start.
pub const MAX_WORKERS: usize = 1024;

/// Bad input, found before anything runs (exit code 2).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BadInput {
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error(transparent)]
    OutDir(#[from] OutDirError),
    #[error(transparent)]
    State(#[from] StateError),
    #[error(transparent)]
    Worker(#[from] WorkerNotFound),
    /// The user's iceoryx2 state directory cannot be trusted or made.
    #[error(transparent)]
    IpcState(#[from] protocol::state::StateDirError),
    #[error(transparent)]
    Shard(#[from] BadShard),
    #[error(transparent)]
    RunFile(#[from] crate::run_files::RunFileError),
    #[error(transparent)]
    Walk(#[from] crate::walk::WalkError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    #[error(transparent)]
    Cache(#[from] crate::cache::CacheError),
    #[error(transparent)]
    Sweep(#[from] crate::sweep_error::SweepError),
    #[error("{origin}: unknown experiment `{name}` (known: {known})")]
    UnknownExperiment {
        origin: String,
        name: String,
        known: String,
    },
    #[error("{origin}: selects no experiment")]
    NoExperiment { origin: String },
    #[error("--stage {stage}: not a stage of this run (its stages: {known})")]
    UnknownStage { stage: String, known: String },
    #[error(
        "--stage {stage}: it runs in rounds; name the round with --round R (rounds start at 1; \
         `gaitfarm stages --out DIR` shows how many were gathered)"
    )]
    RoundNeeded { stage: String },
    #[error("--round {round}: stage {stage} does not run in rounds")]
    NotInRounds { stage: String, round: u32 },
    #[error("--submit: `sbatch` is not on PATH (is this a Slurm login node?)")]
    NoSbatch,
    #[error("--workers {workers}: at most {MAX_WORKERS}")]
    TooManyWorkers { workers: usize },
}

/// Which part of the run this invocation does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Every stage, then the run directory's files.
    Whole,
    /// One shard of one stage (the plan's stage `stage`; of its round
    /// `round` if it runs in rounds, else `round` is 1), after checking
    /// that every earlier stage (and round) was gathered.
    Shard {
        stage: usize,
        round: u32,
        shard: Shard,
    },
    /// Check and gather stage `stage` (its round `round`; 1 for a stage
    /// that does not repeat); after the last round of the last stage,
    /// write the run directory's files.
    Gather { stage: usize, round: u32 },
}

/// What the user asked for, validated.
#[derive(Debug)]
pub struct RunPlan {
    pub manifest: LoadedManifest,
    /// `--only` as given (kept in the run state for `--resume`).
    pub only: Vec<String>,
    pub experiments: Vec<&'static experiments::Experiment>,
    pub out: PathBuf,
    /// 0: in-process on rayon.
    pub workers: usize,
    pub force: bool,
    pub quiet: bool,
    pub target: Target,
    /// The stage cache shared between runs (`--cache`), checked; `None`
    /// computes every stage.
    pub cache: Option<crate::cache::Cache>,
}

impl RunPlan {
    /// Resolves `--only` (or the manifest's `experiments`) against the
    /// catalogue; prerequisites are added.
    pub fn new(
        manifest: LoadedManifest,
        only: &[String],
        out: PathBuf,
        workers: usize,
    ) -> Result<RunPlan, BadInput> {
        let (names, origin) = if only.is_empty() {
            (
                manifest.manifest.experiments.clone(),
                format!("{}: field `experiments`", manifest.origin),
            )
        } else {
            (only.to_vec(), "--only".to_owned())
        };
        // The hidden `diagnostics` experiment runs only when named.
        let hidden = &diagnostics::EXPERIMENT;
        let (diagnostic, names): (Vec<String>, Vec<String>) =
            names.into_iter().partition(|n| n == hidden.name);
        let mut experiments = if names.is_empty() && !diagnostic.is_empty() {
            Vec::new()
        } else {
            catalog::select(&names).map_err(|name| {
                let known: Vec<&str> = catalog::catalog().iter().map(|e| e.name).collect();
                BadInput::UnknownExperiment {
                    origin: origin.clone(),
                    name,
                    known: known.join(", "),
                }
            })?
        };
        if !diagnostic.is_empty() {
            experiments.push(hidden);
        }
        if experiments.is_empty() {
            return Err(BadInput::NoExperiment { origin });
        }
        if workers > MAX_WORKERS {
            return Err(BadInput::TooManyWorkers { workers });
        }
        Ok(RunPlan {
            manifest,
            only: only.to_vec(),
            experiments,
            out,
            workers,
            force: false,
            quiet: false,
            target: Target::Whole,
            cache: None,
        })
    }

    /// Every stage of the run, in order, with its experiment.
    pub fn stages(&self) -> Vec<(&'static experiments::Experiment, &'static dyn Stage)> {
        self.experiments
            .iter()
            .flat_map(|&e| e.stages.iter().map(move |&s| (e, s)))
            .collect()
    }

    /// Prepares `stage` of `experiment` (a round of it, for a stage that
    /// runs in rounds) from the manifest and the artifacts so far.
    pub fn prepare(
        &self,
        experiment: &experiments::Experiment,
        stage: &dyn Stage,
        artifacts: &Artifacts,
    ) -> Prepared {
        let manifest = &self.manifest.manifest;
        if experiment.name == diagnostics::EXPERIMENT.name {
            return stage.prepare(&manifest.diagnostics.converge, artifacts);
        }
        catalog::prepare(experiment, stage, manifest, artifacts)
    }

    /// The round `--round` names for the plan's stage `index`: required
    /// for a stage that runs in rounds, refused for one that does not
    /// (which has the one round 1).
    pub fn round(&self, index: usize, round: Option<u32>) -> Result<u32, BadInput> {
        let stage = self.stages()[index].1;
        let name = stage.key().to_string();
        match (stage.repeats(), round) {
            (true, Some(r)) => Ok(r),
            (true, None) => Err(BadInput::RoundNeeded { stage: name }),
            (false, None) => Ok(1),
            (false, Some(round)) => Err(BadInput::NotInRounds { stage: name, round }),
        }
    }

    /// The index of the stage named `name` (`experiment/stage`).
    pub fn stage_index(&self, name: &str) -> Result<usize, BadInput> {
        let stages = self.stages();
        stages
            .iter()
            .position(|(_, s)| s.key().to_string() == name)
            .ok_or_else(|| {
                let known: Vec<String> = stages.iter().map(|(_, s)| s.key().to_string()).collect();
                BadInput::UnknownStage {
                    stage: name.to_owned(),
                    known: known.join(", "),
                }
            })
    }
}
