//! Throughput of dual Euler angle composition and extraction over 10⁶ prepared frames.
//!
//! `cargo bench --bench dual_euler`. Inputs come from a fixed seed; figures are frames/s.

use std::hint::black_box;

mod support;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dualeuler_core::{
    DualMatrix3, ExtractOptions, Sequence, compose, compose_matrix, extract, extract_angles,
    extract_batch, extract_each,
};
use nalgebra::{Matrix3, Vector3};
use support::Rng;

const FRAMES: usize = 1_000_000;

struct Frames {
    angles: Vec<[f64; 3]>,
    displacements: Vec<[f64; 3]>,
    rotations: Vec<Matrix3<f64>>,
    translations: Vec<Vector3<f64>>,
}

impl Frames {
    /// The rotations and translations, hidden from the optimiser.
    fn motions(&self) -> (&[Matrix3<f64>], &[Vector3<f64>]) {
        (black_box(&self.rotations), black_box(&self.translations))
    }
}

fn frames(seq: Sequence) -> Frames {
    let mut rng = Rng::new(1647);
    let angles: Vec<[f64; 3]> = (0..FRAMES).map(|_| rng.triple([3.1, 1.5, 3.1])).collect();
    let displacements: Vec<[f64; 3]> = (0..FRAMES).map(|_| rng.triple([20.0; 3])).collect();
    let motions: Vec<DualMatrix3<f64>> = angles
        .iter()
        .zip(&displacements)
        .map(|(a, d)| compose(seq, *a, *d))
        .collect();
    Frames {
        rotations: motions.iter().map(|m| m.real).collect(),
        translations: motions.iter().map(DualMatrix3::translation).collect(),
        angles,
        displacements,
    }
}

fn bench(c: &mut Criterion) {
    let seq = Sequence::ZYX;
    let f = frames(seq);
    let options = ExtractOptions::default();
    let mut group = c.benchmark_group("zyx_1e6_frames");
    group.throughput(Throughput::Elements(FRAMES as u64));
    group.sample_size(10);

    let mut out = vec![extract(seq, &DualMatrix3::identity(), &options); FRAMES];
    let continuous = ExtractOptions {
        continuous: true,
        ..options
    };
    for (name, options) in [
        ("extract_dual_batch", options),
        ("extract_dual_batch_continuous", continuous),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let (rotations, translations) = f.motions();
                extract_batch(seq, rotations, translations, &options, &mut out).unwrap();
                black_box(&out);
            });
        });
    }
    // the layout of numpy and C3D outputs: one array per quantity (`extract_each`'s sink)
    let mut angles = vec![[0.0; 3]; FRAMES];
    let mut displacements = vec![[0.0; 3]; FRAMES];
    let mut conditioning = vec![0.0; FRAMES];
    let mut locked = vec![false; FRAMES];
    group.bench_function("extract_dual_into_arrays", |b| {
        b.iter(|| {
            let (rotations, translations) = f.motions();
            extract_each(seq, rotations, translations, &options, |n, e| {
                angles[n] = e.angles.angles();
                displacements[n] = e.angles.displacements();
                conditioning[n] = e.conditioning;
                locked[n] = e.locked;
            })
            .unwrap();
            black_box((&angles, &displacements, &conditioning, &locked));
        });
    });
    let mut real = vec![[0.0; 3]; FRAMES];
    group.bench_function("extract_real", |b| {
        b.iter(|| {
            for (r, slot) in black_box(&f.rotations).iter().zip(real.iter_mut()) {
                *slot = extract_angles(seq, r, &options).0.angles;
            }
            black_box(&real);
        });
    });
    let mut composed = vec![DualMatrix3::identity(); FRAMES];
    group.bench_function("compose_dual", |b| {
        b.iter(|| {
            for ((a, d), slot) in f
                .angles
                .iter()
                .zip(&f.displacements)
                .zip(composed.iter_mut())
            {
                *slot = compose(seq, *black_box(a), *black_box(d));
            }
            black_box(&composed);
        });
    });
    let mut rotations = vec![Matrix3::identity(); FRAMES];
    group.bench_function("compose_real", |b| {
        b.iter(|| {
            for (a, slot) in f.angles.iter().zip(rotations.iter_mut()) {
                *slot = compose_matrix::<f64, f64>(seq, *black_box(a));
            }
            black_box(&rotations);
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
