//! Writing a run directory without ever losing one.
//!
//! A run's files are written in full into a fresh staging directory beside
//! `DIR` (`DIR.partial-<pid>`, or `DIR/.partial-<pid>` where the parent is
//! not writable) and only then moved into `DIR`, the [`COMPLETE_MARKER`]
//! last. The marker lists the run's files: when a forced run replaces an
//! older one, it removes the old run's files that the new run did not
//! write, and nothing else. If a run fails before the move, `DIR` is
//! untouched; if the move itself is interrupted, `DIR` holds no marker and
//! reads as incomplete.

use std::collections::BTreeSet;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

use super::RenderedFile;

/// The file that marks a complete run, written last.
pub const COMPLETE_MARKER: &str = "run-complete";

const MARKER_HEADER: &str = "# gaitfarm: this run directory is complete. Its files:";

/// Why a run may not write into an output directory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutDirError {
    #[error("{}: holds a complete run; pass --force to replace it", dir.display())]
    HoldsCompleteRun { dir: PathBuf },
    #[error("{}: exists and is not a directory", path.display())]
    NotADirectory { path: PathBuf },
    #[error("{}: cannot write there: {error}", path.display())]
    NotWritable { path: PathBuf, error: io::Error },
}

/// Whether `dir` holds a complete run (its marker, or a `summary.csv`
/// written by a run before markers existed).
pub fn holds_complete_run(dir: &Path) -> bool {
    dir.join(COMPLETE_MARKER).is_file() || dir.join("summary.csv").is_file()
}

/// Checks, before a run, that its results can be written to `dir`: `dir`
/// is a writable directory (or can be created) and, unless `force`, does
/// not already hold a complete run.
pub fn check_out_dir(dir: &Path, force: bool) -> Result<(), OutDirError> {
    match fs::metadata(dir) {
        Ok(md) if !md.is_dir() => Err(OutDirError::NotADirectory {
            path: dir.to_owned(),
        }),
        Ok(_) if !force && holds_complete_run(dir) => Err(OutDirError::HoldsCompleteRun {
            dir: dir.to_owned(),
        }),
        Ok(_) => probe(dir),
        Err(error) => {
            // It will be created: its nearest existing ancestor must be a
            // writable directory.
            let mut ancestor = parent(dir);
            while !ancestor.exists() {
                ancestor = parent(&ancestor);
            }
            if !ancestor.is_dir() {
                Err(OutDirError::NotADirectory { path: ancestor })
            } else if error.kind() == io::ErrorKind::NotFound {
                probe(&ancestor)
            } else {
                Err(OutDirError::NotWritable {
                    path: dir.to_owned(),
                    error,
                })
            }
        }
    }
}

/// `path`'s parent, `.` for a bare name (and `/` stays `/`).
fn parent(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if p.as_os_str().is_empty() => PathBuf::from("."),
        Some(p) => p.to_owned(),
        None => path.to_owned(),
    }
}

fn probe(dir: &Path) -> Result<(), OutDirError> {
    let file = dir.join(format!(".gaitfarm-probe-{}", std::process::id()));
    let result = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&file);
    match result {
        Ok(f) => {
            drop(f);
            fs::remove_file(&file).map_err(|error| OutDirError::NotWritable {
                path: dir.to_owned(),
                error,
            })
        }
        Err(error) => Err(OutDirError::NotWritable {
            path: dir.to_owned(),
            error,
        }),
    }
}

/// Writes `files` into staging, then moves them into `dir`.
pub(crate) fn commit(dir: &Path, files: &[RenderedFile]) -> anyhow::Result<()> {
    let staging = staging_dir(dir)?;
    if let Err(e) = write_all(&staging.path, files) {
        let _ = fs::remove_dir_all(&staging.path);
        return Err(e.context(format!("writing the run into {}", staging.path.display())));
    }
    if !staging.inside && !dir.exists() && fs::rename(&staging.path, dir).is_ok() {
        return Ok(());
    }
    move_into(&staging.path, dir, files).with_context(|| {
        format!(
            "moving the run's files from {} into {}",
            staging.path.display(),
            dir.display()
        )
    })?;
    fs::remove_dir_all(&staging.path)
        .with_context(|| format!("removing the staging directory {}", staging.path.display()))
}

struct Staging {
    path: PathBuf,
    /// Inside `dir` rather than beside it.
    inside: bool,
}

/// Claims a fresh staging directory beside `dir`, or inside it where its
/// parent is not writable.
fn staging_dir(dir: &Path) -> anyhow::Result<Staging> {
    let name = dir
        .file_name()
        .map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    let pid = std::process::id();
    let beside = parent(dir);
    fs::create_dir_all(&beside).with_context(|| format!("creating {}", beside.display()))?;
    let mut first_error = None;
    for (base, inside) in [(beside, false), (dir.to_owned(), true)] {
        if inside && !dir.is_dir() {
            break;
        }
        for attempt in 0..100 {
            let stem = if inside { String::new() } else { name.clone() };
            let path = base.join(format!("{stem}.partial-{pid}-{attempt}"));
            match fs::create_dir(&path) {
                Ok(()) => return Ok(Staging { path, inside }),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    first_error.get_or_insert(
                        anyhow::Error::new(e).context(format!("creating {}", path.display())),
                    );
                    break;
                }
            }
        }
    }
    Err(first_error
        .unwrap_or_else(|| anyhow::anyhow!("no free staging directory beside {}", dir.display())))
}

fn write_all(staging: &Path, files: &[RenderedFile]) -> anyhow::Result<()> {
    for f in files {
        write_file(&staging.join(&f.path), &f.bytes)?;
    }
    write_file(&staging.join(COMPLETE_MARKER), marker(files).as_bytes())
}

fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if let Some(p) = path.parent() {
        fs::create_dir_all(p).with_context(|| format!("creating {}", p.display()))?;
    }
    let mut file =
        fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .with_context(|| format!("writing {}", path.display()))
}

fn marker(files: &[RenderedFile]) -> String {
    let mut text = format!("{MARKER_HEADER}\n");
    for f in files {
        text.push_str(&f.path);
        text.push('\n');
    }
    text
}

/// The files an earlier run's marker lists (only plain relative paths).
fn listed_files(dir: &Path) -> BTreeSet<String> {
    let Ok(text) = fs::read_to_string(dir.join(COMPLETE_MARKER)) else {
        return BTreeSet::new();
    };
    text.lines()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter(|l| {
            !l.starts_with('/')
                && l.split('/')
                    .all(|part| !part.is_empty() && part != "." && part != "..")
        })
        .map(str::to_owned)
        .collect()
}

fn move_into(staging: &Path, dir: &Path, files: &[RenderedFile]) -> anyhow::Result<()> {
    let old = listed_files(dir);
    match fs::remove_file(dir.join(COMPLETE_MARKER)) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => {
            return Err(anyhow::Error::new(e).context("removing the old run's marker"));
        }
        _ => {}
    }
    let new: BTreeSet<&str> = files.iter().map(|f| f.path.as_str()).collect();
    for f in files {
        let to = dir.join(&f.path);
        if let Some(p) = to.parent() {
            fs::create_dir_all(p).with_context(|| format!("creating {}", p.display()))?;
        }
        fs::rename(staging.join(&f.path), &to).with_context(|| format!("moving {}", f.path))?;
    }
    for stale in old.iter().filter(|p| !new.contains(p.as_str())) {
        let path = dir.join(stale);
        match fs::remove_file(&path) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => {
                return Err(
                    anyhow::Error::new(e).context(format!("removing the old run's {stale}"))
                );
            }
            _ => {}
        }
        if let Some(p) = path.parent().filter(|p| *p != dir) {
            let _ = fs::remove_dir(p); // only if now empty
        }
    }
    fs::rename(staging.join(COMPLETE_MARKER), dir.join(COMPLETE_MARKER))
        .context("moving the marker")
}
