//! A run's working state inside its directory, kept until the run is
//! complete and after (it is what `gather` and `--resume` read):
//!
//! ```text
//! DIR/.gaitfarm/
//!   run.toml       the manifest's name, origin and digest; the selection
//!   manifest.toml  the resolved manifest (what `--resume DIR` runs)
//!   journal/       every unit output so far (see `journal`)
//!   gathered/      a marker per stage whose units were checked complete
//!                  (per round for a stage that runs in rounds, and one for
//!                  the stage once its last round is gathered, which also
//!                  says how many rounds it took; see `rounds`)
//! ```
//!
//! A directory holds the state of one manifest: a run of another one is
//! refused until `--force` discards the state.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use experiments::StageKey;
use serde::{Deserialize, Serialize};

use crate::journal;
use crate::manifest_file::{self, LoadedManifest, ManifestError, resolved_toml};
use crate::rounds::{Round, stage_stem};

/// The state directory's name inside a run directory.
pub const STATE_DIR: &str = ".gaitfarm";

#[derive(Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
struct RunInfo {
    /// The manifest's name and origin, as the first run was given them
    /// (the report names them).
    name: String,
    origin: String,
    /// [`journal::digest`] of `manifest.toml`.
    manifest: String,
    /// `--only` of the latest run (what `--resume` selects).
    only: Vec<String>,
    /// The command line's overrides (what `--resume` records again).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    overrides: Vec<String>,
}

/// Why a run directory's state does not fit the run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StateError {
    #[error(
        "{}: holds a partial run of another manifest, {theirs}, not {ours}; resume it with \
         `gaitfarm run --resume {}` or pass --force to discard it",
        dir.display(), dir.display()
    )]
    OtherManifest {
        dir: PathBuf,
        theirs: String,
        ours: String,
    },
    #[error("{}: holds no gaitfarm run to resume or gather (no {STATE_DIR}/run.toml)", dir.display())]
    NothingToResume { dir: PathBuf },
    #[error(
        "{}: stage {stage} has not been gathered; run its shards, then `gaitfarm gather --out {} --stage {stage}{round}`{rounds}",
        dir.display(), dir.display()
    )]
    NotGathered {
        dir: PathBuf,
        stage: String,
        /// ` --round R` for a stage that runs in rounds.
        round: String,
        /// What it says about the rounds of one that does.
        rounds: String,
    },
    #[error(
        "{}: stage {stage} runs in rounds and {why}; round {round} cannot run or be gathered now",
        dir.display()
    )]
    RoundNotNext {
        dir: PathBuf,
        stage: String,
        round: u32,
        why: String,
    },
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: io::Error },
    #[error("{}: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
    #[error(transparent)]
    Manifest(#[from] ManifestError),
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> StateError + '_ {
    move |error| StateError::Io {
        path: path.to_owned(),
        error,
    }
}

/// Whether the state of `dir` was found or made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Opened {
    Fresh,
    /// A partial run of the same manifest was found.
    Resumed,
}

/// The state of a run directory that belongs to one manifest.
#[derive(Debug, Clone)]
pub struct RunState {
    dir: PathBuf,
    state: PathBuf,
    /// [`journal::digest`] of the resolved manifest.
    pub digest: String,
}

/// `` `name` (origin, digest) ``
fn describe(name: &str, origin: &str, digest: &str) -> String {
    format!("`{name}` ({origin}, {digest})")
}

impl RunState {
    /// The state path of `dir` (whether or not it exists).
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(STATE_DIR)
    }

    /// Checks `dir`'s state against `manifest` without writing anything:
    /// refuses a partial run of another manifest (unless `force`).
    pub fn check(dir: &Path, manifest: &LoadedManifest, force: bool) -> Result<Opened, StateError> {
        if force {
            return Ok(Opened::Fresh);
        }
        let state = Self::path(dir);
        let Some(info) = read_info(&state)? else {
            return Ok(Opened::Fresh);
        };
        let text = resolved_toml(&manifest.manifest);
        let stored_path = state.join("manifest.toml");
        let stored = fs::read_to_string(&stored_path).map_err(io_error(&stored_path))?;
        if stored != text {
            return Err(StateError::OtherManifest {
                dir: dir.to_owned(),
                theirs: describe(&info.name, &info.origin, &info.manifest),
                ours: describe(
                    &manifest.name,
                    &manifest.origin,
                    &journal::digest(text.as_bytes()),
                ),
            });
        }
        Ok(Opened::Resumed)
    }

    /// [`RunState::check`]s, then makes the state (discarding an old one
    /// when `force`). `only` becomes the stored selection unless one is
    /// stored already and `replace_only` is false (a shard task must not
    /// change the stages its gathers see).
    pub fn open(
        dir: &Path,
        manifest: &LoadedManifest,
        only: &[String],
        replace_only: bool,
        force: bool,
    ) -> Result<(RunState, Opened), StateError> {
        let opened = Self::check(dir, manifest, force)?;
        let state = Self::path(dir);
        if force {
            match fs::remove_dir_all(&state) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(io_error(&state)(e)),
                _ => {}
            }
        }
        for sub in ["journal", "gathered"] {
            let p = state.join(sub);
            fs::create_dir_all(&p).map_err(io_error(&p))?;
        }
        let text = resolved_toml(&manifest.manifest);
        let digest = journal::digest(text.as_bytes());
        let info = RunInfo {
            name: manifest.name.clone(),
            origin: manifest.origin.clone(),
            manifest: digest.clone(),
            only: only.to_vec(),
            overrides: manifest.overrides.clone(),
        };
        if opened == Opened::Fresh {
            write_atomic(&state.join("manifest.toml"), text.as_bytes())?;
        }
        let old = read_info(&state)?.filter(|_| opened == Opened::Resumed);
        let info = match &old {
            // The report names the manifest as the first run was given it.
            Some(old) => RunInfo {
                name: old.name.clone(),
                origin: old.origin.clone(),
                only: if replace_only {
                    info.only
                } else {
                    old.only.clone()
                },
                ..info
            },
            None => info,
        };
        // Unchanged (as for every shard task of a chain): not rewritten.
        if old.as_ref() != Some(&info) {
            let toml = toml::to_string(&info).map_err(|e| StateError::Corrupt {
                path: state.join("run.toml"),
                message: e.to_string(),
            })?;
            write_atomic(&state.join("run.toml"), toml.as_bytes())?;
        }
        Ok((
            RunState {
                dir: dir.to_owned(),
                state,
                digest,
            },
            opened,
        ))
    }

    /// The state of `dir` for `manifest`, read-only: for checking markers
    /// before anything is written, and for `gather`.
    pub fn existing(dir: &Path, manifest: &LoadedManifest) -> RunState {
        let digest = journal::digest(resolved_toml(&manifest.manifest).as_bytes());
        RunState {
            dir: dir.to_owned(),
            state: Self::path(dir),
            digest,
        }
    }

    /// The manifest (with its original name and origin) and selection of
    /// the run whose state `dir` holds: what `--resume DIR` runs.
    pub fn stored(dir: &Path) -> Result<(LoadedManifest, Vec<String>), StateError> {
        let state = Self::path(dir);
        let info = read_info(&state)?.ok_or_else(|| StateError::NothingToResume {
            dir: dir.to_owned(),
        })?;
        let path = state.join("manifest.toml");
        let text = fs::read_to_string(&path).map_err(io_error(&path))?;
        let manifest = manifest_file::parse(&path.display().to_string(), &text)?;
        let loaded = LoadedManifest {
            name: info.name,
            origin: info.origin,
            text,
            manifest,
            overrides: info.overrides,
        };
        Ok((loaded, info.only))
    }

    /// The run directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the journal files are.
    pub fn journal_dir(&self) -> PathBuf {
        self.state.join("journal")
    }

    fn marker(&self, stem: &str) -> PathBuf {
        self.state.join("gathered").join(stem)
    }

    /// The first line of a marker, if it is this manifest's.
    fn marker_lines(&self, stem: &str) -> Option<Vec<String>> {
        let text = fs::read_to_string(self.marker(stem)).ok()?;
        let lines: Vec<String> = text.lines().map(|l| l.trim().to_owned()).collect();
        (lines.first().map(String::as_str) == Some(self.digest.as_str())).then_some(lines)
    }

    /// Whether `stage` was gathered for this manifest (all of its rounds,
    /// for a stage that runs in rounds).
    pub fn is_gathered(&self, stage: &StageKey) -> bool {
        self.marker_lines(&stage_stem(stage)).is_some()
    }

    /// Refuses unless `stage` (all its rounds, if it `repeats`) was gathered.
    pub fn require_gathered(&self, stage: &StageKey, repeats: bool) -> Result<(), StateError> {
        if self.is_gathered(stage) {
            return Ok(());
        }
        let (round, rounds) = if repeats {
            let next = self.rounds_gathered(stage) + 1;
            (
                format!(" --round {next}"),
                format!(
                    " (it runs in rounds: {} gathered so far, the next is round {next})",
                    next - 1
                ),
            )
        } else {
            (String::new(), String::new())
        };
        Err(StateError::NotGathered {
            dir: self.dir.clone(),
            stage: stage.to_string(),
            round,
            rounds,
        })
    }

    /// Records that `stage`'s units were checked complete and gathered;
    /// for a stage that runs in rounds (`rounds` is `Some`), that its last
    /// round was, and how many it took.
    pub fn mark_gathered(&self, stage: &StageKey, rounds: Option<u32>) -> Result<(), StateError> {
        if self.is_gathered(stage) {
            return Ok(());
        }
        let mut text = format!("{}\n", self.digest);
        if let Some(r) = rounds {
            text += &format!("rounds {r}\n");
        }
        write_atomic(&self.marker(&stage_stem(stage)), text.as_bytes())
    }

    /// Whether one round of a stage that runs in rounds was gathered.
    pub fn is_round_gathered(&self, round: &Round) -> bool {
        self.marker_lines(&round.stem()).is_some()
    }

    /// Records that one round was checked complete and gathered.
    pub fn mark_round_gathered(&self, round: &Round) -> Result<(), StateError> {
        if self.is_round_gathered(round) {
            return Ok(());
        }
        write_atomic(
            &self.marker(&round.stem()),
            format!("{}\n", self.digest).as_bytes(),
        )
    }

    /// How many rounds a stage that runs in rounds took, once its last
    /// round is gathered.
    pub fn rounds_taken(&self, stage: &StageKey) -> Option<u32> {
        self.marker_lines(&stage_stem(stage))?
            .iter()
            .find_map(|l| l.strip_prefix("rounds ")?.parse().ok())
    }

    /// How many rounds of `stage`, from the first on, were gathered.
    pub fn rounds_gathered(&self, stage: &StageKey) -> u32 {
        (1..)
            .take_while(|&r| self.is_round_gathered(&Round::nth(*stage, r)))
            .count() as u32
    }

    /// Refuses unless round `round` of the repeating `stage` is one that
    /// may run (or be gathered) now: its earlier rounds were gathered and
    /// asked for another, and the stage did not end before it.
    pub fn require_round(&self, stage: &StageKey, round: u32) -> Result<(), StateError> {
        let why = if round == 0 {
            Some("rounds start at 1".to_owned())
        } else if let Some(taken) = self.rounds_taken(stage).filter(|&t| round > t) {
            Some(format!("its last round was round {taken}"))
        } else {
            let gathered = self.rounds_gathered(stage);
            (round > gathered + 1 && !self.is_gathered(stage)).then(|| match gathered {
                0 => "round 1 comes next (no round has been gathered)".to_owned(),
                g => format!("round {} comes next (rounds 1-{g} are gathered)", g + 1),
            })
        };
        match why {
            None => Ok(()),
            Some(why) => Err(StateError::RoundNotNext {
                dir: self.dir.clone(),
                stage: stage.to_string(),
                round,
                why,
            }),
        }
    }
}

fn read_info(state: &Path) -> Result<Option<RunInfo>, StateError> {
    let path = state.join("run.toml");
    let text = match fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_error(&path)(e)),
    };
    toml::from_str(&text)
        .map(Some)
        .map_err(|e| StateError::Corrupt {
            path,
            message: e.message().to_owned(),
        })
}

/// Writes `bytes` to a fresh file beside `path`, syncs it and renames it
/// over `path`: readers see the old or the new file, never a torn one.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StateError> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let write = || -> io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        io::Write::write_all(&mut f, bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = fs::remove_file(&tmp);
        io_error(path)(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::tests::TempDir;

    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "converge",
    };

    fn refusal(state: &RunState, round: u32) -> String {
        state.require_round(&KEY, round).unwrap_err().to_string()
    }

    #[test]
    fn a_round_may_run_only_when_the_rounds_before_it_asked_for_it() {
        let tmp = TempDir::new();
        let manifest = manifest_file::load(None).unwrap();
        let (state, _) = RunState::open(tmp.path(), &manifest, &[], true, false).unwrap();
        state.require_round(&KEY, 1).unwrap();
        assert!(refusal(&state, 0).contains("rounds start at 1"));
        assert!(refusal(&state, 2).contains("round 1 comes next"));
        let e = state.require_gathered(&KEY, true).unwrap_err().to_string();
        assert!(e.contains("--round 1`"), "{e}");
        for r in 1..=2 {
            state.mark_round_gathered(&Round::nth(KEY, r)).unwrap();
        }
        assert_eq!(state.rounds_gathered(&KEY), 2);
        for r in 1..=3 {
            state.require_round(&KEY, r).unwrap();
        }
        assert!(refusal(&state, 4).contains("round 3 comes next (rounds 1-2 are gathered)"));
        assert_eq!(state.rounds_taken(&KEY), None);
        state.mark_round_gathered(&Round::nth(KEY, 3)).unwrap();
        state.mark_gathered(&KEY, Some(3)).unwrap();
        assert_eq!(state.rounds_taken(&KEY), Some(3));
        state.require_gathered(&KEY, true).unwrap();
        state.require_round(&KEY, 3).unwrap();
        assert!(refusal(&state, 4).contains("its last round was round 3"));
        // Another manifest's markers count for nothing.
        let mut other = manifest;
        other.manifest.seed += 1;
        let theirs = RunState::existing(tmp.path(), &other);
        assert!(!theirs.is_gathered(&KEY));
        assert_eq!(theirs.rounds_gathered(&KEY), 0);
    }
}
