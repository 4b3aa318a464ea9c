//! `gaitfarm`: runs the thesis's experiments over a farm of worker processes.
//!
//! Exit codes: 0 success, 1 the run failed, 2 bad input.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use coordinator::manifest_file::{self, LoadedManifest};
use coordinator::output;
use coordinator::run::{self, BadInput, RunPlan};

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
    /// Work with manifests.
    Manifest {
        #[command(subcommand)]
        command: ManifestCommand,
    },
    /// Print the stages a manifest runs, in order, one per line.
    Stages {
        /// A manifest file; the embedded `thesis` manifest when omitted.
        manifest: Option<PathBuf>,
        /// Only these experiments (and their prerequisites), comma-separated.
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
    },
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

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// A manifest file (TOML); the embedded `thesis` manifest when omitted.
    manifest: Option<PathBuf>,
    /// Worker processes; 0 computes every unit in this process (rayon).
    /// Default: the number of cores.
    #[arg(long, short = 'w')]
    workers: Option<usize>,
    /// Output directory.
    #[arg(long, short = 'o', default_value = "results/thesis")]
    out: PathBuf,
    /// Only these experiments (and their prerequisites), comma-separated.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Replace a complete earlier run in the output directory.
    #[arg(long)]
    force: bool,
    /// No progress output.
    #[arg(long, short = 'q')]
    quiet: bool,
}

fn load(path: Option<&std::path::Path>) -> Result<LoadedManifest, BadInput> {
    manifest_file::load(path).map_err(|e| BadInput(e.to_string()))
}

fn run(args: RunArgs) -> Result<(), Fail> {
    let manifest = load(args.manifest.as_deref())?;
    let workers = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let plan = RunPlan::new(
        manifest,
        &args.only,
        args.out.clone(),
        workers,
        args.force,
        args.quiet,
    )?;
    output::check_out_dir(&plan.out, plan.force).map_err(|e| BadInput(e.to_string()))?;
    run::run(plan).map_err(Fail::Run)
}

fn stages(manifest: Option<PathBuf>, only: Vec<String>) -> Result<(), Fail> {
    let manifest = load(manifest.as_deref())?;
    let plan = RunPlan::new(manifest, &only, PathBuf::new(), 0, false, true)?;
    for e in &plan.experiments {
        for s in e.stages {
            println!("{}", s.key());
        }
    }
    Ok(())
}

enum Fail {
    BadInput(BadInput),
    Run(anyhow::Error),
}

impl From<BadInput> for Fail {
    fn from(e: BadInput) -> Self {
        Fail::BadInput(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Manifest {
            command: ManifestCommand::Show { name },
        } => manifest_file::embedded(&name)
            .map(|m| print!("{}", m.text))
            .map_err(|e| Fail::BadInput(BadInput(e.to_string()))),
        Command::Stages { manifest, only } => stages(manifest, only),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail::BadInput(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(Fail::Run(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
