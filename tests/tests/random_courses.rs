//! Chapter 10 end to end: every course of the manifest is walked at both
//! spacings and reported, with the thesis's metrics in `summary.csv`.

use tests::{SMALL_MANIFEST, csv_rows, run_ok, write_file};

/// The 95% Wilson interval, written out again here (not the crate's).
fn wilson(k: f64, n: f64) -> (f64, f64) {
    let z: f64 = 1.959_963_984_540_054;
    let p = k / n;
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    ((c - h).max(0.0), (c + h).min(1.0))
}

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
    let failure = rows[0].iter().position(|c| c == "failure").unwrap();
    let stopped = rows[0].iter().position(|c| c == "stopped").unwrap();
    let gave_up = rows[0].iter().position(|c| c == "gave_up").unwrap();
    // gaitfarm's terrain walker: the same courses, the same columns.
    let ahead = csv_rows(&out.join("random-courses-terrain-walker.csv"));
    assert_eq!(ahead[0], rows[0]);
    assert_eq!(ahead.len(), rows.len());
    for r in rows[1..].iter().chain(&ahead[1..]) {
        // A failed walk says what ended it, where it stopped, the obstacle
        // it is charged with and how it gave up; a crossed walk none of it.
        let crossed = r[crossed] == "1";
        assert_eq!(crossed, r[failed_at].is_empty(), "{r:?}");
        assert_eq!(crossed, r[failure].is_empty(), "{r:?}");
        assert!(
            ["", "before", "astride", "after"].contains(&r[stopped].as_str()),
            "{r:?}"
        );
        assert_eq!(crossed, r[stopped].is_empty(), "{r:?}");
        assert!(
            ["", "backtracks-spent", "nothing-to-backtrack-to"].contains(&r[gave_up].as_str()),
            "{r:?}"
        );
        assert_eq!(crossed, r[gave_up].is_empty(), "{r:?}");
    }
    // The causes table counts every failed walk once, per spacing.
    let causes = csv_rows(&out.join("random-courses-causes.csv"));
    assert_eq!(
        causes[0],
        ["failure", "roll", "failures_at_90mm", "failures_at_120mm"]
    );
    for (col, mm) in [(2, "90"), (3, "120")] {
        let counted: usize = causes[1..]
            .iter()
            .map(|r| r[col].parse::<usize>().unwrap())
            .sum();
        let failed = rows[1..]
            .iter()
            .filter(|r| r[spacing] == mm && r[crossed] == "0")
            .count();
        assert_eq!(counted, failed, "{mm} mm");
    }
    // Rough terrain: each of the 2 surfaces walked by both walkers.
    let rough = csv_rows(&out.join("rough-terrain.csv"));
    let walker = rough[0].iter().position(|c| c == "walker").unwrap();
    let walkers: Vec<&str> = rough[1..].iter().map(|r| r[walker].as_str()).collect();
    assert_eq!(
        walkers,
        ["thesis", "terrain-walker", "thesis", "terrain-walker"]
    );
    // report.html animates, for each walker, the first three courses it
    // crossed at the first spacing and the first it did not cross, each
    // caption naming its course: the first such rows of its CSV.
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    let caption = |name: &str| -> Option<String> {
        let open = format!("data-walk=\"{name}\"><figcaption>");
        let at = report.find(&open)? + open.len();
        let len = report[at..].find("</figcaption>")?;
        Some(report[at..at + len].to_string())
    };
    let mut fence_crossed = false;
    for (csv, slug) in [
        ("random-courses.csv", "thesis"),
        ("random-courses-terrain-walker.csv", "terrain-walker"),
    ] {
        let rows = csv_rows(&out.join(csv));
        let course = rows[0].iter().position(|c| c == "course").unwrap();
        let obstacles = rows[0].iter().position(|c| c == "obstacles").unwrap();
        let at_90: Vec<&Vec<String>> = rows[1..].iter().filter(|r| r[spacing] == "90").collect();
        let first_crossed: Vec<&str> = at_90
            .iter()
            .filter(|r| r[crossed] == "1")
            .take(3)
            .map(|r| r[course].as_str())
            .collect();
        let first_failed = at_90
            .iter()
            .find(|r| r[crossed] == "0")
            .map(|r| r[course].as_str());
        let mut shown: Vec<(String, &str)> = first_crossed
            .iter()
            .enumerate()
            .map(|(k, c)| (format!("random-courses-{slug}-crossed-{}", k + 1), *c))
            .collect();
        shown.extend(first_failed.map(|c| (format!("random-courses-{slug}-not-crossed"), c)));
        let walks = report
            .matches(&format!("data-walk=\"random-courses-{slug}-"))
            .count();
        assert_eq!(walks, shown.len(), "{slug}: {shown:?}");
        for (name, c) in &shown {
            let caption = caption(name).unwrap_or_else(|| panic!("no walk `{name}`"));
            assert!(
                caption.contains(&format!("course {c} (")),
                "{name}: {caption}"
            );
            assert!(
                caption.contains(", obstacles 90 mm apart"),
                "{name}: {caption}"
            );
            // Its slices are in the walks' data.
            assert!(
                report.contains(&format!("{{\"name\":\"{name}\",")),
                "{name}"
            );
        }
        if slug == "terrain-walker" {
            fence_crossed = at_90
                .iter()
                .any(|r| r[crossed] == "1" && r[obstacles].split(' ').any(|k| k == "fence"));
        }
    }
    // Figures 10.1-10.3 follow the terrain walker's first crossed course
    // with a fence, when there is one.
    for f in 1..=3 {
        let svg = out.join(format!("figures/random-courses-fence-{f}.svg"));
        assert_eq!(svg.exists(), fence_crossed, "{}", svg.display());
    }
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

/// Rows, columns and figure titles say the spacings the manifest gives.
#[test]
fn the_labels_come_from_the_spacings_of_the_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SMALL_MANIFEST.replace(
        "[random-courses]\ncourses = 3\n",
        "[random-courses]\ncourses = 2\nspacing-m = 0.1\nwide-spacing-m = 0.15\n",
    );
    assert_ne!(text, SMALL_MANIFEST);
    let manifest = write_file(tmp.path(), "spaced.toml", &text);
    let out = tmp.path().join("run");
    run_ok(&[
        "run",
        &manifest,
        "--workers",
        "0",
        "--only",
        "random-courses",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    for csv in ["random-courses.csv", "random-courses-terrain-walker.csv"] {
        let rows = csv_rows(&out.join(csv));
        let spacing = rows[0].iter().position(|c| c == "spacing_mm").unwrap();
        let mut spacings: Vec<&str> = rows[1..].iter().map(|r| r[spacing].as_str()).collect();
        spacings.sort_unstable();
        assert_eq!(spacings, ["100", "100", "150", "150"], "{csv}");
    }
    let causes = csv_rows(&out.join("random-courses-causes.csv"));
    assert_eq!(
        causes[0],
        ["failure", "roll", "failures_at_100mm", "failures_at_150mm"]
    );
    let figure =
        std::fs::read_to_string(out.join("figures/random-courses-backtracks.svg")).unwrap();
    assert!(figure.contains("100 mm apart"), "{figure}");
    assert!(!figure.contains("90 mm"), "{figure}");
}

#[test]
fn the_sweep_walks_every_course_at_every_point_the_same_for_any_worker_count() {
    let tmp = tempfile::tempdir().unwrap();
    let text = format!(
        "{SMALL_MANIFEST}\n[course-sweep]\ncourses = 3\nspacings-m = [0.06, 0.09]\n\
         heights-m = [0.005, 0.01]\nspacing-m = 0.09\nheight-m = 0.01\n"
    );
    let manifest = write_file(tmp.path(), "sweep.toml", &text);
    let mut csvs = Vec::new();
    for workers in ["0", "2"] {
        let out = tmp.path().join(format!("run-{workers}"));
        run_ok(&[
            "run",
            &manifest,
            "--workers",
            workers,
            "--only",
            "course-sweep",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        csvs.push(std::fs::read(out.join("course-sweep.csv")).unwrap());
        assert!(out.join("figures/course-sweep-spacing.svg").exists());
    }
    assert_eq!(
        csvs[0], csvs[1],
        "course-sweep.csv differs between 0 and 2 workers"
    );
    let out = tmp.path().join("run-2");
    let rows = csv_rows(&out.join("course-sweep.csv"));
    let col = |name: &str| rows[0].iter().position(|c| c == name).unwrap();
    let (curve, spacing, height) = (col("curve"), col("spacing_mm"), col("height_mm"));
    let (n, k, rate, lo, hi) = (
        col("courses"),
        col("failures"),
        col("failure_rate"),
        col("wilson_low"),
        col("wilson_high"),
    );
    let walker = col("walker");
    // Two points per curve and walker; (90 mm, 10 mm) is on both curves
    // and walked once.
    let points: Vec<(&str, &str, &str, &str)> = rows[1..]
        .iter()
        .map(|r| {
            let at = (r[curve].as_str(), r[spacing].as_str(), r[height].as_str());
            (at.0, at.1, at.2, r[walker].as_str())
        })
        .collect();
    assert_eq!(
        points,
        [
            ("spacing", "60", "10", "thesis"),
            ("spacing", "90", "10", "thesis"),
            ("spacing", "60", "10", "terrain-walker"),
            ("spacing", "90", "10", "terrain-walker"),
            ("height", "90", "5", "thesis"),
            ("height", "90", "10", "thesis"),
            ("height", "90", "5", "terrain-walker"),
            ("height", "90", "10", "terrain-walker"),
        ]
    );
    for (a, b) in [(2, 6), (4, 8)] {
        assert_eq!(
            rows[a][k], rows[b][k],
            "the shared point differs between curves"
        );
    }
    for r in &rows[1..] {
        let (nn, kk): (f64, f64) = (r[n].parse().unwrap(), r[k].parse().unwrap());
        assert_eq!(nn, 3.0);
        let (l, h) = wilson(kk, nn);
        let got: (f64, f64) = (r[lo].parse().unwrap(), r[hi].parse().unwrap());
        assert!(
            (got.0 - l).abs() < 1e-12 && (got.1 - h).abs() < 1e-12,
            "{r:?}"
        );
        assert!((r[rate].parse::<f64>().unwrap() - kk / nn).abs() < 1e-12);
        assert!(got.0 <= kk / nn && kk / nn <= got.1);
    }
}
