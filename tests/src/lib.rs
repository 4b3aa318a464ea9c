//! Helpers for the end-to-end tests in `tests/`: they start the real
//! `gaitfarm` binary, which starts real `gaitfarm-worker` processes.
//!
//! The binaries are the ones `cargo test --workspace` builds next to the
//! test executables (`target/<profile>/`).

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

/// A `gaitfarm` command with the given arguments.
pub fn gaitfarm(args: &[&str]) -> Command {
    let mut c = Command::new(bin_dir().join("gaitfarm"));
    c.args(args);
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
/// of workers: all CSVs but `workers.csv`, the report and the manifest.
pub fn deterministic_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("run directory")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            (name.ends_with(".csv") && name != "workers.csv")
                || name == "report.md"
                || name == "manifest.toml"
        })
        .collect();
    files.sort();
    files
}
