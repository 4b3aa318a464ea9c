//! What to tell the user when iceoryx2 fails.
//!
//! iceoryx2's errors name its own enum variants (`InternalError`,
//! `InsufficientPermissions`, …), which say nothing about what to do. A
//! failure is explained instead by what a user can check and change: the
//! state directory and `/dev/shm` (owner, mode, free space) and the
//! process's open files against `ulimit -n`. [`explain`] looks at the
//! error's own account for hints, then at the machine, and names the path
//! or limit involved and the remedy.

use std::path::{Path, PathBuf};

/// Where POSIX shared memory appears as files (Linux).
pub const SHM_DIR: &str = "/dev/shm";

/// Below this much free space `/dev/shm` counts as full: a farm's
/// segments take a few MiB per worker, more for large outputs.
pub const SHM_LOW_BYTES: u64 = 32 << 20;

/// Fewer free file descriptors than this count as running out: each
/// worker takes a dozen or so (segments, event sockets, the WaitSet).
pub const FD_HEADROOM: u64 = 64;

/// What was measured about the machine when something failed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Probe {
    /// Free and total bytes of `/dev/shm`.
    pub shm_free: Option<u64>,
    pub shm_size: Option<u64>,
    /// Open file descriptors of this process, and its soft limit.
    pub open_files: Option<u64>,
    pub file_limit: Option<u64>,
    /// The state directory and whether this process may create files in it.
    pub state_dir: PathBuf,
    pub state_writable: Option<bool>,
    /// Whether this process may create files in `/dev/shm`.
    pub shm_writable: Option<bool>,
}

impl Probe {
    /// Measures the machine now.
    pub fn now(state_dir: &Path) -> Probe {
        let shm = rustix::fs::statvfs(SHM_DIR).ok();
        let file_limit = rustix::process::getrlimit(rustix::process::Resource::Nofile).current;
        let writable = |p: &Path| {
            rustix::fs::access(
                p,
                rustix::fs::Access::WRITE_OK | rustix::fs::Access::EXEC_OK,
            )
            .map(|()| true)
            .or_else(|e| match e {
                rustix::io::Errno::ACCESS | rustix::io::Errno::ROFS => Ok(false),
                e => Err(e),
            })
            .ok()
        };
        Probe {
            shm_free: shm.as_ref().map(|s| s.f_bavail.saturating_mul(s.f_frsize)),
            shm_size: shm.as_ref().map(|s| s.f_blocks.saturating_mul(s.f_frsize)),
            open_files: open_files(file_limit),
            file_limit,
            state_dir: state_dir.to_owned(),
            state_writable: writable(state_dir),
            shm_writable: writable(Path::new(SHM_DIR)),
        }
    }
}

/// This process's open file descriptors. Counting them opens
/// `/proc/self/fd`, which fails with `EMFILE` exactly when the process is
/// at its `limit`: that failure is the count.
fn open_files(limit: Option<u64>) -> Option<u64> {
    match std::fs::read_dir("/proc/self/fd") {
        // The directory's own descriptor is among those listed.
        Ok(dir) => Some((dir.count() as u64).saturating_sub(1)),
        Err(e) if e.raw_os_error() == Some(rustix::io::Errno::MFILE.raw_os_error()) => limit,
        Err(_) => None,
    }
}

/// The likely cause of a failure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cause {
    /// The process is at (or near) its limit of open files.
    TooManyFiles {
        open: Option<u64>,
        limit: Option<u64>,
    },
    /// `/dev/shm` has (almost) no room left.
    ShmFull {
        free: Option<u64>,
        size: Option<u64>,
    },
    /// A directory we must create files in refuses us.
    Permission { path: PathBuf },
    /// Nothing found.
    Unknown,
}

/// Hints in iceoryx2's account of an error (its `Debug` text).
fn hinted(detail: &str) -> Option<&'static str> {
    const HINTS: [(&str, &str); 9] = [
        ("FileHandleLimit", "files"),
        ("HandleLimit", "files"),
        ("TooManyOpenFiles", "files"),
        ("Permission", "permission"),
        ("OutOfMemory", "shm"),
        ("InsufficientMemory", "shm"),
        ("NoSpace", "shm"),
        ("InsufficientSpace", "shm"),
        ("SizeDoesNotFit", "shm"),
    ];
    HINTS
        .iter()
        .find(|(needle, _)| detail.contains(needle))
        .map(|&(_, cause)| cause)
}

/// The cause of a failure whose iceoryx2 account is `detail`, given what
/// `probe` measured.
pub fn cause(detail: &str, probe: &Probe) -> Cause {
    let files = Cause::TooManyFiles {
        open: probe.open_files,
        limit: probe.file_limit,
    };
    let shm = Cause::ShmFull {
        free: probe.shm_free,
        size: probe.shm_size,
    };
    let permission = || {
        if probe.state_writable == Some(false) {
            Some(Cause::Permission {
                path: probe.state_dir.clone(),
            })
        } else if probe.shm_writable == Some(false) {
            Some(Cause::Permission {
                path: PathBuf::from(SHM_DIR),
            })
        } else {
            None
        }
    };
    match hinted(detail) {
        Some("files") => return files,
        Some("shm") => return shm,
        Some("permission") => {
            if let Some(p) = permission() {
                return p;
            }
        }
        _ => {}
    }
    if let (Some(open), Some(limit)) = (probe.open_files, probe.file_limit)
        && open.saturating_add(FD_HEADROOM) > limit
    {
        return files;
    }
    if probe.shm_free.is_some_and(|free| free < SHM_LOW_BYTES) {
        return shm;
    }
    permission().unwrap_or(Cause::Unknown)
}

fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("?".into(), |b| {
        format!("{:.1} MiB", b as f64 / (1 << 20) as f64)
    })
}

fn count(n: Option<u64>) -> String {
    n.map_or("?".into(), |n| n.to_string())
}

/// One sentence: what is wrong, where, and what to do.
pub fn describe(cause: &Cause, probe: &Probe) -> String {
    match cause {
        Cause::TooManyFiles { open, limit } => format!(
            "too many open files: this process has {} open, its limit (ulimit -n) is {}; \
             raise it (e.g. `ulimit -n 4096`) or run fewer workers (--workers)",
            count(*open),
            count(*limit)
        ),
        Cause::ShmFull { free, size } => format!(
            "{SHM_DIR} is full: {} free of {}; delete what is left there by dead programs \
             (`ls -l {SHM_DIR}`; gaitfarm's own files are gf_<uid>_*), or make it larger \
             (`mount -o remount,size=2G {SHM_DIR}`, or `--shm-size=2g` for a container)",
            mib(*free),
            mib(*size)
        ),
        Cause::Permission { path } => {
            let (owner, mode) = std::fs::metadata(path)
                .map(|m| {
                    use std::os::unix::fs::{MetadataExt, PermissionsExt};
                    (
                        m.uid().to_string(),
                        format!("{:04o}", m.permissions().mode() & 0o7777),
                    )
                })
                .unwrap_or_else(|_| ("?".into(), "?".into()));
            format!(
                "permission denied in {} (owner uid {owner}, mode {mode}, you are uid {}); \
                 make it writable for you{}",
                path.display(),
                crate::state::current_uid(),
                if path == Path::new(SHM_DIR) {
                    String::new()
                } else {
                    format!(", or remove it (rm -r {}) and run again", path.display())
                }
            )
        }
        Cause::Unknown => format!(
            "iceoryx2 failed with its state in {} ({SHM_DIR}: {} free; {} of {} files open); \
             run again with IOX2_LOG_LEVEL=Debug to see iceoryx2's own account",
            probe.state_dir.display(),
            mib(probe.shm_free),
            count(probe.open_files),
            count(probe.file_limit)
        ),
    }
}

/// Explains a failure whose iceoryx2 account is `detail`, measuring the
/// machine now.
pub fn explain(detail: &str, state_dir: &Path) -> String {
    let probe = Probe::now(state_dir);
    describe(&cause(detail, &probe), &probe)
}

/// The least free space in `/dev/shm` a farm of `workers` starts with:
/// 4 MiB, and 2 MiB per worker (a run of the default manifest on two
/// workers allocated at most 6 MiB there; larger outputs take more).
pub fn shm_needed(workers: usize) -> u64 {
    (4 << 20) + (workers as u64) * (2 << 20)
}

/// Refuses to start a farm of `workers` on a `/dev/shm` without room for
/// it: iceoryx2 maps its segments there, and a page that cannot be backed
/// kills the process with SIGBUS instead of returning an error.
pub fn check_shm_room(workers: usize) -> Result<(), String> {
    let Ok(shm) = rustix::fs::statvfs(SHM_DIR) else {
        return Ok(());
    };
    let free = shm.f_bavail.saturating_mul(shm.f_frsize);
    let size = shm.f_blocks.saturating_mul(shm.f_frsize);
    if free >= shm_needed(workers) {
        return Ok(());
    }
    Err(format!(
        "{} (a farm of {workers} needs at least {})",
        describe(
            &Cause::ShmFull {
                free: Some(free),
                size: Some(size),
            },
            &Probe::default()
        ),
        mib(Some(shm_needed(workers)))
    ))
}

/// What a process of the farm prints when it dies of SIGBUS: for
/// gaitfarm, a shared-memory page that `/dev/shm` had no room for.
const SIGBUS_MESSAGE: &[u8] = b"error: /dev/shm ran out of space while shared memory was being \
written (SIGBUS); delete what dead programs left there (`ls -l /dev/shm`; gaitfarm's own files are \
gf_<uid>_*), or make it larger (`mount -o remount,size=2G /dev/shm`, or `--shm-size=2g` for a \
container)\n";

#[allow(unsafe_code)]
extern "C" fn on_sigbus(_: libc::c_int) {
    // Only async-signal-safe calls: write(2) and _exit(2).
    // SAFETY: writes a static buffer to stderr, then ends the process
    // without running any handler or destructor.
    unsafe {
        libc::write(2, SIGBUS_MESSAGE.as_ptr().cast(), SIGBUS_MESSAGE.len());
        libc::_exit(1);
    }
}

/// Makes SIGBUS (a shared-memory page `/dev/shm` has no room for) print
/// what to do and exit 1, instead of "Bus error". Call once at start.
#[allow(unsafe_code)]
pub fn explain_sigbus() {
    // SAFETY: installs a handler that only calls async-signal-safe
    // functions; the sigaction struct is zeroed and then filled in.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigbus as *const () as libc::sighandler_t;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGBUS, &action, std::ptr::null_mut());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy() -> Probe {
        Probe {
            shm_free: Some(8 << 30),
            shm_size: Some(16 << 30),
            open_files: Some(20),
            file_limit: Some(1024),
            state_dir: PathBuf::from("/tmp/gaitfarm-1000"),
            state_writable: Some(true),
            shm_writable: Some(true),
        }
    }

    #[test]
    fn hints_and_measurements_name_the_cause() {
        let p = healthy();
        assert_eq!(
            cause("NodeCreationFailure::InternalError", &p),
            Cause::Unknown
        );
        assert!(matches!(
            cause(
                "SharedMemoryCreationError::PerProcessFileHandleLimitReached",
                &p
            ),
            Cause::TooManyFiles { .. }
        ));
        let near = Probe {
            open_files: Some(1000),
            ..healthy()
        };
        assert!(matches!(
            cause("InternalError", &near),
            Cause::TooManyFiles { .. }
        ));
        let full = Probe {
            shm_free: Some(4096),
            ..healthy()
        };
        assert!(matches!(
            cause("InternalError", &full),
            Cause::ShmFull { .. }
        ));
        let locked = Probe {
            state_writable: Some(false),
            ..healthy()
        };
        assert_eq!(
            cause("InsufficientPermissions", &locked),
            Cause::Permission {
                path: PathBuf::from("/tmp/gaitfarm-1000")
            }
        );
    }

    #[test]
    fn every_description_names_the_path_or_limit_and_a_remedy_but_no_variant() {
        let p = healthy();
        let cases = [
            (
                Cause::TooManyFiles {
                    open: Some(1000),
                    limit: Some(1024),
                },
                ["1000 open", "ulimit -n"],
            ),
            (
                Cause::ShmFull {
                    free: Some(0),
                    size: Some(64 << 10),
                },
                ["/dev/shm is full", "--shm-size"],
            ),
            (
                Cause::Permission {
                    path: PathBuf::from("/nonexistent/gaitfarm"),
                },
                ["/nonexistent/gaitfarm", "writable for you"],
            ),
            (Cause::Unknown, ["/tmp/gaitfarm-1000", "IOX2_LOG_LEVEL"]),
        ];
        for (cause, needles) in cases {
            let text = describe(&cause, &p);
            for needle in needles {
                assert!(text.contains(needle), "{text}");
            }
            assert!(!text.contains("::") && !text.contains('\n'), "{text}");
        }
    }
}
