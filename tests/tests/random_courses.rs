//! Chapter 10 end to end: every course of the manifest is walked at both
//! spacings and reported, with the thesis's metrics in `summary.csv`.

use tests::{SMALL_MANIFEST, csv_rows, run_ok, write_file};

#[test]
fn each_course_is_one_row_per_spacing_and_the_metrics_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    run_ok(&[
        "run",
        &manifest,
        "--workers",
        "2",
        "--only",
        "random-courses,rough-terrain",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    // SMALL_MANIFEST: 3 courses, 2 rough surfaces.
    let rows = csv_rows(&out.join("random-courses.csv"));
    assert_eq!(rows.len(), 1 + 3 * 2);
    let spacing = rows[0].iter().position(|c| c == "spacing_mm").unwrap();
    let mut spacings: Vec<&str> = rows[1..].iter().map(|r| r[spacing].as_str()).collect();
    spacings.sort_unstable();
    assert_eq!(spacings, ["120", "120", "120", "90", "90", "90"]);
    let crossed = rows[0].iter().position(|c| c == "crossed").unwrap();
    let failed_at = rows[0].iter().position(|c| c == "failed_at_kind").unwrap();
    for r in &rows[1..] {
        // A failed walk names the obstacle it stopped at; a crossed one none.
        assert_eq!(r[crossed] == "1", r[failed_at].is_empty(), "{r:?}");
    }
    assert_eq!(csv_rows(&out.join("rough-terrain.csv")).len(), 1 + 2);
    let summary = csv_rows(&out.join("summary.csv"));
    for (e, m) in [
        ("random-courses", "failure_rate_90mm"),
        ("random-courses", "failure_rate_120mm"),
        ("random-courses", "backtracks_0"),
        ("random-courses", "not_crossed_under_20"),
        ("rough-terrain", "failure_rate"),
    ] {
        assert!(
            summary.iter().any(|r| r[0] == e && r[1] == m),
            "{e}/{m} missing from summary.csv"
        );
    }
}
