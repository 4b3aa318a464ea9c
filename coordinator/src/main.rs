//! `gaitfarm`: runs the thesis's experiments over a farm of worker processes.
//!
//! Exit codes: 0 success, 1 the run failed, 2 bad input, 130 interrupted
//! (Ctrl-C or SIGTERM; the journal is kept and the run can be resumed).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use coordinator::manifest_file::{self, LoadedManifest};
use coordinator::output::rundir::holds_complete_run;
use coordinator::plan::{BadInput, RunPlan, Target};
use coordinator::run::{self, RunError};
use coordinator::shard::Shard;
use coordinator::slurm::{self, SlurmPlan};
use coordinator::state::RunState;
use coordinator::{interrupt, output, shell};

/// Reproduces Vogel (1991), "Learning in large state spaces with an
/// application to biped robot walking", as stages of experiments computed by
/// worker processes over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "gaitfarm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a manifest's experiments and write their results.
    Run(RunArgs),
    /// Check that every unit of a stage was computed (by its shards), and
    /// gather it; after the last stage, write the run's results.
    Gather(GatherArgs),
    /// Run a manifest over a grid of overrides and seeds (`KEY=V1,V2`,
    /// `KEY=range(a,b,step)`, `--seeds 1..10`): one run directory per
    /// point, then DIR/sweep.csv (and --plot figures).
    Sweep(coordinator::sweep::SweepArgs),
    /// Work with the stage cache shared between runs.
    Cache {
        #[command(subcommand)]
        command: CacheCommand,
    },
    /// Write (and with --submit, submit) a run as a chain of Slurm jobs:
    /// per stage an array of shard tasks, then a gather job.
    Slurm(SlurmArgs),
    /// Work with manifests.
    Manifest {
        #[command(subcommand)]
        command: ManifestCommand,
    },
    /// Work with a run's gait library (`DIR/gaits.toml`).
    Gaits {
        #[command(subcommand)]
        command: GaitsCommand,
    },
    /// Work with a run's exemplars (`DIR/exemplars.toml`, chapter 8, and
    /// `DIR/teacher-exemplars.toml`, chapter 9's teacher).
    Exemplars {
        #[command(subcommand)]
        command: ExemplarsCommand,
    },
    /// Work with a run's learned obstacle spaces (`DIR/obstacle-spaces.toml`,
    /// chapter 9).
    Obstacles {
        #[command(subcommand)]
        command: ObstaclesCommand,
    },
    /// Walk by a run's controlled gait with search switched off (thesis
    /// 7.4) and report steps per second of wall time.
    Walk(coordinator::walk::WalkArgs),
    /// Compare runs (e.g. one manifest under several seeds): per metric of
    /// their summary.csv the mean, min, max and 95% interval of the mean,
    /// beside the thesis's value.
    Compare(coordinator::compare::CompareArgs),
    /// Print the stages a manifest runs, in order, one per line; a stage
    /// that runs in rounds is marked `(rounds: until it converges)`, and
    /// with --out, how many rounds it took in that run.
    Stages {
        /// A manifest file; the embedded `thesis` manifest when omitted.
        manifest: Option<PathBuf>,
        /// Only these experiments (and their prerequisites), comma-separated.
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// The stages of the run in DIR (its manifest and selection), with
        /// the rounds its repeating stages took so far.
        #[arg(long, short = 'o', value_name = "DIR", conflicts_with_all = ["manifest", "only"])]
        out: Option<PathBuf>,
    },
    /// Test the farm's fault handling (for the end-to-end tests).
    #[command(hide = true)]
    Diagnostics(coordinator::diagnostics::DiagnosticsArgs),
}

#[derive(Debug, Subcommand)]
enum ManifestCommand {
    /// Print an embedded manifest (default: `thesis`).
    Show {
        /// Name of an embedded manifest.
        #[arg(default_value = "thesis")]
        name: String,
    },
}

#[derive(Debug, Subcommand)]
enum CacheCommand {
    /// Print the cache's directory, entries and size.
    Show {
        #[command(flatten)]
        cache: coordinator::cache::CacheArgs,
    },
    /// Remove the oldest entries until the cache holds at most --max-size.
    Prune {
        /// The size to shrink to (`500M`, `2G`, `0` empties it).
        #[arg(long, value_name = "SIZE", default_value = "0", value_parser = coordinator::cache::parse_size)]
        max_size: u64,
        #[command(flatten)]
        cache: coordinator::cache::CacheArgs,
    },
}

#[derive(Debug, Subcommand)]
enum GaitsCommand {
    /// List a run's gaits: name, direction, step length, duration, how
    /// often they repeat and how they were selected.
    Show {
        /// A run directory (the `--out` of `gaitfarm run`).
        dir: PathBuf,
    },
}

#[derive(Debug, Subcommand)]
enum ExemplarsCommand {
    /// List a run's exemplars: each successful crossing's obstacle, steps,
    /// duration and the gaits (with their modifications) it executed; then
    /// the teacher's, when it taught.
    Show {
        /// A run directory (the `--out` of `gaitfarm run`).
        dir: PathBuf,
    },
}

#[derive(Debug, Subcommand)]
enum ObstaclesCommand {
    /// List a run's obstacle spaces: each box's virtual evaluation function
    /// and its bounds per dimension.
    Show {
        /// A run directory (the `--out` of `gaitfarm run`).
        dir: PathBuf,
    },
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// A manifest file (TOML; the embedded `thesis` manifest when omitted),
    /// then overrides `KEY=VALUE` of its parameters by dotted path (e.g.
    /// `random-courses.spacing-m=0.12`), checked as the file is.
    #[arg(value_name = "MANIFEST] [KEY=VALUE")]
    args: Vec<String>,
    /// Worker processes; 0 computes every unit in this process (rayon).
    /// Default: the number of cores.
    #[arg(long, short = 'w')]
    workers: Option<usize>,
    /// Output directory. A partial run of the same manifest there is
    /// resumed; one of another manifest is refused.
    #[arg(long, short = 'o', default_value = "results/thesis")]
    out: PathBuf,
    /// Only these experiments (and their prerequisites), comma-separated.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Replace a complete earlier run, or discard a partial one, in the
    /// output directory.
    #[arg(long, conflicts_with = "stage")]
    force: bool,
    /// Resume the partial run in DIR, with its manifest and selection
    /// (with --stage and --shard: compute that shard of DIR's run).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["args", "out", "only", "force"])]
    resume: Option<PathBuf>,
    /// Compute only one shard (--shard) of this stage (`experiment/stage`,
    /// see `gaitfarm stages`); earlier stages must have been gathered.
    #[arg(long, requires = "shard")]
    stage: Option<String>,
    /// The round of a --stage that runs in rounds (from 1): rounds before
    /// it must have been gathered and asked for another.
    #[arg(long, value_name = "R", requires = "stage")]
    round: Option<u32>,
    /// Shard K of N (0-based): the units u with u % N == K.
    #[arg(long, value_name = "K/N", requires = "stage")]
    shard: Option<Shard>,
    /// Seed every unit's RNG with this instead of the manifest's `seed`:
    /// the override `seed=N` (the resolved manifest.toml records it). One
    /// run per seed makes a seed study (see `gaitfarm sweep --seeds`).
    #[arg(long, conflicts_with = "resume")]
    seed: Option<u64>,
    #[command(flatten)]
    cache: coordinator::cache::CacheArgs,
    /// No progress output and no headline: print only the report's path.
    #[arg(long, short = 'q')]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
struct GatherArgs {
    /// The run directory (its manifest is the one its shards ran).
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// The stage to gather (`experiment/stage`).
    #[arg(long)]
    stage: String,
    /// The round to gather, for a stage that runs in rounds (from 1).
    #[arg(long, value_name = "R")]
    round: Option<u32>,
    /// No progress output.
    #[arg(long, short = 'q')]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
struct SlurmArgs {
    /// A manifest file (TOML; the embedded `thesis` manifest when omitted),
    /// then overrides `KEY=VALUE`, as for `gaitfarm run`.
    #[arg(value_name = "MANIFEST] [KEY=VALUE")]
    args: Vec<String>,
    /// Shards per stage: the array size of each stage's job.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=coordinator::shard::MAX_SHARDS))]
    shards: u64,
    /// The run directory, on a file system every node shares.
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// Only these experiments (and their prerequisites), comma-separated.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Worker processes per task (0: in-process). Default: the task's
    /// `$SLURM_CPUS_PER_TASK`, else 1.
    #[arg(long, short = 'w')]
    workers: Option<usize>,
    /// Discard a partial run (or replace a complete one) in the directory.
    #[arg(long)]
    force: bool,
    /// Seed every unit's RNG with this instead of the manifest's `seed`.
    #[arg(long, conflicts_with = "seeds")]
    seed: Option<u64>,
    /// Seeds, as for `gaitfarm sweep`: with these or with axes
    /// (`KEY=V1,V2`, `KEY=range(a,b,step)`) each point of the sweep is its
    /// own chain in `OUT/<override_dirname>`, all in one submission; run
    /// `gaitfarm sweep` with the same arguments once they are complete to
    /// write OUT/sweep.csv.
    #[arg(long, value_name = "A..B")]
    seeds: Option<String>,
    /// Submit the chain with sbatch (else only write the scripts).
    #[arg(long)]
    submit: bool,
    /// Options for every sbatch, after `--` (e.g. -- --partition=long).
    #[arg(last = true)]
    sbatch_options: Vec<String>,
}

fn load(path: Option<&Path>) -> Result<LoadedManifest, BadInput> {
    Ok(manifest_file::load(path)?)
}

/// The manifest named by the positional arguments (`[MANIFEST]
/// [KEY=VALUE...]`), its overrides and then `seed=N` applied.
fn load_with(args: &[String], seed: Option<u64>) -> Result<LoadedManifest, BadInput> {
    let (path, overrides) = manifest_file::split_args(args);
    let mut overrides = overrides.to_vec();
    overrides.extend(seed.map(|s| format!("seed={s}")));
    Ok(manifest_file::with_overrides(
        load(path.as_deref())?,
        &overrides,
    )?)
}

fn run(args: RunArgs) -> Result<(), RunError> {
    let (manifest, only, out) = match args.resume {
        Some(dir) => {
            let (manifest, only) = RunState::stored(&dir).map_err(BadInput::from)?;
            if holds_complete_run(&dir) {
                eprintln!("nothing to resume: {} holds a complete run", dir.display());
                return Ok(());
            }
            (manifest, only, dir)
        }
        None => (load_with(&args.args, args.seed)?, args.only, args.out),
    };
    let workers = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let mut plan = RunPlan::new(manifest, &only, out, workers)?;
    plan.force = args.force;
    plan.quiet = args.quiet;
    // A shard task computes its units afresh: only whole runs use the cache.
    if args.stage.is_none() {
        plan.cache = args.cache.open().map_err(BadInput::from)?;
    }
    if let (Some(stage), Some(shard)) = (args.stage, args.shard) {
        let stage = plan.stage_index(&stage)?;
        plan.target = Target::Shard {
            stage,
            round: plan.round(stage, args.round)?,
            shard,
        };
    }
    run::run(plan)
}

fn slurm(args: SlurmArgs) -> Result<(), RunError> {
    if args.submit && !slurm::have_sbatch() {
        return Err(RunError::Bad(BadInput::NoSbatch));
    }
    let (_, rest) = manifest_file::split_args(&args.args);
    let (_, axes) = coordinator::sweep::parse_axes(rest, args.seeds.as_deref())?;
    if axes.is_empty() {
        let manifest = load_with(&args.args, args.seed)?;
        let submit = chain(&args, manifest, args.out.clone())?;
        return submit_chains(&args, &[(args.out.clone(), submit)]);
    }
    // A sweep: one chain per point, checked all before anything is written;
    // `--seed S` is the override `seed=S` of every point.
    let mut all = args.args.clone();
    all.extend(args.seed.map(|s| format!("seed={s}")));
    let prepared = coordinator::sweep::prepare_parts(&all, args.seeds.as_deref(), &args.only)?;
    coordinator::sweep::begin(&args.out, &prepared.file, args.force)?;
    let mut chains = Vec::new();
    for (point, manifest) in prepared.file.points.iter().zip(prepared.manifests) {
        let out = args.out.join(&point.dir);
        if !args.force && holds_complete_run(&out) {
            eprintln!("{}: complete, no chain", out.display());
            continue;
        }
        let submit = chain(&args, manifest, out.clone())?;
        chains.push((out, submit));
    }
    submit_chains(&args, &chains)
}

/// Writes the chain of Slurm jobs of one run (in `out`); returns its
/// submit script.
fn chain(args: &SlurmArgs, manifest: LoadedManifest, out: PathBuf) -> Result<PathBuf, RunError> {
    let plan = RunPlan::new(manifest, &args.only, out, args.workers.unwrap_or(0))?;
    if args.workers.unwrap_or(0) > 0 {
        coordinator::exec::find_worker().map_err(BadInput::from)?;
    }
    output::check_out_dir(&plan.out, args.force).map_err(BadInput::from)?;
    RunState::open(&plan.out, &plan.manifest, &plan.only, true, args.force)
        .map_err(BadInput::from)?;
    let absolute =
        |p: &Path| std::path::absolute(p).with_context(|| format!("resolving {}", p.display()));
    let spec = SlurmPlan {
        gaitfarm: std::env::current_exe().context("finding the gaitfarm executable")?,
        dir: absolute(&plan.out)?,
        shards: args.shards,
        workers: args.workers,
        sbatch_options: args.sbatch_options.clone(),
    };
    Ok(slurm::write(&plan, &spec)?)
}

/// Submits the chains (or says how to), one per run directory.
fn submit_chains(args: &SlurmArgs, chains: &[(PathBuf, PathBuf)]) -> Result<(), RunError> {
    if !args.submit {
        for (_, submit) in chains {
            eprintln!(
                "wrote the chain's scripts; submit them with `bash {}`",
                shell::quote(&submit.to_string_lossy())
            );
        }
        return Ok(());
    }
    let mut total = 0;
    for (out, submit) in chains {
        let jobs = slurm::submit(submit)?;
        for job in &jobs {
            println!("{} {}", job.id, job.script);
        }
        total += jobs.len();
        let dir = std::path::absolute(out).unwrap_or_else(|_| out.clone());
        eprintln!(
            "submitted {} jobs; the run is complete when {} exists; failed tasks are listed, with the command \
             that reruns them, in {}",
            jobs.len(),
            dir.join(output::COMPLETE_MARKER).display(),
            dir.join("slurm/failed.log").display()
        );
    }
    if chains.len() > 1 {
        eprintln!(
            "submitted {} chains ({total} jobs); once every point is complete, `gaitfarm sweep` with the \
             same arguments writes {}",
            chains.len(),
            args.out.join(coordinator::sweep::SWEEP_CSV).display()
        );
    }
    Ok(())
}

fn cache(command: CacheCommand) -> Result<(), RunError> {
    let (args, max) = match &command {
        CacheCommand::Show { cache } => (cache, None),
        CacheCommand::Prune { max_size, cache } => (cache, Some(*max_size)),
    };
    let Some(cache) = args.open().map_err(BadInput::from)? else {
        eprintln!("no cache (--no-cache or GAITFARM_CACHE=off)");
        return Ok(());
    };
    if let Some(max) = max {
        let (n, bytes) = cache
            .prune(max)
            .with_context(|| format!("pruning {}", cache.dir().display()))?;
        println!("removed {n} entries ({})", coordinator::cache::human(bytes));
    }
    let (entries, bytes) = cache.size();
    println!(
        "{}: {entries} entries, {}",
        cache.dir().display(),
        coordinator::cache::human(bytes)
    );
    Ok(())
}

fn gather(args: GatherArgs) -> Result<(), RunError> {
    let (manifest, only) = RunState::stored(&args.out).map_err(BadInput::from)?;
    let mut plan = RunPlan::new(manifest, &only, args.out, 0)?;
    plan.quiet = args.quiet;
    let stage = plan.stage_index(&args.stage)?;
    plan.target = Target::Gather {
        stage,
        round: plan.round(stage, args.round)?,
    };
    run::gather(plan)
}

fn stages(
    manifest: Option<PathBuf>,
    only: Vec<String>,
    out: Option<PathBuf>,
) -> Result<(), RunError> {
    let (manifest, only) = match &out {
        Some(dir) => RunState::stored(dir).map_err(BadInput::from)?,
        None => (load(manifest.as_deref())?, only),
    };
    let state = out.as_deref().map(|dir| RunState::existing(dir, &manifest));
    let plan = RunPlan::new(manifest, &only, PathBuf::new(), 0)?;
    for (_, s) in plan.stages() {
        let key = s.key();
        if !s.repeats() {
            println!("{key}");
            continue;
        }
        let taken = state.as_ref().map(|state| {
            match (state.rounds_taken(&key), state.rounds_gathered(&key)) {
                (Some(1), _) => "; this run: 1 round".to_owned(),
                (Some(n), _) => format!("; this run: {n} rounds"),
                (None, 0) => "; this run: no round gathered yet".to_owned(),
                (None, n) => format!("; this run: {n} gathered so far, round {} next", n + 1),
            }
        });
        println!(
            "{key} ({}{})",
            coordinator::rounds::MARKER,
            taken.unwrap_or_default()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Gather(args) => gather(args),
        Command::Slurm(args) => slurm(args),
        Command::Sweep(args) => coordinator::sweep::sweep(&args),
        Command::Cache { command } => cache(command),
        Command::Manifest {
            command: ManifestCommand::Show { name },
        } => manifest_file::embedded(&name)
            .map(|m| print!("{}", m.text))
            .map_err(|e| RunError::Bad(e.into())),
        Command::Gaits {
            command: GaitsCommand::Show { dir },
        } => coordinator::run_files::show_gaits(&dir)
            .map(|text| print!("{text}"))
            .map_err(|e| RunError::Bad(e.into())),
        Command::Exemplars {
            command: ExemplarsCommand::Show { dir },
        } => coordinator::run_files::show_exemplars(&dir)
            .map(|text| print!("{text}"))
            .map_err(|e| RunError::Bad(e.into())),
        Command::Obstacles {
            command: ObstaclesCommand::Show { dir },
        } => coordinator::run_files::show_obstacles(&dir)
            .map(|text| print!("{text}"))
            .map_err(|e| RunError::Bad(e.into())),
        Command::Walk(args) => coordinator::walk::run(&args)
            .map(|report| print!("{report}"))
            .map_err(|e| RunError::Bad(e.into())),
        Command::Compare(args) => {
            coordinator::compare::run(&args, &coordinator::sweep::compare_dirs)
                .map(|table| print!("{table}"))
                .map_err(|e| RunError::Bad(e.into()))
        }
        Command::Stages {
            manifest,
            only,
            out,
        } => stages(manifest, only, out),
        Command::Diagnostics(args) => {
            coordinator::diagnostics::run(&args).map_err(RunError::Failed)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(RunError::Bad(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(RunError::Interrupted { hint }) => {
            eprintln!("{hint}");
            ExitCode::from(interrupt::EXIT_CODE)
        }
        Err(RunError::Failed(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
