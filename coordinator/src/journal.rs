//! The journal: every unit output, appended to a file as it arrives, so that
//! a killed run loses almost nothing and a resumed one computes only what
//! is missing.
//!
//! One file per stage (`<experiment>__<stage>.log`) or per shard of a stage
//! (`<experiment>__<stage>.shard-K-of-N.log`), in `DIR/.gaitfarm/journal/`;
//! a stage that runs in rounds has them per round
//! (`<experiment>__<stage>.round-R.log`, `….round-R.shard-K-of-N.log`,
//! header `stage <experiment>/<stage> round R`; see [`crate::rounds`]).
//! A file is a text header, then binary records:
//!
//! ```text
//! gaitfarm journal v2
//! manifest blake3:<64 hex>       digest of the resolved manifest
//! stage <experiment>/<stage>
//! shard all | K/N
//! units <units of the stage>
//! context blake3:<64 hex>        digest of the stage's encoded context and
//!                                the science's build fingerprint
//! <empty line>
//! record*: len u32 LE | crc u32 LE | unit u64 LE | output (len - 8 bytes)
//! ```
//!
//! `crc` is CRC32C (Castagnoli, as in LevelDB's and RocksDB's log records)
//! over the `len` bytes and the payload (unit and output); the digests of
//! a run's identity are BLAKE3, so that two different manifests or
//! contexts never pass for one. A reader keeps the longest prefix of whole records whose sums
//! match; a torn or corrupt tail (and anything after it) is reported and
//! ignored, so its units are computed again, never used. A writer that
//! reopens a file first cuts it back to that prefix.
//!
//! **fsync policy:** records go through a 64 KiB buffer; the buffer is
//! written and the file `fdatasync`ed at most every [`SYNC_INTERVAL`]
//! (0.5 s), and always when a stage (or an interrupted run) ends. A killed
//! coordinator thus loses at most the last half second of results, a
//! crashed machine the same; neither can make the journal lie.
//!
//! Only one process writes a file at a time (an exclusive `flock`); readers
//! never modify files, so shards of one stage can run at once on a shared
//! file system, each appending to its own file.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::rounds::Round;
use crate::shard::Shard;

/// The longest time a journaled output stays unsynced.
pub const SYNC_INTERVAL: Duration = Duration::from_millis(500);

const MAGIC: &str = "gaitfarm journal v2";
/// Headers are a few hundred bytes; anything longer is not one.
const MAX_HEADER: usize = 4096;
/// len (4) + crc (4).
const RECORD_PREFIX: usize = 8;

/// CRC32C, the records' checksum.
const CRC32C: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);

/// `blake3:<hex>` of `bytes`: the digest of manifests and contexts.
pub fn digest(bytes: &[u8]) -> String {
    format!("blake3:{}", blake3::hash(bytes).to_hex())
}

/// The checksum of a record: CRC32C over its length bytes and payload
/// (the payload given in parts, as it is written).
fn checksum(len: &[u8; 4], payload: &[&[u8]]) -> u32 {
    let mut digest = CRC32C.digest();
    digest.update(len);
    for part in payload {
        digest.update(part);
    }
    digest.finalize()
}

/// What a journal file belongs to; a file whose header differs is refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// [`digest`] of the resolved manifest.
    pub manifest: String,
    /// `experiment/stage`, or `experiment/stage round R` ([`Round::label`]).
    pub stage: String,
    /// `None` for a whole-stage file.
    pub shard: Option<Shard>,
    pub units: u64,
    /// [`digest`] of the stage's encoded context.
    pub context: String,
}

impl Header {
    fn render(&self) -> String {
        let shard = self
            .shard
            .map_or_else(|| "all".to_owned(), |s| s.to_string());
        format!(
            "{MAGIC}\nmanifest {}\nstage {}\nshard {shard}\nunits {}\ncontext {}\n\n",
            self.manifest, self.stage, self.units, self.context
        )
    }

    /// The fields a file must share with the run to be used (the shard may
    /// differ: every shard's file serves the whole stage).
    fn mismatch(&self, found: &Header) -> Option<(&'static str, String, String)> {
        let pairs = [
            ("manifest", &self.manifest, &found.manifest),
            ("stage", &self.stage, &found.stage),
            ("context", &self.context, &found.context),
        ];
        if let Some((field, want, got)) = pairs.into_iter().find(|(_, a, b)| a != b) {
            return Some((field, want.clone(), got.clone()));
        }
        (self.units != found.units)
            .then(|| ("units", self.units.to_string(), found.units.to_string()))
    }
}

/// Why a journal cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JournalError {
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: io::Error },
    #[error("{}: not a gaitfarm journal ({reason})", path.display())]
    NotAJournal { path: PathBuf, reason: String },
    #[error(
        "{}: written for another {field} ({found}, this run has {expected}); \
         remove it or rerun with --force to start afresh",
        path.display()
    )]
    Mismatch {
        path: PathBuf,
        field: &'static str,
        expected: String,
        found: String,
    },
    #[error("{}: another gaitfarm process is writing this journal", path.display())]
    Busy { path: PathBuf },
    #[error("unit {unit}: output of {len} bytes is too large to journal")]
    TooLarge { unit: u64, len: usize },
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> JournalError + '_ {
    move |error| JournalError::Io {
        path: path.to_owned(),
        error,
    }
}

/// A journal file as read: its header and the records of its valid prefix.
#[derive(Debug)]
pub struct JournalFile {
    pub header: Header,
    pub records: Vec<(u64, Vec<u8>)>,
    /// Bytes of header and whole, matching records.
    pub valid_len: u64,
    /// Bytes after `valid_len` that were ignored (a torn or corrupt tail).
    pub dropped: u64,
}

/// Reads `path`. `Ok(None)` for a file too short to hold a whole header
/// (created by a run killed at once): it holds nothing.
pub fn read_file(path: &Path) -> Result<Option<JournalFile>, JournalError> {
    let bytes = fs::read(path).map_err(io_error(path))?;
    let Some(end) = find_header_end(&bytes) else {
        let looks_torn = bytes.len() < MAX_HEADER
            && MAGIC
                .as_bytes()
                .starts_with(&bytes[..bytes.len().min(MAGIC.len())]);
        if looks_torn {
            return Ok(None);
        }
        return Err(JournalError::NotAJournal {
            path: path.to_owned(),
            reason: "no header".into(),
        });
    };
    let header = parse_header(&bytes[..end]).map_err(|reason| JournalError::NotAJournal {
        path: path.to_owned(),
        reason,
    })?;
    let mut records = Vec::new();
    let mut at = end;
    while let Some((unit, output, next)) = record_at(&bytes, at) {
        records.push((unit, output.to_vec()));
        at = next;
    }
    Ok(Some(JournalFile {
        header,
        records,
        valid_len: at as u64,
        dropped: (bytes.len() - at) as u64,
    }))
}

fn find_header_end(bytes: &[u8]) -> Option<usize> {
    let window = &bytes[..bytes.len().min(MAX_HEADER)];
    window.windows(2).position(|w| w == b"\n\n").map(|i| i + 2)
}

fn parse_header(bytes: &[u8]) -> Result<Header, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "header is not UTF-8".to_owned())?;
    let mut lines = text.lines();
    if lines.next() != Some(MAGIC) {
        return Err(format!("first line is not `{MAGIC}`"));
    }
    let mut field = |name: &str| -> Result<String, String> {
        lines
            .next()
            .and_then(|l| l.strip_prefix(name))
            .and_then(|v| v.strip_prefix(' '))
            .map(str::to_owned)
            .ok_or_else(|| format!("no `{name}` line"))
    };
    let manifest = field("manifest")?;
    let stage = field("stage")?;
    let shard = match field("shard")?.as_str() {
        "all" => None,
        s => Some(s.parse::<Shard>().map_err(|e| e.to_string())?),
    };
    let units = field("units")?
        .parse()
        .map_err(|_| "bad `units`".to_owned())?;
    let context = field("context")?;
    Ok(Header {
        manifest,
        stage,
        shard,
        units,
        context,
    })
}

/// The record at `at`, if whole and intact, and where the next starts.
fn record_at(bytes: &[u8], at: usize) -> Option<(u64, &[u8], usize)> {
    let prefix = bytes.get(at..at.checked_add(RECORD_PREFIX)?)?;
    let len_bytes: [u8; 4] = prefix[..4].try_into().ok()?;
    let len = u32::from_le_bytes(len_bytes) as usize;
    let sum = u32::from_le_bytes(prefix[4..].try_into().ok()?);
    let start = at + RECORD_PREFIX;
    let payload = bytes.get(start..start.checked_add(len)?)?;
    if len < 8 || checksum(&len_bytes, &[payload]) != sum {
        return None;
    }
    let unit = u64::from_le_bytes(payload[..8].try_into().ok()?);
    Some((unit, &payload[8..], start + len))
}

/// Appends records to one journal file; see the module docs for when they
/// reach the disk.
#[derive(Debug)]
pub struct Writer {
    path: PathBuf,
    out: BufWriter<File>,
    last_sync: Instant,
    written: u64,
}

impl Writer {
    /// Opens (or creates) `path` for appending, after checking its header
    /// against `header` and cutting off a torn tail.
    pub fn open(path: &Path, header: &Header) -> Result<Writer, JournalError> {
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(io_error(path))?;
        match rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive) {
            Ok(()) => {}
            Err(rustix::io::Errno::WOULDBLOCK) => {
                return Err(JournalError::Busy {
                    path: path.to_owned(),
                });
            }
            // A file system without locks: go on unlocked.
            Err(_) => {}
        }
        // Read only once the lock is held: the file cannot grow any more.
        let existing = read_file(path)?;
        if let Some((field, expected, found)) =
            existing.as_ref().and_then(|f| header.mismatch(&f.header))
        {
            return Err(JournalError::Mismatch {
                path: path.to_owned(),
                field,
                expected,
                found,
            });
        }
        let fresh = existing.is_none();
        let keep = existing.as_ref().map_or(0, |f| f.valid_len);
        file.set_len(keep).map_err(io_error(path))?;
        file.seek(io::SeekFrom::End(0)).map_err(io_error(path))?;
        if fresh {
            file.write_all(header.render().as_bytes())
                .and_then(|()| file.sync_all())
                .map_err(io_error(path))?;
            if let Some(dir) = path.parent() {
                // Make the new file's name durable too (best effort).
                let _ = File::open(dir).and_then(|d| d.sync_all());
            }
        }
        Ok(Writer {
            path: path.to_owned(),
            out: BufWriter::with_capacity(64 * 1024, file),
            last_sync: Instant::now(),
            written: 0,
        })
    }

    /// Appends one unit's output.
    pub fn append(&mut self, unit: u64, output: &[u8]) -> Result<(), JournalError> {
        let len = output
            .len()
            .checked_add(8)
            .and_then(|l| u32::try_from(l).ok())
            .ok_or(JournalError::TooLarge {
                unit,
                len: output.len(),
            })?;
        let len_bytes = len.to_le_bytes();
        let unit_bytes = unit.to_le_bytes();
        let sum = checksum(&len_bytes, &[&unit_bytes, output]);
        let path = &self.path;
        (|| {
            self.out.write_all(&len_bytes)?;
            self.out.write_all(&sum.to_le_bytes())?;
            self.out.write_all(&unit_bytes)?;
            self.out.write_all(output)
        })()
        .map_err(io_error(path))?;
        self.written += 1;
        if self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.sync()?;
        }
        Ok(())
    }

    /// Writes the buffer and syncs the file's data.
    pub fn sync(&mut self) -> Result<(), JournalError> {
        let path = &self.path;
        self.out.flush().map_err(io_error(path))?;
        self.out.get_ref().sync_data().map_err(io_error(path))?;
        self.last_sync = Instant::now();
        Ok(())
    }

    /// Records appended through this writer.
    pub fn written(&self) -> u64 {
        self.written
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        // Best effort; `sync` is what callers rely on.
        let _ = self.out.flush();
    }
}

/// The file name of a stage's (or a round's, or a shard's) journal.
pub fn file_name(stage: &Round, shard: Option<Shard>) -> String {
    let base = stage.stem();
    match shard {
        None => format!("{base}.log"),
        Some(s) => format!("{base}.shard-{}-of-{}.log", s.index, s.count),
    }
}

/// Every unit output of a stage found in its journal files.
#[derive(Debug, Default)]
pub struct StageRecords {
    pub outputs: BTreeMap<u64, Vec<u8>>,
    /// Units found more than once (in one file or several), ascending.
    pub doubled: Vec<u64>,
    /// Files whose tail was ignored, with the bytes dropped.
    pub torn: Vec<(PathBuf, u64)>,
    /// The files read.
    pub files: Vec<PathBuf>,
    /// The shards whose files were read (none for whole-stage files).
    pub shards: Vec<Shard>,
}

/// Reads and merges every journal file of `header.stage` in `dir`; each must
/// match `header` (manifest, stage, context, units). Units at or beyond
/// `header.units` are ignored.
pub fn read_stage(
    dir: &Path,
    stage: &Round,
    header: &Header,
) -> Result<StageRecords, JournalError> {
    let prefix = format!("{}.", stage.stem());
    // `<stem>.log` or `<stem>.shard-K-of-N.log`: never another round's.
    let ours = |name: &str| {
        name.strip_prefix(&prefix).is_some_and(|rest| {
            rest == "log" || (rest.starts_with("shard-") && rest.ends_with(".log"))
        })
    };
    let mut files: Vec<PathBuf> = match fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(ours))
            .collect(),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Vec::new(),
        Err(error) => {
            return Err(JournalError::Io {
                path: dir.to_owned(),
                error,
            });
        }
    };
    files.sort();
    let mut merged = StageRecords::default();
    for path in files {
        let Some(file) = read_file(&path)? else {
            merged.files.push(path);
            continue;
        };
        if let Some((field, expected, found)) = header.mismatch(&file.header) {
            return Err(JournalError::Mismatch {
                path,
                field,
                expected,
                found,
            });
        }
        merged.shards.extend(file.header.shard);
        if file.dropped > 0 {
            merged.torn.push((path.clone(), file.dropped));
        }
        for (unit, output) in file.records {
            if unit >= header.units {
                continue;
            }
            if merged.outputs.insert(unit, output).is_some() {
                merged.doubled.push(unit);
            }
        }
        merged.files.push(path);
    }
    merged.doubled.sort_unstable();
    merged.doubled.dedup();
    Ok(merged)
}

#[cfg(test)]
mod tests;
