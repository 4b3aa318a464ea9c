//! Chapter 9's learned obstacle spaces of a run directory
//! (`obstacle-spaces.toml`): loading them with located errors, and
//! `gaitfarm obstacles show`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use experiments::skills::obstacle_space::{OBSTACLE_SPACES_FILE, ObstacleSpaces};

use crate::manifest_file::{Located, one_line, position};

/// Why a run directory's obstacle spaces could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ObstaclesError {
    #[error(
        "{file}: cannot read: {error} (the obstacle spaces are written by the virtual-evaluation experiment)"
    )]
    Read { file: String, error: std::io::Error },
    #[error("{0}")]
    Invalid(Located),
}

/// The obstacle spaces' file of run directory `dir`.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(OBSTACLE_SPACES_FILE)
}

/// Loads `DIR/obstacle-spaces.toml`.
pub fn load(dir: &Path) -> Result<ObstacleSpaces, ObstaclesError> {
    let p = path(dir);
    let file = p.display().to_string();
    let text = std::fs::read_to_string(&p).map_err(|error| ObstaclesError::Read {
        file: file.clone(),
        error,
    })?;
    ObstacleSpaces::from_toml(&text).map_err(|e| {
        ObstaclesError::Invalid(Located {
            file,
            at: position(&text, e.span.map_or(0, |s| s.start)),
            field: None,
            message: one_line(&e.message),
        })
    })
}

/// `gaitfarm obstacles show`: one line per bound of each box.
pub fn show(spaces: &ObstacleSpaces) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} box(es) after {} round(s) of the boundary adjuster ({}), θ = {} rad",
        spaces.boxes.len(),
        spaces.rounds,
        if spaces.converged {
            "converged"
        } else {
            "stopped at max-rounds"
        },
        spaces.threshold_rad
    );
    let _ = writeln!(
        out,
        "{:<9} {:<16} {:>12} {:>12}",
        "vef", "dimension", "min", "max"
    );
    for b in &spaces.boxes {
        if b.bounds.is_empty() {
            let _ = writeln!(out, "{:<9} (no bound: everywhere)", b.vef);
        }
        for x in &b.bounds {
            let _ = writeln!(
                out,
                "{:<9} {:<16} {:>12.5} {:>12.5}",
                b.vef, x.dimension, x.min, x.max
            );
        }
    }
    if spaces.boxes.is_empty() {
        out.push_str("(no boxes: the biped walks by the normal search everywhere)\n");
    }
    out
}
