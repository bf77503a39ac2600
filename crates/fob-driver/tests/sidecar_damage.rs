//! Damaged sidecars (`.meta`): every malformed chunk line is a typed
//! [`Error::BadCapture`] naming its line, and no mutation of the committed capture's
//! sidecar (byte flips, deleted and duplicated lines, huge or non-finite numbers) makes
//! [`Sidecar::parse`], [`Replay::from_parts`], [`Replay::decode`] or reading the replay
//! panic.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Duration;

use fob_driver::capture::{Chunk, Sidecar};
use fob_driver::{Error, Options, Replay};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn committed() -> (String, Vec<u8>) {
    (
        std::fs::read_to_string(data("group3.meta")).unwrap(),
        std::fs::read(data("group3.bin")).unwrap(),
    )
}

/// A single-Bird sidecar whose chunk lines are `chunks` (the header is lines 1–7).
fn sidecar(chunks: &str) -> String {
    format!(
        "fob-capture 1\nbaud 115200\nrate_hz 103.3\nmaster 0\ngroup 0\nquaternion conjugate\n\
         bird 0 position button=0 metal=0 scale=36\n{chunks}"
    )
}

/// `text` must be refused with a `BadCapture` that names `line` (1-based).
fn refused_at(text: &str, line: usize) {
    match Sidecar::parse(text) {
        Err(Error::BadCapture(what)) => assert!(
            what.starts_with(&format!("sidecar line {line}:")),
            "{what:?} does not name line {line}"
        ),
        other => panic!("line {line}: expected BadCapture, got {other:?}"),
    }
}

#[test]
fn chunk_times_that_are_no_durations_are_refused() {
    for t in ["1e20", "inf", "-inf", "NaN", "-1", "-0.5", "1e309"] {
        refused_at(&sidecar(&format!("chunk 0 7 0.1\nchunk 7 7 {t}\n")), 9);
    }
    // Large but representable receive times are kept exactly as written.
    let s = Sidecar::parse(&sidecar("chunk 0 7 1e9\n")).unwrap();
    assert_eq!(s.chunks[0].time, Duration::from_secs(1_000_000_000));
}

#[test]
fn chunk_offsets_must_follow_each_other() {
    // A length near 2^64 whose end wraps past 2^64, or whose end the next chunk misses.
    refused_at(
        &sidecar("chunk 0 7 0.1\nchunk 7 18446744073709551615 0.2\n"),
        9,
    );
    refused_at(
        &sidecar("chunk 0 18446744073709551615 0.1\nchunk 18446744073709551615 2 0.2\n"),
        9,
    );
    refused_at(
        &sidecar("chunk 0 18446744073709551615 0.1\nchunk 0 2 0.2\n"),
        9,
    );
    // A gap, an overlap (a duplicated line), a first chunk not at 0.
    refused_at(&sidecar("chunk 0 7 0.1\nchunk 9 7 0.2\n"), 9);
    refused_at(&sidecar("chunk 0 7 0.1\nchunk 0 7 0.1\n"), 9);
    refused_at(&sidecar("chunk 3 7 0.1\n"), 8);
}

#[test]
fn a_programmatic_sidecar_with_a_wrapping_length_is_refused() {
    let mut s = Sidecar::parse(&sidecar("")).unwrap();
    let time = Duration::ZERO;
    s.chunks = vec![
        Chunk {
            offset: 0,
            len: usize::MAX,
            time,
        },
        Chunk {
            offset: u64::MAX,
            len: 2,
            time,
        },
    ];
    match Replay::from_parts(s, vec![0x80; 20]) {
        Err(Error::BadCapture(what)) => assert!(what.contains("chunk 1"), "{what}"),
        other => panic!("expected BadCapture, got {other:?}"),
    }
}

#[test]
fn open_names_the_line_of_a_damaged_sidecar() {
    let (meta, bin) = committed();
    let dir = std::env::temp_dir().join(format!("fob-driver-{}-damage", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("capture.bin");
    std::fs::write(&path, bin).unwrap();
    // Line 12 is the third chunk line.
    let mut lines: Vec<String> = meta.lines().map(str::to_owned).collect();
    lines[11] = "chunk 30 13 inf".into();
    std::fs::write(path.with_extension("meta"), lines.join("\n") + "\n").unwrap();
    let e = Replay::open(&path).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad capture: sidecar line 12: chunk time \"inf\" is not a time in seconds"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// One damage to the sidecar's lines.
#[derive(Debug, Clone)]
enum Damage {
    FlipByte {
        line: usize,
        at: usize,
        mask: u8,
    },
    Delete {
        line: usize,
    },
    Duplicate {
        line: usize,
    },
    Number {
        line: usize,
        field: usize,
        with: &'static str,
    },
}

const HUGE: [&str; 12] = [
    "1e20",
    "inf",
    "-inf",
    "NaN",
    "-1",
    "1e308",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "4294967296",
    "256",
    "0",
];

fn damage() -> impl Strategy<Value = Damage> {
    let line = 0usize..256;
    prop_oneof![
        (line.clone(), 0usize..64, 1u8..=255).prop_map(|(line, at, mask)| Damage::FlipByte {
            line,
            at,
            mask
        }),
        line.clone().prop_map(|line| Damage::Delete { line }),
        line.clone().prop_map(|line| Damage::Duplicate { line }),
        (line, 0usize..4, prop::sample::select(HUGE.to_vec()))
            .prop_map(|(line, field, with)| Damage::Number { line, field, with }),
    ]
}

fn apply(lines: &mut Vec<Vec<u8>>, d: &Damage) {
    let n = lines.len();
    if n == 0 {
        return;
    }
    match *d {
        Damage::FlipByte { line, at, mask } => {
            let l = &mut lines[line % n];
            if !l.is_empty() {
                let k = at % l.len();
                l[k] ^= mask;
            }
        }
        Damage::Delete { line } => {
            lines.remove(line % n);
        }
        Damage::Duplicate { line } => {
            let l = lines[line % n].clone();
            lines.insert(line % n, l);
        }
        Damage::Number { line, field, with } => {
            let l = String::from_utf8_lossy(&lines[line % n]).into_owned();
            let mut f: Vec<&str> = l.split(' ').collect();
            let k = 1 + field % f.len().saturating_sub(1).max(1);
            if k < f.len() {
                f[k] = with;
            } else {
                f.push(with);
            }
            lines[line % n] = f.join(" ").into_bytes();
        }
    }
}

/// Parse, load and decode a damaged sidecar, then read the replay to its end; whether
/// it was decoded (else refused with a typed error).
fn survives(text: &str, bin: &[u8]) -> bool {
    let Ok(s) = Sidecar::parse(text) else {
        return false;
    };
    let Ok(mut replay) = Replay::from_parts(s, bin.to_vec()) else {
        return false;
    };
    let out = replay.decode(Options::default());
    assert_eq!(out.summary.records as usize, out.records.len());
    let mut read = 0;
    let mut buf = [0u8; 97];
    loop {
        let n = replay.read(&mut buf).unwrap();
        if n == 0 {
            break;
        }
        read += n;
    }
    assert_eq!(read, bin.len(), "a replay hands out every byte once");
    true
}

#[test]
fn damaged_sidecars_give_typed_errors_never_panics() {
    let (meta, bin) = committed();
    let lines: Vec<Vec<u8>> = meta.lines().map(|l| l.as_bytes().to_vec()).collect();
    let config = Config {
        cases: 2048,
        rng_seed: RngSeed::Fixed(0x51DE_CA12),
        failure_persistence: None,
        ..Config::default()
    };
    let decoded = std::cell::Cell::new(0);
    TestRunner::new(config)
        .run(
            &(prop::collection::vec(damage(), 1..3), any::<bool>()),
            |(damages, cut_last)| {
                let mut l = lines.clone();
                for d in &damages {
                    apply(&mut l, d);
                }
                let mut text = l.join(&b'\n');
                if !cut_last {
                    text.push(b'\n');
                }
                if survives(&String::from_utf8_lossy(&text), &bin) {
                    decoded.set(decoded.get() + 1);
                }
                Ok(())
            },
        )
        .unwrap();
    // Both outcomes are exercised: damage the parser tolerates, and damage it refuses.
    let decoded = decoded.get();
    assert!((32..2000).contains(&decoded), "{decoded} of 2048 decoded");
}
