//! The iceoryx2 farm against the in-process executor, with real worker
//! processes (`gaitfarm-worker`, built by `ensure_worker_built` if needed).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Once;

use coordinator::exec::Executor;
use coordinator::exec::farm::{Farm, MAX_ATTEMPTS, UnitsFailed};
use coordinator::exec::inprocess::InProcess;
use experiments::manifest::FarmParams;
use experiments::stage::Prepared;
use experiments::stage::diagnostics::{ECHO, FAULTY, Fault, echo_context, faulty_context};

const SEED: u64 = 11;

/// Builds `gaitfarm-worker` into the profile directory this test runs from
/// (`target/<profile>/`, where `Farm` looks for it), once per test binary.
fn ensure_worker_built() {
    static BUILD: Once = Once::new();
    BUILD.call_once(|| {
        let exe = std::env::current_exe().unwrap();
        let profile_dir = exe.parent().and_then(Path::parent).unwrap().to_owned();
        let release = profile_dir.file_name().is_some_and(|n| n == "release");
        let mut cargo = Command::new(option_env!("CARGO").unwrap_or("cargo"));
        cargo
            .args(["build", "--quiet", "-p", "worker"])
            .current_dir(env!("CARGO_MANIFEST_DIR"));
        if release {
            cargo.arg("--release");
        }
        let status = cargo.status().expect("running cargo build -p worker");
        assert!(status.success(), "cargo build -p worker failed");
        assert!(
            profile_dir.join("gaitfarm-worker").is_file(),
            "no worker in {profile_dir:?}"
        );
    });
}

fn in_process(prepared: &Prepared) -> Vec<Vec<u8>> {
    InProcess::new()
        .run_stage(ECHO, prepared, SEED, &mut |_| {})
        .unwrap()
}

#[test]
fn two_workers_return_the_bytes_of_in_process_and_leave_no_files() {
    ensure_worker_built();
    let mut farm = Farm::start(2, &FarmParams::default()).unwrap();
    let prefix = farm.run_id().file_prefix();
    for payload in [0, 64] {
        let prepared = echo_context(10_000, payload);
        let mut last = 0;
        let got = farm
            .run_stage(ECHO, &prepared, SEED, &mut |done| last = done)
            .unwrap();
        assert_eq!(last, 10_000);
        assert!(
            got == in_process(&prepared),
            "farm and in-process differ, payload {payload}"
        );
    }
    let workers = farm.workers();
    assert_eq!(workers.len(), 2);
    assert!(
        workers.iter().all(|w| w.units_done > 0 && w.restarts == 0),
        "{workers:?}"
    );
    assert_eq!(workers.iter().map(|w| w.units_done).sum::<u64>(), 20_000);
    farm.shutdown().unwrap();
    assert_eq!(
        protocol::run::leftover_files(&prefix),
        Vec::<PathBuf>::new()
    );
}

#[test]
fn a_stage_with_no_units_and_a_stage_of_one_unit_work() {
    ensure_worker_built();
    let mut farm = Farm::start(
        2,
        &FarmParams {
            batch_size: 3,
            batches_in_flight: 1,
            ..FarmParams::default()
        },
    )
    .unwrap();
    for units in [0, 1, 7] {
        let prepared = echo_context(units, 5);
        let got = farm.run_stage(ECHO, &prepared, SEED, &mut |_| {}).unwrap();
        assert!(got == in_process(&prepared), "{units} units");
    }
}

#[test]
fn a_worker_killed_mid_stage_is_replaced_and_the_bytes_are_the_same() {
    ensure_worker_built();
    let mut farm = Farm::start(
        2,
        &FarmParams {
            batch_size: 50,
            batches_in_flight: 2,
            ..FarmParams::default()
        },
    )
    .unwrap();
    let prefix = farm.run_id().file_prefix();
    let victim = farm.workers()[0].pid;
    let prepared = echo_context(20_000, 16);
    let mut killed = false;
    let got = farm
        .run_stage(ECHO, &prepared, SEED, &mut |done| {
            if !killed && done >= 1000 {
                killed = true;
                let status = Command::new("kill")
                    .args(["-9", &victim.to_string()])
                    .status();
                assert!(status.unwrap().success());
            }
        })
        .unwrap();
    assert!(
        got == in_process(&prepared),
        "outputs differ after a killed worker"
    );
    let workers = farm.workers();
    assert_eq!(workers[0].restarts, 1, "{workers:?}");
    assert_ne!(workers[0].pid, victim);
    // The replacement works for later stages too.
    let again = echo_context(500, 3);
    assert!(farm.run_stage(ECHO, &again, SEED, &mut |_| {}).unwrap() == in_process(&again));
    farm.shutdown().unwrap();
    assert_eq!(
        protocol::run::leftover_files(&prefix),
        Vec::<PathBuf>::new()
    );
}

#[test]
fn a_worker_that_exits_before_its_hello_is_a_clear_error() {
    let err = Farm::start_with_worker(1, &FarmParams::default(), "/bin/false".into()).unwrap_err();
    let message = format!("{err:#}");
    assert!(
        message.contains("worker 0") && message.contains("before saying hello"),
        "{message}"
    );
}

#[test]
fn run_units_computes_only_the_listed_units_and_streams_them() {
    ensure_worker_built();
    let mut farm = Farm::start(
        2,
        &FarmParams {
            batch_size: 4,
            ..FarmParams::default()
        },
    )
    .unwrap();
    let prepared = echo_context(100, 8);
    let reference = in_process(&prepared);
    let wanted: Vec<u64> = [3, 4, 5, 6, 7, 8, 50, 99, 20, 21].to_vec();
    let mut got = Vec::new();
    farm.run_units(ECHO, &prepared, SEED, &wanted, &mut |unit, output| {
        got.push((unit, output));
    })
    .unwrap();
    got.sort();
    let mut expected: Vec<(u64, Vec<u8>)> = wanted
        .iter()
        .map(|&u| (u, reference[u as usize].clone()))
        .collect();
    expected.sort();
    assert!(
        got == expected,
        "{:?}",
        got.iter().map(|g| g.0).collect::<Vec<_>>()
    );
    let done: u64 = farm.workers().iter().map(|w| w.units_done).sum();
    assert_eq!(done, wanted.len() as u64);
    let err = farm
        .run_units(ECHO, &prepared, SEED, &[100], &mut |_, _| {})
        .unwrap_err();
    assert!(format!("{err:#}").contains("does not exist"), "{err:#}");
}

/// Every unit but the poisoned ones comes back, each exactly once, and the
/// poisoned ones are reported after `MAX_ATTEMPTS` attempts.
fn check_poisoned(fault: Fault, params: FarmParams) {
    ensure_worker_built();
    let mut farm = Farm::start(2, &params).unwrap();
    let prefix = farm.run_id().file_prefix();
    let poisoned = vec![5, 17];
    let clean = faulty_context(40, 8, Vec::new(), fault);
    let reference = InProcess::new()
        .run_stage(FAULTY, &clean, SEED, &mut |_| {})
        .unwrap();
    let prepared = faulty_context(40, 8, poisoned.clone(), fault);
    let all: Vec<u64> = (0..40).collect();
    let mut got = vec![None; 40];
    let err = farm
        .run_units(FAULTY, &prepared, SEED, &all, &mut |unit, output| {
            assert!(
                got[unit as usize].replace(output).is_none(),
                "unit {unit} twice"
            );
        })
        .unwrap_err();
    let failed = err
        .downcast_ref::<UnitsFailed>()
        .expect("a UnitsFailed error");
    let units: Vec<u64> = failed.failures.iter().map(|f| f.unit).collect();
    assert_eq!(units, poisoned, "{failed:?}");
    assert!(
        failed
            .failures
            .iter()
            .all(|f| f.attempts == MAX_ATTEMPTS && f.stage == "diagnostics/faulty")
    );
    assert_eq!(farm.failures(), &failed.failures[..]);
    for (unit, output) in got.iter().enumerate() {
        if poisoned.contains(&(unit as u64)) {
            assert!(output.is_none(), "poisoned unit {unit} delivered");
        } else {
            assert!(output.as_ref() == Some(&reference[unit]), "unit {unit}");
        }
    }
    // The farm still works afterwards.
    let again = echo_context(50, 3);
    assert!(farm.run_stage(ECHO, &again, SEED, &mut |_| {}).unwrap() == in_process(&again));
    farm.shutdown().unwrap();
    assert_eq!(
        protocol::run::leftover_files(&prefix),
        Vec::<PathBuf>::new()
    );
}

#[test]
fn a_panicking_unit_is_bisected_out_and_reported() {
    check_poisoned(
        Fault::Panic,
        FarmParams {
            batch_size: 8,
            ..FarmParams::default()
        },
    );
}

#[test]
fn an_aborting_unit_is_bisected_out_and_reported() {
    check_poisoned(
        Fault::Abort,
        FarmParams {
            batch_size: 8,
            ..FarmParams::default()
        },
    );
}

#[test]
fn a_hanging_unit_is_caught_by_the_deadline() {
    check_poisoned(
        Fault::Hang,
        FarmParams {
            batch_size: 2,
            unit_deadline_s: 0.5,
            ..FarmParams::default()
        },
    );
}
