//! Processes and shared-memory files, for the fault tests: finding a
//! coordinator's workers through `/proc`, killing them, and listing what a
//! run left under `/dev/shm` and iceoryx2's root.

use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The parent pid and state letter of `pid` (from `/proc/<pid>/stat`).
fn stat(pid: u32) -> Option<(u32, char)> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name is in parentheses and may hold spaces.
    let rest = &text[text.rfind(')')? + 2..];
    let mut fields = rest.split(' ');
    let state = fields.next()?.chars().next()?;
    let ppid = fields.next()?.parse().ok()?;
    Some((ppid, state))
}

/// Whether `pid` is a running process (not gone, not a zombie).
pub fn is_running(pid: u32) -> bool {
    stat(pid).is_some_and(|(_, state)| state != 'Z' && state != 'X')
}

/// The running children of `pid`.
pub fn children_of(pid: u32) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut children: Vec<u32> = entries
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
        .filter(|&p| stat(p).is_some_and(|(ppid, s)| ppid == pid && s != 'Z'))
        .collect();
    children.sort_unstable();
    children
}

/// The command line of `pid`.
pub fn cmdline(pid: u32) -> Vec<String> {
    std::fs::read(format!("/proc/{pid}/cmdline"))
        .unwrap_or_default()
        .split(|&b| b == 0)
        .filter(|s| !s.is_empty())
        .map(|s| String::from_utf8_lossy(s).into_owned())
        .collect()
}

/// The value after `--flag` on `pid`'s command line.
pub fn arg_of(pid: u32, flag: &str) -> Option<String> {
    let args = cmdline(pid);
    let at = args.iter().position(|a| a == flag)?;
    args.get(at + 1).cloned()
}

/// Sends SIGKILL; whether the process was there to receive it.
pub fn kill9(pid: u32) -> bool {
    std::process::Command::new("kill")
        .args(["-9", &pid.to_string()])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Polls `f` every 20 ms until it returns `Some` or `timeout` passes.
pub fn wait_for<T>(timeout: Duration, mut f: impl FnMut() -> Option<T>) -> Option<T> {
    let deadline = Instant::now() + timeout;
    loop {
        if let Some(v) = f() {
            return Some(v);
        }
        if Instant::now() > deadline {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The worker processes of coordinator `pid` once there are `n` of them.
pub fn workers_of(pid: u32, n: usize, timeout: Duration) -> Option<Vec<u32>> {
    wait_for(timeout, || {
        let workers: Vec<u32> = children_of(pid)
            .into_iter()
            .filter(|&c| {
                cmdline(c)
                    .first()
                    .is_some_and(|exe| exe.ends_with("gaitfarm-worker"))
            })
            .collect();
        (workers.len() >= n).then_some(workers)
    })
}

/// The run a worker belongs to, from its `--run-id` and `--state-dir`.
pub fn run_of_worker(pid: u32) -> Option<protocol::run::Run> {
    let id = protocol::run::RunId::parse(&arg_of(pid, "--run-id")?).ok()?;
    let state = protocol::state::StateDir::open(arg_of(pid, "--state-dir")?.as_ref()).ok()?;
    Some(protocol::run::Run::new(id, state))
}

/// The files of `run` wherever iceoryx2 writes (`/dev/shm` and the
/// user's state directory; named `gf_<uid>_<run-id>_*`).
pub fn files_of_run(run: &protocol::run::Run) -> Vec<PathBuf> {
    protocol::run::leftover_files(run)
}
