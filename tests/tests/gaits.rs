//! The gait library of a real run: written as `gaits.toml`, listed by
//! `gaitfarm gaits show`, and refused with one located line when broken.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use skills::gaits::GaitLibrary;
use tests::{SMALL_MANIFEST, csv_rows, run, run_ok, write_file};

/// One small run up to `linearise`, shared by the tests of this file.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
        let out = tmp.path().join("run");
        run_ok(&[
            "run",
            &manifest,
            "--workers",
            "2",
            "--only",
            "linearise",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        (tmp, out)
    })
    .1
}

#[test]
fn the_library_holds_the_gaits_of_the_gaits_table_linearised() {
    let text = std::fs::read_to_string(run_dir().join("gaits.toml")).unwrap();
    let lib = GaitLibrary::from_toml(&text).unwrap();
    let rows = csv_rows(&run_dir().join("gaits.csv"));
    let names: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    let in_lib: Vec<&str> = lib.gaits.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, in_lib);
    assert!(!lib.gaits.is_empty(), "the small run finds gaits");
    assert!(lib.gaits.iter().all(|g| g.linearised));
}

#[test]
fn gaits_show_lists_every_gait_of_the_run() {
    let out = run_ok(&["gaits", "show", run_dir().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let text = std::fs::read_to_string(run_dir().join("gaits.toml")).unwrap();
    let lib = GaitLibrary::from_toml(&text).unwrap();
    assert_eq!(stdout.lines().count(), lib.gaits.len() + 1, "{stdout}");
    for g in &lib.gaits {
        assert!(
            stdout.lines().any(|l| l.starts_with(&g.name)),
            "{}: {stdout}",
            g.name
        );
    }
}

#[test]
fn a_missing_or_broken_library_is_bad_input_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(&["gaits", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("gaits.toml"), "{stderr}");

    let good = std::fs::read_to_string(run_dir().join("gaits.toml")).unwrap();
    let line = good
        .lines()
        .position(|l| l.starts_with("cell = "))
        .expect("a cell line")
        + 1;
    let broken = good.replacen("cell = ", "cell = \"x\" ", 1);
    write_file(tmp.path(), "gaits.toml", &broken);
    let out = run(&["gaits", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("gaits.toml:{line}:")),
        "line {line}: {stderr}"
    );
}
