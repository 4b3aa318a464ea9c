//! Sweeps as users run them (issue 28): overrides on the command line,
//! `gaitfarm sweep` over a grid and seeds, and the stage cache shared
//! between runs.

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use tests::{SMALL_MANIFEST, assert_same_results, csv_rows, run, run_ok, write_file};

/// Two experiments of SMALL_MANIFEST: a few stages, a few seconds.
const ONLY: &str = "survival-time";

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_bad(args: &[&str], must_mention: &[&str]) -> String {
    let out = run(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    for m in must_mention {
        assert!(err.contains(m), "{err:?} should mention {m:?}");
    }
    err
}

#[test]
fn bad_overrides_are_one_line_naming_the_override_and_field_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("out");
    let cases: [(&str, &[&str]); 7] = [
        // unknown key
        (
            "survival-time.seriess=3",
            &["survival-time.seriess=3", "seriess"],
        ),
        ("nope.x=1", &["nope.x=1", "nope"]),
        // wrong type
        (
            "survival-time.series=abc",
            &[
                "survival-time.series=abc",
                "field `survival-time.series`",
                "invalid type",
            ],
        ),
        (
            "survival-time.series=1.5",
            &["field `survival-time.series`", "invalid type"],
        ),
        // out of range
        (
            "survival-time.series=0",
            &[
                "survival-time.series=0",
                "field `survival-time.series`",
                "must be",
            ],
        ),
        // through a value that is not a table
        ("seed.x=1", &["seed.x=1", "not a table"]),
        // not KEY=VALUE
        ("seed", &["override `seed`", "KEY=VALUE"]),
    ];
    for (o, mention) in cases {
        assert_bad(
            &["run", &manifest, o, "--out", s(&out), "--only", ONLY],
            mention,
        );
        assert!(!out.exists(), "{o}: something was written under --out");
    }
    // The same checks in a sweep, before any point runs.
    assert_bad(
        &[
            "sweep",
            &manifest,
            "survival-time.series=2,0",
            "--out",
            s(&out),
        ],
        &["survival-time.series=0", "must be"],
    );
    assert_bad(
        &[
            "sweep",
            &manifest,
            "survival-time.series=range(1,3,0)",
            "--out",
            s(&out),
        ],
        &["range(1,3,0)", "step"],
    );
    assert_bad(
        &[
            "sweep",
            &manifest,
            "seed=1,2",
            "--seeds",
            "1..2",
            "--out",
            s(&out),
        ],
        &["seed"],
    );
    assert!(!out.exists(), "a bad sweep wrote under --out");
}

#[test]
fn overrides_and_the_seed_are_recorded_in_the_resolved_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("out");
    run_ok(&[
        "run",
        &manifest,
        "survival-time.series=2",
        "--seed",
        "3",
        "--only",
        ONLY,
        "--out",
        s(&out),
        "--quiet",
        "--no-cache",
    ]);
    let text = fs::read_to_string(out.join("manifest.toml")).unwrap();
    assert!(
        text.starts_with("# override: survival-time.series=2\n# override: seed=3\n"),
        "{text}"
    );
    assert!(text.contains("\nseed = 3\n"), "{text}");
    // `--seed N` is the override `seed=N`: the same run.
    let same = tmp.path().join("same");
    run_ok(&[
        "run",
        &manifest,
        "survival-time.series=2",
        "seed=3",
        "--only",
        ONLY,
        "--out",
        s(&same),
        "--quiet",
        "--no-cache",
    ]);
    assert_same_results(&out, &same);
}

/// The one-by-one run of a sweep's point.
fn single(manifest: &str, overrides: &[&str], out: &Path) {
    let mut args = vec!["run", manifest];
    args.extend_from_slice(overrides);
    args.extend([
        "--only",
        ONLY,
        "--out",
        s(out),
        "--quiet",
        "--no-cache",
        "-w",
        "2",
    ]);
    run_ok(&args);
}

#[test]
fn a_sweep_of_two_by_two_points_and_two_seeds_is_the_eight_runs_made_one_by_one() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let sweep = tmp.path().join("sweep");
    let cache = tmp.path().join("cache");
    let args = [
        "sweep",
        &manifest,
        "survival-time.series=2,3",
        "survival-time.tests-per-series=range(10,14,2)",
        "--seeds",
        "1..2",
        "--only",
        ONLY,
        "--out",
        s(&sweep),
        "--cache",
        s(&cache),
        "-w",
        "2",
        "--plot",
        "survival-time/params_at_0",
    ];
    let done = run(&args);
    assert!(done.status.success(), "{}", stderr(&done));
    let listed = fs::read_to_string(sweep.join("sweep.toml")).unwrap();
    let mut n = 0;
    for series in ["2", "3"] {
        for tests in ["10", "12"] {
            for seed in ["1", "2"] {
                n += 1;
                let name = format!(
                    "seed={seed},survival-time.series={series},survival-time.tests-per-series={tests}"
                );
                assert!(
                    listed.contains(&format!("\"{name}\"")),
                    "{name} not in {listed}"
                );
                let one = tmp.path().join(format!("one-{n}"));
                single(
                    &manifest,
                    &[
                        &format!("survival-time.series={series}"),
                        &format!("survival-time.tests-per-series={tests}"),
                        &format!("seed={seed}"),
                    ],
                    &one,
                );
                assert_same_results(&one, &sweep.join(&name));
            }
        }
    }
    // One tidy row per point of the grid and metric, the seeds' spread.
    let rows = csv_rows(&sweep.join("sweep.csv"));
    let header = &rows[0];
    assert_eq!(
        header[..3],
        [
            "survival-time.series",
            "survival-time.tests-per-series",
            "experiment"
        ]
    );
    assert!(header.contains(&"ci95_lo".to_owned()) && header.contains(&"seeds".to_owned()));
    let seeds = header.iter().position(|h| h == "seeds").unwrap();
    let metrics = rows[1..]
        .iter()
        .filter(|r| r[0] == "2" && r[1] == "10")
        .count();
    assert!(metrics > 0);
    assert_eq!(rows.len() - 1, 4 * metrics, "{rows:?}");
    assert!(rows[1..].iter().all(|r| r[seeds] == "2"), "{rows:?}");
    for key in ["survival-time_series", "survival-time_tests-per-series"] {
        let svg = sweep.join(format!("figures/survival-time_params_at_0-by-{key}.svg"));
        assert!(svg.is_file(), "{} missing", svg.display());
    }
    // `gaitfarm compare` reads the sweep's directory: its eight runs.
    let compared = run_ok(&["compare", s(&sweep)]);
    let text = String::from_utf8_lossy(&compared.stdout);
    assert!(text.contains("8 runs") || text.contains(" 8 "), "{text}");
    // Started again, the sweep resumes: every point is complete, skipped.
    let again = run(&args);
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(
        stderr(&again).matches("complete, skipped").count(),
        8,
        "{}",
        stderr(&again)
    );
    // Another sweep on the same directory is refused.
    assert_bad(
        &[
            "sweep",
            &manifest,
            "survival-time.series=2,4",
            "--only",
            ONLY,
            "--out",
            s(&sweep),
            "--cache",
            s(&cache),
        ],
        &["another sweep"],
    );
}

fn entries(cache: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for sub in fs::read_dir(cache.join("v1")).unwrap() {
        for f in fs::read_dir(sub.unwrap().path()).unwrap() {
            out.push(f.unwrap().path());
        }
    }
    out.sort();
    out
}

#[test]
fn a_second_run_reuses_the_cache_byte_for_byte_and_a_bad_entry_is_recomputed() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let cache = tmp.path().join("cache");
    let go = |name: &str| {
        let out = tmp.path().join(name);
        let done = run(&[
            "run",
            &manifest,
            "--only",
            ONLY,
            "--out",
            s(&out),
            "--cache",
            s(&cache),
            "-w",
            "0",
        ]);
        assert!(done.status.success(), "{}", stderr(&done));
        (out, stderr(&done))
    };
    let plain = tmp.path().join("plain");
    single(&manifest, &[], &plain);
    let (first, said) = go("first");
    assert!(!said.contains("reused from the cache"), "{said}");
    assert!(
        said.contains("cache: ") && said.contains("entries"),
        "{said}"
    );
    assert_same_results(&plain, &first);
    // Owner-only, as the iceoryx2 state.
    assert_eq!(
        fs::metadata(&cache).unwrap().permissions().mode() & 0o777,
        0o700
    );
    let stored = entries(&cache);
    assert!(stored.len() >= 2, "{stored:?}");
    for e in &stored {
        assert_eq!(
            fs::metadata(e).unwrap().permissions().mode() & 0o777,
            0o600,
            "{}",
            e.display()
        );
    }
    let (second, said) = go("second");
    assert!(
        said.contains(&format!(
            "reused from the cache: {} of {} stage(s)",
            stored.len(),
            stored.len()
        )),
        "{said}"
    );
    assert_same_results(&plain, &second);
    // A corrupted entry (one flipped byte) is caught by its checksum,
    // reported and computed again; a foreign one (another stage's file
    // under this key) likewise.
    let mut bytes = fs::read(&stored[0]).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    fs::write(&stored[0], &bytes).unwrap();
    let (third, said) = go("third");
    assert!(
        said.contains("is corrupted: its checksum does not match"),
        "{said}"
    );
    assert!(said.contains("computing stage"), "{said}");
    assert_same_results(&plain, &third);
    let k = stored.len();
    fs::copy(&stored[1], &stored[0]).unwrap();
    let (fourth, said) = go("fourth");
    assert!(said.contains("is foreign"), "{said}");
    assert!(
        said.contains(&format!("reused from the cache: {} of {k}", k - 1)),
        "{said}"
    );
    assert_same_results(&plain, &fourth);
    // An untrusted cache directory is bad input, as the iceoryx2 state is.
    let open = tmp.path().join("open");
    fs::create_dir(&open).unwrap();
    fs::set_permissions(&open, fs::Permissions::from_mode(0o777)).unwrap();
    let out = tmp.path().join("never");
    assert_bad(
        &[
            "run",
            &manifest,
            "--only",
            ONLY,
            "--out",
            s(&out),
            "--cache",
            s(&open),
        ],
        &["refusing this cache directory", "world-writable"],
    );
    assert!(!out.exists());
    // `gaitfarm cache prune` empties it.
    let pruned = run_ok(&["cache", "prune", "--max-size", "0", "--cache", s(&cache)]);
    assert!(String::from_utf8_lossy(&pruned.stdout).contains("0 entries, 0 B"));
}
