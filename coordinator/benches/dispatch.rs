//! What it costs to hand a unit to another process and get it back.
//!
//! * `iox_*`: one empty unit's round trip coordinator -> worker ->
//!   coordinator on gaitfarm's own channels (`protocol::channel`: bincode
//!   `ToWorker::Batch` out, `FromWorker::Results` back, an event wake-up
//!   each way), against a child process that echoes. `iox_spin_*`: the same
//!   messages with both sides polling instead of waiting on events.
//! * `uds_*`: the same encoded messages over a Unix domain socket.
//! * `farm<W>_*`: the real `Farm` with W `gaitfarm-worker`s running the
//!   `diagnostics/echo` stage (0-byte payloads), batched as a run would be;
//!   `inprocess_*` the same stage on rayon. Coordinator and worker CPU
//!   time come from getrusage.
//! * Run with `GF_BENCH_ROLE=echo-unit` and a unit index, the binary is the
//!   one-process-per-unit task that `bench/run.sh` hands to xargs, GNU
//!   parallel and HyperQueue: it computes one echo unit and prints it.
//!
//! Prints one `key value` line per figure (`bench/run.sh` collects them).
//! Sizes: `GF_BENCH_ROUNDTRIPS` (20000), `GF_BENCH_UNITS` (1000000).
//! Percentiles need every sample, so this is a plain `harness = false`
//! main rather than a criterion group.

use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use coordinator::exec::Executor;
use coordinator::exec::farm::Farm;
use coordinator::exec::inprocess::InProcess;
use experiments::manifest::FarmParams;
use experiments::stage::diagnostics::{ECHO, echo_context};
use protocol::channel::{ChannelParams, RunNode, coordinator_link, with_waiter, worker_link};
use protocol::run::{RunId, init_logging, remove_run_files};
use protocol::{FromWorker, PROTOCOL_VERSION, Role, ToWorker};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const ROLE: &str = "GF_BENCH_ROLE";
const SEED: u64 = 7;

fn main() -> Res<()> {
    init_logging();
    match std::env::var(ROLE).as_deref() {
        Ok("echo-unit") => return echo_unit(),
        Ok("iox-echo") => return iox_child(false),
        Ok("iox-spin-echo") => return iox_child(true),
        Ok("uds-echo") => return uds_child(),
        _ => {}
    }
    let round_trips = env_or("GF_BENCH_ROUNDTRIPS", 20_000);
    let units = env_or("GF_BENCH_UNITS", 1_000_000);

    report("iox", &iox_round_trips(round_trips, false)?);
    report("iox_spin", &iox_round_trips(round_trips, true)?);
    report("uds", &uds_round_trips(round_trips)?);

    for workers in [1, 2] {
        farm_echo(workers, units, &FarmParams::default())?;
    }
    // Unbatched: one unit per batch, still two batches in flight.
    let one = FarmParams {
        batch_size: 1,
        ..FarmParams::default()
    };
    farm_echo_named("farm2_batch1", 2, round_trips, &one)?;
    inprocess_echo(units)?;
    Ok(())
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn message(i: u64) -> ToWorker {
    ToWorker::Batch {
        stage_seq: 1,
        batch_id: i,
        first: i,
        count: 0,
    }
}

fn reply(message: &ToWorker) -> Option<FromWorker> {
    match *message {
        ToWorker::Batch {
            stage_seq,
            batch_id,
            first,
            ..
        } => Some(FromWorker::Results {
            stage_seq,
            batch_id,
            first,
            outputs: Vec::new(),
        }),
        _ => None,
    }
}

/// Prints median, p99, p99.9 and mean of round trips, in µs.
fn report(name: &str, ns: &[u64]) {
    let mut v = ns.to_vec();
    v.sort_unstable();
    let at = |q: f64| v[((v.len() as f64 * q) as usize).min(v.len() - 1)] as f64 / 1e3;
    let mean = v.iter().sum::<u64>() as f64 / v.len() as f64 / 1e3;
    println!("{name}_roundtrips {}", v.len());
    println!("{name}_rt_min_us {:.2}", at(0.0));
    println!("{name}_rt_median_us {:.2}", at(0.5));
    println!("{name}_rt_p99_us {:.2}", at(0.99));
    println!("{name}_rt_p999_us {:.2}", at(0.999));
    println!("{name}_rt_mean_us {mean:.2}");
}

fn spawn_self(role: &str, extra: &[(&str, &str)]) -> Res<Child> {
    let mut cmd = Command::new(std::env::current_exe()?);
    cmd.env(ROLE, role).stdin(Stdio::null());
    for (k, v) in extra {
        cmd.env(k, v);
    }
    Ok(cmd.spawn()?)
}

// ---- iceoryx2, gaitfarm's channels ----

fn iox_round_trips(n: u64, spin: bool) -> Res<Vec<u64>> {
    let run = RunId::generate();
    let samples = {
        let node = RunNode::new(&run, "bench-coordinator")?;
        let link = coordinator_link(&node, 0, 0, ChannelParams { in_flight: 2 })?;
        let role = if spin { "iox-spin-echo" } else { "iox-echo" };
        let mut child = spawn_self(role, &[("GF_BENCH_RUN", run.as_str())])?;
        let samples = with_waiter(&[&link.results], |waiter| -> Res<Vec<u64>> {
            let recv = || -> Res<usize> {
                loop {
                    let got = link.results.drain()?.len();
                    if got > 0 {
                        return Ok(got);
                    }
                    if spin {
                        std::hint::spin_loop();
                    } else {
                        waiter.wait(Duration::from_secs(5))?;
                    }
                }
            };
            recv()?; // the child's hello: its ports exist
            let mut samples = Vec::with_capacity(n as usize);
            for i in 0..n + n / 10 {
                let t = Instant::now();
                link.jobs.send(&message(i))?;
                recv()?;
                if i >= n / 10 {
                    samples.push(t.elapsed().as_nanos() as u64);
                }
            }
            link.jobs.send(&ToWorker::Shutdown)?;
            Ok(samples)
        })??;
        child.wait()?;
        samples
    };
    remove_run_files(&run);
    Ok(samples)
}

fn iox_child(spin: bool) -> Res<()> {
    let run = RunId::parse(&std::env::var("GF_BENCH_RUN")?)?;
    let node = RunNode::new(&run, "bench-echo")?;
    let link = worker_link(&node, 0, 0)?;
    link.results.send(&FromWorker::Hello {
        version: PROTOCOL_VERSION,
        role: Role::Worker,
        pid: std::process::id(),
        slot: 0,
    })?;
    with_waiter(&[&link.jobs], |waiter| -> Res<()> {
        loop {
            for m in link.jobs.drain()? {
                match reply(&m) {
                    Some(r) => link.results.send(&r)?,
                    None => return Ok(()),
                }
            }
            if spin {
                std::hint::spin_loop();
            } else {
                waiter.wait(Duration::from_secs(5))?;
            }
        }
    })?
}

// ---- Unix domain socket, the same bytes ----

fn write_frame(s: &mut UnixStream, bytes: &[u8]) -> std::io::Result<()> {
    let mut frame = Vec::with_capacity(4 + bytes.len());
    frame.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    frame.extend_from_slice(bytes);
    s.write_all(&frame)
}

fn read_frame(s: &mut UnixStream, buf: &mut Vec<u8>) -> std::io::Result<()> {
    let mut len = [0u8; 4];
    s.read_exact(&mut len)?;
    buf.resize(u32::from_le_bytes(len) as usize, 0);
    s.read_exact(buf)
}

fn uds_round_trips(n: u64) -> Res<Vec<u64>> {
    let dir = std::env::temp_dir().join(format!("gf-bench-uds-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("sock");
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path)?;
    let mut child = spawn_self(
        "uds-echo",
        &[("GF_BENCH_SOCK", path.to_str().ok_or("path")?)],
    )?;
    let (mut s, _) = listener.accept()?;
    let mut buf = Vec::new();
    let mut samples = Vec::with_capacity(n as usize);
    for i in 0..n + n / 10 {
        let t = Instant::now();
        write_frame(&mut s, &protocol::encode(&message(i)))?;
        read_frame(&mut s, &mut buf)?;
        let _: FromWorker = protocol::decode(&buf)?;
        if i >= n / 10 {
            samples.push(t.elapsed().as_nanos() as u64);
        }
    }
    write_frame(&mut s, &protocol::encode(&ToWorker::Shutdown))?;
    child.wait()?;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(samples)
}

fn uds_child() -> Res<()> {
    let mut s = UnixStream::connect(std::env::var("GF_BENCH_SOCK")?)?;
    let mut buf = Vec::new();
    loop {
        read_frame(&mut s, &mut buf)?;
        let m: ToWorker = protocol::decode(&buf)?;
        match reply(&m) {
            Some(r) => write_frame(&mut s, &protocol::encode(&r))?,
            None => return Ok(()),
        }
    }
}

// ---- the real farm, amortised ----

/// User + system CPU seconds of this process and of its reaped children.
#[allow(unsafe_code)]
fn cpu_s() -> (f64, f64) {
    let get = |who| {
        // SAFETY: getrusage writes one rusage into the zeroed struct we own.
        let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
        unsafe { libc::getrusage(who, &mut ru) };
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        tv(ru.ru_utime) + tv(ru.ru_stime)
    };
    (get(libc::RUSAGE_SELF), get(libc::RUSAGE_CHILDREN))
}

fn farm_echo(workers: usize, units: u64, params: &FarmParams) -> Res<()> {
    farm_echo_named(&format!("farm{workers}"), workers, units, params)
}

fn farm_echo_named(name: &str, workers: usize, units: u64, params: &FarmParams) -> Res<()> {
    let prepared = echo_context(units, 0);
    let (self0, children0) = cpu_s();
    let t0 = Instant::now();
    let mut farm = Farm::start(workers, params).map_err(|e| format!("{e:#}"))?;
    let started = t0.elapsed();
    let (self1, _) = cpu_s();
    let t = Instant::now();
    let out = farm
        .run_stage(ECHO, &prepared, SEED, &mut |_| {})
        .map_err(|e| format!("{e:#}"))?;
    let wall = t.elapsed().as_secs_f64();
    let (self2, _) = cpu_s();
    let batches: u64 = farm.workers().iter().map(|w| w.batches_done).sum();
    farm.shutdown().map_err(|e| format!("{e:#}"))?;
    drop(farm);
    let (_, children1) = cpu_s();
    assert_eq!(out.len() as u64, units);
    println!("{name}_units {units}");
    println!("{name}_batches {batches}");
    println!("{name}_start_ms {:.1}", started.as_secs_f64() * 1e3);
    println!("{name}_wall_s {wall:.4}");
    println!("{name}_us_per_unit {:.4}", wall / units as f64 * 1e6);
    println!(
        "{name}_coord_cpu_us_per_unit {:.4}",
        (self2 - self1) / units as f64 * 1e6
    );
    // Worker CPU includes their start-up (small against the stage).
    println!(
        "{name}_worker_cpu_us_per_unit {:.4}",
        (children1 - children0) / units as f64 * 1e6
    );
    println!("{name}_coord_cpu_start_ms {:.1}", (self1 - self0) * 1e3);
    Ok(())
}

fn inprocess_echo(units: u64) -> Res<()> {
    let prepared = echo_context(units, 0);
    let mut exec = InProcess::new();
    let t = Instant::now();
    let out = exec
        .run_stage(ECHO, &prepared, SEED, &mut |_| {})
        .map_err(|e| format!("{e:#}"))?;
    let wall = t.elapsed().as_secs_f64();
    assert_eq!(out.len() as u64, units);
    println!("inprocess_units {units}");
    println!("inprocess_wall_s {wall:.4}");
    println!("inprocess_us_per_unit {:.4}", wall / units as f64 * 1e6);
    Ok(())
}

// ---- one process per unit ----

/// Computes the echo unit given as the first argument and prints it.
fn echo_unit() -> Res<()> {
    let unit: u64 = std::env::args().nth(1).ok_or("no unit")?.parse()?;
    let prepared = echo_context(unit + 1, 0);
    let runner = ECHO.load(&prepared.context, SEED)?;
    let out = runner.run(unit);
    std::io::stdout().write_all(&out)?;
    Ok(())
}
