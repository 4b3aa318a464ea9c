//! gaitfarm's wire protocol: the messages between the coordinator and its
//! workers, their bincode encoding, and the iceoryx2 channels that carry them.
//!
//! **Architecture Invariant:** only this crate knows the shared-memory
//! layout. The binaries see typed messages ([`ToWorker`], [`FromWorker`]) and
//! the channel wrappers in [`channel`]; neither names an iceoryx2 service.
//!
//! A session starts with a hello in each direction that carries
//! [`PROTOCOL_VERSION`] and the sender's [`Role`]; a peer of another version
//! is refused with [`DecodeError::VersionMismatch`], never a panic.

use serde::{Deserialize, Serialize, de::DeserializeOwned};

pub mod channel;
pub mod diagnose;
pub mod run;
pub mod state;

/// Bumped whenever a message changes shape. The `Hello` variants stay first
/// and keep `version` as their first field, so that any version can read
/// another's version number.
pub const PROTOCOL_VERSION: u32 = 2;

/// A worker groups the outputs of fast units for at most this long (in
/// milliseconds) before it sends them.
pub const STREAM_INTERVAL_MS: u64 = 50;

/// A unit that took this long (in milliseconds) or longer is sent alone,
/// at once: its send costs well under 1% of its time.
pub const SLOW_UNIT_MS: u64 = 10;

/// The largest message either side decodes (a guard against garbage lengths).
pub const MAX_MESSAGE_BYTES: usize = 1 << 30;

/// Who sent a hello.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Role {
    Coordinator,
    Worker,
}

/// Coordinator to worker, on the worker's `jobs` channel.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum ToWorker {
    /// The coordinator's answer to the worker's hello.
    Hello {
        version: u32,
        role: Role,
        run_id: String,
    },
    /// A stage's context; later batches of `stage_seq` use it.
    Stage {
        stage_seq: u64,
        /// `experiment/stage`, as `experiments::pipeline::stage` looks it up.
        key: String,
        seed: u64,
        context: Vec<u8>,
    },
    /// Compute units `first..first + count` of stage `stage_seq`.
    Batch {
        stage_seq: u64,
        batch_id: u64,
        first: u64,
        count: u64,
    },
    /// Exit cleanly.
    Shutdown,
}

/// Worker to coordinator, on the worker's `results` channel.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum FromWorker {
    /// Sent once the worker's channels are open.
    Hello {
        version: u32,
        role: Role,
        pid: u32,
        slot: u32,
    },
    /// The outputs of units `first..first + outputs.len()` of batch
    /// `batch_id`, in unit order, as they are computed: a worker streams a
    /// batch in several of these, so that a worker killed mid-batch loses
    /// at most what it had not sent yet, and silence means no progress.
    /// A finished unit is sent at once when it took [`SLOW_UNIT_MS`] or
    /// more, or when the last send was [`STREAM_INTERVAL_MS`] or more ago;
    /// faster units are grouped, and the last unit of a batch always ends
    /// a message. The batch is done once all its units came.
    Results {
        stage_seq: u64,
        batch_id: u64,
        first: u64,
        outputs: Vec<Vec<u8>>,
    },
    /// A stage could not be loaded (`batch_id` is `None`) or a unit
    /// panicked: the first unit of the batch not yet sent in `Results`
    /// (the worker sends what it finished before it, then this, and
    /// computes nothing more of the batch).
    Failed {
        stage_seq: u64,
        batch_id: Option<u64>,
        message: String,
    },
}

/// A message that could not be decoded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    #[error("peer speaks gaitfarm protocol version {theirs}, this binary speaks version {ours}")]
    VersionMismatch { ours: u32, theirs: u32 },
    #[error("hello from a {theirs:?}, expected a {expected:?}")]
    WrongRole { expected: Role, theirs: Role },
    #[error("malformed {what} message ({len} bytes)")]
    Malformed {
        what: &'static str,
        len: usize,
        #[source]
        source: bincode::error::DecodeError,
    },
    #[error("{what} message has {extra} trailing bytes")]
    TrailingBytes { what: &'static str, extra: usize },
}

/// A message type of this protocol.
pub trait Message: Serialize + DeserializeOwned {
    /// For error messages.
    const WHAT: &'static str;
    /// The role that sends this type's hello.
    const SENDER: Role;
    /// `Some((version, role))` when this is a hello.
    fn hello(&self) -> Option<(u32, Role)>;
}

impl Message for ToWorker {
    const WHAT: &'static str = "coordinator-to-worker";
    const SENDER: Role = Role::Coordinator;
    fn hello(&self) -> Option<(u32, Role)> {
        match self {
            ToWorker::Hello { version, role, .. } => Some((*version, *role)),
            _ => None,
        }
    }
}

impl Message for FromWorker {
    const WHAT: &'static str = "worker-to-coordinator";
    const SENDER: Role = Role::Worker;
    fn hello(&self) -> Option<(u32, Role)> {
        match self {
            FromWorker::Hello { version, role, .. } => Some((*version, *role)),
            _ => None,
        }
    }
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<MAX_MESSAGE_BYTES>()
}

/// Encodes a message.
pub fn encode<M: Message>(message: &M) -> Vec<u8> {
    // Plain data (no maps with non-string keys, no unsized sequences) always
    // encodes into a Vec.
    bincode::serde::encode_to_vec(message, config()).expect("bincode encoding of plain data")
}

/// Decodes a message; a hello of another version or from the wrong role is
/// an error, as is anything malformed.
pub fn decode<M: Message>(bytes: &[u8]) -> Result<M, DecodeError> {
    let decoded = bincode::serde::decode_from_slice::<M, _>(bytes, config());
    let (message, used) = match decoded {
        Ok(v) => v,
        Err(source) => {
            // A hello of another version may have another shape: report the
            // version, which every version puts in the same place.
            if let Some(theirs) = peek_hello_version(bytes)
                && theirs != PROTOCOL_VERSION
            {
                return Err(DecodeError::VersionMismatch {
                    ours: PROTOCOL_VERSION,
                    theirs,
                });
            }
            return Err(DecodeError::Malformed {
                what: M::WHAT,
                len: bytes.len(),
                source,
            });
        }
    };
    if let Some((theirs, role)) = message.hello() {
        if theirs != PROTOCOL_VERSION {
            return Err(DecodeError::VersionMismatch {
                ours: PROTOCOL_VERSION,
                theirs,
            });
        }
        if role != M::SENDER {
            return Err(DecodeError::WrongRole {
                expected: M::SENDER,
                theirs: role,
            });
        }
    }
    if used != bytes.len() {
        return Err(DecodeError::TrailingBytes {
            what: M::WHAT,
            extra: bytes.len() - used,
        });
    }
    Ok(message)
}

/// The version in a hello (variant 0, first field), if `bytes` start like one.
fn peek_hello_version(bytes: &[u8]) -> Option<u32> {
    let ((variant, version), _) =
        bincode::serde::decode_from_slice::<(u32, u32), _>(bytes, config()).ok()?;
    (variant == 0).then_some(version)
}

#[cfg(test)]
mod tests;
