use std::fs;

use experiments::StageKey;

use super::*;
use crate::output::tests::TempDir;

const KEY: StageKey = StageKey {
    experiment: "survival-time",
    stage: "tests",
};

fn header(shard: Option<Shard>) -> Header {
    Header {
        manifest: digest(b"manifest"),
        stage: KEY.to_string(),
        shard,
        units: 10,
        context: digest(b"context"),
    }
}

fn write(dir: &Path, shard: Option<Shard>, units: &[u64]) -> PathBuf {
    let path = dir.join(file_name(&Round::whole(KEY), shard));
    let mut w = Writer::open(&path, &header(shard)).unwrap();
    for &u in units {
        w.append(u, &output(u)).unwrap();
    }
    w.sync().unwrap();
    path
}

fn output(unit: u64) -> Vec<u8> {
    (0..unit as u8 * 3).collect()
}

#[test]
fn records_round_trip_and_a_reopened_journal_appends() {
    let tmp = TempDir::new();
    let path = write(tmp.path(), None, &[0, 3, 1]);
    write(tmp.path(), None, &[7]);
    let f = read_file(&path).unwrap().unwrap();
    assert_eq!(f.header, header(None));
    assert_eq!(f.dropped, 0);
    let units: Vec<u64> = f.records.iter().map(|r| r.0).collect();
    assert_eq!(units, [0, 3, 1, 7]);
    assert!(f.records.iter().all(|(u, o)| *o == output(*u)));
}

#[test]
fn a_journal_cut_anywhere_keeps_exactly_its_whole_records() {
    let tmp = TempDir::new();
    let path = write(tmp.path(), None, &[0, 1, 2, 3]);
    let bytes = fs::read(&path).unwrap();
    let header_len = header(None).render().len();
    let ends: Vec<usize> = {
        let mut at = header_len;
        let mut v = vec![at];
        for u in 0..4 {
            at += RECORD_PREFIX + 8 + output(u).len();
            v.push(at);
        }
        v
    };
    for cut in 0..bytes.len() {
        fs::write(&path, &bytes[..cut]).unwrap();
        let whole = ends.iter().filter(|&&e| e <= cut).count();
        match read_file(&path).unwrap() {
            None => assert!(cut < header_len, "cut {cut}"),
            Some(f) => {
                assert_eq!(f.records.len(), whole - 1, "cut {cut}");
                assert_eq!(f.valid_len + f.dropped, cut as u64);
            }
        }
    }
}

#[test]
fn a_corrupt_record_and_everything_after_it_is_dropped_then_cut_on_reopen() {
    let tmp = TempDir::new();
    let path = write(tmp.path(), None, &[0, 1, 2, 3]);
    let mut bytes = fs::read(&path).unwrap();
    let header_len = header(None).render().len();
    // A byte of unit 1's output.
    let at = header_len + RECORD_PREFIX + 8 + RECORD_PREFIX + 8 + 1;
    bytes[at] ^= 0x40;
    fs::write(&path, &bytes).unwrap();
    let f = read_file(&path).unwrap().unwrap();
    assert_eq!(f.records.len(), 1);
    assert!(f.dropped > 0);
    let records = read_stage(tmp.path(), &Round::whole(KEY), &header(None)).unwrap();
    assert_eq!(records.outputs.keys().copied().collect::<Vec<_>>(), [0]);
    assert_eq!(records.torn.len(), 1);
    // Reopening cuts the tail and appends after the good prefix.
    write(tmp.path(), None, &[1]);
    let f = read_file(&path).unwrap().unwrap();
    assert_eq!(f.dropped, 0);
    assert_eq!(f.records.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1]);
}

#[test]
fn a_stage_merges_its_shards_and_reports_doubled_units() {
    let tmp = TempDir::new();
    write(tmp.path(), Some(Shard { index: 0, count: 2 }), &[0, 2, 4]);
    write(tmp.path(), Some(Shard { index: 1, count: 2 }), &[1, 3]);
    write(tmp.path(), Some(Shard { index: 1, count: 3 }), &[1, 4]);
    let r = read_stage(tmp.path(), &Round::whole(KEY), &header(None)).unwrap();
    assert_eq!(
        r.outputs.keys().copied().collect::<Vec<_>>(),
        [0, 1, 2, 3, 4]
    );
    assert_eq!(r.doubled, [1, 4]);
    assert_eq!(r.files.len(), 3);
}

#[test]
fn a_journal_of_another_manifest_or_context_is_refused() {
    let tmp = TempDir::new();
    let path = write(tmp.path(), None, &[0]);
    let mut other = header(None);
    other.context = digest(b"another context");
    let e = read_stage(tmp.path(), &Round::whole(KEY), &other).unwrap_err();
    assert!(
        matches!(
            e,
            JournalError::Mismatch {
                field: "context",
                ..
            }
        ),
        "{e}"
    );
    other = header(None);
    other.manifest = digest(b"another manifest");
    let e = Writer::open(&path, &other).unwrap_err();
    assert!(
        matches!(
            e,
            JournalError::Mismatch {
                field: "manifest",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn two_writers_of_one_journal_are_refused() {
    let tmp = TempDir::new();
    let path = tmp.path().join("j.log");
    let _first = Writer::open(&path, &header(None)).unwrap();
    let e = Writer::open(&path, &header(None)).unwrap_err();
    assert!(matches!(e, JournalError::Busy { .. }), "{e}");
}

#[test]
fn records_carry_crc32c_and_identities_blake3() {
    // The standard check values of both algorithms.
    assert_eq!(CRC32C.checksum(b"123456789"), 0xe306_9283);
    assert_eq!(
        digest(b""),
        "blake3:af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9adc112b7cc9a93cae41f3262"
    );
    // A record's checksum is CRC32C over its length and payload, however
    // the payload is split.
    let len = 11u32.to_le_bytes();
    let whole = [&len[..], &b"unit1234abc"[..]].concat();
    assert_eq!(
        checksum(&len, &[&b"unit1234"[..], &b"abc"[..]]),
        CRC32C.checksum(&whole)
    );
    let tmp = TempDir::new();
    let path = write(tmp.path(), None, &[2]);
    let bytes = fs::read(&path).unwrap();
    let at = header(None).render().len();
    let stored = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap());
    let mut covered = bytes[at..at + 4].to_vec();
    covered.extend_from_slice(&bytes[at + RECORD_PREFIX..]);
    assert_eq!(stored, CRC32C.checksum(&covered));
}

#[test]
fn each_round_reads_only_its_own_journals() {
    let tmp = TempDir::new();
    let round = |r| Round::nth(KEY, r);
    let header_of = |r: u32| Header {
        stage: round(r).label(),
        ..header(None)
    };
    for (r, units) in [(1, &[0u64, 1][..]), (10, &[2, 3][..]), (11, &[4][..])] {
        let path = tmp.path().join(file_name(&round(r), None));
        let mut w = Writer::open(&path, &header_of(r)).unwrap();
        for &u in units {
            w.append(u, &output(u)).unwrap();
        }
        w.sync().unwrap();
    }
    let shard = Some(Shard { index: 1, count: 2 });
    let path = tmp.path().join(file_name(&round(1), shard));
    assert!(path.ends_with("survival-time__tests.round-1.shard-1-of-2.log"));
    let mut w = Writer::open(
        &path,
        &Header {
            shard,
            ..header_of(1)
        },
    )
    .unwrap();
    w.append(5, &output(5)).unwrap();
    w.sync().unwrap();
    let one = read_stage(tmp.path(), &round(1), &header_of(1)).unwrap();
    assert_eq!(one.outputs.keys().copied().collect::<Vec<_>>(), [0, 1, 5]);
    let ten = read_stage(tmp.path(), &round(10), &header_of(10)).unwrap();
    assert_eq!(ten.outputs.keys().copied().collect::<Vec<_>>(), [2, 3]);
    // The stage as a whole (were it not in rounds) has no journal here.
    let whole = read_stage(tmp.path(), &Round::whole(KEY), &header(None)).unwrap();
    assert!(whole.files.is_empty(), "{:?}", whole.files);
}
