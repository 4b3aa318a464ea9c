use super::*;

fn samples_to_worker() -> Vec<ToWorker> {
    vec![
        ToWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Coordinator,
            run_id: "r1".into(),
        },
        ToWorker::Stage {
            stage_seq: 3,
            key: "diagnostics/echo".into(),
            seed: 7,
            context: vec![1, 2, 3],
        },
        ToWorker::Batch {
            stage_seq: 3,
            batch_id: 9,
            first: 1000,
            count: 4096,
        },
        ToWorker::Shutdown,
    ]
}

fn samples_from_worker() -> Vec<FromWorker> {
    vec![
        FromWorker::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Worker,
            pid: 42,
            slot: 1,
        },
        FromWorker::Results {
            stage_seq: 3,
            batch_id: 9,
            first: 1000,
            outputs: vec![vec![], vec![5; 64]],
        },
        FromWorker::Failed {
            stage_seq: 3,
            batch_id: Some(9),
            message: "unit 1003 panicked".into(),
        },
        FromWorker::Failed {
            stage_seq: 3,
            batch_id: None,
            message: "unknown stage".into(),
        },
    ]
}

#[test]
fn every_message_round_trips() {
    for m in samples_to_worker() {
        assert_eq!(decode::<ToWorker>(&encode(&m)).unwrap(), m);
    }
    for m in samples_from_worker() {
        assert_eq!(decode::<FromWorker>(&encode(&m)).unwrap(), m);
    }
}

#[test]
fn a_hello_of_another_version_is_a_version_mismatch() {
    let hello = FromWorker::Hello {
        version: PROTOCOL_VERSION + 1,
        role: Role::Worker,
        pid: 1,
        slot: 0,
    };
    let err = decode::<FromWorker>(&encode(&hello)).unwrap_err();
    assert!(
        matches!(err, DecodeError::VersionMismatch { ours: PROTOCOL_VERSION, theirs } if theirs == PROTOCOL_VERSION + 1),
        "{err:?}"
    );
    assert!(err.to_string().contains("version"), "{err}");
}

#[test]
fn a_hello_of_another_shape_still_reports_its_version() {
    // What a future version's hello might look like: variant 0, version,
    // then fields this version does not know.
    let future = bincode::serde::encode_to_vec((0u32, 99u32, "extra", [1u8; 3]), config()).unwrap();
    let err = decode::<ToWorker>(&future).unwrap_err();
    assert!(
        matches!(err, DecodeError::VersionMismatch { theirs: 99, .. }),
        "{err:?}"
    );
}

#[test]
fn a_hello_from_the_wrong_role_is_refused() {
    let hello = FromWorker::Hello {
        version: PROTOCOL_VERSION,
        role: Role::Coordinator,
        pid: 1,
        slot: 0,
    };
    let err = decode::<FromWorker>(&encode(&hello)).unwrap_err();
    assert!(matches!(err, DecodeError::WrongRole { .. }), "{err:?}");
}

#[test]
fn garbage_and_truncations_are_errors() {
    assert!(matches!(
        decode::<ToWorker>(&[]),
        Err(DecodeError::Malformed { .. })
    ));
    assert!(matches!(
        decode::<FromWorker>(&[0xff; 16]),
        Err(DecodeError::Malformed { .. })
    ));
    for m in samples_from_worker() {
        let bytes = encode(&m);
        for cut in 0..bytes.len() {
            assert!(
                decode::<FromWorker>(&bytes[..cut]).is_err(),
                "{m:?} cut at {cut}"
            );
        }
        let mut long = bytes.clone();
        long.push(0);
        assert!(matches!(
            decode::<FromWorker>(&long),
            Err(DecodeError::TrailingBytes { extra: 1, .. })
        ));
    }
}

#[test]
fn a_huge_length_prefix_is_an_error_not_an_allocation() {
    // Results { stage_seq 0, batch_id 0, first 0, outputs: len 2^60 }.
    let mut bytes = vec![1u8, 0, 0, 0, 0xfd];
    bytes.extend_from_slice(&(1u64 << 60).to_le_bytes());
    assert!(decode::<FromWorker>(&bytes).is_err());
}

/// A fuzz-style check: random bytes and random bit flips of valid messages
/// never panic the decoder.
#[test]
fn random_bytes_never_panic_the_decoder() {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let valid: Vec<Vec<u8>> = samples_from_worker()
        .iter()
        .map(encode)
        .chain(samples_to_worker().iter().map(encode))
        .collect();
    for i in 0..20_000 {
        let bytes: Vec<u8> = if i % 2 == 0 {
            let len = (next() % 64) as usize;
            (0..len).map(|_| next() as u8).collect()
        } else {
            let mut b = valid[(next() as usize) % valid.len()].clone();
            let at = (next() as usize) % b.len();
            b[at] ^= 1 << (next() % 8);
            b
        };
        let _ = decode::<ToWorker>(&bytes);
        let _ = decode::<FromWorker>(&bytes);
    }
}

#[test]
fn run_ids_are_checked() {
    assert!(run::RunId::parse("abc123").is_ok());
    assert!(run::RunId::parse("").is_err());
    assert!(run::RunId::parse("a/b").is_err());
    assert!(run::RunId::parse("a_b").is_err());
    let id = run::RunId::generate();
    assert_eq!(run::RunId::parse(id.as_str()).unwrap(), id);
    assert_eq!(id.coordinator_pid(), Some(std::process::id()));
    assert_eq!(run::RunId::parse("abc").unwrap().coordinator_pid(), None);
}
