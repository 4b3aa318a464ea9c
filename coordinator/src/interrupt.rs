//! Ctrl-C (SIGINT) and SIGTERM during a run.
//!
//! The first signal asks the run to stop: executors stop dispatching units
//! (they poll [`requested`]), the run loop syncs the journal, shuts the
//! workers down, prints how to resume and exits with [`EXIT_CODE`]. An
//! executor that notices says so with [`acknowledge`]; if none does within
//! [`GRACE`] (one that cannot stop mid-stage), or on a second signal, the
//! process prints the same line and exits at once: the journal is
//! append-only and checksummed, so whatever it holds stays usable, and the
//! workers exit when their coordinator does (parent-death signal).

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use signal_hook::consts::{SIGINT, SIGTERM};

/// The exit code of an interrupted run (128 + SIGINT, as shells report it).
pub const EXIT_CODE: u8 = 130;
/// How long an executor has to notice a stop request.
pub const GRACE: Duration = Duration::from_secs(3);

static REQUESTED: AtomicBool = AtomicBool::new(false);
static ACKNOWLEDGED: AtomicBool = AtomicBool::new(false);
/// The line printed on a forced exit; `None` until [`install`]ed.
static HINT: Mutex<Option<String>> = Mutex::new(None);

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Tells the signal thread that the stop request is being handled.
pub fn acknowledge() {
    ACKNOWLEDGED.store(true, Ordering::SeqCst);
}

/// An operation stopped because of a stop request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// Returns [`Interrupted`] (and acknowledges it) once a stop was requested.
pub fn check() -> Result<(), Interrupted> {
    if requested() {
        acknowledge();
        return Err(Interrupted);
    }
    Ok(())
}

/// Handles SIGINT and SIGTERM from now on; `resume_hint` is the line
/// printed when the process has to exit without the run loop's help. A
/// second call (the next run of a sweep) only replaces the line.
pub fn install(resume_hint: String) -> std::io::Result<()> {
    {
        let mut hint = HINT
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let first = hint.is_none();
        *hint = Some(resume_hint);
        if !first {
            return Ok(());
        }
    }
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            let exit = || -> ! {
                let hint = HINT
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                eprintln!("{}", hint.as_deref().unwrap_or("interrupted"));
                std::process::exit(i32::from(EXIT_CODE))
            };
            if signals.forever().next().is_none() {
                return;
            }
            REQUESTED.store(true, Ordering::SeqCst);
            let start = Instant::now();
            while start.elapsed() < GRACE {
                if signals.pending().next().is_some() {
                    exit();
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if !ACKNOWLEDGED.load(Ordering::SeqCst) {
                exit();
            }
            // Acknowledged: the run loop exits by itself; a second signal still
            // ends the process at once.
            if signals.forever().next().is_some() {
                exit();
            }
        })?;
    Ok(())
}
