//! fob-driver decoding: throughput over a realistic captured stream (three Birds in group
//! mode, POSITION/ANGLES + POSITION/MATRIX + POSITION/QUATERNION, emulator with the manual's
//! noise, fixed seed) and the latency from the last byte of a record to the decoded pose.
//!
//! Run: `cargo bench --bench decode`. For scale: one Bird at 115200 baud carries at most
//! 11.5 kB/s (MAN p.32 Table 2).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fob_driver::codec::{BirdLayout, Decoder, Layout};
use fob_driver::emulator::{Emulator, EmulatorConfig, NoiseModel, Scripted};
use fob_driver::record::EulerAngles;
use fob_driver::{Options, RecordFormat};
use nalgebra::Vector3;

const FORMATS: [RecordFormat; 3] = [
    RecordFormat::PositionAngles,
    RecordFormat::PositionMatrix,
    RecordFormat::PositionQuaternion,
];

/// `seconds` of a 3-Bird group stream at 103.3 Hz, as the emulator puts it on the wire.
fn captured_stream(seconds: u64) -> (Vec<u8>, Layout) {
    let mut cfg = EmulatorConfig::flock(3);
    cfg.noise = NoiseModel::manual();
    cfg.seed = 42;
    let motion = Scripted(|bird: u8, t: Duration| {
        let s = t.as_secs_f64();
        EulerAngles {
            azimuth: (30.0 * (0.9 * s).sin()).to_radians(),
            elevation: (20.0 * (1.1 * s).sin()).to_radians(),
            roll: (40.0 * (0.5 * s).sin()).to_radians(),
        }
        .pose(Vector3::new(
            300.0 + 40.0 * s.sin(),
            60.0 * f64::from(bird),
            150.0,
        ))
    });
    let mut e = Emulator::new(cfg, Box::new(motion)).unwrap();
    // AUTO-CONFIG 3, one format per Bird, group mode, STREAM.
    e.input(
        &[
            0x50, 0x32, 0x03, 0xF1, 0x59, 0xF2, 0x5A, 0xF3, 0x5D, 0x50, 0x23, 0x01, 0x40,
        ],
        Duration::ZERO,
    );
    let mut out = Vec::new();
    for ms in 0..seconds * 1000 {
        e.take_output(Duration::from_millis(ms), &mut out);
    }
    let layout = Layout::group(
        FORMATS
            .iter()
            .enumerate()
            .map(|(i, &f)| BirdLayout::new(i as u8 + 1, f))
            .collect(),
    );
    (out, layout)
}

fn throughput(c: &mut Criterion) {
    let (bytes, layout) = captured_stream(60);
    let mut g = c.benchmark_group("decode_stream");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    for chunk in [8usize, 64, 4096] {
        g.bench_with_input(BenchmarkId::new("chunk", chunk), &chunk, |b, &chunk| {
            b.iter(|| {
                let mut d = Decoder::new(layout.clone(), Options::default());
                let mut n = 0usize;
                for part in bytes.chunks(chunk) {
                    for r in d.push(black_box(part)) {
                        n += usize::from(r.is_ok());
                    }
                }
                black_box(n)
            })
        });
    }
    g.finish();
}

fn latency(c: &mut Criterion) {
    let mut g = c.benchmark_group("last_byte_to_pose");
    let (bytes, _) = captured_stream(1);
    for format in FORMATS {
        // One standalone record of this format, all but its last byte already pushed.
        let layout = Layout::single(BirdLayout::new(0, format));
        let start = bytes.iter().position(|b| b & 0x80 != 0).unwrap_or(0);
        let record: Vec<u8> = bytes[start..start + format.data_len()]
            .iter()
            .enumerate()
            .map(|(i, &b)| if i == 0 { b | 0x80 } else { b & 0x7F })
            .collect();
        let (head, last) = record.split_at(record.len() - 1);
        let mut primed = Decoder::new(layout, Options::default());
        assert_eq!(primed.push(head).count(), 0);
        g.bench_function(format.name(), |b| {
            b.iter_batched_ref(
                || primed.clone(),
                |d| black_box(d.push(black_box(last)).next()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, throughput, latency);
criterion_main!(benches);
