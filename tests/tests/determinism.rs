//! The same manifest and seed give byte-identical results whatever the
//! number of workers, and the work really is spread over processes.

use std::collections::HashSet;

use tests::{SMALL_MANIFEST, csv_rows, deterministic_files, run_ok, write_file};

#[test]
fn results_are_byte_identical_for_0_1_and_2_workers() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let dirs: Vec<_> = ["0", "1", "2"]
        .iter()
        .map(|w| {
            let out = tmp.path().join(format!("w{w}"));
            run_ok(&[
                "run",
                &manifest,
                "--workers",
                w,
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ]);
            out
        })
        .collect();
    let reference = deterministic_files(&dirs[0]);
    assert!(
        reference.len() >= 6,
        "expected the chapter 5 CSVs, got {reference:?}"
    );
    for dir in &dirs[1..] {
        let names = |d: &std::path::Path| {
            deterministic_files(d)
                .iter()
                .map(|p| p.file_name().unwrap().to_owned())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&dirs[0]), names(dir));
        for file in &reference {
            let other = dir.join(file.file_name().unwrap());
            assert!(
                std::fs::read(file).unwrap() == std::fs::read(&other).unwrap(),
                "{} differs from {}",
                other.display(),
                file.display()
            );
        }
    }
}

#[test]
fn two_workers_are_two_processes_that_each_did_units() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    let child = tests::gaitfarm(&[
        "run",
        &manifest,
        "--workers",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ])
    .stderr(std::process::Stdio::piped())
    .spawn()
    .unwrap();
    let coordinator = child.id().to_string();
    let done = child.wait_with_output().unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let rows = csv_rows(&out.join("workers.csv"));
    assert_eq!(
        rows[0],
        ["slot", "pid", "units_done", "batches_done", "restarts"]
    );
    assert_eq!(rows.len(), 3, "{rows:?}");
    let pids: HashSet<&str> = rows[1..].iter().map(|r| r[1].as_str()).collect();
    assert_eq!(pids.len(), 2, "{rows:?}");
    assert!(
        !pids.contains(coordinator.as_str()),
        "the coordinator did the work itself: {rows:?}"
    );
    for r in &rows[1..] {
        assert!(
            r[2].parse::<u64>().unwrap() > 0,
            "worker {} did no units: {rows:?}",
            r[0]
        );
    }
}
