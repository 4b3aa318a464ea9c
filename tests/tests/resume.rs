//! A killed or interrupted coordinator loses nothing: its journal is
//! resumed and the results are byte-identical to a clean run's.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

use tests::{
    RESUMABLE_MANIFEST, assert_same_results, gaitfarm, run, run_ok, send_signal, wait_until,
    write_file,
};

/// The journal of the long stage of `RESUMABLE_MANIFEST`.
const JOURNAL: &str = ".gaitfarm/journal/survival-time__tests.log";
const PATIENCE: Duration = Duration::from_secs(120);

/// A clean run of `RESUMABLE_MANIFEST`, shared by the tests of this file,
/// and the manifest's path (a resumed run must be given the same path, as
/// the report names it).
fn clean() -> &'static (tempfile::TempDir, PathBuf, String) {
    static CLEAN: OnceLock<(tempfile::TempDir, PathBuf, String)> = OnceLock::new();
    CLEAN.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let manifest = write_file(tmp.path(), "resumable.toml", RESUMABLE_MANIFEST);
        let out = tmp.path().join("clean");
        run_ok(&[
            "run",
            &manifest,
            "--workers",
            "0",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        (tmp, out, manifest)
    })
}

fn manifest() -> &'static str {
    &clean().2
}

/// Starts a run of `RESUMABLE_MANIFEST` into `out`.
fn start(out: &Path, workers: &str) -> Child {
    gaitfarm(&[
        "run",
        manifest(),
        "--workers",
        workers,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ])
    .stderr(Stdio::piped())
    .spawn()
    .unwrap()
}

/// SIGKILLs the run and reaps it.
fn kill(mut child: Child) {
    child.kill().unwrap();
    child.wait().unwrap();
}

/// `gaitfarm run --resume OUT --workers N --quiet`, which must succeed.
fn resume(out: &Path, workers: &str) {
    run_ok(&[
        "run",
        "--resume",
        out.to_str().unwrap(),
        "--workers",
        workers,
        "--quiet",
    ]);
}

fn journal_len(out: &Path) -> u64 {
    fs::metadata(out.join(JOURNAL)).map_or(0, |m| m.len())
}

/// Waits until the long stage's journal holds some records (the header is
/// about 150 bytes; the test asserts the run was not finished by then).
fn wait_for_records(out: &Path, child: &mut Child) {
    wait_until(PATIENCE, "journaled records", || {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be interrupted"
        );
        journal_len(out) > 2000
    });
}

#[test]
fn a_coordinator_killed_mid_stage_resumes_to_identical_results() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("killed");
    let mut child = start(&out, "0");
    wait_for_records(&out, &mut child);
    kill(child);
    assert!(!out.join("summary.csv").exists());
    // A plain rerun into the directory resumes it.
    let again = run_ok(&[
        "run",
        manifest(),
        "--workers",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("resuming the partial run"), "{stderr}");
    assert_same_results(&clean().1, &out);
    // Every unit was journaled exactly once: the journal has the clean
    // run's length (records are the same, only their order differs).
    assert_eq!(journal_len(&out), journal_len(&clean().1));
}

#[test]
fn a_coordinator_killed_with_workers_resumes_to_identical_results() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("killed");
    let child = start(&out, "2");
    // Killed once the first stage is journaled and the second has begun.
    wait_until(PATIENCE, "the second stage", || out.join(JOURNAL).exists());
    kill(child);
    resume(&out, "2");
    assert_same_results(&clean().1, &out);
}

#[test]
fn a_corrupt_journal_tail_is_computed_again_not_used() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("corrupt");
    let mut child = start(&out, "0");
    wait_for_records(&out, &mut child);
    kill(child);
    // Flip a byte of the last whole record's output and leave a torn one
    // after it.
    let path = out.join(JOURNAL);
    let mut bytes = fs::read(&path).unwrap();
    let n = bytes.len();
    bytes[n - 3] ^= 0xff;
    bytes.extend_from_slice(&[40, 0, 0, 0, 1, 2, 3]);
    fs::write(&path, &bytes).unwrap();
    let again = run_ok(&["run", "--resume", out.to_str().unwrap(), "--workers", "0"]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("torn or corrupt tail"), "{stderr}");
    assert_same_results(&clean().1, &out);
    assert_eq!(journal_len(&out), journal_len(&clean().1));
}

#[test]
fn ctrl_c_keeps_the_journal_and_says_how_to_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("interrupted");
    let mut child = start(&out, "0");
    wait_for_records(&out, &mut child);
    send_signal(child.id(), "INT");
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("gaitfarm run --resume {}", out.display())),
        "{stderr}"
    );
    assert!(journal_len(&out) > 2000);
    resume(&out, "0");
    assert_same_results(&clean().1, &out);
}

#[test]
fn a_partial_run_of_another_manifest_is_refused_and_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("partial");
    let mut child = start(&out, "0");
    wait_for_records(&out, &mut child);
    kill(child);
    let journal = fs::read(out.join(JOURNAL)).unwrap();
    let other = write_file(
        tmp.path(),
        "other.toml",
        &RESUMABLE_MANIFEST.replace("seed = 7", "seed = 8"),
    );
    let refused = run(&[
        "run",
        &other,
        "--workers",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    for name in ["resumable.toml", "other.toml", "--resume", "--force"] {
        assert!(stderr.contains(name), "{stderr:?} should name {name}");
    }
    assert_eq!(
        fs::read(out.join(JOURNAL)).unwrap(),
        journal,
        "the partial run was touched"
    );
    // --resume finishes the original run.
    resume(&out, "0");
    assert_same_results(&clean().1, &out);
}
