//! A sweep's errors and the names they mention, apart from the sweep
//! itself so that `plan`'s `BadInput` can hold them without `plan` and
//! `sweep` depending on each other.

use std::path::PathBuf;

/// The file that makes a directory a sweep's.
pub const SWEEP_TOML: &str = "sweep.toml";
/// The most points one sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// A sweep's arguments that cannot be run (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("`{text}`: {message}")]
    Axis { text: String, message: String },
    #[error("--seeds {text}: expected A..B (inclusive) or A,B,C of whole numbers")]
    Seeds { text: String },
    #[error("--seeds and the axis `seed=` both sweep the seed; give one")]
    SeedTwice,
    #[error("`{key}` is given twice")]
    KeyTwice { key: String },
    #[error("{points} points: at most {MAX_POINTS}")]
    TooMany { points: usize },
    #[error(
        "{}: holds another sweep ({}); use another --out, or --force to replace it",
        dir.display(), file.display()
    )]
    OtherSweep { dir: PathBuf, file: PathBuf },
    #[error("{}: not empty and not a sweep directory (no {SWEEP_TOML}); use another --out", dir.display())]
    NotASweep { dir: PathBuf },
    #[error("{}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    #[error("--plot {metric}: no metric of that name in the sweep's summaries")]
    UnknownMetric { metric: String },
}
