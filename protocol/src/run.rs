//! Runs: each coordinator run has its own id, and every iceoryx2 file of the
//! run carries the prefix `gf_<run-id>_`, so runs never see each other's
//! services and a run's leftovers are recognisable by name.

use std::collections::BTreeSet;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use iceoryx2::prelude::*;

/// Every iceoryx2 file of a gaitfarm run starts with this.
pub const FILE_PREFIX: &str = "gf_";

/// The id of one coordinator run: letters and digits only.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunId(String);

/// A run id from the command line that is not one.
#[derive(Debug, thiserror::Error)]
#[error("invalid run id {0:?}: expected 1 to 32 ASCII letters or digits")]
pub struct InvalidRunId(pub String);

impl RunId {
    /// A fresh id from this process's id and the clock.
    pub fn generate() -> RunId {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        RunId(format!(
            "{:x}{:x}",
            std::process::id(),
            nanos & 0xffff_ffff_ffff
        ))
    }

    pub fn parse(s: &str) -> Result<RunId, InvalidRunId> {
        let ok = (1..=32).contains(&s.len()) && s.bytes().all(|b| b.is_ascii_alphanumeric());
        if ok {
            Ok(RunId(s.to_owned()))
        } else {
            Err(InvalidRunId(s.to_owned()))
        }
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The prefix of every file of this run (`gf_<id>_`).
    pub fn file_prefix(&self) -> String {
        format!("{FILE_PREFIX}{}_", self.0)
    }

    /// The iceoryx2 configuration of this run: defaults plus the run prefix.
    pub fn config(&self) -> Config {
        config_with_prefix(&self.file_prefix())
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn config_with_prefix(prefix: &str) -> Config {
    let mut config = Config::default();
    // Run ids are checked to be alphanumeric, so the prefix is a file name.
    config.global.prefix =
        FileName::new(prefix.as_bytes()).expect("run prefix is a valid file name");
    config
}

/// Quiets iceoryx2's own logging to warnings (unless `IOX2_LOG_LEVEL` says
/// otherwise); call once at start of each binary.
pub fn init_logging() {
    set_log_level_from_env_or(LogLevel::Warn);
}

/// Where POSIX shared memory appears as files (Linux).
const SHM_DIR: &str = "/dev/shm";

/// A run without live nodes whose files are younger than this may be one
/// that is just starting: its files are left alone.
const STARTUP_GRACE: Duration = Duration::from_secs(60);

/// What [`cleanup_dead_runs`] found.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Cleanup {
    /// Dead nodes whose resources were removed.
    pub removed_nodes: usize,
    /// Dead nodes that could not be removed (permissions, being cleaned).
    pub failed_nodes: usize,
    /// Runs without live nodes whose remaining files were deleted.
    pub removed_runs: usize,
}

/// Removes what earlier gaitfarm runs left when they crashed: first the
/// resources of their dead nodes (iceoryx2's own cleanup), then, for runs
/// with no live node left, the files iceoryx2 never removes (the per-domain
/// node counter). Live runs are untouched: a node counts as dead only when
/// no process holds its lock, and a run's files go only when it has no live
/// node and its files are older than a minute.
pub fn cleanup_dead_runs() -> Cleanup {
    let mut cleanup = Cleanup::default();
    let node_dir = path_string(&Config::default().global.node_dir());
    let mut prefixes = run_prefixes(&node_dir);
    prefixes.extend(run_prefixes(SHM_DIR));
    for prefix in prefixes {
        let config = config_with_prefix(&prefix);
        let mut dead = Vec::new();
        let mut others = 0;
        let listed = Node::<ipc::Service>::list(&config, |state| {
            match state {
                NodeState::Dead(view) => dead.push(view),
                _ => others += 1,
            }
            CallbackProgression::Continue
        });
        if listed.is_err() {
            continue;
        }
        for view in dead {
            match view.try_remove_stale_resources() {
                Ok(()) => cleanup.removed_nodes += 1,
                Err(_) => cleanup.failed_nodes += 1,
            }
        }
        if others == 0 && files_older_than(&prefix, STARTUP_GRACE) {
            remove_files_with_prefix(&prefix);
            cleanup.removed_runs += 1;
        }
    }
    cleanup
}

/// Deletes the files of a finished run that iceoryx2 leaves behind. Call
/// only when no process of the run is alive (all workers reaped, the
/// coordinator's node dropped).
pub fn remove_run_files(run: &RunId) {
    remove_files_with_prefix(&run.file_prefix());
}

fn path_string(path: &Path) -> String {
    String::from_utf8_lossy(path.as_bytes()).into_owned()
}

/// The directories where iceoryx2 puts files named with the prefix.
fn run_dirs() -> [String; 3] {
    let global = Config::default().global;
    [
        SHM_DIR.to_owned(),
        path_string(&global.node_dir()),
        path_string(&global.service_dir()),
    ]
}

fn files_with_prefix(prefix: &str) -> Vec<std::path::PathBuf> {
    run_dirs()
        .iter()
        .filter_map(|dir| std::fs::read_dir(dir).ok())
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect()
}

fn files_older_than(prefix: &str, age: Duration) -> bool {
    files_with_prefix(prefix).iter().all(|path| {
        std::fs::metadata(path)
            .and_then(|m| m.modified())
            .is_ok_and(|t| t.elapsed().is_ok_and(|e| e > age))
    })
}

fn remove_files_with_prefix(prefix: &str) {
    for path in files_with_prefix(prefix) {
        let _ = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
}

/// The distinct `gf_<id>_` prefixes of the entries of `dir`.
fn run_prefixes(dir: &str) -> BTreeSet<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeSet::new();
    };
    entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|name| {
            let rest = name.strip_prefix(FILE_PREFIX)?;
            let id = &rest[..rest.find('_')?];
            RunId::parse(id).ok().map(|id| id.file_prefix())
        })
        .collect()
}
