//! Stages that run in rounds, as many as their data asks for: the hidden
//! `diagnostics` experiment's `diagnostics/converge` halves numbers until
//! they fall below a threshold (then takes one more round with nothing to
//! do, `settle-rounds = 1`, so every run also has a round of 0 units), and
//! `diagnostics/settled` reads the last round's numbers. In-process, on 2
//! workers, killed and resumed mid-rounds, or sharded round by round and
//! gathered, a run writes the same bytes.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use tests::{assert_same_results, csv_rows, gaitfarm, run, run_ok, wait_until, write_file};

/// 24 numbers; a round's units are the numbers still above the threshold.
const ROUNDS_MANIFEST: &str = r#"
seed = 5
experiments = ["diagnostics"]

[diagnostics.converge]
numbers = 24
settle-rounds = 1
"#;

const CONVERGE: &str = "diagnostics/converge";
const MARKER: &str = "(rounds: until it converges)";

fn run_into(manifest: &str, out: &Path, workers: &str) {
    run_ok(&[
        "run",
        manifest,
        "--workers",
        workers,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
}

/// What `gaitfarm stages --out DIR` says of the stage in rounds.
fn stages_line(out: &Path) -> String {
    let listed = run_ok(&["stages", "--out", out.to_str().unwrap()]);
    String::from_utf8_lossy(&listed.stdout)
        .lines()
        .find(|l| l.starts_with(CONVERGE))
        .unwrap_or_else(|| panic!("no {CONVERGE} in `stages --out`"))
        .to_owned()
}

/// The rounds the finished run in `out` took, from its gathered marker,
/// checked against `stages --out` and the report.
fn rounds_taken(out: &Path) -> u32 {
    let marker = fs::read_to_string(out.join(".gaitfarm/gathered/diagnostics__converge")).unwrap();
    let rounds: u32 = marker
        .lines()
        .find_map(|l| l.strip_prefix("rounds "))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no rounds in the marker: {marker}"));
    let s = if rounds == 1 { "" } else { "s" };
    assert_eq!(
        stages_line(out),
        format!("{CONVERGE} (rounds: until it converges; this run: {rounds} round{s})")
    );
    let report = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains(&format!("this run took {rounds} rounds")),
        "the report names the rounds taken"
    );
    rounds
}

/// A finished run's rounds: each round halved the numbers still above the
/// threshold, and the last one (settling) had no units and no journal.
fn check_rounds(out: &Path) -> u32 {
    let rounds = rounds_taken(out);
    assert!(rounds >= 4, "a few rounds at least: {rounds}");
    let rows = csv_rows(&out.join("diagnostics-converge.csv"));
    assert_eq!(rows[0], ["round", "number", "value"]);
    let last_halving = rows[1..]
        .iter()
        .map(|r| r[0].parse::<u32>().unwrap())
        .max()
        .unwrap();
    assert_eq!(last_halving, rounds - 1, "the last round had nothing to do");
    let journal = out.join(".gaitfarm/journal");
    for r in 1..rounds {
        assert!(
            fs::read_dir(&journal).unwrap().any(|e| e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(&format!("diagnostics__converge.round-{r}."))),
            "round {r} has a journal"
        );
        assert!(
            out.join(format!(
                ".gaitfarm/gathered/diagnostics__converge.round-{r}"
            ))
            .exists()
        );
    }
    let settled = csv_rows(&out.join("diagnostics-settled.csv"));
    assert_eq!(settled.len(), 1 + 24);
    assert!(settled[1..].iter().all(|r| r[2] == rounds.to_string()));
    rounds
}

#[test]
fn rounds_give_the_same_bytes_in_process_and_on_two_workers() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "rounds.toml", ROUNDS_MANIFEST);
    let zero = tmp.path().join("zero");
    let two = tmp.path().join("two");
    run_into(&manifest, &zero, "0");
    run_into(&manifest, &two, "2");
    assert_same_results(&zero, &two);
    let rounds = check_rounds(&zero);
    assert_eq!(check_rounds(&two), rounds);
    // How many rounds is the data's business: another seed takes another
    // number of them (seed 5: 11 rounds, seed 3: 9).
    let other = write_file(
        tmp.path(),
        "seed3.toml",
        &ROUNDS_MANIFEST.replace("seed = 5", "seed = 3"),
    );
    let three = tmp.path().join("seed-3");
    run_into(&other, &three, "0");
    assert_ne!(
        check_rounds(&three),
        rounds,
        "rounds that depend on the data"
    );
}

#[test]
fn stages_marks_a_stage_in_rounds() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "rounds.toml", ROUNDS_MANIFEST);
    let listed = run_ok(&["stages", &manifest]);
    assert_eq!(
        String::from_utf8_lossy(&listed.stdout),
        format!("{CONVERGE} {MARKER}\ndiagnostics/settled\n")
    );
    // A default run never runs the hidden experiment.
    let thesis = run_ok(&["stages"]);
    assert!(!String::from_utf8_lossy(&thesis.stdout).contains("diagnostics"));
}

/// Round `r`'s journal (whole-stage file) in `out`.
fn round_journal(out: &Path, r: u32) -> PathBuf {
    out.join(format!(
        ".gaitfarm/journal/diagnostics__converge.round-{r}.log"
    ))
}

#[test]
fn a_run_killed_mid_rounds_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    // Units that take tens of milliseconds, so that a round outlasts the
    // journal's first sync (0.5 s).
    let slow = ROUNDS_MANIFEST.replace("settle-rounds = 1", "settle-rounds = 1\nwork = 40000000");
    let manifest = write_file(tmp.path(), "slow.toml", &slow);
    let clean = tmp.path().join("clean");
    run_into(&manifest, &clean, "0");
    for workers in ["0", "2"] {
        let out = tmp.path().join(format!("killed-{workers}"));
        let mut child = gaitfarm(&[
            "run",
            &manifest,
            "--workers",
            workers,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
        // Mid-round 2: its journal holds some records (more than a header).
        let journal = round_journal(&out, 2);
        wait_until(Duration::from_secs(120), "round 2's first records", || {
            fs::metadata(&journal).is_ok_and(|m| m.len() > 400)
        });
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(
            !out.join(".gaitfarm/gathered/diagnostics__converge")
                .exists(),
            "killed before the stage's last round"
        );
        assert!(!out.join("run-complete").exists());
        run_ok(&[
            "run",
            "--resume",
            out.to_str().unwrap(),
            "--workers",
            workers,
            "--quiet",
        ]);
        assert_same_results(&clean, &out);
        assert_eq!(rounds_taken(&out), rounds_taken(&clean));
    }
}

/// `gaitfarm run MANIFEST --out OUT --stage STAGE [--round R] --shard K/N`.
fn shard(manifest: &str, out: &Path, stage: &str, round: Option<u32>, shard: &str) -> Vec<String> {
    let mut args = vec![
        "run".to_owned(),
        manifest.to_owned(),
        "--out".into(),
        out.to_str().unwrap().into(),
        "--workers".into(),
        "0".into(),
        "--stage".into(),
        stage.into(),
    ];
    if let Some(r) = round {
        args.extend(["--round".into(), r.to_string()]);
    }
    args.extend(["--shard".into(), shard.into(), "--quiet".into()]);
    args
}

fn run_args(args: &[String]) -> std::process::Output {
    run(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

fn ok_args(args: &[String]) {
    let out = run_args(args);
    assert!(
        out.status.success(),
        "gaitfarm {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Exit code 2 and one line of stderr containing `says`.
fn refused(out: &std::process::Output, says: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(says), "{says:?} not in: {stderr}");
}

#[test]
fn sharded_rounds_and_their_gathers_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "rounds.toml", ROUNDS_MANIFEST);
    let one = tmp.path().join("one");
    run_into(&manifest, &one, "0");
    let out = tmp.path().join("sharded");
    let dir = out.to_str().unwrap();
    // A stage in rounds needs its round; one that is not, none.
    refused(
        &run_args(&shard(&manifest, &out, CONVERGE, None, "0/3")),
        "runs in rounds; name the round with --round R",
    );
    refused(
        &run_args(&shard(
            &manifest,
            &out,
            "diagnostics/settled",
            Some(1),
            "0/3",
        )),
        "does not run in rounds",
    );
    // Only the round that comes next.
    refused(
        &run_args(&shard(&manifest, &out, CONVERGE, Some(2), "0/3")),
        "round 1 comes next",
    );
    // The stage after it waits for its last round.
    refused(
        &run_args(&shard(&manifest, &out, "diagnostics/settled", None, "0/3")),
        "has not been gathered",
    );
    let mut round = 1;
    loop {
        assert!(round <= 20, "the stage's own limit is 20 rounds");
        // In reverse, for a change.
        for k in ["2/3", "1/3", "0/3"] {
            ok_args(&shard(&manifest, &out, CONVERGE, Some(round), k));
        }
        refused(
            &run_args(&shard(&manifest, &out, CONVERGE, Some(round + 1), "0/3")),
            &format!("round {round} comes next"),
        );
        let r = round.to_string();
        run_ok(&[
            "gather", "--out", dir, "--stage", CONVERGE, "--round", &r, "--quiet",
        ]);
        if !stages_line(&out).contains("gathered so far") {
            break;
        }
        assert!(stages_line(&out).ends_with(&format!("round {} next)", round + 1)));
        round += 1;
    }
    let after = (round + 1).to_string();
    refused(
        &run(&[
            "gather", "--out", dir, "--stage", CONVERGE, "--round", &after,
        ]),
        &format!("its last round was round {round}"),
    );
    for k in ["0/3", "1/3", "2/3"] {
        ok_args(&shard(&manifest, &out, "diagnostics/settled", None, k));
    }
    run_ok(&[
        "gather",
        "--out",
        dir,
        "--stage",
        "diagnostics/settled",
        "--quiet",
    ]);
    assert_same_results(&one, &out);
    assert_eq!(check_rounds(&out), round);
    assert_eq!(round, rounds_taken(&one));
}
