//! Chapter 8's exemplars of a real run: written as `exemplars.toml`, listed
//! by `gaitfarm exemplars show`, and refused with one located line when
//! broken.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use model::{BipedState, Obstacle, ObstacleKind, Terrain, Walker};
use skills::exemplars::{Exemplar, ExemplarLibrary, ExemplarStep};
use tests::{SMALL_MANIFEST, csv_rows, run, run_ok, write_file};

/// One small run of the qualitative experiment, shared by this file's tests.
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
            "qualitative",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        (tmp, out)
    })
    .1
}

/// The transfer walk's rows of a run: (case and obstacle, walked_with).
/// Each case walks toward each of its obstacles, standing from the start.
fn transfer_rows(dir: &Path) -> Vec<(String, String)> {
    let rows = csv_rows(&dir.join("qualitative-transfer.csv"));
    assert_eq!(
        rows[0],
        [
            "case",
            "obstacle",
            "step",
            "walked_with",
            "support_foot_x_mm",
            "free_foot_x_mm",
            "free_foot_height_mm",
            "stop"
        ]
    );
    rows[1..]
        .iter()
        .map(|r| (format!("{}/{}", r[0], r[1]), r[3].clone()))
        .collect()
}

#[test]
fn transfer_walks_with_the_controller_first_and_says_what_walked_each_step() {
    let rows = transfer_rows(run_dir());
    let walks: std::collections::BTreeSet<&String> = rows.iter().map(|(c, _)| c).collect();
    for case in ["strong-transfer", "weak-transfer"] {
        assert!(
            walks.iter().any(|w| w.starts_with(&format!("{case}/"))),
            "{case}: no walk"
        );
    }
    for walk in walks {
        let by: Vec<&str> = rows
            .iter()
            .filter(|(c, _)| c == walk)
            .map(|(_, b)| b.as_str())
            .collect();
        // At most the default transfer-max-steps; the controller's steps
        // come first.
        let case = walk;
        assert!(!by.is_empty() && by.len() <= 10, "{case}: {by:?}");
        assert!(
            by.iter().all(|b| *b == "controller" || *b == "search"),
            "{case}: {by:?}"
        );
        let first_search = by.iter().position(|b| *b == "search").unwrap_or(by.len());
        assert!(
            by[first_search..].iter().all(|b| *b == "search"),
            "{case}: {by:?}"
        );
    }
    let report = std::fs::read_to_string(run_dir().join("report.md")).unwrap();
    for echo in [
        "`transfer-walk = \"controller\"`",
        "`crossing.evaluation = \"swing-foot-forward\"`",
        "`crossing.tie-break = \"first-generated\"`",
        "`crossing.crossed = \"both-feet-beyond\"`",
        "after walking toward the fence, standing from the start",
    ] {
        assert!(report.contains(echo), "report.md lacks {echo}");
    }
    let manifest = std::fs::read_to_string(run_dir().join("manifest.toml")).unwrap();
    for key in [
        "transfer-walk = \"controller\"",
        "tie-break = \"first-generated\"",
    ] {
        assert!(manifest.contains(key), "manifest.toml lacks {key}");
    }
    // Every code 0-9 of each pair, one row each.
    let codes = csv_rows(&run_dir().join("qualitative-codes.csv"));
    assert_eq!(codes[0], ["pair", "code", "u1_nm", "u2_nm", "u3_nm"]);
    assert_eq!((codes.len() - 1) % 10, 0);
}

#[test]
fn transfer_walk_search_walks_every_step_with_the_search() {
    let tmp = tempfile::tempdir().unwrap();
    let text = format!("{SMALL_MANIFEST}\n[qualitative]\ntransfer-walk = \"search\"\n");
    let manifest = write_file(tmp.path(), "search.toml", &text);
    let out = tmp.path().join("run");
    run_ok(&[
        "run",
        &manifest,
        "--workers",
        "0",
        "--only",
        "qualitative",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let rows = transfer_rows(&out);
    assert!(
        !rows.is_empty() && rows.iter().all(|(_, b)| b == "search"),
        "{rows:?}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("`transfer-walk = \"search\"`"));
}

/// A library of one two-step exemplar, independent of what a run finds.
fn one_exemplar() -> ExemplarLibrary {
    let w = Walker::at_origin(BipedState::at_rest([0.05, 0.1, 0.03, 0.1, -0.1]));
    let step = |gait: &str| ExemplarStep {
        gait: gait.into(),
        origin: 0,
        modifications: vec!["add(G,1)".into(), "lengthen(G)".into()],
        commands: vec![[0.1, 0.7, 0.0], [0.0, 0.657, 0.05]],
        states: vec![w, w, w],
    };
    ExemplarLibrary::new(
        0.04,
        vec![Exemplar {
            name: "strong-no-training/fence-4-mm".into(),
            case: "strong-no-training".into(),
            obstacle: "fence 4 mm".into(),
            terrain: Terrain {
                obstacles: vec![Obstacle {
                    kind: ObstacleKind::Wall,
                    x: 0.02,
                    height: 0.004,
                    width: 0.0,
                }],
            },
            beyond_x_m: 0.03,
            start: w,
            steps: vec![step("(9.5.5, 5.5.7)"), step("(5.5.5, 5.5.5)")],
        }],
    )
}

#[test]
fn a_run_writes_one_exemplar_per_crossing_and_show_lists_them() {
    let text = std::fs::read_to_string(run_dir().join("exemplars.toml")).unwrap();
    let lib = ExemplarLibrary::from_toml(&text).unwrap();
    // One exemplar per trial the table marks as crossed.
    let rows = csv_rows(&run_dir().join("qualitative.csv"));
    let crossed = rows[0].iter().position(|c| c == "crossed").unwrap();
    let n = rows[1..].iter().filter(|r| r[crossed] == "1").count();
    assert_eq!(lib.exemplars.len(), n);
    for x in &lib.exemplars {
        assert!(!x.steps.is_empty(), "{}", x.name);
        for s in &x.steps {
            assert_eq!(s.states.len(), s.commands.len() + 1, "{}", x.name);
        }
    }
    let out = run_ok(&["exemplars", "show", run_dir().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        stdout.lines().count(),
        lib.exemplars.len().max(1) + 1,
        "{stdout}"
    );
    for x in &lib.exemplars {
        assert!(
            stdout.lines().any(|l| l.starts_with(&x.name)),
            "{}: {stdout}",
            x.name
        );
    }
}

#[test]
fn show_lists_a_library_with_its_gaits_and_modifications() {
    let tmp = tempfile::tempdir().unwrap();
    write_file(tmp.path(), "exemplars.toml", &one_exemplar().to_toml());
    let out = run_ok(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    let l = lines[1];
    assert!(l.starts_with("strong-no-training/fence-4-mm"), "{l}");
    assert!(l.contains("fence 4 mm"), "{l}");
    assert!(l.contains("(9.5.5, 5.5.7) [add(G,1) lengthen(G)]"), "{l}");
    // 2 steps, 4 slices, 0.16 s.
    assert!(
        l.contains(" 2 ") && l.contains(" 4 ") && l.contains("0.16"),
        "{l}"
    );
}

#[test]
fn show_lists_the_teachers_exemplars_after_chapter_8s_and_a_broken_file_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    write_file(tmp.path(), "exemplars.toml", &one_exemplar().to_toml());
    let mut lib = one_exemplar();
    lib.exemplars[0].name = "teacher/step-up-10-mm-at-21.9-mm".into();
    lib.exemplars[0].case = "teacher".into();
    write_file(tmp.path(), "teacher-exemplars.toml", &lib.to_toml());
    let out = run_ok(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    let at = |prefix: &str| lines.iter().position(|l| l.starts_with(prefix));
    let (ch8, teacher, heading) = (
        at("strong-no-training/fence-4-mm").expect(&stdout),
        at("teacher/step-up-10-mm-at-21.9-mm").expect(&stdout),
        at("The teacher's").expect(&stdout),
    );
    assert!(ch8 < heading && heading < teacher, "{stdout}");

    write_file(tmp.path(), "teacher-exemplars.toml", "format = \"one\"\n");
    let out = run(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("teacher-exemplars.toml:1"), "{stderr}");
}

#[test]
fn a_missing_or_broken_exemplars_file_is_bad_input_naming_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("exemplars.toml"), "{stderr}");

    let good = one_exemplar().to_toml();
    // A wrong type: the line of the field is named.
    let line = good
        .lines()
        .position(|l| l.starts_with("beyond-x-m = "))
        .expect("a beyond-x-m line")
        + 1;
    write_file(
        tmp.path(),
        "exemplars.toml",
        &good.replacen("beyond-x-m = ", "beyond-x-m = \"x\" ", 1),
    );
    let out = run(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("exemplars.toml:{line}:")),
        "line {line}: {stderr}"
    );

    // A step with a state missing: the exemplar's name line is named.
    let mut short = one_exemplar();
    short.exemplars[0].steps[1].states.pop();
    let text = short.to_toml();
    let line = text.lines().position(|l| l.starts_with("name = ")).unwrap() + 1;
    write_file(tmp.path(), "exemplars.toml", &text);
    let out = run(&["exemplars", "show", tmp.path().to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("exemplars.toml:{line}:")),
        "line {line}: {stderr}"
    );
    assert!(stderr.contains("step 1"), "{stderr}");
}
