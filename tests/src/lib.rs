//! Helpers for the end-to-end tests in `tests/`: they start the real
//! `gaitfarm` binary, which starts real `gaitfarm-worker` processes.
//!
//! The binaries are the ones `cargo test --workspace` builds next to the
//! test executables (`target/<profile>/`).

pub mod procs;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `target/<profile>/`, found from the running test executable.
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test>-<hash>
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf();
    for bin in ["gaitfarm", "gaitfarm-worker"] {
        assert!(
            dir.join(bin).exists(),
            "{} is missing: run the tests with `cargo test --workspace`, which builds it",
            dir.join(bin).display()
        );
    }
    dir
}

/// The environment that turns the stage cache off (unless `--cache`).
pub const NO_CACHE: (&str, &str) = ("GAITFARM_CACHE", "off");

/// A `gaitfarm` command with the given arguments.
pub fn gaitfarm(args: &[&str]) -> Command {
    let mut c = Command::new(bin_dir().join("gaitfarm"));
    // Under `cargo run` gaitfarm builds its worker first; under `cargo test`
    // the worker is already built beside it. The tests never touch the
    // user's stage cache: those of the cache pass `--cache DIR`.
    c.args(args).env_remove("CARGO").env(NO_CACHE.0, NO_CACHE.1);
    c
}

/// Runs `gaitfarm` and returns its output, whatever the exit code.
pub fn run(args: &[&str]) -> Output {
    gaitfarm(args).output().expect("starting gaitfarm")
}

/// Runs `gaitfarm` and panics with its stderr unless it exits 0.
pub fn run_ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "gaitfarm {args:?} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A small manifest: every experiment, far fewer units (8 start cells,
/// walks of 4 steps).
pub const SMALL_MANIFEST: &str = r#"
seed = 7

[operator-subspaces]
tests = 60

[lookup-table]
states = 50

[survival-time]
series = 3
tests-per-series = 12
range-tests = 60

[start-positions]
theta = [[-0.08, 0.0], [0.0, 0.08]]
eta = [[-0.05, -0.01], [0.01, 0.05]]
zeta = [[-0.05, -0.01], [0.01, 0.05]]

[step-search]
max-steps = 4
short-steps = 2

[weightings]
steps = 4
random-inner = 3
random-dynamic = 2

[model-sweep]
steps = 2
cell-stride = 2

[gait-discovery]
candidates = 6
figure-steps = 1

[linearise]
max-rounds = 3
max-repeats = 20
strip-steps = 4

[interleave]
thetas = [0.0, 0.05]
max-steps = 4

[turning]
extra-starts = 1
walk-steps = 2
approach-steps = 2
after-steps = 2

[gait-switching]
approach-steps = 2

[control]
repetitions = 10
search-steps = 2
procedure-steps = 1
direction-steps = 2

[positional-control]
lookup-states = 40

[robustness]
responsiveness = { from = -0.2, to = 0.2, points = 5 }
perception-offset-rad = { from = -0.02, to = 0.02, points = 3 }

[virtual-evaluation]
max-rounds = 3
test-positions-m = [0.02]
positions-m = [0.02]
random-fences = 1
slope-gradients = [0.5]

[random-courses]
courses = 3

[rough-terrain]
surfaces = 2
"#;

/// Writes `text` as `name` in `dir` and returns its path as a string.
pub fn write_file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("writing a test file");
    p.to_str().expect("utf-8 temp path").to_owned()
}

/// The rows of a CSV file, header first.
pub fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    r.records()
        .map(|rec| rec.expect("csv record").iter().map(str::to_owned).collect())
        .collect()
}

/// Every file of a run directory whose bytes must not depend on the number
/// of workers: all CSVs but `workers.csv`, the report, and the TOML files
/// (the manifest, the gait library, the controllers).
pub fn deterministic_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("run directory")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            (name.ends_with(".csv") && name != "workers.csv")
                || name == "report.md"
                || name == "report.html"
                || name.ends_with(".toml")
        })
        .collect();
    files.sort();
    files
}

/// A manifest whose run takes several seconds in-process (about 100 µs of
/// CPU per unit), long enough to be interrupted mid-stage well after the
/// journal's first sync (0.5 s): `survival-time` only, 90,000 test runs.
pub const RESUMABLE_MANIFEST: &str = r#"
seed = 7
experiments = ["survival-time"]

[survival-time]
series = 3
tests-per-series = 30000
"#;

/// Panics unless the run directories `a` and `b` hold the same
/// deterministic files (and figures) with the same bytes.
pub fn assert_same_results(a: &Path, b: &Path) {
    let names = |d: &Path| -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = deterministic_files(d)
            .iter()
            .map(|p| PathBuf::from(p.file_name().expect("file name")))
            .collect();
        if let Ok(entries) = std::fs::read_dir(d.join("figures")) {
            files.extend(
                entries.map(|e| Path::new("figures").join(e.expect("dir entry").file_name())),
            );
        }
        files.sort();
        files
    };
    let files = names(a);
    assert!(
        files.iter().any(|f| f.ends_with("summary.csv")),
        "{} holds no results: {files:?}",
        a.display()
    );
    assert_eq!(
        files,
        names(b),
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    for f in &files {
        assert!(
            std::fs::read(a.join(f)).expect("reading a result")
                == std::fs::read(b.join(f)).expect("reading a result"),
            "{} differs between {} and {}",
            f.display(),
            a.display(),
            b.display()
        );
    }
}

/// Sends `signal` (e.g. "INT") to process `pid` with kill(1).
pub fn send_signal(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .expect("running kill");
    assert!(status.success(), "kill -{signal} {pid} failed");
}

/// Waits (up to `limit`) until `ready` holds, polling every 10 ms.
pub fn wait_until(limit: std::time::Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !ready() {
        assert!(
            start.elapsed() < limit,
            "gave up after {limit:?} waiting for {what}"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}
