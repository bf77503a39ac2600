//! Shared helpers for the fob-driver integration tests.
#![allow(dead_code)]

use fob_driver::codec::encode_record;
use fob_driver::{BirdLayout, DecodeError, Decoder, Layout, Options, Record, RecordFormat};

/// Tolerance for values that went through 14-bit quantisation (radians or fractions).
pub const EPS_WORD: f64 = 1e-3;

/// Parse a hex string like "C8 08 51".
pub fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).expect("hex byte"))
        .collect()
}

/// Decode all of `bytes` in one push and split records from errors.
pub fn decode_all(layout: Layout, bytes: &[u8]) -> (Vec<Record>, Vec<DecodeError>) {
    let mut d = Decoder::new(layout, Options::default());
    let mut recs = Vec::new();
    let mut errs = Vec::new();
    for item in d.push(bytes) {
        match item {
            Ok(r) => recs.push(r),
            Err(e) => errs.push(e),
        }
    }
    (recs, errs)
}

/// Words of a record with the low two bits cleared (what survives the link, MAN p.41).
pub fn quantise(words: &[i16]) -> Vec<i16> {
    words.iter().map(|w| w & !3).collect()
}

/// Encode one record for a layout entry.
pub fn encode_for(bird: &BirdLayout, group: bool, words: &[i16], button: u8, metal: u8) -> Vec<u8> {
    let mut out = Vec::new();
    encode_record(
        words,
        bird.button.then_some(button),
        bird.metal.then_some(metal),
        group.then_some(bird.address),
        &mut out,
    );
    out
}

/// A standalone POSITION/ANGLES layout.
pub fn standalone(format: RecordFormat) -> Layout {
    Layout::single(BirdLayout::new(0, format))
}
