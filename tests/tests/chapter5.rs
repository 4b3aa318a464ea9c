//! Chapter 5 outcomes as properties any correct implementation has, read
//! from the CSVs of a real run on the default manifest.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use tests::{csv_rows, run_ok};

/// One run of the default manifest's chapter 5 experiments (2 workers),
/// shared by the tests of this file.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("thesis");
        let only = "operator-subspaces,lookup-table,survival-time";
        let out_dir = out.to_str().unwrap();
        run_ok(&[
            "run",
            "--workers",
            "2",
            "--only",
            only,
            "--out",
            out_dir,
            "--quiet",
        ]);
        (tmp, out)
    })
    .1
}

fn row<'a>(rows: &'a [Vec<String>], key: &[&str]) -> &'a Vec<String> {
    rows.iter()
        .find(|r| r.iter().zip(key).all(|(a, b)| a == b))
        .unwrap_or_else(|| panic!("no row {key:?}"))
}

#[test]
fn a_parameter_the_simulator_never_reads_gets_weight_zero_at_every_threshold() {
    let rows = csv_rows(&run_dir().join("survival-time-weights.csv"));
    let header = &rows[0];
    assert_eq!(&header[..2], ["parameter", "weight_slices"]);
    for name in ["wall_w", "ditch_h", "slope_w"] {
        let r = row(&rows, &[name]);
        assert_eq!(r[1], "0", "{name}: {r:?}");
        assert!(
            r[2..].iter().all(|c| c == "0"),
            "{name} above a threshold: {r:?}"
        );
    }
}

#[test]
fn r_u1_contains_zeta_and_not_theta() {
    let rows = csv_rows(&run_dir().join("operator-subspaces.csv"));
    assert_eq!(
        rows[0],
        [
            "motor",
            "parameter",
            "in_subspace",
            "share_of_tests_detecting"
        ]
    );
    assert_eq!(row(&rows, &["u1", "zeta"])[2], "1");
    assert_eq!(row(&rows, &["u1", "theta"])[2], "0");
    assert_eq!(row(&rows, &["u2", "psi"])[2], "1");
}

#[test]
fn the_report_compares_the_inner_state_space_with_the_thesis_angles() {
    let report = std::fs::read_to_string(run_dir().join("report.md")).unwrap();
    assert!(report.contains("Above θ = 1.5: {"), "{report}");
    assert!(report.contains("the thesis found the 5 angles {theta, psi, phi, eta, zeta}"));
    for fig in [
        "survival-time-threshold-0.svg",
        "survival-time-threshold-1.5.svg",
    ] {
        assert!(
            report.contains(&format!("figures/{fig}")),
            "{fig} not embedded"
        );
        assert!(run_dir().join("figures").join(fig).exists());
    }
}

#[test]
fn summary_holds_the_chapter_5_metrics_beside_the_thesis() {
    let rows = csv_rows(&run_dir().join("summary.csv"));
    assert_eq!(
        rows[0],
        ["experiment", "metric", "thesis", "measured", "kind"]
    );
    let keys: Vec<String> = rows[1..]
        .iter()
        .map(|r| format!("{}/{}", r[0], r[1]))
        .collect();
    for k in [
        "operator-subspaces/detect_rate_per_test",
        "operator-subspaces/detect_rate_after_10_tests",
        "survival-time/params_at_0",
        "survival-time/params_at_0.5",
        "survival-time/params_at_1",
        "survival-time/params_at_1.5",
    ] {
        assert!(keys.iter().any(|x| x == k), "{k} missing from {keys:?}");
    }
    assert_eq!(
        row(&rows, &["operator-subspaces", "detect_rate_per_test"])[2],
        "0.4..0.8"
    );
}
