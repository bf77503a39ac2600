//! Property tests: encode → random chunking → decode, with garbage and dropped bytes
//! injected; resynchronisation within one record; scaling round trips.

mod support;

use fob_driver::codec::{BirdLayout, Decoder, Layout};
use fob_driver::record::pose_words;
use fob_driver::{Options, Record, RecordFormat, Scale};
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use support::{encode_for, quantise};

/// What a record must reproduce exactly.
type Key = (u8, Option<u8>, Vec<i16>, Option<u8>, Option<u8>);

fn key(r: &Record) -> Key {
    (
        r.bird,
        r.address,
        r.raw.as_slice().to_vec(),
        r.button,
        r.metal,
    )
}

fn format() -> impl Strategy<Value = RecordFormat> {
    prop::sample::select(RecordFormat::ALL.to_vec())
}

fn bird(address: u8) -> impl Strategy<Value = BirdLayout> {
    (format(), any::<bool>(), any::<bool>()).prop_map(move |(format, button, metal)| BirdLayout {
        address,
        format,
        button,
        metal,
        scale: Scale::Inches36,
    })
}

fn layout() -> impl Strategy<Value = Layout> {
    prop_oneof![
        bird(0).prop_map(Layout::single),
        prop::sample::subsequence((1u8..=14).collect::<Vec<_>>(), 1..=4)
            .prop_flat_map(|addrs| addrs.into_iter().map(bird).collect::<Vec<_>>())
            .prop_map(Layout::group),
    ]
}

/// One encoded record per element, with the key it must decode to.
fn stream(layout: &Layout, cycles: usize, seed: &[u16]) -> Vec<(Vec<u8>, Key)> {
    let mut out = Vec::new();
    let mut s = seed.iter().cycle();
    let mut next = || *s.next().unwrap_or(&0);
    for _ in 0..cycles {
        for b in layout.birds() {
            let words: Vec<i16> = (0..b.format.words()).map(|_| next() as i16).collect();
            let button = [0x00, 0x10, 0x30, 0x70][usize::from(next() % 4)];
            let metal = (next() % 128) as u8;
            let bytes = encode_for(b, layout.is_group(), &words, button, metal);
            let k = (
                b.address,
                layout.is_group().then_some(b.address),
                quantise(&words),
                b.button.then_some(button),
                b.metal.then_some(metal),
            );
            out.push((bytes, k));
        }
    }
    out
}

fn decode_chunked(layout: Layout, bytes: &[u8], chunks: &[usize]) -> (Vec<Key>, Decoder) {
    let mut d = Decoder::new(layout, Options::default());
    let mut keys = Vec::new();
    support::push_chunked(&mut d, bytes, chunks, |item| {
        if let Ok(r) = item {
            keys.push(key(&r));
        }
    });
    (keys, d)
}

fn is_subsequence(needle: &[Key], hay: &[Key]) -> bool {
    let mut it = hay.iter();
    needle.iter().all(|n| it.any(|h| h == n))
}

proptest! {
    #![proptest_config(ProptestConfig::default())]

    #[test]
    fn clean_stream_round_trips(
        layout in layout(),
        cycles in 1usize..20,
        seed in prop::collection::vec(any::<u16>(), 1..64),
        chunks in prop::collection::vec(1usize..40, 1..16),
    ) {
        let recs = stream(&layout, cycles, &seed);
        let bytes: Vec<u8> = recs.iter().flat_map(|(b, _)| b.clone()).collect();
        let want: Vec<Key> = recs.into_iter().map(|(_, k)| k).collect();
        let (got, d) = decode_chunked(layout, &bytes, &chunks);
        prop_assert_eq!(&got, &want);
        prop_assert_eq!(d.stats().errors, 0);
        prop_assert_eq!(d.stats().dropped_bytes, 0);
        prop_assert_eq!(d.pending_bytes(), 0);
    }

    #[test]
    fn garbage_between_records_is_skipped_and_counted(
        layout in layout(),
        cycles in 1usize..12,
        seed in prop::collection::vec(any::<u16>(), 1..64),
        // Plain bytes that are not an address (1..=14 here): garbage ending in a valid
        // address byte at exactly a record's length is indistinguishable from a record.
        garbage in prop::collection::vec(prop::collection::vec(
            prop_oneof![Just(0u8), 15u8..0x80], 0..8), 1..8),
        chunks in prop::collection::vec(1usize..40, 1..16),
    ) {
        let recs = stream(&layout, cycles, &seed);
        let mut bytes = Vec::new();
        let mut total = 0;
        for (i, (b, _)) in recs.iter().enumerate() {
            let g = &garbage[i % garbage.len()];
            bytes.extend_from_slice(g);
            total += g.len();
            bytes.extend_from_slice(b);
        }
        let want: Vec<Key> = recs.into_iter().map(|(_, k)| k).collect();
        let (got, d) = decode_chunked(layout, &bytes, &chunks);
        prop_assert_eq!(&got, &want);
        prop_assert_eq!(d.stats().dropped_bytes, total as u64);
    }

    #[test]
    fn resync_within_one_record_after_corruption(
        layout in layout(),
        cycles in 3usize..12,
        seed in prop::collection::vec(any::<u16>(), 1..64),
        victim in any::<prop::sample::Index>(),
        cut in any::<prop::sample::Index>(),
        drop_n in 0usize..6,
        insert in prop::collection::vec(any::<u8>(), 0..6),
        chunks in prop::collection::vec(1usize..40, 1..16),
    ) {
        let recs = stream(&layout, cycles, &seed);
        let k = victim.index(recs.len());
        let mut bytes = Vec::new();
        for (i, (b, _)) in recs.iter().enumerate() {
            if i == k {
                let at = cut.index(b.len());
                let mut c = b.clone();
                let end = (at + drop_n).min(c.len());
                c.splice(at..end, insert.iter().copied());
                bytes.extend_from_slice(&c);
            } else {
                bytes.extend_from_slice(b);
            }
        }
        let untouched: Vec<Key> = recs
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != k)
            .map(|(_, (_, key))| key.clone())
            .collect();
        let (got, d) = decode_chunked(layout, &bytes, &chunks);
        // Every record not touched by the corruption comes out, in order: the decoder
        // is back in sync by the start of the next record.
        prop_assert!(is_subsequence(&untouched, &got), "lost an intact record");
        prop_assert!(got.len() <= untouched.len() + 1 + insert.len());
        let s = d.stats();
        prop_assert_eq!(s.bytes_in, bytes.len() as u64);
    }

    #[test]
    fn any_input_never_panics(
        layout in layout(),
        bytes in prop::collection::vec(any::<u8>(), 0..512),
        chunks in prop::collection::vec(1usize..64, 1..8),
    ) {
        let (_, d) = decode_chunked(layout, &bytes, &chunks);
        let s = d.stats();
        prop_assert!(s.dropped_bytes + d.pending_bytes() as u64 <= s.bytes_in);
    }

    #[test]
    fn scaled_pose_round_trips(
        format in format(),
        scale in prop::sample::select(vec![Scale::Inches36, Scale::Inches72, Scale::Inches144]),
        p in prop::array::uniform3(-0.95f64..0.95),
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.1f64..3.1,
    ) {
        let opts = Options::default();
        let pos = Vector3::from(p) * scale.full_scale_mm();
        let ax = Vector3::from(axis);
        prop_assume!(ax.norm() > 1e-3);
        let q = UnitQuaternion::from_scaled_axis(ax.normalize() * angle);
        let words = pose_words(format, &pos, &q, scale, &opts);
        let bird = BirdLayout { scale, ..BirdLayout::new(0, format) };
        let bytes = encode_for(&bird, false, words.as_slice(), 0, 0);
        let mut d = Decoder::new(Layout::single(bird), opts);
        let r = d.push(&bytes).next().expect("a record").expect("no error");
        if let Some(got) = r.position {
            // One effective step is 4 counts (MAN p.41), plus rounding.
            let step = 4.0 * scale.mm_per_count();
            prop_assert!((got - pos).abs().max() <= step, "{} vs {}", got, pos);
        }
        if let Some(o) = r.orientation {
            // Near elevation ±90° azimuth and roll are ill-conditioned (MAN p.64).
            let (_, el, _) = q.euler_angles();
            let tol = if el.abs() > 1.5 { 0.05 } else { 3e-3 };
            prop_assert!(o.angle_to(&q) < tol, "angle error {}", o.angle_to(&q));
        }
    }
}

/// A whole group-mode record lost (MAN p.129): Birds 1 and 3 send POSITION/ANGLES
/// (13 bytes with the address), Bird 2 POSITION (7 bytes). When Bird 2's record of the
/// second cycle is missing, Bird 3's record begins where Bird 2's was expected, and its
/// 7th byte is 2 (the LS byte of word 3 = 8, MAN p.41): Bird 2's length and address
/// fit, but the byte after it has no phasing bit. No phantom Bird 2 record comes out and
/// Bird 3's real record is kept, whichever read boundary falls inside the stream.
#[test]
fn a_lost_group_record_leaves_no_phantom() {
    let birds = [
        BirdLayout::new(1, RecordFormat::PositionAngles),
        BirdLayout::new(2, RecordFormat::Position),
        BirdLayout::new(3, RecordFormat::PositionAngles),
    ];
    let layout = Layout::group(birds.to_vec());
    let words = |bird: usize, cycle: usize| -> Vec<i16> {
        let n = birds[bird].format.words();
        (0..n)
            .map(|w| match (bird, w) {
                (2, 3) => 8, // encodes to LS byte 0x02: Bird 2's address
                _ => (400 * bird + 40 * cycle + 4 * w) as i16,
            })
            .collect()
    };
    let mut bytes = Vec::new();
    let mut want = Vec::new();
    for cycle in 0..3 {
        for (i, b) in birds.iter().enumerate() {
            if (cycle, i) == (1, 1) {
                continue; // the lost record
            }
            let w = words(i, cycle);
            bytes.extend(encode_for(b, true, &w, 0, 0));
            want.push((b.address, Some(b.address), quantise(&w), None, None));
        }
    }
    assert_eq!(
        bytes[(13 + 7 + 13) + 13 + 6],
        2,
        "Bird 3's 7th byte is Bird 2's address"
    );
    for split in 1..=bytes.len() {
        let (got, d) = decode_chunked(layout.clone(), &bytes, &[split, bytes.len()]);
        assert_eq!(got, want, "read boundary after byte {split}");
        assert_eq!(
            d.stats().dropped_bytes,
            0,
            "read boundary after byte {split}"
        );
    }
}
