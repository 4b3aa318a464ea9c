//! The exemplars of a run directory: chapter 8's (`exemplars.toml`) and
//! chapter 9's teacher's (`teacher-exemplars.toml`): loading them with
//! located errors, and `gaitfarm exemplars show`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use experiments::chapters::ch9::teacher::TEACHER_EXEMPLARS_FILE;
use experiments::skills::exemplars::{EXEMPLARS_FILE, ExemplarLibrary};

use crate::manifest_file::{Located, one_line, position};

/// Why a run directory's exemplars could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ExemplarsError {
    #[error(
        "{file}: cannot read: {error} (the exemplars are written by the qualitative experiment)"
    )]
    Read { file: String, error: std::io::Error },
    #[error("{0}")]
    Invalid(Located),
}

/// The exemplars' file of run directory `dir`.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(EXEMPLARS_FILE)
}

/// Loads `DIR/exemplars.toml`.
pub fn load(dir: &Path) -> Result<ExemplarLibrary, ExemplarsError> {
    load_from(&path(dir))
}

/// Loads `DIR/teacher-exemplars.toml`, when the teacher wrote one.
pub fn load_teacher(dir: &Path) -> Result<Option<ExemplarLibrary>, ExemplarsError> {
    let p = dir.join(TEACHER_EXEMPLARS_FILE);
    if !p.exists() {
        return Ok(None);
    }
    load_from(&p).map(Some)
}

fn load_from(p: &Path) -> Result<ExemplarLibrary, ExemplarsError> {
    let file = p.display().to_string();
    let text = std::fs::read_to_string(p).map_err(|error| ExemplarsError::Read {
        file: file.clone(),
        error,
    })?;
    ExemplarLibrary::from_toml(&text).map_err(|e| {
        ExemplarsError::Invalid(Located {
            file,
            at: position(&text, e.span.map_or(0, |s| s.start)),
            field: None,
            message: one_line(&e.message),
        })
    })
}

/// `gaitfarm exemplars show`: one line per exemplar.
pub fn show(lib: &ExemplarLibrary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<44} {:<18} {:>5} {:>7} {:>8}  gaits",
        "exemplar", "obstacle", "steps", "slices", "time_s"
    );
    for x in &lib.exemplars {
        let slices: usize = x.steps.iter().map(|s| s.commands.len()).sum();
        let gaits: Vec<String> = x
            .steps
            .iter()
            .map(|s| {
                if s.modifications.is_empty() {
                    s.gait.clone()
                } else {
                    format!("{} [{}]", s.gait, s.modifications.join(" "))
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "{:<44} {:<18} {:>5} {:>7} {:>8.2}  {}",
            x.name,
            x.obstacle,
            x.steps.len(),
            slices,
            slices as f64 * lib.slice_s,
            gaits.join("; ")
        );
    }
    if lib.exemplars.is_empty() {
        out.push_str("(no exemplars: no crossing got both feet beyond its obstacle)\n");
    }
    out
}
