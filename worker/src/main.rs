//! gaitfarm-worker: computes units of experiment stages for a coordinator.
//!
//! Started by the coordinator, never by hand. It opens its slot's channels,
//! says hello, then computes the batches it is sent until told to shut down.
//! It dies with its coordinator: a watchdog thread checks the parent four
//! times a second; once it is gone the worker stops after the unit it is
//! computing and exits cleanly (releasing its shared memory), and if that
//! takes longer than [`ORPHAN_GRACE`] the watchdog ends the process.
//! Logs go to stderr; data only over iceoryx2.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use clap::Parser;
use experiments::stage::UnitRunner;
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
/// How often the watchdog checks the parent.
const WATCH: Duration = Duration::from_millis(250);
/// How long an orphaned worker has to exit cleanly before it is ended.
const ORPHAN_GRACE: Duration = Duration::from_secs(2);
/// Debug builds only: the protocol version this worker claims in its hello
/// (for testing the coordinator's version check).
const FAKE_VERSION_ENV: &str = "GAITFARM_WORKER_FAKE_VERSION";

/// Set by the watchdog once the coordinator is gone.
static ORPHANED: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    let args = Args::parse();
    watch_parent(
        args.parent
            .unwrap_or_else(std::os::unix::process::parent_id),
    );
    ignore_interrupts();
    init_logging();
    // One line per panic: the coordinator reports the unit anyway.
    std::panic::set_hook(Box::new(|info| eprintln!("gaitfarm-worker: {info}")));
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gaitfarm-worker {}: error: {e:#}", args.slot);
            ExitCode::FAILURE
        }
    }
}

/// Starts the watchdog: once `parent` is no longer this process's parent
/// (the coordinator died by whatever signal), it sets [`ORPHANED`], gives
/// the main thread [`ORPHAN_GRACE`] to exit cleanly, then ends the process.
fn watch_parent(parent: u32) {
    std::thread::spawn(move || {
        while std::os::unix::process::parent_id() == parent {
            std::thread::sleep(WATCH);
        }
        ORPHANED.store(true, Ordering::SeqCst);
        std::thread::sleep(ORPHAN_GRACE);
        eprintln!("gaitfarm-worker: the coordinator (pid {parent}) is gone; exiting");
        hard_exit();
    });
}

/// Ignores SIGINT: Ctrl-C reaches the whole process group, and the
/// coordinator, not the worker, decides what a stop means (it sends
/// `Shutdown`, or dies, which the watchdog notices).
#[allow(unsafe_code)]
fn ignore_interrupts() {
    // SAFETY: setting a signal's disposition to SIG_IGN installs no handler
    // and touches no memory of ours.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_IGN);
    }
}

/// Ends the process at once (no destructors, no atexit handlers racing the
/// main thread).
#[allow(unsafe_code)]
fn hard_exit() -> ! {
    // SAFETY: _exit takes an exit status and never returns.
    unsafe { libc::_exit(1) }
}

/// The protocol version to claim: ours, unless a debug build is told to lie.
fn claimed_version() -> u32 {
    if cfg!(debug_assertions)
        && let Some(v) = std::env::var(FAKE_VERSION_ENV)
            .ok()
            .and_then(|v| v.parse().ok())
    {
        return v;
    }
    PROTOCOL_VERSION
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
            version: claimed_version(),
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
    if ORPHANED.load(Ordering::SeqCst) || std::os::unix::process::parent_id() != parent {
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
                let loaded = match experiments::catalog::stage(&key) {
                    None => Err(format!("unknown stage {key:?}")),
                    Some(stage) => {
                        match catch_unwind(AssertUnwindSafe(|| stage.load(&context, seed))) {
                            Ok(Ok(runner)) => Ok(Loaded { key, runner }),
                            Ok(Err(e)) => Err(e.to_string()),
                            Err(panic) => Err(format!(
                                "loading {key} panicked: {}",
                                panic_message(&*panic)
                            )),
                        }
                    }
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
                        let reply = match compute(loaded, first, count) {
                            Ok(outputs) => FromWorker::Results {
                                stage_seq,
                                batch_id,
                                first,
                                outputs,
                            },
                            Err(Stop::Orphaned) => bail!("the coordinator is gone"),
                            Err(Stop::Panicked(message)) => FromWorker::Failed {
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

/// Why a batch stopped early.
enum Stop {
    /// A unit panicked (the message names it).
    Panicked(String),
    /// The coordinator died: stop computing and exit.
    Orphaned,
}

/// Computes units `first..first + count`; a panicking unit becomes an error
/// that names it.
fn compute(loaded: &Loaded, first: u64, count: u64) -> Result<Vec<Vec<u8>>, Stop> {
    (first..first + count)
        .map(|unit| {
            if ORPHANED.load(Ordering::Relaxed) {
                return Err(Stop::Orphaned);
            }
            catch_unwind(AssertUnwindSafe(|| loaded.runner.run(unit))).map_err(|panic| {
                Stop::Panicked(format!(
                    "unit {unit} of {} panicked: {}",
                    loaded.key,
                    panic_message(&*panic)
                ))
            })
        })
        .collect()
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "non-string panic".to_owned())
}
