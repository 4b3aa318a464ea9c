//! Progress on stderr: a bar per stage on a terminal, otherwise a plain
//! `stage X: n/m units` line now and then (for logs and batch jobs).

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Plain lines are written at most this often per stage.
const PLAIN_INTERVAL: Duration = Duration::from_secs(10);

/// Reports a run's progress on stderr.
#[derive(Debug)]
pub struct Progress {
    mode: Mode,
}

#[derive(Debug)]
enum Mode {
    Quiet,
    Bars(MultiProgress),
    Plain,
}

impl Progress {
    /// Bars on a terminal, plain lines otherwise, nothing when `quiet`.
    pub fn new(quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bars(MultiProgress::with_draw_target(ProgressDrawTarget::stderr()))
        } else {
            Mode::Plain
        };
        Progress { mode }
    }

    /// Starts reporting a stage of `units` units.
    pub fn stage(&self, name: &str, units: u64) -> StageProgress {
        let kind = match &self.mode {
            Mode::Quiet => Kind::Quiet,
            Mode::Bars(multi) => {
                let style = ProgressStyle::with_template(
                    "{prefix:>32} [{bar:40}] {pos}/{len} units {elapsed_precise} (eta {eta})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
                let bar = multi.add(
                    ProgressBar::new(units)
                        .with_style(style)
                        .with_prefix(name.to_owned()),
                );
                Kind::Bar(bar)
            }
            Mode::Plain => Kind::Plain(Mutex::new(Plain {
                last: None,
                printed: None,
            })),
        };
        StageProgress {
            name: name.to_owned(),
            units,
            kind,
        }
    }

    /// Ends all reporting (bars stay on screen).
    pub fn finish(&self) {
        if let Mode::Bars(multi) = &self.mode {
            let _ = multi.clear();
        }
    }
}

/// One stage's progress; see [`Progress::stage`].
#[derive(Debug)]
pub struct StageProgress {
    name: String,
    units: u64,
    kind: Kind,
}

#[derive(Debug)]
enum Kind {
    Quiet,
    Bar(ProgressBar),
    Plain(Mutex<Plain>),
}

#[derive(Debug)]
struct Plain {
    /// When the last line was written.
    last: Option<Instant>,
    /// The count in the last line written.
    printed: Option<u64>,
}

impl StageProgress {
    /// Records that `done` units are complete.
    pub fn set(&self, done: u64) {
        match &self.kind {
            Kind::Quiet => {}
            Kind::Bar(bar) => bar.set_position(done),
            Kind::Plain(state) => {
                let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
                if s.last.is_none_or(|t| t.elapsed() >= PLAIN_INTERVAL) {
                    s.last = Some(Instant::now());
                    s.printed = Some(done);
                    self.line(done);
                }
            }
        }
    }

    /// Marks the stage complete.
    pub fn finish(&self) {
        match &self.kind {
            Kind::Quiet => {}
            Kind::Bar(bar) => bar.finish(),
            Kind::Plain(state) => {
                let s = state.lock().unwrap_or_else(|e| e.into_inner());
                if s.printed != Some(self.units) {
                    self.line(self.units);
                }
            }
        }
    }

    fn line(&self, done: u64) {
        // Progress is best effort: a closed stderr must not fail the run.
        let _ = writeln!(
            std::io::stderr().lock(),
            "stage {}: {done}/{} units",
            self.name,
            self.units
        );
    }
}
