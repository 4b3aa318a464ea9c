//! Every kind of bad input of issue 6: one line naming what is wrong (the
//! file, line and field for a manifest), exit code 2, nothing written.

use std::path::Path;

use tests::{RESUMABLE_MANIFEST, gaitfarm, write_file};

/// Runs `gaitfarm run ARGS --out OUT` (with `env`), and checks the bad-input
/// contract; returns stderr.
fn refused(args: &[&str], out: &Path, env: &[(&str, &str)], must_mention: &[&str]) -> String {
    let mut cmd = gaitfarm(args);
    cmd.args(["--out", out.to_str().unwrap()]);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let done = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr).into_owned();
    assert_eq!(done.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{args:?}: one line expected: {stderr}"
    );
    for m in must_mention {
        assert!(
            stderr.contains(m),
            "{args:?}: {stderr:?} should mention {m:?}"
        );
    }
    assert!(!out.exists(), "{args:?}: something was written under --out");
    stderr
}

#[test]
fn each_bad_manifest_names_its_file_line_and_field() {
    // (file, text, line, field or words the message must hold)
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "syntax.toml",
            "seed = 1\n[survival-time\nseries = 3\n",
            ":2:",
            "expected",
        ),
        (
            "unknown-key.toml",
            "seed = 1\n[lookup-table]\nstatez = 5\n",
            ":3:",
            "statez",
        ),
        (
            "unknown-table.toml",
            "seed = 1\n[survival-tim]\n",
            ":2:",
            "survival-tim",
        ),
        (
            "wrong-type.toml",
            "seed = 1\n[survival-time]\nseries = \"three\"\n",
            ":3:",
            "survival-time.series",
        ),
        (
            "negative-count.toml",
            "seed = 1\n[survival-time]\nseries = -3\n",
            ":3:",
            "survival-time.series",
        ),
        (
            "zero-count.toml",
            "seed = 1\n[lookup-table]\nstates = 0\n",
            ":3:",
            "lookup-table.states",
        ),
        (
            "inverted.toml",
            "seed = 1\n[environment]\nwall-height-m = [0.5, 0.1]\n",
            ":3:",
            "environment.wall-height-m",
        ),
        (
            "empty-interval.toml",
            "seed = 1\n[environment]\nwall-height-m = []\n",
            ":3:",
            "wall-height-m",
        ),
        (
            "nan.toml",
            "seed = 1\n[survival-time]\nthresholds = [0.5, nan]\n",
            ":3:",
            "survival-time.thresholds[1]",
        ),
        (
            "inf.toml",
            "seed = 1\n[operator-subspaces]\nthreshold = inf\n",
            ":3:",
            "operator-subspaces.threshold",
        ),
        (
            "unknown-transfer-walk.toml",
            "seed = 1\n[qualitative]\ntransfer-walk = \"walking\"\n",
            ":3:",
            "walking",
        ),
        (
            "unknown-tie-break.toml",
            "seed = 1\n[qualitative.crossing]\ntie-break = \"random\"\n",
            ":3:",
            "random",
        ),
        (
            "spacing-holds-no-obstacle.toml",
            "seed = 1\n[random-courses]\nspacing-m = 0\n",
            ":3:",
            "random-courses.spacing-m",
        ),
        (
            "wide-spacing-holds-no-obstacle.toml",
            "seed = 1\n[random-courses]\nwide-spacing-m = 0.02\n",
            ":3:",
            "random-courses.wide-spacing-m",
        ),
        (
            "unknown-terrain-walker-search.toml",
            "seed = 1\n[terrain-walker]\nsearch = \"blind\"\n",
            ":3:",
            "terrain-walker.search",
        ),
        (
            "rough-segments-inverted.toml",
            "seed = 1\n[rough-terrain]\nmin-segment-m = 0.05\n",
            ":3:",
            "rough-terrain.min-segment-m",
        ),
        ("float-seed.toml", "seed = 1.5\n", ":1:", "seed"),
        ("string-seed.toml", "seed = \"1991\"\n", ":1:", "seed"),
        (
            "missing-seed.toml",
            "[survival-time]\nseries = 3\n",
            ":1:",
            "seed",
        ),
        (
            "unknown-experiment.toml",
            "seed = 1\nexperiments = [\"walking\"]\n",
            ":2:",
            "walking",
        ),
        (
            "too-many-states.toml",
            "seed = 1\n[lookup-table]\nstates = 100000000000\n",
            ":3:",
            "10000000",
        ),
        (
            "too-many-tests.toml",
            "seed = 1\n[survival-time]\nseries = 10000\ntests-per-series = 1000000\n",
            ":4:",
            "at most 10,000,000",
        ),
    ];
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    for (name, text, line, field) in cases {
        let path = write_file(tmp.path(), name, text);
        refused(
            &["run", &path, "--workers", "0"],
            &out,
            &[],
            &[name, line, field],
        );
    }
}

#[test]
fn bad_command_lines_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "ok.toml", RESUMABLE_MANIFEST);
    let out = tmp.path().join("out");
    refused(
        &["run", "/nonexistent/m.toml"],
        &out,
        &[],
        &["/nonexistent/m.toml", "cannot read"],
    );
    refused(
        &["run", &manifest, "--only", "walking"],
        &out,
        &[],
        &["--only", "walking"],
    );
    refused(&["run", &manifest, "--only", ""], &out, &[], &["--only"]);
    refused(
        &["run", &manifest, "--workers", "100000"],
        &out,
        &[],
        &["--workers", "1024"],
    );
    refused(
        &["run", &manifest, "--workers", "2"],
        &out,
        &[("GAITFARM_WORKER", "/nonexistent/gaitfarm-worker")],
        &["GAITFARM_WORKER", "/nonexistent/gaitfarm-worker"],
    );
    refused(
        &[
            "run",
            &manifest,
            "--stage",
            "walking/steps",
            "--shard",
            "0/2",
        ],
        &out,
        &[],
        &["walking/steps"],
    );
    let resume = tests::run(&["run", "--resume", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&resume.stderr);
    assert_eq!(resume.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no gaitfarm run to resume"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn an_out_that_is_a_file_or_cannot_be_written_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "ok.toml", RESUMABLE_MANIFEST);
    let file = std::path::PathBuf::from(write_file(tmp.path(), "a-file", "precious"));
    refused(
        &["run", &manifest],
        &file.join("sub"),
        &[],
        &["not a directory"],
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"precious");
    // Tests run as root here, for whom permission bits do not stop writes:
    // /proc refuses everyone.
    refused(
        &["run", &manifest],
        Path::new("/proc/gaitfarm-test/out"),
        &[],
        &["cannot write"],
    );
}
