//! The gait library of a run directory (`gaits.toml`): loading it with
//! located errors, and `gaitfarm gaits show`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use experiments::skills::gaits::{GaitLibrary, LIBRARY_FILE};

use crate::manifest_file::{Located, one_line, position};

/// Why a run directory's gait library could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum GaitsError {
    #[error(
        "{file}: cannot read: {error} (the library is written by the gait-discovery experiment)"
    )]
    Read { file: String, error: std::io::Error },
    #[error("{0}")]
    Invalid(Located),
}

/// The library file of run directory `dir`.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(LIBRARY_FILE)
}

/// Loads `DIR/gaits.toml`.
pub fn load(dir: &Path) -> Result<GaitLibrary, GaitsError> {
    let p = path(dir);
    let file = p.display().to_string();
    let text = std::fs::read_to_string(&p).map_err(|error| GaitsError::Read {
        file: file.clone(),
        error,
    })?;
    GaitLibrary::from_toml(&text).map_err(|e| {
        GaitsError::Invalid(Located {
            file,
            at: position(&text, e.span.map_or(0, |s| s.start)),
            field: None,
            message: one_line(&e.message),
        })
    })
}

/// `gaitfarm gaits show`: one line per gait.
pub fn show(lib: &GaitLibrary) -> String {
    let dt = lib.slice_s;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<18} {:<9} {:>8} {:>7} {:>6} {:>8} {:>8}  {:<18} selection",
        "gait", "direction", "step_mm", "slices", "time_s", "rec_rep", "lin_rep", "from"
    );
    for g in &lib.gaits {
        let _ = writeln!(
            out,
            "{:<18} {:<9} {:>8.1} {:>7} {:>6.2} {:>8} {:>8}  {:<18} {}",
            g.name,
            g.direction.name(),
            1000.0 * g.step_length_m,
            g.commands.len(),
            g.commands.len() as f64 * dt,
            g.recorded_repeats,
            if g.linearised {
                g.repeats.to_string()
            } else {
                "-".into()
            },
            format!("{} cell {} step {}", g.search, g.cell, g.step),
            g.selection
        );
    }
    if lib.gaits.is_empty() {
        out.push_str("(no gaits: gait discovery found no usable step)\n");
    }
    out
}
