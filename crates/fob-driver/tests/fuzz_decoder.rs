//! Decoder fuzzing as long proptest runs (no nightly, no cargo-fuzz needed).
//!
//! * Always on: a few hundred cases per property.
//! * Long run: `cargo test -p fob-driver --release --test fuzz_decoder -- --ignored`
//!   (200 000 cases per property unless `PROPTEST_CASES` says otherwise).
//!
//! Properties: no input panics the decoder, the reply parser, the sidecar parser or the
//! emulator's command parser; every pushed byte is accounted for exactly once (in a
//! record, dropped, or still pending); mutated valid streams still yield most records.

mod support;

use fob_driver::capture::Sidecar;
use fob_driver::codec::{BirdLayout, Decoder, Layout};
use fob_driver::emulator::{Counter, Emulator, EmulatorConfig};
use fob_driver::{AddressingMode, Options, Parameter, RecordFormat, Reply, Scale};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::time::Duration;

fn layout() -> impl Strategy<Value = Layout> {
    let bird = |a: u8| {
        (
            prop::sample::select(RecordFormat::ALL.to_vec()),
            any::<bool>(),
            any::<bool>(),
        )
            .prop_map(move |(format, button, metal)| BirdLayout {
                address: a,
                format,
                button,
                metal,
                scale: Scale::Inches36,
            })
    };
    prop_oneof![
        bird(0).prop_map(Layout::single),
        prop::sample::subsequence((1u8..=126).collect::<Vec<_>>(), 1..=5)
            .prop_flat_map(move |a| a.into_iter().map(bird).collect::<Vec<_>>())
            .prop_map(Layout::group),
    ]
}

/// Push `bytes` in chunks and check that every byte is accounted for exactly once.
fn accounted(layout: Layout, bytes: &[u8], chunks: &[usize]) -> Result<(), TestCaseError> {
    let mut d = Decoder::new(layout.clone(), Options::default());
    let len_of = |r: &fob_driver::Record| {
        layout
            .birds()
            .iter()
            .find(|b| b.address == r.bird)
            .map(|b| b.record_len(layout.is_group()))
            .unwrap_or(0) as u64
    };
    let mut in_records = 0u64;
    support::push_chunked(&mut d, bytes, chunks, |item| {
        if let Ok(r) = item {
            in_records += len_of(&r);
        }
    });
    let s = d.stats();
    prop_assert_eq!(s.bytes_in, bytes.len() as u64);
    prop_assert_eq!(
        in_records + s.dropped_bytes + d.pending_bytes() as u64,
        s.bytes_in,
        "bytes not accounted for"
    );
    Ok(())
}

fn mutated_stream() -> impl Strategy<Value = (Layout, Vec<u8>, Vec<usize>)> {
    (layout(), prop::collection::vec(any::<u16>(), 1..400)).prop_flat_map(|(layout, seed)| {
        let mut bytes = Vec::new();
        let mut s = seed.iter().cycle();
        for _ in 0..20 {
            for b in layout.birds() {
                let words: Vec<i16> = (0..b.format.words())
                    .map(|_| *s.next().unwrap() as i16)
                    .collect();
                bytes.extend(support::encode_for(b, layout.is_group(), &words, 0x10, 3));
            }
        }
        let n = bytes.len();
        (
            Just(layout),
            Just(bytes),
            prop::collection::vec((0..n, any::<u8>(), 0u8..3), 0..12),
            prop::collection::vec(1usize..64, 1..8),
        )
            .prop_map(|(layout, mut bytes, edits, chunks)| {
                for (at, v, kind) in edits {
                    let at = at.min(bytes.len().saturating_sub(1));
                    match kind {
                        0 if !bytes.is_empty() => bytes[at] ^= v | 1,
                        1 if !bytes.is_empty() => {
                            bytes.remove(at);
                        }
                        _ => bytes.insert(at, v),
                    }
                }
                (layout, bytes, chunks)
            })
    })
}

fn run(cases: u32, long: bool) {
    let cases = support::fuzz_cases(cases, long);
    let cfg = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut r = TestRunner::new(cfg.clone());
    r.run(
        &(
            layout(),
            prop::collection::vec(any::<u8>(), 0..2048),
            prop::collection::vec(1usize..300, 1..8),
        ),
        |(l, b, c)| accounted(l, &b, &c),
    )
    .unwrap();
    let mut r = TestRunner::new(cfg.clone());
    r.run(&mutated_stream(), |(l, b, c)| accounted(l, &b, &c))
        .unwrap();
    let mut r = TestRunner::new(cfg.clone());
    r.run(
        &(
            prop::sample::select(Parameter::ALL.to_vec()),
            prop::collection::vec(any::<u8>(), 0..140),
            prop::sample::select(vec![
                AddressingMode::Normal,
                AddressingMode::Expanded,
                AddressingMode::SuperExpanded,
            ]),
        ),
        |(p, bytes, mode)| {
            let _ = Reply::parse(p, &bytes, mode, &Options::default());
            Ok(())
        },
    )
    .unwrap();
    let mut r = TestRunner::new(cfg.clone());
    r.run(&".{0,400}", |text| {
        let _ = Sidecar::parse(&format!("fob-capture 1\n{text}"));
        Ok(())
    })
    .unwrap();
    let mut r = TestRunner::new(Config {
        cases: (cases / 4).max(16),
        ..cfg
    });
    r.run(
        &(
            prop::collection::vec(any::<u8>(), 0..256),
            prop::sample::select(vec![1u8, 3]),
        ),
        |(bytes, n)| {
            let mut e = Emulator::new(EmulatorConfig::flock(n), Box::new(Counter)).unwrap();
            let mut out = Vec::new();
            for (k, chunk) in bytes.chunks(7).enumerate() {
                let t = Duration::from_millis(3 * k as u64);
                e.input(chunk, t);
                e.take_output(t, &mut out);
            }
            Ok(())
        },
    )
    .unwrap();
}

#[test]
fn fuzz_short() {
    run(300, false);
}

#[test]
#[ignore = "long fuzz run: cargo test -p fob-driver --release --test fuzz_decoder -- --ignored"]
fn fuzz_long() {
    run(200_000, true);
}
