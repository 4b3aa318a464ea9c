//! The farm under faults, through the real binaries: poisoned and hung
//! units, a worker of another protocol version, two runs at once, a worker
//! and a coordinator killed with SIGKILL. Plus the fault soak, gated by
//! `GAITFARM_SOAK=1` (many random kills, each run compared with a clean one).

use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use tests::procs::{self, files_of_run, kill9, workers_of};
use tests::{SMALL_MANIFEST, csv_rows, deterministic_files, gaitfarm, run, write_file};

/// The experiments the run-based fault tests use: chapter 5 and the start
/// positions, cheap enough that the tests stay fast whatever the science
/// of later chapters costs.
const ONLY: &str = "operator-subspaces,lookup-table,survival-time,start-positions";

/// SMALL_MANIFEST with enough units that a run takes a few seconds on two
/// workers, so that a kill lands mid-run.
fn long_manifest() -> String {
    SMALL_MANIFEST
        .replace("tests = 60", "tests = 8000")
        .replace("states = 50", "states = 8000")
        .replace("range-tests = 60", "range-tests = 8000")
}

fn run_args<'a>(manifest: &'a str, out: &'a Path, workers: &'a str) -> Vec<&'a str> {
    vec![
        "run",
        manifest,
        "--workers",
        workers,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--only",
        ONLY,
    ]
}

fn spawn(args: &[&str]) -> Child {
    gaitfarm(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting gaitfarm")
}

/// Waits for `child` at most `timeout`, killing it (and failing) past that.
fn finish(mut child: Child, timeout: Duration) -> Output {
    let deadline = Instant::now() + timeout;
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "gaitfarm still running after {timeout:?}:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "gaitfarm failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The files of `dir` that differ from the clean run in `reference`.
fn differences(reference: &Path, dir: &Path) -> Vec<PathBuf> {
    let mut differ: Vec<PathBuf> = deterministic_files(reference)
        .into_iter()
        .filter(|f| std::fs::read(f).ok() != std::fs::read(dir.join(f.file_name().unwrap())).ok())
        .collect();
    if deterministic_files(dir).len() != deterministic_files(reference).len() {
        differ.push(dir.to_owned());
    }
    differ
}

fn restarts(dir: &Path) -> u64 {
    csv_rows(&dir.join("workers.csv"))[1..]
        .iter()
        .map(|r| r[4].parse::<u64>().unwrap())
        .sum()
}

/// `gaitfarm diagnostics` over 40 units of 8 bytes, poisoned as asked.
fn diagnostics(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "diagnostics",
        "--units",
        "40",
        "--payload",
        "8",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    finish(spawn(&args), Duration::from_secs(60))
}

/// A poisoned run exits 1 with the units in failures.csv, and every other
/// unit's output equals a clean in-process run's.
fn check_poisoned(fault: &str, extra: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let clean = tmp.path().join("clean");
    assert_ok(&diagnostics(&clean, &["--workers", "0"]));
    let bad = tmp.path().join(fault);
    let mut args = vec!["--workers", "2", "--poison", "3,31", "--fault", fault];
    args.extend_from_slice(extra);
    let out = diagnostics(&bad, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr
            .lines()
            .last()
            .unwrap()
            .contains("failed on every attempt"),
        "{stderr}"
    );
    let failures = csv_rows(&bad.join("failures.csv"));
    assert_eq!(failures[0], ["stage", "unit", "attempts", "error"]);
    let units: Vec<(&str, &str, &str)> = failures[1..]
        .iter()
        .map(|r| (r[0].as_str(), r[1].as_str(), r[2].as_str()))
        .collect();
    assert_eq!(
        units,
        [
            ("diagnostics/faulty", "3", "3"),
            ("diagnostics/faulty", "31", "3")
        ]
    );
    let expected: Vec<Vec<String>> = csv_rows(&clean.join("outputs.csv"))
        .into_iter()
        .filter(|r| r[0] != "3" && r[0] != "31")
        .collect();
    assert_eq!(csv_rows(&bad.join("outputs.csv")), expected);
}

#[test]
fn a_unit_that_aborts_every_worker_is_recorded_and_the_rest_complete() {
    check_poisoned("abort", &["--batch-size", "8"]);
}

#[test]
fn a_unit_that_panics_is_recorded_and_the_rest_complete() {
    check_poisoned("panic", &["--batch-size", "8"]);
}

#[test]
fn a_hung_unit_is_killed_at_its_deadline_and_recorded() {
    check_poisoned("hang", &["--batch-size", "2", "--unit-deadline-s", "0.8"]);
}

#[test]
fn a_worker_of_another_protocol_version_is_one_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    let child = gaitfarm(&run_args(&manifest, &out, "1"))
        .env("GAITFARM_WORKER_FAKE_VERSION", "99")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let done = finish(child, Duration::from_secs(30));
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(1), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        errors[0].contains("protocol version 99")
            && errors[0].contains(&format!("version {}", protocol::PROTOCOL_VERSION)),
        "{stderr}"
    );
    assert!(!out.join("run-complete").exists());
}

#[test]
fn two_runs_at_once_match_a_clean_run() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let clean = tmp.path().join("clean");
    assert_ok(&run(&run_args(&manifest, &clean, "0")));
    let dirs = [tmp.path().join("a"), tmp.path().join("b")];
    let children: Vec<Child> = dirs
        .iter()
        .map(|d| spawn(&run_args(&manifest, d, "1")))
        .collect();
    for (child, dir) in children.into_iter().zip(&dirs) {
        assert_ok(&finish(child, Duration::from_secs(60)));
        assert_eq!(differences(&clean, dir), Vec::<PathBuf>::new());
    }
}

#[test]
fn a_worker_killed_mid_run_changes_no_byte_and_is_restarted() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "long.toml", &long_manifest());
    let clean = tmp.path().join("clean");
    assert_ok(&run(&run_args(&manifest, &clean, "0")));
    let out = tmp.path().join("killed");
    let child = spawn(&run_args(&manifest, &out, "2"));
    let workers = workers_of(child.id(), 2, Duration::from_secs(20)).expect("two workers");
    std::thread::sleep(Duration::from_millis(300));
    assert!(kill9(workers[0]), "worker {} was gone already", workers[0]);
    let done = finish(child, Duration::from_secs(60));
    assert_ok(&done);
    assert!(
        String::from_utf8_lossy(&done.stderr).contains("restarting it"),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    assert_eq!(differences(&clean, &out), Vec::<PathBuf>::new());
    assert!(restarts(&out) >= 1, "workers.csv shows no restart");
}

/// A manifest of one long stage (survival-time, 60,000 runs of ~100 µs)
/// whose workers count as hung after 2 s of silence. Guided scheduling
/// cuts its first batches at thousands of units: a deadline per batch
/// would be hours.
const STALL_MANIFEST: &str = r#"
seed = 7
experiments = ["survival-time"]

[farm]
unit-deadline-s = 2.0

[survival-time]
series = 3
tests-per-series = 20000
"#;

#[test]
fn a_stopped_worker_is_replaced_after_its_deadline_and_changes_no_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "stall.toml", STALL_MANIFEST);
    let args = |out: &Path, workers: &'static str| -> Vec<String> {
        ["run", &manifest, "--workers", workers, "--quiet", "--out"]
            .iter()
            .map(|s| s.to_string())
            .chain([out.to_str().unwrap().to_owned()])
            .collect()
    };
    let clean = tmp.path().join("clean");
    let clean_args = args(&clean, "2");
    let started = Instant::now();
    assert_ok(&run(&clean_args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()));
    let work = started.elapsed();

    let out = tmp.path().join("stopped");
    let stopped_args = args(&out, "2");
    let started = Instant::now();
    let child = spawn(&stopped_args.iter().map(String::as_str).collect::<Vec<_>>());
    let workers = workers_of(child.id(), 2, Duration::from_secs(20)).expect("two workers");
    // Mid-stage: once the journal holds results.
    let journal = out.join(".gaitfarm/journal/survival-time__tests.log");
    tests::wait_until(Duration::from_secs(30), "the first results", || {
        std::fs::metadata(&journal).is_ok_and(|m| m.len() > 4096)
    });
    tests::send_signal(workers[0], "STOP");
    // Deadline and the work, with room for a loaded machine; a deadline
    // per batch (the old rule) would take far longer than this.
    let done = finish(child, work * 3 + Duration::from_secs(2 + 30));
    let took = started.elapsed();
    // The stopped worker was killed (SIGKILL ends a stopped process too);
    // if not, let it go before the temp dir goes.
    if procs::is_running(workers[0]) {
        tests::send_signal(workers[0], "CONT");
    }
    assert_ok(&done);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(stderr.contains("hung (sent nothing for"), "{stderr}");
    assert_eq!(differences(&clean, &out), Vec::<PathBuf>::new());
    assert!(restarts(&out) >= 1, "workers.csv shows no restart");
    eprintln!("clean run {work:?}, with a worker stopped {took:?}");
}

#[test]
fn workers_of_a_killed_coordinator_exit_and_its_files_are_cleaned() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "long.toml", &long_manifest());
    let out = tmp.path().join("killed");
    let mut child = spawn(&run_args(&manifest, &out, "2"));
    let workers = workers_of(child.id(), 2, Duration::from_secs(20)).expect("two workers");
    let run = procs::run_of_worker(workers[0]).expect("the worker's run");
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        !files_of_run(&run).is_empty(),
        "no files named {}*",
        run.file_prefix()
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let alive = procs::wait_for(Duration::from_secs(5), || {
        (!workers.iter().any(|&w| procs::is_running(w))).then_some(())
    });
    assert!(
        alive.is_some(),
        "workers {workers:?} outlived their coordinator by 5 s"
    );
    // The next run cleans up what the dead one left.
    let next = tmp.path().join("next");
    assert_ok(&diagnostics(&next, &["--workers", "1"]));
    assert_eq!(files_of_run(&run), Vec::<PathBuf>::new());
    assert!(!out.join("run-complete").exists());
}

/// A small xorshift generator: the soak needs no reproducible stream.
fn next(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

/// `GAITFARM_SOAK=1` (runs: `GAITFARM_SOAK_RUNS`, default 20): full runs of
/// the long manifest on 2 workers, each with 1 to 3 workers SIGKILLed at
/// random moments, each compared byte for byte with a clean run.
#[test]
fn fault_soak() {
    if std::env::var_os("GAITFARM_SOAK").is_none() {
        eprintln!("fault soak skipped: set GAITFARM_SOAK=1 to run it");
        return;
    }
    let runs: usize = std::env::var("GAITFARM_SOAK_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "long.toml", &long_manifest());
    let clean = tmp.path().join("clean");
    assert_ok(&run(&run_args(&manifest, &clean, "0")));
    let mut rng = 0x2545_f491_4f6c_dd1d_u64 ^ u64::from(std::process::id());
    let (mut kills, mut restarted, mut differing) = (0, 0, 0);
    for i in 0..runs {
        let out = tmp.path().join(format!("run{i}"));
        let child = spawn(&run_args(&manifest, &out, "2"));
        let wanted = 1 + next(&mut rng) % 3;
        let mut landed = 0;
        for _ in 0..wanted {
            std::thread::sleep(Duration::from_millis(50 + next(&mut rng) % 1000));
            let Some(workers) = workers_of(child.id(), 1, Duration::from_millis(500)) else {
                break;
            };
            let victim = workers[(next(&mut rng) as usize) % workers.len()];
            if kill9(victim) {
                landed += 1;
            }
        }
        let done = finish(child, Duration::from_secs(120));
        assert_ok(&done);
        kills += landed;
        restarted += restarts(&out);
        let diff = differences(&clean, &out);
        if !diff.is_empty() {
            differing += 1;
            eprintln!("run {i}: {diff:?} differ from the clean run");
        }
    }
    eprintln!(
        "fault soak: {runs} runs, {kills} workers killed, {restarted} restarts, {differing} runs with differences"
    );
    assert_eq!(differing, 0);
}
