//! The decoder against hostile bytes: property tests over arbitrary and
//! mutated messages, and a replay of the regression corpus in
//! `tests/corpus/` (every file is decoded as both message types; a file
//! named `ok-*` must decode to a message that encodes back to its bytes).
//! To keep an input that once broke the decoder, add it to the corpus.

use proptest::prelude::*;
use protocol::{DecodeError, FromWorker, PROTOCOL_VERSION, Role, ToWorker, decode, encode};

fn to_worker() -> impl Strategy<Value = ToWorker> {
    prop_oneof![
        "[a-z0-9]{0,32}".prop_map(|run_id| ToWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Coordinator,
            run_id,
        }),
        (
            any::<u64>(),
            ".{0,40}",
            any::<u64>(),
            prop::collection::vec(any::<u8>(), 0..64)
        )
            .prop_map(|(stage_seq, key, seed, context)| ToWorker::Stage {
                stage_seq,
                key,
                seed,
                context,
            }),
        (any::<u64>(), any::<u64>(), any::<u64>(), any::<u64>()).prop_map(
            |(stage_seq, batch_id, first, count)| ToWorker::Batch {
                stage_seq,
                batch_id,
                first,
                count,
            }
        ),
        Just(ToWorker::Shutdown),
    ]
}

fn from_worker() -> impl Strategy<Value = FromWorker> {
    prop_oneof![
        (any::<u32>(), any::<u32>()).prop_map(|(pid, slot)| FromWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Worker,
            pid,
            slot,
        }),
        (
            any::<u64>(),
            any::<u64>(),
            any::<u64>(),
            prop::collection::vec(prop::collection::vec(any::<u8>(), 0..16), 0..8)
        )
            .prop_map(
                |(stage_seq, batch_id, first, outputs)| FromWorker::Results {
                    stage_seq,
                    batch_id,
                    first,
                    outputs,
                }
            ),
        (any::<u64>(), any::<Option<u64>>(), ".{0,40}").prop_map(
            |(stage_seq, batch_id, message)| FromWorker::Failed {
                stage_seq,
                batch_id,
                message,
            }
        ),
    ]
}

/// A small edit of a byte string.
#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Set(usize, u8),
    Truncate(usize),
    Insert(usize, u8),
    Remove(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, v)| Mutation::Set(i, v)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(i, v)| Mutation::Insert(i, v)),
        any::<usize>().prop_map(Mutation::Remove),
    ]
}

fn mutate(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for m in mutations {
        let n = bytes.len();
        match *m {
            Mutation::Flip(i, b) if n > 0 => bytes[i % n] ^= 1 << b,
            Mutation::Set(i, v) if n > 0 => bytes[i % n] = v,
            Mutation::Truncate(i) => bytes.truncate(i % (n + 1)),
            Mutation::Insert(i, v) => bytes.insert(i % (n + 1), v),
            Mutation::Remove(i) if n > 0 => {
                bytes.remove(i % n);
            }
            _ => {}
        }
    }
    bytes
}

/// Decodes as both types; a successful decode must be stable.
fn decode_both(bytes: &[u8]) {
    if let Ok(m) = decode::<ToWorker>(bytes) {
        assert_eq!(encode(&m), bytes, "{m:?} does not encode back to its bytes");
    }
    if let Ok(m) = decode::<FromWorker>(bytes) {
        assert_eq!(encode(&m), bytes, "{m:?} does not encode back to its bytes");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic_the_decoder(bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        decode_both(&bytes);
    }

    #[test]
    fn mutated_messages_to_workers_never_panic_the_decoder(
        m in to_worker(),
        edits in prop::collection::vec(mutation(), 1..4),
    ) {
        decode_both(&mutate(encode(&m), &edits));
    }

    #[test]
    fn mutated_messages_from_workers_never_panic_the_decoder(
        m in from_worker(),
        edits in prop::collection::vec(mutation(), 1..4),
    ) {
        decode_both(&mutate(encode(&m), &edits));
    }

    #[test]
    fn every_message_round_trips(a in to_worker(), b in from_worker()) {
        prop_assert_eq!(decode::<ToWorker>(&encode(&a)).unwrap(), a);
        prop_assert_eq!(decode::<FromWorker>(&encode(&b)).unwrap(), b);
    }
}

fn corpus_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

#[test]
fn the_corpus_replays_without_panics() {
    let mut files: Vec<_> = std::fs::read_dir(corpus_dir())
        .expect("protocol/tests/corpus")
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 10, "corpus too small: {files:?}");
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        decode_both(&bytes);
        let decoded = decode::<ToWorker>(&bytes).is_ok() || decode::<FromWorker>(&bytes).is_ok();
        assert_eq!(
            decoded,
            name.starts_with("ok-"),
            "{name}: decodes = {decoded}"
        );
    }
}

#[test]
fn the_corpus_version_mismatches_are_reported_as_such() {
    for name in ["hello-version-99.bin", "hello-future-shape.bin"] {
        let bytes = std::fs::read(corpus_dir().join(name)).unwrap();
        let err = decode::<FromWorker>(&bytes).unwrap_err();
        assert!(
            matches!(err, DecodeError::VersionMismatch { theirs: 99, .. }),
            "{name}: {err:?}"
        );
    }
}

/// Writes the seed corpus (run with `GAITFARM_WRITE_CORPUS=1` after a
/// protocol change; review the diff).
#[test]
fn write_seed_corpus_when_asked() {
    if std::env::var_os("GAITFARM_WRITE_CORPUS").is_none() {
        return;
    }
    let dir = corpus_dir();
    let put = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    let hello = FromWorker::Hello {
        version: PROTOCOL_VERSION,
        role: Role::Worker,
        pid: 4242,
        slot: 1,
    };
    put("ok-hello-from-worker.bin", &encode(&hello));
    put(
        "ok-hello-to-worker.bin",
        &encode(&ToWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Coordinator,
            run_id: "abc123".into(),
        }),
    );
    let results = encode(&FromWorker::Results {
        stage_seq: 3,
        batch_id: 9,
        first: 1000,
        outputs: vec![vec![], vec![5; 20]],
    });
    put("ok-results.bin", &results);
    put(
        "ok-batch.bin",
        &encode(&ToWorker::Batch {
            stage_seq: 1,
            batch_id: 2,
            first: 300,
            count: u64::MAX,
        }),
    );
    put(
        "ok-failed.bin",
        &encode(&FromWorker::Failed {
            stage_seq: 1,
            batch_id: None,
            message: "unknown stage".into(),
        }),
    );
    put("results-truncated.bin", &results[..results.len() - 3]);
    let mut trailing = results.clone();
    trailing.push(0);
    put("results-trailing-byte.bin", &trailing);
    put("empty.bin", &[]);
    put("unknown-variant.bin", &[17]);
    let mut huge = vec![1u8, 0, 0, 0, 0xfd];
    huge.extend_from_slice(&(1u64 << 60).to_le_bytes());
    put("results-huge-length.bin", &huge);
    put(
        "hello-version-99.bin",
        &encode(&FromWorker::Hello {
            version: 99,
            role: Role::Worker,
            pid: 1,
            slot: 0,
        }),
    );
    // Variant 0, version 99, then fields this version does not know.
    put(
        "hello-future-shape.bin",
        &[0, 99, 5, b'e', b'x', b't', b'r', b'a'],
    );
    put(
        "hello-wrong-role.bin",
        &encode(&FromWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Coordinator,
            // (pid 1 would make it a valid coordinator hello)
            pid: 100_000,
            slot: 0,
        }),
    );
    let mut bad_utf8 = encode(&FromWorker::Failed {
        stage_seq: 1,
        batch_id: None,
        message: "ab".into(),
    });
    let n = bad_utf8.len();
    bad_utf8[n - 1] = 0xff;
    put("failed-invalid-utf8.bin", &bad_utf8);
    put("bool-option-tag-7.bin", &[2, 1, 7, 0]);
}
