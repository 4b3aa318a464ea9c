//! Where a user's iceoryx2 state lives, and whether it can be trusted.
//!
//! Every file iceoryx2 keeps for a gaitfarm run outside `/dev/shm` (node
//! locks and records, service records, event sockets) goes under one
//! directory per user:
//!
//! - `$XDG_RUNTIME_DIR/gaitfarm/` when `XDG_RUNTIME_DIR` is set (it is the
//!   user's own, mode 0700, by the XDG specification), else
//! - `/tmp/gaitfarm-<uid>/`,
//!
//! created with mode 0700. The shared-memory segments in `/dev/shm` carry
//! the uid in their names (`gf_<uid>_<run>_…`, see [`crate::run`]) and are
//! created by iceoryx2 owner-only.
//!
//! Another local user can create `/tmp/gaitfarm-<uid>` before we do. The
//! directory is therefore refused unless it is a real directory (not a
//! symbolic link), owned by the running user and neither group- nor
//! world-writable, and unless its parent is one that nobody else can swap
//! it out of (owned by the user or root, and not writable by others unless
//! sticky, as `/tmp` is). The checks run on file descriptors opened with
//! `O_NOFOLLOW`, so a link planted in their place is never followed.

use std::ffi::OsStr;
use std::os::fd::OwnedFd;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

use rustix::fs::{AtFlags, FileType, Mode, OFlags};
use rustix::io::Errno;

/// The environment variable that puts the state under the user's runtime
/// directory.
pub const XDG_RUNTIME_DIR: &str = "XDG_RUNTIME_DIR";

/// The mode the state directory is created with.
const MODE: u32 = 0o700;

/// A state directory that was checked: it belongs to `uid`, and only
/// `uid` can write to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateDir {
    path: PathBuf,
    uid: u32,
}

/// Why the state directory cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum StateDirError {
    /// The directory (or its parent) could let another user redirect or
    /// read our files.
    #[error(
        "{}: refusing this iceoryx2 state directory: {reason}; {remedy}",
        path.display()
    )]
    Untrusted {
        path: PathBuf,
        reason: String,
        remedy: String,
    },
    /// It could not be created or opened.
    #[error("{}: cannot {action} the iceoryx2 state directory: {error}; {remedy}", path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        error: String,
        remedy: String,
    },
}

/// The running user's effective uid.
pub fn current_uid() -> u32 {
    rustix::process::geteuid().as_raw()
}

impl StateDir {
    /// The state directory of the running user (see the module docs),
    /// created if missing, and checked.
    pub fn for_current_user() -> Result<StateDir, StateDirError> {
        let uid = current_uid();
        let path = default_path(uid, std::env::var_os(XDG_RUNTIME_DIR).as_deref());
        StateDir::prepare(&path, uid)
    }

    /// Creates `path` (mode 0700) unless it exists, then checks it.
    pub fn prepare(path: &Path, uid: u32) -> Result<StateDir, StateDirError> {
        let (parent, name) = split(path)?;
        let parent_fd = open_parent(parent, path, uid)?;
        match rustix::fs::mkdirat(&parent_fd, name, Mode::from_raw_mode(MODE)) {
            Ok(()) | Err(Errno::EXIST) => {}
            Err(e) => {
                return Err(io(path, "create", e, remedy_for_errno(e, parent)));
            }
        }
        check_entry(&parent_fd, path, name, uid)?;
        Ok(StateDir {
            path: path.to_owned(),
            uid,
        })
    }

    /// Checks an existing state directory (a worker opens the one its
    /// coordinator created) without creating anything.
    pub fn open(path: &Path) -> Result<StateDir, StateDirError> {
        let uid = current_uid();
        let (parent, name) = split(path)?;
        let parent_fd = open_parent(parent, path, uid)?;
        check_entry(&parent_fd, path, name, uid)?;
        Ok(StateDir {
            path: path.to_owned(),
            uid,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The uid the directory belongs to (the running user).
    pub fn uid(&self) -> u32 {
        self.uid
    }
}

/// `$XDG_RUNTIME_DIR/gaitfarm` when `xdg` is an absolute path, else
/// `/tmp/gaitfarm-<uid>`.
pub fn default_path(uid: u32, xdg: Option<&OsStr>) -> PathBuf {
    match xdg.map(Path::new) {
        Some(dir) if dir.is_absolute() => dir.join("gaitfarm"),
        _ => PathBuf::from(format!("/tmp/gaitfarm-{uid}")),
    }
}

fn split(path: &Path) -> Result<(&Path, &OsStr), StateDirError> {
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) if path.is_absolute() => Ok((parent, name)),
        _ => Err(StateDirError::Untrusted {
            path: path.to_owned(),
            reason: "it is not an absolute path to a directory".into(),
            remedy: format!("set {XDG_RUNTIME_DIR} to an absolute path or unset it"),
        }),
    }
}

fn io(path: &Path, action: &'static str, e: Errno, remedy: String) -> StateDirError {
    StateDirError::Io {
        path: path.to_owned(),
        action,
        error: std::io::Error::from(e).to_string(),
        remedy,
    }
}

fn remedy_for_errno(e: Errno, parent: &Path) -> String {
    match e {
        Errno::ACCESS | Errno::PERM | Errno::ROFS => format!(
            "make {} writable for you, or set {XDG_RUNTIME_DIR} to a directory of your own",
            parent.display()
        ),
        Errno::NOSPC | Errno::DQUOT => {
            format!("free space on the file system of {}", parent.display())
        }
        Errno::NOENT | Errno::NOTDIR => format!(
            "{} does not exist: create it, or set {XDG_RUNTIME_DIR} to a directory that does (or unset it)",
            parent.display()
        ),
        Errno::MFILE | Errno::NFILE => "too many open files: raise the limit (ulimit -n)".into(),
        _ => format!("check {} and its permissions", parent.display()),
    }
}

/// Opens the parent (following links: it is a system directory or the
/// user's runtime directory) and checks that nobody else can replace
/// entries in it.
fn open_parent(parent: &Path, path: &Path, uid: u32) -> Result<OwnedFd, StateDirError> {
    let fd = rustix::fs::open(
        parent,
        OFlags::RDONLY | OFlags::DIRECTORY | OFlags::CLOEXEC,
        Mode::empty(),
    )
    .map_err(|e| io(parent, "open the parent of", e, remedy_for_errno(e, parent)))?;
    let st = rustix::fs::fstat(&fd)
        .map_err(|e| io(parent, "inspect the parent of", e, String::new()))?;
    let mode = st.st_mode;
    let owner = st.st_uid;
    let others_write = mode & 0o022 != 0;
    let sticky = mode & 0o1000 != 0;
    let reason = if owner != uid && owner != 0 {
        Some(format!(
            "its parent {} belongs to uid {owner}, not to you (uid {uid}) or root",
            parent.display()
        ))
    } else if others_write && !sticky {
        Some(format!(
            "its parent {} is writable by others (mode {:04o}) without the sticky bit, so they could replace it",
            parent.display(),
            mode & 0o7777
        ))
    } else {
        None
    };
    match reason {
        Some(reason) => Err(StateDirError::Untrusted {
            path: path.to_owned(),
            reason,
            remedy: format!("set {XDG_RUNTIME_DIR} to a directory only you can write to"),
        }),
        None => Ok(fd),
    }
}

/// Checks `parent/name` without following a link in its place.
fn check_entry(parent: &OwnedFd, path: &Path, name: &OsStr, uid: u32) -> Result<(), StateDirError> {
    let untrusted = |reason: String, remedy: String| StateDirError::Untrusted {
        path: path.to_owned(),
        reason,
        remedy,
    };
    let remove = format!(
        "remove it (rm -r {}) and run again; gaitfarm creates its own",
        path.display()
    );
    let st = rustix::fs::statat(parent, name, AtFlags::SYMLINK_NOFOLLOW)
        .map_err(|e| io(path, "inspect", e, remedy_for_errno(e, path)))?;
    match FileType::from_raw_mode(st.st_mode) {
        FileType::Directory => {}
        FileType::Symlink => {
            return Err(untrusted(
                "it is a symbolic link, which could send our files anywhere".into(),
                remove,
            ));
        }
        _ => return Err(untrusted("it is not a directory".into(), remove)),
    }
    // Check what is actually there now, through a descriptor that cannot
    // be a link.
    let fd = rustix::fs::openat(
        parent,
        name,
        OFlags::RDONLY | OFlags::DIRECTORY | OFlags::NOFOLLOW | OFlags::CLOEXEC,
        Mode::empty(),
    )
    .map_err(|e| match e {
        Errno::LOOP | Errno::NOTDIR => untrusted(
            "it is a symbolic link, which could send our files anywhere".into(),
            remove.clone(),
        ),
        e => io(path, "open", e, remedy_for_errno(e, path)),
    })?;
    let st = rustix::fs::fstat(&fd).map_err(|e| io(path, "inspect", e, String::new()))?;
    if st.st_uid != uid {
        return Err(untrusted(
            format!("it belongs to uid {}, not to you (uid {uid})", st.st_uid),
            remove,
        ));
    }
    let mode = st.st_mode & 0o7777;
    if mode & 0o022 != 0 {
        let who = if mode & 0o002 != 0 { "world" } else { "group" };
        return Err(untrusted(
            format!("it is {who}-writable (mode {mode:04o})"),
            format!(
                "make it private (chmod 700 {}) or remove it",
                path.display()
            ),
        ));
    }
    Ok(())
}

/// `path` as bytes, for iceoryx2's path type.
pub(crate) fn path_bytes(path: &Path) -> &[u8] {
    path.as_os_str().as_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("gf-state-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir(&dir).unwrap();
        // A private parent, as a runtime directory is.
        std::fs::set_permissions(&dir, std::os::unix::fs::PermissionsExt::from_mode(0o700))
            .unwrap();
        dir
    }

    #[test]
    fn the_default_path_is_per_user() {
        assert_eq!(default_path(1234, None), Path::new("/tmp/gaitfarm-1234"));
        assert_eq!(
            default_path(1234, Some(OsStr::new("/run/user/1234"))),
            Path::new("/run/user/1234/gaitfarm")
        );
        // A relative runtime directory is ignored, as the XDG spec says.
        assert_eq!(
            default_path(7, Some(OsStr::new("relative"))),
            Path::new("/tmp/gaitfarm-7")
        );
    }

    #[test]
    fn a_fresh_directory_is_created_private_and_accepted_again() {
        use std::os::unix::fs::PermissionsExt;
        let dir = temp("fresh");
        let state = dir.join("gaitfarm");
        let got = StateDir::prepare(&state, current_uid()).unwrap();
        assert_eq!(got.path(), state);
        let mode = std::fs::metadata(&state).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);
        StateDir::prepare(&state, current_uid()).unwrap();
        StateDir::open(&state).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_planted_symlink_is_refused_and_not_followed() {
        let dir = temp("symlink");
        let target = dir.join("elsewhere");
        std::fs::create_dir(&target).unwrap();
        let state = dir.join("gaitfarm");
        std::os::unix::fs::symlink(&target, &state).unwrap();
        let err = StateDir::prepare(&state, current_uid()).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("symbolic link"), "{text}");
        assert!(text.contains(&state.display().to_string()), "{text}");
        assert!(!text.contains('\n'), "{text}");
        assert_eq!(std::fs::read_dir(&target).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_group_or_world_writable_directory_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = temp("writable");
        let state = dir.join("gaitfarm");
        for (mode, who) in [(0o777, "world-writable"), (0o770, "group-writable")] {
            let _ = std::fs::remove_dir(&state);
            std::fs::create_dir(&state).unwrap();
            std::fs::set_permissions(&state, PermissionsExt::from_mode(mode)).unwrap();
            let text = StateDir::prepare(&state, current_uid())
                .unwrap_err()
                .to_string();
            assert!(text.contains(who), "{text}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_of_another_user_is_refused() {
        let dir = temp("foreign");
        let state = dir.join("gaitfarm");
        std::fs::create_dir(&state).unwrap();
        // Checked against a uid that does not own it (no chown needed).
        let other = current_uid().wrapping_add(4242);
        let text = StateDir::prepare(&state, other).unwrap_err().to_string();
        assert!(
            text.contains(&format!("not to you (uid {other})")),
            "{text}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_in_its_place_is_refused() {
        let dir = temp("file");
        let state = dir.join("gaitfarm");
        std::fs::write(&state, b"").unwrap();
        let text = StateDir::prepare(&state, current_uid())
            .unwrap_err()
            .to_string();
        assert!(text.contains("not a directory"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
