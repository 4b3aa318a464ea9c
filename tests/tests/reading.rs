//! The results as a person reads them: the end of a run on the terminal,
//! `summary.csv`'s kinds, `--seed`, and `gaitfarm compare`.

use tests::{SMALL_MANIFEST, csv_rows, run, run_ok, write_file};

#[test]
fn a_run_ends_with_its_headline_and_quiet_keeps_only_the_report_path() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let loud = tmp.path().join("loud");
    let out = run_ok(&["run", &manifest, "-w", "0", "--out", loud.to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "The thesis beside this run:",
        "gaitfarm's departures from the thesis:",
        "step-search",
        "success_20_steps_plain",
        "wall time: ",
        &format!("report: {}", loud.join("report.md").display()),
    ] {
        assert!(
            stdout.contains(needle),
            "stdout lacks {needle:?}:\n{stdout}"
        );
    }
    // Rates read as percentages with their counts, e.g. `50% (8/16)`.
    assert!(
        stdout.lines().any(|l| l.contains("% (") && l.contains('/')),
        "no rate with its count:\n{stdout}"
    );
    let quiet = tmp.path().join("quiet");
    let out = run_ok(&[
        "run",
        &manifest,
        "-w",
        "0",
        "--out",
        quiet.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        format!("{}\n", quiet.join("report.md").display())
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn summary_lists_thesis_metrics_then_departures_and_compare_reads_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let dirs: Vec<String> = [8u64, 9, 10]
        .iter()
        .map(|seed| {
            let dir = tmp.path().join(format!("seed-{seed}"));
            let d = dir.to_str().unwrap().to_owned();
            let s = seed.to_string();
            run_ok(&["run", &manifest, "-w", "0", "--out", &d, "--seed", &s, "-q"]);
            let resolved = std::fs::read_to_string(dir.join("manifest.toml")).unwrap();
            assert!(resolved.contains(&format!("seed = {seed}\n")), "{resolved}");
            d
        })
        .collect();
    let rows = csv_rows(&std::path::Path::new(&dirs[0]).join("summary.csv"));
    assert_eq!(
        rows[0],
        ["experiment", "metric", "thesis", "measured", "kind"]
    );
    let kinds: Vec<&str> = rows[1..].iter().map(|r| r[4].as_str()).collect();
    let first_departure = kinds
        .iter()
        .position(|k| *k == "departure")
        .expect("departures");
    assert!(kinds[..first_departure].iter().all(|k| *k == "thesis"));
    assert!(kinds[first_departure..].iter().all(|k| *k == "departure"));
    for r in &rows[1..] {
        assert_eq!(r[2].is_empty(), r[4] == "departure", "{r:?}");
    }
    assert!(
        rows.iter().any(|r| r[1] == "gaitfarm.success_4_steps"),
        "no departure row for gaitfarm's search: {rows:?}"
    );

    let csv = tmp.path().join("compare.csv");
    let mut args = vec!["compare"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", csv.to_str().unwrap()]);
    let out = run_ok(&args);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("3 run(s)"), "{table}");
    assert!(table.contains("95% interval"), "{table}");
    let compared = csv_rows(&csv);
    assert_eq!(
        compared[0][..6],
        ["experiment", "metric", "kind", "thesis", "runs", "mean"]
    );
    // Every metric of the summaries, each from all three runs.
    assert_eq!(compared.len(), rows.len());
    assert!(compared[1..].iter().all(|r| r[4] == "3"), "{compared:?}");

    let missing = tmp.path().join("nothing-here");
    let out = run(&["compare", &dirs[0], missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("nothing-here/summary.csv"), "{stderr}");
}
