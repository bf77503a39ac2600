//! Throughput of the two marker fitters (conventions §7).
//!
//! `cargo bench --bench fit`. Inputs come from a fixed seed; figures are frames/s:
//! - `closed_form/batch`: [`FitReference::fit_batch`], 10⁶ frames × 4 markers, 0.5 mm noise;
//! - `closed_form/batch+ZYX`: the same, then the ZYX dual Euler extraction of every frame
//!   (`extract_each`);
//! - `closed_form/frame+ZYX`: one fused loop, fit and extraction per frame;
//! - `sqp/*`: the paper's SQP per frame (from the closed form), with and without the escape
//!   descents, one reused [`SqpSolver`] (set up on its first fit), then its profile.

use std::hint::black_box;
use std::time::Duration;

mod support;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dualeuler::sqp::{Escape, SqpOptions, SqpSolver};
use dualeuler_core::{
    BatchOutput, ExtractOptions, FitOptions, FitReference, FrameStatus, Sequence, extract,
    extract_each,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use support::Rng;
use support::cluster::marker_cluster;

const FRAMES: usize = 1_000_000;
const MARKERS: usize = 4;

/// `frames` frames of the reference moved by random motions, with `noise` mm uniform noise.
fn markers(frames: usize, noise: f64) -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(1647);
    let reference = marker_cluster();
    let mut out = Vec::with_capacity(frames * MARKERS);
    for _ in 0..frames {
        let [roll, pitch, yaw] = rng.triple([3.1, 1.5, 3.1]);
        let r = Rotation3::from_euler_angles(roll, pitch, yaw);
        let t = rng.vector(200.0);
        out.extend(reference.iter().map(|p| r * p + t + rng.vector(noise)));
    }
    out
}

/// The batch fit's output buffers, allocated once for every timed call.
struct Fits {
    rotations: Vec<Matrix3<f64>>,
    translations: Vec<Vector3<f64>>,
    rms: Vec<f64>,
    status: Vec<FrameStatus>,
}

impl Fits {
    fn new(frames: usize) -> Self {
        Self {
            rotations: vec![Matrix3::zeros(); frames],
            translations: vec![Vector3::zeros(); frames],
            rms: vec![0.0; frames],
            status: vec![FrameStatus::Valid; frames],
        }
    }

    fn output(&mut self) -> BatchOutput<'_, f64> {
        BatchOutput {
            rotations: &mut self.rotations,
            translations: &mut self.translations,
            rms: &mut self.rms,
            status: &mut self.status,
            residuals: None,
        }
    }
}

fn closed_form(c: &mut Criterion) {
    let reference = marker_cluster();
    let current = markers(FRAMES, 0.5);
    let fitter = FitReference::new(&reference, None, &FitOptions::default()).unwrap();
    let seq: Sequence = "ZYX".parse().unwrap();
    let mut fits = Fits::new(FRAMES);
    let mut group = c.benchmark_group("closed_form");
    group
        .throughput(Throughput::Elements(FRAMES as u64))
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.bench_function("batch", |b| {
        b.iter(|| {
            fitter
                .fit_batch(black_box(&current), fits.output())
                .unwrap()
        });
    });
    group.bench_function("batch+ZYX", |b| {
        let options = ExtractOptions::default();
        b.iter(|| {
            fitter
                .fit_batch(black_box(&current), fits.output())
                .unwrap();
            let mut sum = 0.0;
            extract_each(
                seq,
                &fits.rotations,
                &fits.translations,
                &ExtractOptions {
                    tolerance: 1e-6,
                    ..options
                },
                |_, e| {
                    sum += e.angles.angles[0].real + e.angles.angles[2].dual;
                },
            )
            .unwrap();
            black_box(sum)
        });
    });
    group.bench_function("frame+ZYX", |b| {
        let options = ExtractOptions::default();
        b.iter(|| {
            let mut sum = 0.0;
            for frame in black_box(&current).chunks_exact(MARKERS) {
                let fit = fitter.fit(frame, None).unwrap();
                let e = extract(seq, &fit.dual_matrix(), &options);
                sum += e.angles.angles[0].real + e.angles.angles[2].dual;
            }
            black_box(sum)
        });
    });
    group.finish();
}

fn sqp(c: &mut Criterion) {
    // About 2 % of these frames need clarabel at all (a QP step that leaves the trust
    // region's box) and a few of those take a long descent; 64 frames held one to three of
    // them, so the mean went from 0.7 (SplitMix64 draws) to 3.0 (xoshiro draws, one frame
    // of 193) clarabel iterations a frame. 1024 frames give 0.9-1.2 for either generator
    // and any seed tried (docs/performance.md).
    const N: usize = 1024;
    let reference = marker_cluster();
    let current = markers(N, 0.5);
    let mut group = c.benchmark_group("sqp");
    group
        .throughput(Throughput::Elements(N as u64))
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (name, escape) in [
        ("escape_never", Escape::Never),
        ("escape_always", Escape::Always),
    ] {
        let options = SqpOptions {
            escape,
            ..SqpOptions::default()
        };
        let mut solver = SqpSolver::new(options);
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for frame in black_box(&current).chunks_exact(MARKERS) {
                    sum += solver.fit(&reference, frame).unwrap().objective;
                }
                black_box(sum)
            });
        });
    }
    group.finish();
    for escape in [Escape::Never, Escape::Always] {
        profile(&reference, &current, escape);
    }
}

/// Where the time goes: the solver's profile over the bench's frames (after one unprofiled
/// pass, so the clarabel set-up is not counted, as in the timed loops).
#[inline(never)] // a symbol of its own for callgrind (`--toggle-collect=fit::profile`)
fn profile(reference: &[Vector3<f64>], current: &[Vector3<f64>], escape: Escape) {
    let mut solver = SqpSolver::new(SqpOptions {
        escape,
        ..SqpOptions::default()
    });
    for profiled in [false, true] {
        solver.set_profiling(profiled);
        for frame in current.chunks_exact(MARKERS) {
            solver.fit(reference, frame).unwrap();
        }
    }
    let p = solver.profile();
    let per = |d: Duration| d.as_secs_f64() * 1e6 / p.fits as f64;
    println!(
        "sqp profile ({escape:?}, {} frames): {:.2} SQP iterations and {:.1} clarabel iterations per frame; \
         per frame {:.1} µs total = clarabel set-up {:.1} + data update {:.1} + solve {:.1} + screening {:.1} + own algebra {:.1}",
        p.fits,
        p.iterations as f64 / p.fits as f64,
        p.qp_iterations as f64 / p.fits as f64,
        per(p.total),
        per(p.qp_setup),
        per(p.qp_update),
        per(p.qp_solve),
        per(p.screening),
        per(p.algebra()),
    );
}

criterion_group!(benches, closed_form, sqp);
criterion_main!(benches);
