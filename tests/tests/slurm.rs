//! The same manifest through a real Slurm cluster, 3 shards per stage,
//! gives byte for byte what one machine gives; a failed shard is reported
//! with the command that reruns it, and that command completes the run; a
//! stage that runs in rounds extends the chain round by round, and the
//! stage after it waits for its last round.
//!
//! Gated: runs only with `GAITFARM_SLURM_TEST=1` and a cluster reachable
//! through `SLURM_CONF` (`scripts/slurm-local.sh start` makes one; `.ci/run`
//! does both).

use std::fs;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use tests::{SMALL_MANIFEST, assert_same_results, run_ok, wait_until, write_file};

/// A whole chain takes about 10 s on a fresh single-node cluster.
const PATIENCE: Duration = Duration::from_secs(240);

fn enabled() -> bool {
    if std::env::var_os("GAITFARM_SLURM_TEST").is_some_and(|v| v == "1") {
        return true;
    }
    eprintln!("skipped: set GAITFARM_SLURM_TEST=1 (with a cluster, see scripts/slurm-local.sh)");
    false
}

/// `gaitfarm slurm MANIFEST --shards 3 --out OUT --workers 0 ARGS`.
fn slurm(manifest: &str, out: &Path, args: &[&str]) -> std::process::Output {
    let mut all = vec![
        "slurm",
        manifest,
        "--shards",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--workers",
        "0",
    ];
    all.extend_from_slice(args);
    run_ok(&all)
}

/// Waits until the run in `out` is complete; panics with the failures if
/// a task fails first.
fn wait_complete(out: &Path) {
    wait_until(PATIENCE, "the Slurm chain", || {
        if let Ok(failed) = fs::read_to_string(out.join("slurm/failed.log")) {
            panic!("a task failed:\n{failed}");
        }
        out.join("run-complete").exists()
    });
}

/// The single-machine run of SMALL_MANIFEST, given the same manifest path.
fn reference(tmp: &Path, manifest: &str) -> std::path::PathBuf {
    let out = tmp.join("one-machine");
    run_ok(&[
        "run",
        manifest,
        "--workers",
        "0",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    out
}

#[test]
fn a_sharded_slurm_chain_gives_the_single_machine_bytes() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let one = reference(tmp.path(), &manifest);
    let out = tmp.path().join("cluster");
    let listed = String::from_utf8_lossy(&run_ok(&["stages", &manifest]).stdout).into_owned();
    let stages = listed.lines().count();
    // Submitted at once: up to the first stage in rounds, whose gathers
    // submit the rest.
    let upfront = listed
        .lines()
        .position(|l| l.contains("(rounds:"))
        .map_or(stages, |i| i + 1);
    let submitted = slurm(&manifest, &out, &["--submit"]);
    let jobs = String::from_utf8_lossy(&submitted.stdout);
    assert_eq!(
        jobs.lines().count(),
        2 * upfront,
        "per stage an array and a gather: {jobs}"
    );
    wait_complete(&out);
    assert_same_results(&one, &out);
    // Every round of a stage in rounds is one more array and gather.
    let taken =
        String::from_utf8_lossy(&run_ok(&["stages", "--out", out.to_str().unwrap()]).stdout)
            .lines()
            .filter_map(|l| {
                let rounds = l.split_once("this run: ")?.1.split_whitespace().next()?;
                rounds.parse::<usize>().ok()
            })
            .collect::<Vec<_>>();
    let passes = stages + taken.iter().map(|r| r - 1).sum::<usize>();
    let all = fs::read_to_string(out.join("slurm/jobs.txt")).unwrap();
    assert_eq!(all.lines().count(), 2 * passes, "{all}");
    let logs = fs::read_dir(out.join("slurm/logs")).unwrap().count();
    assert_eq!(logs, passes * (3 + 1), "a log per task and per gather");
}

#[test]
fn a_failed_shard_is_named_with_the_command_that_reruns_it() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let one = reference(tmp.path(), &manifest);
    let out = tmp.path().join("cluster");
    slurm(&manifest, &out, &[]);
    // Shard 1 of the last stage cannot take its journal's lock: it fails.
    let journal = out.join(".gaitfarm/journal/survival-time__tests.shard-1-of-3.log");
    fs::write(&journal, b"").unwrap();
    let mut holder: Child = Command::new("flock")
        .args([
            "--nonblock",
            "--no-fork",
            journal.to_str().unwrap(),
            "sleep",
            "600",
        ])
        .spawn()
        .expect("running flock (util-linux)");
    std::thread::sleep(Duration::from_millis(200));
    let submit = Command::new("bash")
        .arg(out.join("slurm/submit.sh"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(submit.success());
    let failed = out.join("slurm/failed.log");
    wait_until(PATIENCE, "the failure report", || failed.exists());
    holder.kill().unwrap();
    holder.wait().unwrap();
    let report = fs::read_to_string(&failed).unwrap();
    assert_eq!(report.lines().count(), 1, "{report}");
    assert!(
        report.contains("stage survival-time/tests shard 1/3 failed"),
        "{report}"
    );
    let rerun = report
        .split_once("with: ")
        .and_then(|(_, r)| r.split_once(" (several"))
        .map(|(command, _)| command)
        .unwrap_or_else(|| panic!("no rerun command in {report}"));
    fs::remove_file(&failed).unwrap();
    let status = Command::new("bash")
        .args(["-c", rerun])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success(), "{rerun}");
    wait_complete(&out);
    assert_same_results(&one, &out);
}

/// The hidden `diagnostics` experiment: a stage in rounds (the last of them
/// with 0 units), then a stage that reads its last round.
const ROUNDS_MANIFEST: &str = r#"
seed = 5
experiments = ["diagnostics"]

[diagnostics.converge]
numbers = 24
settle-rounds = 1
"#;

#[test]
fn a_chain_with_a_stage_in_rounds_extends_itself_to_the_single_machine_bytes() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "rounds.toml", ROUNDS_MANIFEST);
    let one = reference(tmp.path(), &manifest);
    let out = tmp.path().join("cluster");
    let submitted = slurm(&manifest, &out, &["--submit"]);
    let jobs = String::from_utf8_lossy(&submitted.stdout);
    // Up to round 1's gather, which submits what follows it.
    assert_eq!(
        jobs.lines().count(),
        2,
        "round 1's array and gather: {jobs}"
    );
    assert!(
        jobs.contains("diagnostics__converge.gather.sbatch:round-1"),
        "{jobs}"
    );
    wait_complete(&out);
    assert_same_results(&one, &out);
    let marker = fs::read_to_string(out.join(".gaitfarm/gathered/diagnostics__converge")).unwrap();
    let rounds: usize = marker
        .lines()
        .find_map(|l| l.strip_prefix("rounds "))
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(rounds >= 4, "{rounds}");
    // Every round's array and gather, then the stage after it.
    let all = fs::read_to_string(out.join("slurm/jobs.txt")).unwrap();
    assert_eq!(all.lines().count(), 2 * rounds + 2, "{all}");
    for r in 1..=rounds {
        assert!(all.contains(&format!("array.sbatch:round-{r} ")), "{all}");
        assert!(all.contains(&format!("gather.sbatch:round-{r} ")), "{all}");
    }
    let logs: Vec<String> = fs::read_dir(out.join("slurm/logs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(logs.len(), rounds * (3 + 1) + 3 + 1, "{logs:?}");
    assert!(
        logs.iter()
            .any(|l| l == &format!("00-diagnostics__converge.array.round-{rounds}.shard-2.log")),
        "{logs:?}"
    );
}

#[test]
fn a_failed_shard_of_a_round_reruns_and_the_chain_goes_on() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "rounds.toml", ROUNDS_MANIFEST);
    let one = reference(tmp.path(), &manifest);
    let out = tmp.path().join("cluster");
    slurm(&manifest, &out, &[]);
    // Shard 1 of round 2 cannot take its journal's lock: it fails.
    let journal = out.join(".gaitfarm/journal/diagnostics__converge.round-2.shard-1-of-3.log");
    fs::write(&journal, b"").unwrap();
    let mut holder: Child = Command::new("flock")
        .args([
            "--nonblock",
            "--no-fork",
            journal.to_str().unwrap(),
            "sleep",
            "600",
        ])
        .spawn()
        .expect("running flock (util-linux)");
    std::thread::sleep(Duration::from_millis(200));
    let submit = Command::new("bash")
        .arg(out.join("slurm/submit.sh"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(submit.success());
    let failed = out.join("slurm/failed.log");
    wait_until(PATIENCE, "the failure report", || failed.exists());
    holder.kill().unwrap();
    holder.wait().unwrap();
    let report = fs::read_to_string(&failed).unwrap();
    assert_eq!(report.lines().count(), 1, "{report}");
    assert!(
        report.contains("stage diagnostics/converge round 2 shard 1/3 failed"),
        "{report}"
    );
    assert!(report.contains("array.round-2.shard-1.log"), "{report}");
    let rerun = report
        .split_once("with: ")
        .and_then(|(_, r)| r.split_once(" (several"))
        .map(|(command, _)| command)
        .unwrap_or_else(|| panic!("no rerun command in {report}"));
    fs::remove_file(&failed).unwrap();
    let status = Command::new("bash")
        .args(["-c", rerun])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success(), "{rerun}");
    wait_complete(&out);
    assert_same_results(&one, &out);
}

/// `--seed` reaches every task of the chain, and a sweep of chapter 10
/// (the small manifest with a few `course-sweep` courses) runs through
/// `gaitfarm slurm` unchanged: the chain gives the single machine's bytes
/// for the same seed.
#[test]
fn a_seeded_sweep_through_slurm_gives_the_single_machine_bytes_of_that_seed() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let text = format!(
        "{SMALL_MANIFEST}\n[course-sweep]\ncourses = 2\nspacings-m = [0.06, 0.09]\n\
         heights-m = [0.01]\n"
    );
    let manifest = write_file(tmp.path(), "sweep.toml", &text);
    let one = tmp.path().join("one-machine");
    let only = ["--only", "course-sweep", "--seed", "3"];
    let mut args = vec!["run", &manifest, "--workers", "0", "--quiet", "--out"];
    args.push(one.to_str().unwrap());
    args.extend_from_slice(&only);
    run_ok(&args);
    let out = tmp.path().join("cluster");
    let mut submit = vec!["--submit"];
    submit.extend_from_slice(&only);
    slurm(&manifest, &out, &submit);
    wait_complete(&out);
    assert_same_results(&one, &out);
    assert!(out.join("course-sweep.csv").exists());
    let resolved = fs::read_to_string(out.join("manifest.toml")).unwrap();
    assert!(
        resolved.lines().any(|l| l.trim() == "seed = 3"),
        "the chain's manifest has the seed given: {resolved}"
    );
}

/// `gaitfarm slurm` takes a sweep's arguments: each point its own chain,
/// all in one submission; `gaitfarm sweep` with the same arguments then
/// finds every point complete and writes sweep.csv, and each point is the
/// bytes of its run made on one machine.
#[test]
fn a_sweep_through_slurm_is_one_chain_per_point() {
    if !enabled() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("sweep");
    let axes = [
        "survival-time.series=2,3",
        "--seeds",
        "1..2",
        "--only",
        "survival-time",
    ];
    let submitted = slurm(&manifest, &out, &[&axes[..], &["--submit"]].concat());
    assert!(!submitted.stdout.is_empty());
    let points = [
        "seed=1,survival-time.series=2",
        "seed=2,survival-time.series=2",
        "seed=1,survival-time.series=3",
        "seed=2,survival-time.series=3",
    ];
    for p in points {
        wait_complete(&out.join(p));
    }
    let mut args = vec!["sweep", &manifest];
    args.extend_from_slice(&axes);
    args.extend(["--out", out.to_str().unwrap(), "--no-cache"]);
    let swept = run_ok(&args);
    assert_eq!(
        String::from_utf8_lossy(&swept.stderr)
            .matches("complete, skipped")
            .count(),
        4
    );
    assert!(out.join("sweep.csv").is_file());
    let one = tmp.path().join("one");
    run_ok(&[
        "run",
        &manifest,
        "survival-time.series=3",
        "seed=2",
        "--only",
        "survival-time",
        "--workers",
        "0",
        "--out",
        one.to_str().unwrap(),
        "--quiet",
    ]);
    assert_same_results(&one, &out.join(points[3]));
}
