//! Capture-reader fuzzing (format 2, `docs/capture-format.md`) as seeded proptest runs.
//!
//! * Always on: a fixed budget of cases per property (seeded, so every run is the same).
//! * Long run: `PROPTEST_CASES=200000 cargo test -p fob-driver --release --test fuzz_capture
//!   -- --ignored` (200 000 cases per property unless `PROPTEST_CASES` says otherwise).
//!
//! Properties: a mutated index (flipped, deleted, duplicated or inserted bytes, cut ends,
//! forged blocks with valid CRCs and wrapping offsets or times) never fails a capture
//! whose `.bin` is intact and never changes its records, only their times; a mutated or cut
//! `.bin` is read or refused with [`Error::BadCapture`], never a panic; arbitrary bytes
//! after the format-2 magic are refused or read, never a panic.

mod support;

use std::io::Read;
use std::sync::OnceLock;

use fob_driver::capture::index_path;
use fob_driver::emulator::Counter;
use fob_driver::{Error, Options, RecordFormat, Replay};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};

/// A two-Bird capture of 700 records (three index blocks) and its raw words.
struct Fixture {
    bin: Vec<u8>,
    idx: Vec<u8>,
    raw: Vec<Vec<i16>>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir =
            std::env::temp_dir().join(format!("fob-driver-{}-fuzz-capture", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bin = dir.join("capture.bin");
        support::live_capture(
            &bin,
            Box::new(Counter),
            (1, RecordFormat::PositionAngles),
            700,
        );
        let fixture = Fixture {
            bin: std::fs::read(&bin).unwrap(),
            idx: std::fs::read(index_path(&bin)).unwrap(),
            raw: Vec::new(),
        };
        std::fs::remove_dir_all(bin.parent().unwrap()).unwrap();
        let raw = Replay::from_capture(fixture.bin.clone(), Some(&fixture.idx))
            .unwrap()
            .decode(Options::default())
            .records
            .into_iter()
            .map(|r| r.record.raw.as_slice().to_vec())
            .collect();
        Fixture { raw, ..fixture }
    })
}

/// An index block written from the documented layout (not the driver's encoder), with a
/// valid CRC-32 whatever its fields say.
fn forged_block(
    flags: u8,
    tick_ns: u32,
    start: u64,
    end: u64,
    base: u64,
    deltas: &[u64],
) -> Vec<u8> {
    let mut payload = Vec::new();
    for &d in deltas {
        let mut v = d;
        loop {
            let byte = (v & 0x7F) as u8;
            v >>= 7;
            if v == 0 {
                payload.push(byte);
                break;
            }
            payload.push(byte | 0x80);
        }
    }
    let mut out = vec![0xFB, b'I', b'D', b'X', flags];
    out.extend_from_slice(&(deltas.len() as u16).to_le_bytes());
    out.extend_from_slice(&tick_ns.to_le_bytes());
    for v in [start, end, base] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Flip { at: usize, mask: u8 },
    Delete { at: usize, len: usize },
    Duplicate { at: usize, len: usize },
    Insert { at: usize, bytes: Vec<u8> },
    Cut { keep: usize },
    Forge { at: usize, block: Vec<u8> },
}

/// Field values that wrap or overflow when added, multiplied or cast.
fn edge_u64() -> impl Strategy<Value = u64> {
    prop_oneof![
        Just(0u64),
        Just(u64::MAX),
        Just(u64::MAX - 1),
        Just(1u64 << 63),
        Just(u64::from(u32::MAX) + 1),
        0u64..5000,
        any::<u64>(),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = any::<usize>();
    prop_oneof![
        (at, 1u8..=255).prop_map(|(at, mask)| Edit::Flip { at, mask }),
        (at, 1usize..200).prop_map(|(at, len)| Edit::Delete { at, len }),
        (at, 1usize..200).prop_map(|(at, len)| Edit::Duplicate { at, len }),
        (at, prop::collection::vec(any::<u8>(), 1..64))
            .prop_map(|(at, bytes)| Edit::Insert { at, bytes }),
        any::<usize>().prop_map(|keep| Edit::Cut { keep }),
        (
            at,
            0u8..3,
            prop_oneof![
                Just(0u32),
                Just(1u32),
                Just(u32::MAX),
                Just(86_806u32),
                any::<u32>()
            ],
            edge_u64(),
            edge_u64(),
            edge_u64(),
            prop::collection::vec(edge_u64(), 0..300),
        )
            .prop_map(|(at, flags, tick, start, end, base, deltas)| Edit::Forge {
                at,
                block: forged_block(flags, tick, start, end, base, &deltas),
            }),
    ]
}

fn apply(bytes: &mut Vec<u8>, e: &Edit) {
    let n = bytes.len();
    let pos = |at: usize| if n == 0 { 0 } else { at % (n + 1) };
    match e {
        Edit::Flip { at, mask } if n > 0 => bytes[at % n] ^= mask,
        Edit::Flip { .. } => {}
        Edit::Delete { at, len } => {
            let a = pos(*at);
            bytes.drain(a..(a + len).min(n));
        }
        Edit::Duplicate { at, len } => {
            let a = pos(*at);
            let piece = bytes[a..(a + len).min(n)].to_vec();
            bytes.splice(a..a, piece);
        }
        Edit::Insert { at, bytes: b } => {
            let a = pos(*at);
            bytes.splice(a..a, b.iter().copied());
        }
        Edit::Cut { keep } => bytes.truncate(pos(*keep)),
        Edit::Forge { at, block } => {
            let a = pos(*at);
            bytes.splice(a..a, block.iter().copied());
        }
    }
}

/// Decode a loaded replay and read it to its end; nothing may panic, every byte is handed
/// out once.
fn exercise(mut replay: Replay) -> Result<Vec<Vec<i16>>, TestCaseError> {
    let out = replay.decode(Options::default());
    prop_assert_eq!(out.summary.records as usize, out.records.len());
    prop_assert!(out.summary.estimated_times <= out.summary.records);
    let mut buf = [0u8; 61];
    while replay
        .read(&mut buf)
        .map_err(|e| TestCaseError::fail(e.to_string()))?
        > 0
    {}
    Ok(out
        .records
        .iter()
        .map(|r| r.record.raw.as_slice().to_vec())
        .collect())
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0xCA97_0002),
        failure_persistence: None,
        ..Config::default()
    }
}

fn run(cases: u32, long: bool) {
    let cases = support::fuzz_cases(cases, long);
    let f = fixture();
    // A damaged index costs times, never records.
    TestRunner::new(config(cases))
        .run(&prop::collection::vec(edit(), 1..5), |edits| {
            let mut idx = f.idx.clone();
            for e in &edits {
                apply(&mut idx, e);
            }
            let replay = Replay::from_capture(f.bin.clone(), Some(&idx)).map_err(|e| {
                TestCaseError::fail(format!("an index edit failed the capture: {e}"))
            })?;
            prop_assert_eq!(&exercise(replay)?, &f.raw);
            Ok(())
        })
        .unwrap();
    // A damaged .bin is read or refused with a typed error.
    TestRunner::new(config(cases))
        .run(&prop::collection::vec(edit(), 1..4), |edits| {
            let mut bin = f.bin.clone();
            for e in &edits {
                apply(&mut bin, e);
            }
            match Replay::from_capture(bin, Some(&f.idx)) {
                Ok(replay) => drop(exercise(replay)?),
                Err(Error::BadCapture(what)) => prop_assert!(what.starts_with("capture header: ")),
                Err(other) => return Err(TestCaseError::fail(format!("untyped: {other:?}"))),
            }
            Ok(())
        })
        .unwrap();
    // Anything after the magic, with any index.
    TestRunner::new(config(cases))
        .run(
            &(
                prop::collection::vec(any::<u8>(), 0..600),
                prop::option::of(prop::collection::vec(any::<u8>(), 0..400)),
            ),
            |(tail, idx)| {
                let mut bin = b"fob-capture 2 header=".to_vec();
                bin.extend_from_slice(&tail);
                match Replay::from_capture(bin, idx.as_deref()) {
                    Ok(replay) => drop(exercise(replay)?),
                    Err(Error::BadCapture(_)) => {}
                    Err(other) => return Err(TestCaseError::fail(format!("untyped: {other:?}"))),
                }
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn fuzz_short() {
    run(256, false);
}

#[test]
#[ignore = "long fuzz run: cargo test -p fob-driver --release --test fuzz_capture -- --ignored"]
fn fuzz_long() {
    run(200_000, true);
}
