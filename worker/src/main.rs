//! gaitfarm-worker: computes units of experiment stages for a coordinator.
//!
//! Started by the coordinator, never by hand. It opens its slot's channels,
//! says hello, then computes the batches it is sent until told to shut down.
//! It dies with its coordinator (parent-death signal, and a parent check at
//! least once a second). Logs go to stderr; data only over iceoryx2.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, bail};
use clap::Parser;
use experiments::pipeline::UnitRunner;
use protocol::channel::{RunNode, WorkerLink, with_waiter, worker_link};
use protocol::run::{RunId, init_logging};
use protocol::{FromWorker, PROTOCOL_VERSION, Role, ToWorker};

/// Computes units of gaitfarm stages sent over iceoryx2 (started by `gaitfarm`).
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// The coordinator's run id.
    #[arg(long)]
    run_id: String,
    /// This worker's slot (0-based).
    #[arg(long)]
    slot: u32,
    /// How many times the slot was restarted before (selects its channels).
    #[arg(long, default_value_t = 0)]
    generation: u32,
    /// The coordinator's process id; the worker exits when its parent is
    /// another process.
    #[arg(long)]
    parent: Option<u32>,
}

/// How long a wait for jobs lasts before the worker checks its parent.
const WAIT: Duration = Duration::from_millis(500);

fn main() -> ExitCode {
    die_with_parent();
    let args = Args::parse();
    init_logging();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gaitfarm-worker {}: error: {e:#}", args.slot);
            ExitCode::FAILURE
        }
    }
}

/// Asks the kernel to kill this process when the thread that started it ends.
#[allow(unsafe_code)]
fn die_with_parent() {
    // SAFETY: prctl(PR_SET_PDEATHSIG) takes a signal number and touches no
    // memory of ours.
    unsafe {
        libc::prctl(
            libc::PR_SET_PDEATHSIG,
            libc::SIGKILL as libc::c_ulong,
            0,
            0,
            0,
        );
    }
}

/// A stage context decoded once, for all of its batches.
struct Loaded {
    key: String,
    runner: Box<dyn UnitRunner>,
}

fn run(args: &Args) -> anyhow::Result<()> {
    let parent = args
        .parent
        .unwrap_or_else(std::os::unix::process::parent_id);
    check_parent(parent)?;
    let run = RunId::parse(&args.run_id)?;
    let node = RunNode::new(&run, &format!("gaitfarm-worker-{}", args.slot))?;
    let link = worker_link(&node, args.slot, args.generation).context("opening channels")?;
    link.results
        .send(&FromWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Worker,
            pid: std::process::id(),
            slot: args.slot,
        })
        .context("sending hello")?;

    let mut worker = Worker {
        link: &link,
        run: &run,
        greeted: false,
        stages: BTreeMap::new(),
    };
    with_waiter(&[&link.jobs], |waiter| -> anyhow::Result<()> {
        loop {
            for message in link.jobs.drain()? {
                if !worker.handle(message)? {
                    return Ok(());
                }
            }
            waiter.wait(WAIT)?;
            check_parent(parent)?;
        }
    })?
}

fn check_parent(parent: u32) -> anyhow::Result<()> {
    if std::os::unix::process::parent_id() != parent {
        bail!("the coordinator (pid {parent}) is gone");
    }
    Ok(())
}

struct Worker<'a> {
    link: &'a WorkerLink,
    run: &'a RunId,
    greeted: bool,
    /// Loaded stages by sequence number; only the newest is kept.
    stages: BTreeMap<u64, Result<Loaded, String>>,
}

impl Worker<'_> {
    /// Handles one message; `false` means shut down.
    fn handle(&mut self, message: ToWorker) -> anyhow::Result<bool> {
        match message {
            ToWorker::Hello { run_id, .. } => {
                // `decode` has checked version and role.
                if run_id != self.run.as_str() {
                    bail!(
                        "hello from run {run_id}, but this worker belongs to run {}",
                        self.run
                    );
                }
                self.greeted = true;
            }
            _ if !self.greeted => bail!("the coordinator sent work before its hello"),
            ToWorker::Stage {
                stage_seq,
                key,
                seed,
                context,
            } => {
                let loaded = match experiments::pipeline::stage(&key) {
                    None => Err(format!("unknown stage {key:?}")),
                    Some(stage) => match stage.load(&context, seed) {
                        Ok(runner) => Ok(Loaded { key, runner }),
                        Err(e) => Err(e.to_string()),
                    },
                };
                if let Err(message) = &loaded {
                    self.fail(stage_seq, None, message.clone())?;
                }
                self.stages.retain(|&seq, _| seq > stage_seq);
                self.stages.insert(stage_seq, loaded);
            }
            ToWorker::Batch {
                stage_seq,
                batch_id,
                first,
                count,
            } => {
                match self.stages.get(&stage_seq) {
                    None => self.fail(
                        stage_seq,
                        Some(batch_id),
                        "batch for a stage never sent".into(),
                    )?,
                    // Already reported when the stage arrived.
                    Some(Err(_)) => {}
                    Some(Ok(loaded)) => {
                        let result = compute(loaded, first, count);
                        let reply = match result {
                            Ok(outputs) => FromWorker::Results {
                                stage_seq,
                                batch_id,
                                first,
                                outputs,
                            },
                            Err(message) => FromWorker::Failed {
                                stage_seq,
                                batch_id: Some(batch_id),
                                message,
                            },
                        };
                        self.link.results.send(&reply).context("sending results")?;
                    }
                }
            }
            ToWorker::Shutdown => return Ok(false),
        }
        Ok(true)
    }

    fn fail(&self, stage_seq: u64, batch_id: Option<u64>, message: String) -> anyhow::Result<()> {
        eprintln!("gaitfarm-worker: stage {stage_seq}: {message}");
        self.link
            .results
            .send(&FromWorker::Failed {
                stage_seq,
                batch_id,
                message,
            })
            .context("reporting a failure")
    }
}

/// Computes units `first..first + count`; a panicking unit becomes an error
/// that names it.
fn compute(loaded: &Loaded, first: u64, count: u64) -> Result<Vec<Vec<u8>>, String> {
    (first..first + count)
        .map(|unit| {
            catch_unwind(AssertUnwindSafe(|| loaded.runner.run(unit))).map_err(|panic| {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "non-string panic".to_owned());
                format!("unit {unit} of {} panicked: {what}", loaded.key)
            })
        })
        .collect()
}
