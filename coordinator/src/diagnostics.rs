//! `gaitfarm diagnostics` (hidden): runs the `diagnostics/faulty` stage on
//! the farm, with chosen units that panic, abort or hang, and writes what
//! came back. For the end-to-end fault tests (`tests/tests/farm_faults.rs`);
//! not part of any experiment.
//!
//! ```text
//! DIR/outputs.csv   unit,output (hex of the unit's output bytes), by unit
//! DIR/failures.csv  stage,unit,attempts,error (only when units failed)
//! DIR/workers.csv   slot,pid,units_done,batches_done,restarts
//! ```
//! Exit 1 when any unit failed, as for `gaitfarm run`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, bail};
use experiments::manifest::FarmParams;
use experiments::stage::diagnostics::{FAULTY, Fault, faulty_context};

use crate::exec::Executor;
use crate::exec::farm::{Farm, UnitsFailed, failures_csv};
use crate::exec::inprocess::InProcess;

/// Arguments of `gaitfarm diagnostics`.
#[derive(Debug, clap::Args)]
pub struct DiagnosticsArgs {
    /// Units of the stage.
    #[arg(long, default_value_t = 100)]
    pub units: u64,
    /// Bytes of each unit's output.
    #[arg(long, default_value_t = 8)]
    pub payload: u64,
    /// Units that misbehave, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub poison: Vec<u64>,
    /// How poisoned units misbehave.
    #[arg(long, value_enum, default_value_t = FaultArg::Panic)]
    pub fault: FaultArg,
    /// Worker processes (0: in-process, only without poisoned units).
    #[arg(long, short = 'w', default_value_t = 2)]
    pub workers: usize,
    /// `farm.batch-size`.
    #[arg(long, default_value_t = 0)]
    pub batch_size: u64,
    /// `farm.unit-deadline-s`.
    #[arg(long, default_value_t = 60.0)]
    pub unit_deadline_s: f64,
    /// The seed of the units' RNGs.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (created).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
}

/// [`Fault`] on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FaultArg {
    Panic,
    Abort,
    Hang,
}

impl From<FaultArg> for Fault {
    fn from(f: FaultArg) -> Fault {
        match f {
            FaultArg::Panic => Fault::Panic,
            FaultArg::Abort => Fault::Abort,
            FaultArg::Hang => Fault::Hang,
        }
    }
}

/// Runs `gaitfarm diagnostics`.
pub fn run(args: &DiagnosticsArgs) -> anyhow::Result<()> {
    if args.workers == 0 && !args.poison.is_empty() {
        bail!("poisoned units need --workers 1 or more (they would take this process down)");
    }
    let prepared = faulty_context(
        args.units,
        args.payload,
        args.poison.clone(),
        args.fault.into(),
    );
    let mut exec: Box<dyn Executor> = if args.workers == 0 {
        Box::new(InProcess::new())
    } else {
        let params = FarmParams {
            batch_size: args.batch_size,
            unit_deadline_s: args.unit_deadline_s,
            ..FarmParams::default()
        };
        Box::new(Farm::start(args.workers, &params).context("starting the workers")?)
    };
    let all: Vec<u64> = (0..args.units).collect();
    let mut outputs = BTreeMap::new();
    let result = exec.run_units(FAULTY, &prepared, args.seed, &all, &mut |unit, output| {
        let previous = outputs.insert(unit, output);
        assert!(previous.is_none(), "unit {unit} delivered twice");
    });
    let workers = exec.workers();
    exec.shutdown().context("stopping the workers")?;
    let failed = match result {
        Ok(()) => None,
        Err(e) => match e.downcast::<UnitsFailed>() {
            Ok(failed) => Some(failed),
            Err(e) => return Err(e),
        },
    };

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["unit", "output"])?;
    for (unit, output) in &outputs {
        let hex: String = output.iter().map(|b| format!("{b:02x}")).collect();
        w.write_record([unit.to_string(), hex])?;
    }
    write(&args.out.join("outputs.csv"), &w.into_inner()?)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["slot", "pid", "units_done", "batches_done", "restarts"])?;
    for r in &workers {
        w.write_record([
            r.index.to_string(),
            r.pid.to_string(),
            r.units_done.to_string(),
            r.batches_done.to_string(),
            r.restarts.to_string(),
        ])?;
    }
    write(&args.out.join("workers.csv"), &w.into_inner()?)?;
    match failed {
        None => Ok(()),
        Some(failed) => {
            write(
                &args.out.join("failures.csv"),
                &failures_csv(&failed.failures),
            )?;
            Err(failed.into())
        }
    }
}

fn write(path: &std::path::Path, bytes: &[u8]) -> anyhow::Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))
}
