//! Runs: each coordinator run has its own id, and every iceoryx2 file of the
//! run carries the prefix `gf_<run-id>_`, so runs never see each other's
//! services and a run's leftovers are recognisable by name.

use std::collections::BTreeSet;
use std::time::{SystemTime, UNIX_EPOCH};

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
        let nanos = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        RunId(format!("{:x}{:x}", std::process::id(), nanos & 0xffff_ffff_ffff))
    }

    pub fn parse(s: &str) -> Result<RunId, InvalidRunId> {
        let ok = (1..=32).contains(&s.len()) && s.bytes().all(|b| b.is_ascii_alphanumeric());
        if ok { Ok(RunId(s.to_owned())) } else { Err(InvalidRunId(s.to_owned())) }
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
    config.global.prefix = FileName::new(prefix.as_bytes()).expect("run prefix is a valid file name");
    config
}

/// Quiets iceoryx2's own logging to warnings (unless `IOX2_LOG_LEVEL` says
/// otherwise); call once at start of each binary.
pub fn init_logging() {
    set_log_level_from_env_or(LogLevel::Warn);
}

/// What [`cleanup_dead_runs`] found.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Cleanup {
    /// Dead nodes whose resources were removed.
    pub removed: usize,
    /// Dead nodes that could not be removed (permissions, being cleaned).
    pub failed: usize,
}

/// Removes the resources of dead nodes that earlier gaitfarm runs left when
/// they crashed. Nodes of live runs are untouched: a node counts as dead only
/// when no process holds its lock.
pub fn cleanup_dead_runs() -> Cleanup {
    let mut cleanup = Cleanup::default();
    for prefix in run_prefixes() {
        let config = config_with_prefix(&prefix);
        let mut dead = Vec::new();
        let listed = Node::<ipc::Service>::list(&config, |state| {
            if let NodeState::Dead(view) = state {
                dead.push(view);
            }
            CallbackProgression::Continue
        });
        if listed.is_err() {
            continue;
        }
        for view in dead {
            match view.try_remove_stale_resources() {
                Ok(()) => cleanup.removed += 1,
                Err(_) => cleanup.failed += 1,
            }
        }
    }
    cleanup
}

/// The distinct `gf_<id>_` prefixes of node files under iceoryx2's node
/// directory.
fn run_prefixes() -> BTreeSet<String> {
    let dir = Config::default().global.node_dir();
    let dir = String::from_utf8_lossy(dir.as_bytes()).into_owned();
    let Ok(entries) = std::fs::read_dir(&dir) else { return BTreeSet::new() };
    entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|name| {
            let rest = name.strip_prefix(FILE_PREFIX)?;
            let id = &rest[..rest.find('_')?];
            RunId::parse(id).ok().map(|id| id.file_prefix())
        })
        .collect()
}
