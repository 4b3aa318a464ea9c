//! Chapter 7 end to end: a small run writes the controllers beside the
//! gait library, and `gaitfarm walk` walks by a controlled gait with
//! search switched off, refusing bad input with one line naming the file.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use skills::control::{Controller, GaitControllers};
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
fn a_run_writes_the_controllers_and_their_tables() {
    for name in ["inertial", "positional"] {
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
    // One gaitfarm controller per named gait, each holding its own gait
    // from the gait's own start for every execution.
    let file = std::fs::read_to_string(run_dir().join("gaitfarm-controller.toml")).unwrap();
    let all = GaitControllers::from_toml(&file).unwrap();
    let gaits = gait_names();
    assert!(!gaits.is_empty());
    assert_eq!(
        all.gaits.iter().map(|g| g.name.clone()).collect::<Vec<_>>(),
        gaits
    );
    for g in &all.gaits {
        assert_eq!(g.stored.name, g.name);
        assert_eq!(
            g.feedback.commands.len(),
            g.stored.commands.len(),
            "{}",
            g.name
        );
    }
    let hold = csv_rows(&run_dir().join("gaitfarm-control-hold.csv"));
    let held: Vec<&Vec<String>> = hold.iter().filter(|r| r[2] == "gaitfarm").collect();
    assert_eq!(held.len(), gaits.len(), "{hold:?}");
    for r in held {
        assert_eq!(
            (r[6].as_str(), r[8].as_str()),
            (r[7].as_str(), "none"),
            "{r:?}"
        );
    }
}

/// The named gaits of the shared run's `gaits.toml`, in order.
fn gait_names() -> Vec<String> {
    let text = std::fs::read_to_string(run_dir().join("gaits.toml")).unwrap();
    skills::gaits::GaitLibrary::from_toml(&text)
        .unwrap()
        .gaits
        .iter()
        .map(|g| g.name.clone())
        .collect()
}

/// A number of `out` right after `before` (and a space or `+`).
fn number_after(out: &str, before: &str) -> f64 {
    let at = out
        .find(before)
        .unwrap_or_else(|| panic!("no `{before}` in {out}"))
        + before.len();
    let rest = out[at..].trim_start();
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn walk_reports_steps_per_second_with_search_off() {
    let dir = run_dir().to_str().unwrap();
    for controller in ["inertial", "positional", "gaitfarm", "none"] {
        let out = run_ok(&["walk", dir, "--controller", controller, "--steps", "100"]);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(stdout.contains("search off:"), "{stdout}");
        assert!(stdout.contains("steps per second"), "{stdout}");
        assert!(stdout.contains("stored gait: step"), "{stdout}");
    }
}

/// Each named gait walks under its own controller: all its steps, the way
/// the stored gait goes (a backward gait backward), at the held step; the
/// held step is within 10% of the stored one, or the walk says it is not
/// and why.
#[test]
fn each_gait_walks_its_own_way_under_its_own_controller() {
    let dir = run_dir().to_str().unwrap();
    let text = std::fs::read_to_string(run_dir().join("gaitfarm-controller.toml")).unwrap();
    let all = GaitControllers::from_toml(&text).unwrap();
    let mut backward = 0;
    for g in &all.gaits {
        let out = run_ok(&[
            "walk",
            dir,
            "--gait",
            &g.name,
            "--controller",
            "gaitfarm",
            "--steps",
            "200",
            "--search-steps",
            "0",
        ]);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(stdout.contains(&format!("gait `{}`", g.name)), "{stdout}");
        assert!(stdout.contains("walked 200 of 200 steps"), "{stdout}");
        let forward_mm = number_after(&stdout, "steps (no failure),");
        let stored = g.stored.step_length_m;
        assert_eq!(forward_mm.signum(), stored.signum(), "{}: {stdout}", g.name);
        if stored < 0.0 {
            backward += 1;
        }
        // The walk's mean step is the held step (its start is the stored
        // gait's, so the first executions settle onto the fixed point).
        let mean = number_after(&stdout, "walked: mean step");
        let held = 1000.0 * g.held_step_m;
        assert!(
            (mean - held).abs() <= 0.05 * held.abs(),
            "{}: {mean} vs {held}: {stdout}",
            g.name
        );
        let shown = number_after(&stdout, "stored gait: step");
        assert!(
            (shown - 1000.0 * stored).abs() <= 0.051,
            "{shown}: {stdout}"
        );
        let within = (g.held_step_m - stored).abs() <= 0.1 * stored.abs();
        if within {
            assert!(stdout.contains("within 10% of the stored step"), "{stdout}");
            assert!(!stdout.contains("NOT within"), "{stdout}");
        } else {
            assert!(
                stdout.contains("NOT within 10% of the stored step"),
                "{stdout}"
            );
            assert!(stdout.contains("because"), "{stdout}");
        }
    }
    assert!(backward > 0, "the run has no backward gait to walk");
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
