//! Each user's runs are isolated: two users at once on one machine, a
//! planted state directory refused, and iceoryx2 failures (a full
//! `/dev/shm`, too few file descriptors) explained by what to do.
//!
//! The tests that need a second Unix user, `chown` or a private mount
//! namespace run only as root (`.ci/run` runs as root); elsewhere they say
//! that they were skipped.

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use tests::{SMALL_MANIFEST, assert_same_results, bin_dir, gaitfarm, run_ok, write_file};

/// Cheap experiments: the test is about the farm, not the science.
const ONLY: &str = "operator-subspaces,lookup-table,survival-time";

/// The second user the tests create when run as root.
const OTHER_USER: &str = "gaitfarm-test2";

fn is_root() -> bool {
    protocol::state::current_uid() == 0
}

fn skip(why: &str) {
    eprintln!("skipped: {why}");
}

/// The uid and gid of [`OTHER_USER`], created if missing (root only).
fn other_user() -> (u32, u32) {
    let id = |flag: &str| -> Option<u32> {
        let out = Command::new("id").args([flag, OTHER_USER]).output().ok()?;
        String::from_utf8_lossy(&out.stdout).trim().parse().ok()
    };
    if id("-u").is_none() {
        let status = Command::new("useradd")
            .args([
                "--system",
                "--no-create-home",
                "--shell",
                "/usr/sbin/nologin",
                OTHER_USER,
            ])
            .status()
            .expect("running useradd");
        // 9: it exists (another test created it meanwhile).
        assert!(
            status.success() || status.code() == Some(9),
            "useradd {OTHER_USER}: {status}"
        );
    }
    (
        id("-u").expect("uid of the test user"),
        id("-g").expect("gid of the test user"),
    )
}

fn run_args(manifest: &str, out: &Path, workers: &str) -> Vec<String> {
    [
        "run",
        manifest,
        "--workers",
        workers,
        "--quiet",
        "--only",
        ONLY,
        "--out",
        out.to_str().unwrap(),
    ]
    .map(str::to_owned)
    .to_vec()
}

fn wait(child: std::process::Child, what: &str) -> Output {
    let out = child.wait_with_output().expect("waiting for gaitfarm");
    assert!(
        out.status.success(),
        "{what}: gaitfarm failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn two_users_at_once_each_get_the_bytes_of_a_single_run() {
    if !is_root() {
        return skip("two users at once needs root to create the second user");
    }
    let (uid, gid) = other_user();
    assert!(
        bin_dir()
            .ancestors()
            .all(|d| std::fs::metadata(d).is_ok_and(|m| m.mode() & 0o005 == 0o005)),
        "the second user cannot reach {}",
        bin_dir().display()
    );
    let tmp = tempfile::tempdir().unwrap();
    std::fs::set_permissions(tmp.path(), PermissionsExt::from_mode(0o755)).unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let single = tmp.path().join("single");
    let single_args = run_args(&manifest, &single, "2");
    run_ok(&single_args.iter().map(String::as_str).collect::<Vec<_>>());

    let theirs_dir = tmp.path().join("theirs");
    std::fs::create_dir(&theirs_dir).unwrap();
    std::os::unix::fs::chown(&theirs_dir, Some(uid), Some(gid)).unwrap();
    let ours = tmp.path().join("ours");
    let theirs = theirs_dir.join("run");
    let mut other = gaitfarm(
        &run_args(&manifest, &theirs, "2")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    other
        .uid(uid)
        .gid(gid)
        .env_remove(protocol::state::XDG_RUNTIME_DIR)
        .env("HOME", &theirs_dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mine = gaitfarm(
        &run_args(&manifest, &ours, "2")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let theirs_child = other.spawn().unwrap();
    // Both farms are up at once: each sees only its own user's state.
    let their_state = PathBuf::from(format!("/tmp/gaitfarm-{uid}"));
    tests::wait_until(Duration::from_secs(30), "the second user's state", || {
        their_state.is_dir()
    });
    let meta = std::fs::symlink_metadata(&their_state).unwrap();
    assert!(meta.is_dir());
    assert_eq!(meta.uid(), uid);
    assert_eq!(meta.mode() & 0o777, 0o700, "{}", their_state.display());
    // Their segments carry their uid and are theirs alone.
    let shm = |owner: u32| -> Vec<(String, u32, u32)> {
        std::fs::read_dir("/dev/shm")
            .unwrap()
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let m = e.metadata().ok()?;
                (name.starts_with(&protocol::run::user_prefix(owner)))
                    .then(|| (name, m.uid(), m.mode() & 0o777))
            })
            .collect()
    };
    // Once a channel's segment exists, the node that made the node counter
    // owner-only (right after creating it) has been created.
    let deadline = Instant::now() + Duration::from_secs(30);
    let channel = |seen: &[(String, u32, u32)]| seen.iter().any(|(n, ..)| n.ends_with(".data"));
    while !channel(&shm(uid)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let seen = shm(uid);
    assert!(
        channel(&seen),
        "no /dev/shm segment of uid {uid} seen: {seen:?}"
    );
    for (name, owner, mode) in &seen {
        assert_eq!(*owner, uid, "{name}");
        assert_eq!(mode & 0o077, 0, "{name} is mode {mode:o}");
    }
    wait(mine, "the first user");
    wait(theirs_child, "the second user");
    assert_same_results(&single, &ours);
    assert_same_results(&single, &theirs);
}

/// `gaitfarm run --workers 1` with `XDG_RUNTIME_DIR` set to `runtime`.
fn run_with_runtime_dir(runtime: &Path, out: &Path) -> Output {
    let tmp = out.parent().unwrap();
    let manifest = write_file(tmp, "small.toml", SMALL_MANIFEST);
    gaitfarm(
        &run_args(&manifest, out, "1")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    )
    .env(protocol::state::XDG_RUNTIME_DIR, runtime)
    .output()
    .expect("starting gaitfarm")
}

/// A refusal: exit 2, one line naming the state directory and `reason`,
/// nothing written.
fn assert_refused(out: &Output, state: &Path, reason: &str, run_dir: &Path) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].contains(&state.display().to_string()) && lines[0].contains(reason),
        "{stderr}"
    );
    assert!(!run_dir.exists(), "{} was written", run_dir.display());
}

#[test]
fn a_planted_state_directory_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let runtime = tmp.path().join("runtime");
    std::fs::create_dir(&runtime).unwrap();
    std::fs::set_permissions(&runtime, PermissionsExt::from_mode(0o700)).unwrap();
    let state = runtime.join("gaitfarm");
    let out = tmp.path().join("run");

    // A symbolic link to somewhere else: refused, and nothing lands there.
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, &state).unwrap();
    assert_refused(
        &run_with_runtime_dir(&runtime, &out),
        &state,
        "symbolic link",
        &out,
    );
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
    std::fs::remove_file(&state).unwrap();

    // World-writable.
    std::fs::create_dir(&state).unwrap();
    std::fs::set_permissions(&state, PermissionsExt::from_mode(0o777)).unwrap();
    assert_refused(
        &run_with_runtime_dir(&runtime, &out),
        &state,
        "world-writable",
        &out,
    );

    // Another user's.
    if is_root() {
        std::fs::set_permissions(&state, PermissionsExt::from_mode(0o700)).unwrap();
        std::os::unix::fs::chown(&state, Some(65534), Some(65534)).unwrap();
        assert_refused(
            &run_with_runtime_dir(&runtime, &out),
            &state,
            "belongs to uid 65534",
            &out,
        );
    } else {
        skip("a state directory of another user needs root to chown");
    }

    // Once it is removed, gaitfarm makes its own, private one.
    std::fs::remove_dir(&state).unwrap();
    let done = run_with_runtime_dir(&runtime, &out);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let meta = std::fs::symlink_metadata(&state).unwrap();
    assert!(meta.is_dir());
    assert_eq!(meta.mode() & 0o777, 0o700);
}

/// The one error line of a failed run (exit 1).
fn error_line(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    let line = errors[0].to_owned();
    // Never iceoryx2's own enum variants.
    assert!(!line.contains("::"), "{line}");
    line
}

#[test]
fn a_full_dev_shm_is_named_with_the_remedy() {
    if !is_root() || Command::new("unshare").arg("--version").output().is_err() {
        return skip("a full /dev/shm is simulated in a private mount namespace (root, unshare)");
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    // A 64 KiB /dev/shm seen by this run alone.
    let script = "mount -t tmpfs -o size=64k tmpfs /dev/shm && exec \"$0\" \"$@\"";
    let mut cmd = Command::new("unshare");
    cmd.args(["--mount", "--propagation", "private", "sh", "-c", script])
        .arg(bin_dir().join("gaitfarm"))
        .args(run_args(&manifest, &out, "2"))
        .env_remove("CARGO")
        .env(tests::NO_CACHE.0, tests::NO_CACHE.1);
    let done = cmd.output().unwrap();
    let line = error_line(&done);
    assert!(
        line.contains("/dev/shm is full") && line.contains("--shm-size"),
        "{line}"
    );
}

#[test]
fn too_few_file_descriptors_are_named_with_the_remedy() {
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    let mut cmd = Command::new("sh");
    cmd.args(["-c", "ulimit -n 32 && exec \"$0\" \"$@\""])
        .arg(bin_dir().join("gaitfarm"))
        .args(run_args(&manifest, &out, "2"))
        .env_remove("CARGO")
        .env(tests::NO_CACHE.0, tests::NO_CACHE.1);
    let done = cmd.output().unwrap();
    let line = error_line(&done);
    assert!(
        line.contains("too many open files") && line.contains("ulimit -n"),
        "{line}"
    );
}
