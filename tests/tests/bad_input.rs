//! Bad input: one line naming the file, line and field; exit 2; nothing
//! written; nothing already there lost.

use tests::{SMALL_MANIFEST, run, run_ok, write_file};

fn assert_bad(args: &[&str], must_mention: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "one line expected: {stderr}"
    );
    for m in must_mention {
        assert!(stderr.contains(m), "{stderr:?} should mention {m:?}");
    }
    stderr
}

#[test]
fn a_malformed_manifest_names_file_line_and_field_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let cases = [
        (
            "unknown-key.toml",
            "seed = 1\n\n[survival-time]\nseries = 3\nseriess = 4\n",
            ":5",
            "seriess",
        ),
        (
            "wrong-type.toml",
            "seed = 1\n[model]\ndt-s = \"fast\"\n",
            ":3",
            "dt-s",
        ),
        (
            "out-of-range.toml",
            "seed = 1\n[lookup-table]\n\nstates = 0\n",
            ":4",
            "lookup-table.states",
        ),
        ("bad-seed.toml", "seed = 1.5\n", ":1", "seed"),
    ];
    for (name, text, line, field) in cases {
        let path = write_file(tmp.path(), name, text);
        assert_bad(
            &["run", &path, "--out", out.to_str().unwrap()],
            &[name, line, field],
        );
        assert!(!out.exists(), "{name}: something was written under --out");
    }
}

#[test]
fn a_missing_manifest_and_an_unknown_experiment_are_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    assert_bad(
        &["run", "/nonexistent/m.toml", "--out", out.to_str().unwrap()],
        &["/nonexistent/m.toml"],
    );
    assert_bad(
        &["run", "--only", "nope", "--out", out.to_str().unwrap()],
        &["--only", "nope"],
    );
    assert!(!out.exists());
}

#[test]
fn a_complete_run_is_left_alone_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    run_ok(&["run", &manifest, "--workers", "0", "--out", o, "--quiet"]);
    let summary = std::fs::read(out.join("summary.csv")).unwrap();
    std::fs::write(out.join("summary.csv"), b"precious").unwrap();
    assert_bad(
        &["run", &manifest, "--workers", "0", "--out", o, "--quiet"],
        &["--force"],
    );
    assert_eq!(std::fs::read(out.join("summary.csv")).unwrap(), b"precious");
    run_ok(&[
        "run",
        &manifest,
        "--workers",
        "0",
        "--out",
        o,
        "--quiet",
        "--force",
    ]);
    assert_eq!(std::fs::read(out.join("summary.csv")).unwrap(), summary);
}
