//! Chapter 9 on the farm: the boundary adjuster's rounds give the same
//! bytes in-process and on two workers, its boxes are written as
//! `obstacle-spaces.toml`, listed by `gaitfarm obstacles show`, and a broken
//! file is refused with one located line.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use skills::obstacle_space::{BoundEntry, BoxEntry, ObstacleSpaces};
use tests::{SMALL_MANIFEST, assert_same_results, csv_rows, run, run_ok, write_file};

/// The virtual-evaluation experiment (with its prerequisites) of the small
/// manifest, on `workers` workers.
fn run_with(tmp: &Path, workers: &str) -> PathBuf {
    let manifest = write_file(tmp, "small.toml", SMALL_MANIFEST);
    let out = tmp.join(format!("run-{workers}"));
    run_ok(&[
        "run",
        &manifest,
        "--workers",
        workers,
        "--only",
        "virtual-evaluation",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    out
}

fn runs() -> &'static (tempfile::TempDir, PathBuf, PathBuf) {
    static RUNS: OnceLock<(tempfile::TempDir, PathBuf, PathBuf)> = OnceLock::new();
    RUNS.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let farm = run_with(tmp.path(), "2");
        let local = run_with(tmp.path(), "0");
        (tmp, farm, local)
    })
}

#[test]
fn the_adjusters_rounds_give_the_same_bytes_in_process_and_on_two_workers() {
    let (_, farm, local) = runs();
    assert_same_results(farm, local);
    // One journal per round, as many as the rounds table has rows.
    let journals = std::fs::read_dir(farm.join(".gaitfarm/journal"))
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy()
                .starts_with("virtual-evaluation__adjust.round-")
        })
        .count();
    let rounds = csv_rows(&farm.join("virtual-evaluation-rounds.csv"));
    assert_eq!(journals, rounds.len() - 1);
    assert!((1..=3).contains(&journals), "max-rounds = 3: {journals}");
}

#[test]
fn a_run_writes_its_boxes_and_metrics_and_show_lists_them() {
    let (_, farm, _) = runs();
    let text = std::fs::read_to_string(farm.join("obstacle-spaces.toml")).unwrap();
    let spaces = ObstacleSpaces::from_toml(&text).unwrap();
    let after = csv_rows(&farm.join("virtual-evaluation-boxes.csv"))
        .into_iter()
        .filter(|r| r[0] == "after")
        .count();
    assert_eq!(spaces.boxes.len(), after);
    let summary = csv_rows(&farm.join("summary.csv"));
    for key in ["functions_found", "steps_up_crossed", "fences_crossed"] {
        assert!(
            summary
                .iter()
                .any(|r| r[0] == "virtual-evaluation" && r[1] == key),
            "{key} missing from summary.csv"
        );
    }
    // gaitfarm's terrain walker walks 9.4's courses too: its departure
    // rows (counts, as the thesis's) re-derive from its walks in the
    // crossings table.
    let crossings = csv_rows(&farm.join("virtual-evaluation-crossings.csv"));
    let col = |name: &str| crossings[0].iter().position(|c| c == name).unwrap();
    let (kind, variant, crossed) = (col("kind"), col("variant"), col("crossed"));
    for (k, key) in [("fence", "fences_crossed"), ("step-up", "steps_up_crossed")] {
        let walks: Vec<&Vec<String>> = crossings[1..]
            .iter()
            .filter(|r| r[kind] == k && r[variant] == "terrain-walker")
            .collect();
        assert!(!walks.is_empty(), "no terrain-walker walk of {k}");
        let hits = walks.iter().filter(|r| r[crossed] == "1").count();
        let row = summary
            .iter()
            .find(|r| r[0] == "virtual-evaluation" && r[1] == format!("terrain-walker.{key}"))
            .unwrap_or_else(|| panic!("terrain-walker.{key} missing from summary.csv"));
        assert_eq!(row[4], "departure", "{row:?}");
        let measured: f64 = row[3].parse().unwrap();
        assert_eq!(measured, hits as f64, "{row:?}: {hits} of {}", walks.len());
    }
    let out = run_ok(&["obstacles", "show", farm.to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    for b in &spaces.boxes {
        assert!(stdout.contains(&b.vef), "{}: {stdout}", b.vef);
    }
}

fn one_box() -> ObstacleSpaces {
    ObstacleSpaces {
        format: skills::obstacle_space::OBSTACLE_SPACES_FORMAT,
        dimensions: skills::obstacle_walk::DIMS
            .iter()
            .map(|d| (*d).to_owned())
            .collect(),
        threshold_rad: 0.03,
        rounds: 7,
        converged: true,
        boxes: vec![BoxEntry {
            vef: "(000+0)".into(),
            bounds: vec![
                BoundEntry {
                    dimension: "distance".into(),
                    min: -0.006,
                    max: 0.025,
                },
                BoundEntry {
                    dimension: "eta".into(),
                    min: -0.11,
                    max: -0.04,
                },
            ],
        }],
    }
}

#[test]
fn show_lists_each_bound_of_each_box() {
    let tmp = tempfile::tempdir().unwrap();
    write_file(tmp.path(), "obstacle-spaces.toml", &one_box().to_toml());
    let out = run_ok(&["obstacles", "show", tmp.path().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 4, "{stdout}");
    assert!(
        lines[0].contains("7 round(s)") && lines[0].contains("converged"),
        "{stdout}"
    );
    assert!(
        lines[2].starts_with("(000+0)") && lines[2].contains("distance"),
        "{stdout}"
    );
    assert!(
        lines[2].contains("-0.00600") && lines[2].contains("0.02500"),
        "{stdout}"
    );
    assert!(
        lines[3].contains("eta") && lines[3].contains("-0.11000"),
        "{stdout}"
    );
}

#[test]
fn a_missing_or_broken_obstacle_spaces_file_is_bad_input_naming_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_str().unwrap();
    let out = run(&["obstacles", "show", dir]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("obstacle-spaces.toml"), "{stderr}");

    let good = one_box().to_toml();
    let line = good
        .lines()
        .position(|l| l.starts_with("min = "))
        .expect("a min line")
        + 1;
    write_file(
        tmp.path(),
        "obstacle-spaces.toml",
        &good.replacen("min = ", "min = \"low\" ", 1),
    );
    let out = run(&["obstacles", "show", dir]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("obstacle-spaces.toml:{line}")),
        "line {line}: {stderr}"
    );
}
