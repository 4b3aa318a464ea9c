//! Chapter 7 end to end: a small run writes the controllers beside the
//! gait library, and `gaitfarm walk` walks by a controlled gait with
//! search switched off, refusing bad input with one line naming the file.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use skills::control::Controller;
use tests::{SMALL_MANIFEST, csv_rows, run, run_ok};

/// One small run up to `robustness`, shared by the tests of this file.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let manifest = tests::write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
        let out = tmp.path().join("run");
        run_ok(&[
            "run",
            &manifest,
            "--workers",
            "0",
            "--only",
            "robustness",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        (tmp, out)
    })
    .1
}

#[test]
fn a_run_writes_both_controllers_and_their_tables() {
    for name in ["inertial", "positional", "gaitfarm"] {
        let text =
            std::fs::read_to_string(run_dir().join(format!("{name}-controller.toml"))).unwrap();
        let c = Controller::from_toml(&text).unwrap();
        assert_eq!(c.name, name);
    }
    let runs = csv_rows(&run_dir().join("inertial-control-trajectory-runs.csv"));
    assert!(runs.len() >= 2, "the gait's own start at least: {runs:?}");
    let sweep = csv_rows(&run_dir().join("robustness.csv"));
    // Open loop, the thesis's two controllers and gaitfarm's, each
    // undisturbed, 5 speeds, 3 offsets.
    assert_eq!(sweep.len(), 1 + 4 * (1 + 5 + 3));
    // gaitfarm's controller holds the gait from its own start.
    let hold = csv_rows(&run_dir().join("gaitfarm-control-hold.csv"));
    assert!(hold.len() > 1, "{hold:?}");
}

#[test]
fn walk_reports_steps_per_second_with_search_off() {
    let dir = run_dir().to_str().unwrap();
    for controller in ["inertial", "positional", "gaitfarm", "none"] {
        let out = run_ok(&["walk", dir, "--controller", controller, "--steps", "100"]);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(stdout.contains("search off:"), "{stdout}");
        assert!(stdout.contains("steps per second"), "{stdout}");
    }
}

#[test]
fn walk_refuses_bad_input_with_one_line_naming_the_file() {
    let check = |args: &[&str], names: &str| {
        let out = run(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(names), "{args:?}: {stderr}");
    };
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nothing");
    check(&["walk", missing.to_str().unwrap()], "nothing");
    // A directory without a run: its manifest is named.
    check(&["walk", tmp.path().to_str().unwrap()], "manifest.toml");
    let dir = run_dir().to_str().unwrap();
    check(&["walk", dir, "--gait", "no-such-gait"], "gaits.toml");
    // A run without the controller's file.
    let copy = tmp.path().join("run");
    std::fs::create_dir(&copy).unwrap();
    for f in ["manifest.toml", "gaits.toml"] {
        std::fs::copy(run_dir().join(f), copy.join(f)).unwrap();
    }
    check(
        &["walk", copy.to_str().unwrap(), "--controller", "positional"],
        "positional-controller.toml",
    );
}
