//! Executors compute a stage's units: in-process on rayon, or on a farm of
//! worker processes over iceoryx2. Both return the same bytes.

use std::path::PathBuf;

use experiments::stage::{Prepared, Stage};

pub mod farm;
pub mod inprocess;

/// One worker's share of a run, for `workers.csv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorkerRecord {
    /// 0-based slot.
    pub index: usize,
    /// Process id (the coordinator's own for in-process work).
    pub pid: u32,
    pub units_done: u64,
    pub batches_done: u64,
    /// Times this slot's process was replaced after dying.
    pub restarts: u32,
}

/// Computes units of stages.
pub trait Executor {
    /// Computes only the listed units of `stage` (indices below
    /// `prepared.units`), calling `on_output(unit, output)` for each as it
    /// arrives, in no particular order. The run loop journals each output
    /// in `on_output`.
    ///
    /// Once [`crate::interrupt::requested`] (Ctrl-C), an executor should
    /// stop dispatching, call [`crate::interrupt::acknowledge`] and return
    /// [`crate::interrupt::Interrupted`]; one that does not is ended after
    /// [`crate::interrupt::GRACE`] (the journal stays usable either way).
    fn run_units(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        units: &[u64],
        on_output: &mut dyn FnMut(u64, Vec<u8>),
    ) -> anyhow::Result<()>;

    /// Computes units `0..prepared.units` of `stage` and returns their
    /// outputs in unit order. `progress` is called with the number of units
    /// completed so far, whenever some complete.
    fn run_stage(
        &mut self,
        stage: &'static dyn Stage,
        prepared: &Prepared,
        seed: u64,
        progress: &mut dyn FnMut(u64),
    ) -> anyhow::Result<Vec<Vec<u8>>> {
        let all: Vec<u64> = (0..prepared.units).collect();
        let mut outputs = vec![Vec::new(); all.len()];
        let mut done = 0;
        self.run_units(stage, prepared, seed, &all, &mut |unit, output| {
            outputs[unit as usize] = output;
            done += 1;
            progress(done);
        })?;
        Ok(outputs)
    }

    /// Per-worker statistics so far.
    fn workers(&self) -> Vec<WorkerRecord>;

    /// Stops workers and releases shared memory.
    fn shutdown(&mut self) -> anyhow::Result<()>;
}

/// The worker binary cannot be found (bad input: nothing has run yet).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorkerNotFound {
    #[error("{}={}: no such file (unset it to use gaitfarm-worker next to gaitfarm)", farm::WORKER_ENV, .0.display())]
    FromEnv(PathBuf),
    #[error("cannot find the worker binary: none of {} exists; build it (cargo build -p worker), set {} or pass --workers 0", .0.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "), farm::WORKER_ENV)]
    NextToExe(Vec<PathBuf>),
    #[error("cannot find the running executable: {0}")]
    NoExe(std::io::Error),
}

/// The worker binary: `$GAITFARM_WORKER`, else `gaitfarm-worker` next to
/// this executable or one directory up (where cargo puts the binaries
/// beside the `deps/` of test executables).
pub fn find_worker() -> Result<PathBuf, WorkerNotFound> {
    if let Some(path) = std::env::var_os(farm::WORKER_ENV) {
        let path = PathBuf::from(path);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(WorkerNotFound::FromEnv(path))
        };
    }
    let exe = std::env::current_exe().map_err(WorkerNotFound::NoExe)?;
    let name = format!("gaitfarm-worker{}", std::env::consts::EXE_SUFFIX);
    let candidates: Vec<PathBuf> = exe
        .ancestors()
        .skip(1)
        .take(2)
        .map(|dir| dir.join(&name))
        .collect();
    // Under `cargo run` the worker is (re)built first, so that it is never
    // missing or older than this binary.
    if let Some(built) = build_worker_with_cargo(&exe, &name) {
        return Ok(built);
    }
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or(WorkerNotFound::NextToExe(candidates))
}

/// Under `cargo run` (which builds only the `gaitfarm` binary), builds
/// `gaitfarm-worker` in the same profile — a no-op when it is up to date —
/// and returns its path. Cargo tells a program it runs where it is through
/// the `CARGO` variable; anywhere else this does nothing.
fn build_worker_with_cargo(exe: &std::path::Path, name: &str) -> Option<PathBuf> {
    let cargo = std::env::var_os("CARGO")?;
    let dir = exe.parent()?;
    let release = dir.file_name()? == "release";
    if !dir.join(name).is_file() {
        eprintln!(
            "gaitfarm-worker is not built yet: building it (cargo build -p worker{})",
            if release { " --release" } else { "" }
        );
    }
    let mut cmd = std::process::Command::new(cargo);
    cmd.args(["build", "--quiet", "-p", "worker"]);
    if release {
        cmd.arg("--release");
    }
    let ok = cmd.status().ok()?.success();
    let built = dir.join(name);
    (ok && built.is_file()).then_some(built)
}
