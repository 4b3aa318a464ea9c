//! The stage cache: a stage's unit outputs kept between runs, so that a run
//! whose earlier stages match another's reuses them instead of computing
//! them again (Snakemake's reuse of outputs whose inputs did not change).
//!
//! A stage's (or a round's) outputs are determined by what its units read:
//! its encoded context (the parameters the stage reads, copied out of the
//! resolved manifest, and what it took from earlier stages' artifacts),
//! the science's build fingerprint, the seed its units draw from, its
//! label and its number of units. The entry's key is the BLAKE3 digest of
//! all of these (see [`key`]); the journal's `context` digest is already
//! the first two. Gathering still runs on the outputs, so a run that
//! reuses every stage writes the same bytes as one that computed them
//! (tested in `tests/tests/cache.rs`).
//!
//! Layout: `DIR/v1/<2 hex>/<64 hex>`, each entry
//!
//! ```text
//! gaitfarm cache v1
//! key <64 hex>
//! stage <label>
//! units <n>
//! sum blake3:<64 hex>     digest of everything after the empty line
//! <empty line>
//! per unit, in order: len u64 LE | output
//! ```
//!
//! An entry whose header names another key, stage or unit count
//! (a foreign entry), whose sum does not match (a corrupted one), or that
//! is not a plain file of the user's with owner-only permissions is
//! reported, removed and computed again; it is never used.
//!
//! `DIR` is `--cache DIR`, else `$GAITFARM_CACHE`, else
//! `$XDG_CACHE_HOME/gaitfarm`, else `~/.cache/gaitfarm`
//! (`--no-cache` or `GAITFARM_CACHE=off` turn it off). It gets the checks
//! of the iceoryx2 state directory (`protocol::state`): created 0700,
//! refused when it is a symbolic link, another user's, group- or
//! world-writable, or in a parent others could swap it out of. Entries are
//! written 0600 to a temporary name and renamed into place, so a reader
//! never sees half an entry.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use protocol::state::{StateDir, StateDirError, current_uid};

const MAGIC: &str = "gaitfarm cache v1";
const VERSION_DIR: &str = "v1";
/// Headers are a few hundred bytes.
const MAX_HEADER: usize = 4096;

/// The environment variable naming the cache directory (`off`: none).
pub const ENV: &str = "GAITFARM_CACHE";

/// Why the cache directory cannot be used (bad input: exit 2).
#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    #[error("{}: refusing this cache directory: {reason}; {remedy}", path.display())]
    Untrusted {
        path: PathBuf,
        reason: String,
        remedy: String,
    },
    #[error("{}: cannot use this cache directory: {error}; {remedy}", path.display())]
    Io {
        path: PathBuf,
        error: String,
        remedy: String,
    },
    #[error("the cache directory must be an absolute path or relative to this one ({0})")]
    NoHome(String),
}

/// What to tell a user whose cache directory was refused.
const ELSEWHERE: &str = "choose a directory of your own with --cache DIR (or GAITFARM_CACHE, XDG_CACHE_HOME), or --no-cache";

/// The cache directory a run uses by default: `$GAITFARM_CACHE`, else
/// `$XDG_CACHE_HOME/gaitfarm` (when absolute), else `~/.cache/gaitfarm`;
/// `None` when `GAITFARM_CACHE=off` or there is no home.
pub fn default_dir() -> Option<PathBuf> {
    if let Some(v) = std::env::var_os(ENV) {
        if v == "off" {
            return None;
        }
        if !v.is_empty() {
            return Some(PathBuf::from(v));
        }
    }
    match std::env::var_os("XDG_CACHE_HOME").map(PathBuf::from) {
        Some(dir) if dir.is_absolute() => Some(dir.join("gaitfarm")),
        _ => std::env::var_os("HOME")
            .map(PathBuf::from)
            .filter(|h| h.is_absolute())
            .map(|h| h.join(".cache").join("gaitfarm")),
    }
}

/// `--cache DIR` and `--no-cache`, for every command that runs stages.
#[derive(Debug, Clone, clap::Args)]
pub struct CacheArgs {
    /// The stage cache shared between runs: a stage whose parameters,
    /// inputs, code and seed match a cached one is reused, not computed.
    /// Default: $GAITFARM_CACHE, else $XDG_CACHE_HOME/gaitfarm, else
    /// ~/.cache/gaitfarm.
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    pub cache: Option<PathBuf>,
    /// Compute every stage; read and write no cache.
    #[arg(long)]
    pub no_cache: bool,
}

impl CacheArgs {
    /// The checked cache these arguments name, if any.
    pub fn open(&self) -> Result<Option<Cache>, CacheError> {
        if self.no_cache {
            return Ok(None);
        }
        match self.cache.clone().or_else(default_dir) {
            Some(dir) => Cache::open(&dir).map(Some),
            None => Ok(None),
        }
    }
}

/// What a lookup found.
#[derive(Debug)]
pub enum Lookup {
    /// Every unit's output, in unit order.
    Hit(Vec<Vec<u8>>),
    Miss,
    /// An entry was there but could not be trusted (removed): why.
    Bad(String),
}

/// A checked cache directory.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
    uid: u32,
}

/// The key of a stage's (or round's) outputs: BLAKE3 over the format, the
/// label, the units, the context digest (context and build fingerprint)
/// and the seed the units draw from.
pub fn key(label: &str, units: u64, context: &str, seed: u64) -> String {
    let mut h = blake3::Hasher::new();
    for part in [MAGIC, label, &units.to_string(), context, &seed.to_string()] {
        h.update(&(part.len() as u64).to_le_bytes());
        h.update(part.as_bytes());
    }
    h.finalize().to_hex().to_string()
}

impl Cache {
    /// Creates `dir` (and its parents) if missing and checks it as the
    /// iceoryx2 state directory is checked.
    pub fn open(dir: &Path) -> Result<Cache, CacheError> {
        let dir = std::path::absolute(dir).map_err(|e| CacheError::NoHome(e.to_string()))?;
        if let Some(parent) = dir.parent()
            && !parent.exists()
        {
            fs::DirBuilder::new()
                .recursive(true)
                .mode(0o700)
                .create(parent)
                .map_err(|e| CacheError::Io {
                    path: parent.to_owned(),
                    error: e.to_string(),
                    remedy: ELSEWHERE.into(),
                })?;
        }
        let uid = current_uid();
        StateDir::prepare(&dir, uid).map_err(|e| match e {
            StateDirError::Untrusted {
                path,
                reason,
                remedy,
            } => CacheError::Untrusted {
                path,
                reason,
                remedy: cache_remedy(remedy),
            },
            StateDirError::Io {
                path,
                action,
                error,
                remedy,
            } => CacheError::Io {
                path,
                error: format!("cannot {action} it: {error}"),
                remedy: cache_remedy(remedy),
            },
            e => CacheError::Io {
                path: dir.clone(),
                error: e.to_string(),
                remedy: ELSEWHERE.into(),
            },
        })?;
        Ok(Cache { dir, uid })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, key: &str) -> PathBuf {
        self.dir.join(VERSION_DIR).join(&key[..2]).join(key)
    }

    /// Whether an entry for `key` is there (unchecked).
    pub fn contains(&self, key: &str) -> bool {
        self.path(key).is_file()
    }

    /// The outputs stored under `key` for `label` and `units`, checked.
    pub fn get(&self, key: &str, label: &str, units: u64) -> Lookup {
        let path = self.path(key);
        let file = match OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NOFOLLOW)
            .open(&path)
        {
            Ok(f) => f,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Lookup::Miss,
            Err(e) => return self.bad(&path, format!("cannot be opened ({e})")),
        };
        match self.read(file, key, label, units) {
            Ok(outputs) => Lookup::Hit(outputs),
            Err(why) => self.bad(&path, why),
        }
    }

    fn bad(&self, path: &Path, why: String) -> Lookup {
        let _ = fs::remove_file(path);
        Lookup::Bad(format!("cache entry {} {why}", path.display()))
    }

    fn read(
        &self,
        mut file: File,
        key: &str,
        label: &str,
        units: u64,
    ) -> Result<Vec<Vec<u8>>, String> {
        let meta = file
            .metadata()
            .map_err(|e| format!("cannot be inspected ({e})"))?;
        if !meta.file_type().is_file() {
            return Err("is not a plain file".into());
        }
        if meta.uid() != self.uid {
            return Err(format!(
                "belongs to uid {}, not to you (uid {})",
                meta.uid(),
                self.uid
            ));
        }
        if meta.mode() & 0o077 != 0 {
            return Err(format!(
                "is not owner-only (mode {:04o})",
                meta.mode() & 0o7777
            ));
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        file.read_to_end(&mut bytes)
            .map_err(|e| format!("cannot be read ({e})"))?;
        let window = &bytes[..bytes.len().min(MAX_HEADER)];
        let end = window
            .windows(2)
            .position(|w| w == b"\n\n")
            .map(|i| i + 2)
            .ok_or("has no header (foreign or corrupted)")?;
        let header =
            std::str::from_utf8(&bytes[..end]).map_err(|_| "has a header that is not text")?;
        let mut lines = header.lines();
        let mut field = |name: &str| {
            lines
                .next()
                .and_then(|l| l.strip_prefix(name))
                .and_then(|v| v.strip_prefix(' '))
                .map(str::to_owned)
        };
        let magic_ok = header.lines().next() == Some(MAGIC);
        let _ = field("");
        let (Some(k), Some(stage), Some(n), Some(sum)) =
            (field("key"), field("stage"), field("units"), field("sum"))
        else {
            return Err("is not a gaitfarm cache entry (foreign)".into());
        };
        if !magic_ok {
            return Err("is not a gaitfarm cache v1 entry (foreign)".into());
        }
        if k != key || stage != label || n != units.to_string() {
            return Err(format!(
                "is foreign: it holds stage {stage} ({n} units, key {k}), not {label} ({units} units)"
            ));
        }
        let body = &bytes[end..];
        if sum != format!("blake3:{}", blake3::hash(body).to_hex()) {
            return Err("is corrupted: its checksum does not match".into());
        }
        let mut outputs = Vec::with_capacity(units as usize);
        let mut at = 0usize;
        for _ in 0..units {
            let len = body
                .get(at..at + 8)
                .and_then(|b| b.try_into().ok())
                .map(u64::from_le_bytes)
                .ok_or("is truncated")? as usize;
            let out = body.get(at + 8..at + 8 + len).ok_or("is truncated")?;
            outputs.push(out.to_vec());
            at += 8 + len;
        }
        if at != body.len() {
            return Err("has bytes after its last unit".into());
        }
        Ok(outputs)
    }

    /// Stores `outputs` (every unit's, in unit order) under `key`.
    pub fn put<'a>(
        &self,
        key: &str,
        label: &str,
        outputs: impl ExactSizeIterator<Item = &'a Vec<u8>>,
    ) -> io::Result<()> {
        let path = self.path(key);
        let sub = path.parent().expect("entries are in subdirectories");
        fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(sub)?;
        let units = outputs.len();
        let mut body = Vec::new();
        for o in outputs {
            body.extend_from_slice(&(o.len() as u64).to_le_bytes());
            body.extend_from_slice(o);
        }
        let header = format!(
            "{MAGIC}\nkey {key}\nstage {label}\nunits {units}\nsum blake3:{}\n\n",
            blake3::hash(&body).to_hex()
        );
        let tmp = sub.join(format!(".{key}.{}.tmp", std::process::id()));
        let result = (|| {
            let mut f = OpenOptions::new()
                .write(true)
                .create_new(true)
                .mode(0o600)
                .custom_flags(libc::O_NOFOLLOW)
                .open(&tmp)?;
            f.write_all(header.as_bytes())?;
            f.write_all(&body)?;
            f.set_permissions(fs::Permissions::from_mode(0o600))?;
            fs::rename(&tmp, &path)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        result
    }

    /// Every entry: path, size and last modification, oldest first.
    fn entries(&self) -> Vec<(PathBuf, u64, std::time::SystemTime)> {
        let mut out = Vec::new();
        let Ok(subs) = fs::read_dir(self.dir.join(VERSION_DIR)) else {
            return out;
        };
        for sub in subs.filter_map(Result::ok) {
            let Ok(files) = fs::read_dir(sub.path()) else {
                continue;
            };
            for f in files.filter_map(Result::ok) {
                if let Ok(m) = f.metadata()
                    && m.is_file()
                {
                    let when = m.modified().unwrap_or(std::time::UNIX_EPOCH);
                    out.push((f.path(), m.len(), when));
                }
            }
        }
        out.sort_by(|a, b| a.2.cmp(&b.2).then_with(|| a.0.cmp(&b.0)));
        out
    }

    /// Entries and bytes.
    pub fn size(&self) -> (usize, u64) {
        let e = self.entries();
        (e.len(), e.iter().map(|e| e.1).sum())
    }

    /// Removes the oldest entries until at most `max_bytes` remain; returns
    /// the entries and bytes removed.
    pub fn prune(&self, max_bytes: u64) -> io::Result<(usize, u64)> {
        let entries = self.entries();
        let mut total: u64 = entries.iter().map(|e| e.1).sum();
        let (mut n, mut bytes) = (0, 0);
        for (path, len, _) in entries {
            if total <= max_bytes {
                break;
            }
            fs::remove_file(&path)?;
            total -= len;
            n += 1;
            bytes += len;
        }
        Ok((n, bytes))
    }
}

fn cache_remedy(remedy: String) -> String {
    if remedy.contains("XDG_RUNTIME_DIR") || remedy.is_empty() {
        ELSEWHERE.into()
    } else {
        remedy
    }
}

/// `bytes` readably: `12.3 MB`.
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    match bytes {
        0..1_000 => format!("{bytes} B"),
        1_000..1_000_000 => format!("{:.1} kB", b / 1e3),
        1_000_000..1_000_000_000 => format!("{:.1} MB", b / 1e6),
        _ => format!("{:.2} GB", b / 1e9),
    }
}

/// A size as typed for `cache prune --max-size`: `500M`, `2G`, `10k`,
/// `0`, or plain bytes.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (num, mult) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let m = match c.to_ascii_uppercase() {
                'K' => 1e3,
                'M' => 1e6,
                'G' => 1e9,
                'T' => 1e12,
                'B' => 1.0,
                _ => return Err(format!("`{text}`: expected a size such as 500M or 2G")),
            };
            (&t[..i], m)
        }
        _ => (t, 1.0),
    };
    let n: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: expected a size such as 500M or 2G"))?;
    if !(n >= 0.0 && n.is_finite()) {
        return Err(format!("`{text}`: a size is at least 0"));
    }
    Ok((n * mult) as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp() -> (tempfile::TempDir, Cache) {
        let t = tempfile::tempdir().unwrap();
        let c = Cache::open(&t.path().join("cache")).unwrap();
        (t, c)
    }

    #[test]
    fn an_entry_round_trips_and_a_changed_byte_is_caught() {
        let (_t, c) = temp();
        let outs = vec![b"one".to_vec(), Vec::new(), b"three".to_vec()];
        let k = key("a/b", 3, "blake3:x", 7);
        assert!(matches!(c.get(&k, "a/b", 3), Lookup::Miss));
        c.put(&k, "a/b", outs.iter()).unwrap();
        let mode = fs::metadata(c.path(&k)).unwrap().mode() & 0o777;
        assert_eq!(mode, 0o600);
        match c.get(&k, "a/b", 3) {
            Lookup::Hit(o) => assert_eq!(o, outs),
            other => panic!("{other:?}"),
        }
        let mut bytes = fs::read(c.path(&k)).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 1;
        fs::write(c.path(&k), &bytes).unwrap();
        match c.get(&k, "a/b", 3) {
            Lookup::Bad(why) => assert!(why.contains("checksum"), "{why}"),
            other => panic!("{other:?}"),
        }
        assert!(!c.contains(&k), "a bad entry is removed");
    }

    #[test]
    fn a_foreign_entry_is_refused() {
        let (_t, c) = temp();
        let (k1, k2) = (key("a/b", 1, "c", 1), key("a/b", 1, "c", 2));
        c.put(&k1, "a/b", [b"x".to_vec()].iter()).unwrap();
        // k2's entry lives under its own two-character directory.
        fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(c.path(&k2).parent().unwrap())
            .unwrap();
        fs::copy(c.path(&k1), c.path(&k2)).unwrap();
        fs::set_permissions(c.path(&k2), fs::Permissions::from_mode(0o600)).unwrap();
        match c.get(&k2, "a/b", 1) {
            Lookup::Bad(why) => assert!(why.contains("foreign"), "{why}"),
            other => panic!("{other:?}"),
        }
        c.put(&k1, "a/b", [b"x".to_vec()].iter()).unwrap();
        fs::set_permissions(c.path(&k1), fs::Permissions::from_mode(0o644)).unwrap();
        match c.get(&k1, "a/b", 1) {
            Lookup::Bad(why) => assert!(why.contains("owner-only"), "{why}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn prune_removes_the_oldest_first() {
        let (_t, c) = temp();
        for i in 0..3u64 {
            let k = key("s", 1, "c", i);
            c.put(&k, "s", [vec![0u8; 100]].iter()).unwrap();
            let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1000 + i);
            File::options()
                .write(true)
                .open(c.path(&k))
                .unwrap()
                .set_modified(t)
                .unwrap();
        }
        let (n, total) = c.size();
        assert_eq!(n, 3);
        let (removed, _) = c.prune(total - 1).unwrap();
        assert_eq!(removed, 1);
        assert!(!c.contains(&key("s", 1, "c", 0)));
        assert!(c.contains(&key("s", 1, "c", 2)));
        assert_eq!(c.prune(0).unwrap().0, 2);
    }

    #[test]
    fn a_world_writable_cache_directory_is_refused() {
        let t = tempfile::tempdir().unwrap();
        let dir = t.path().join("cache");
        fs::create_dir(&dir).unwrap();
        fs::set_permissions(&dir, fs::Permissions::from_mode(0o777)).unwrap();
        let e = Cache::open(&dir).unwrap_err().to_string();
        assert!(
            e.contains("refusing this cache directory") && e.contains("world-writable"),
            "{e}"
        );
    }

    #[test]
    fn sizes_read_and_print() {
        assert_eq!(parse_size("500M").unwrap(), 500_000_000);
        assert_eq!(parse_size("0").unwrap(), 0);
        assert!(parse_size("big").is_err());
        assert_eq!(human(1_500_000), "1.5 MB");
    }
}
