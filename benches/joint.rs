//! Throughput of `joint::joint_angles` over 10⁶ pairs of segment frames: the relative motion
//! `R_pᵀ R_d`, `R_pᵀ (o_d − o_p)` and its dual Euler decomposition in a clinical convention.
//!
//! `cargo bench --bench joint`. Inputs come from a fixed seed; figures are frame pairs/s. Each
//! case twice: `joint_angles` (collecting the results into new vectors) and `…_each`
//! (`joint_angles_each` writing the angles into a buffer the caller reuses).

use std::hint::black_box;

mod support;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dualeuler::anatomy::Side;
use dualeuler::convention::Convention;
use dualeuler::frames::Frames;
use dualeuler::joint::{JointOptions, joint_angles, joint_angles_each};
use nalgebra::{Rotation3, Vector3};
use support::Rng;

const FRAMES: usize = 1_000_000;

/// Random segment frames: rotations from uniform Euler angles, origins within 500 mm.
fn segment(rng: &mut Rng) -> Frames {
    let (rotation, origin) = (0..FRAMES)
        .map(|_| {
            let [a, b, c] = rng.triple([3.1, 1.5, 3.1]);
            (
                *Rotation3::from_euler_angles(a, b, c).matrix(),
                Vector3::from(rng.triple([500.0; 3])),
            )
        })
        .unzip();
    Frames::new(rotation, origin).expect("equal lengths")
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng::new(1647);
    let (proximal, distal) = (segment(&mut rng), segment(&mut rng));
    let mut group = c.benchmark_group("joint_angles_1e6_frames");
    group.throughput(Throughput::Elements(FRAMES as u64));
    group.sample_size(10);
    for preset in ["plug-in-gait-knee", "isb-hip"] {
        let convention: Convention = preset.parse().expect("a preset");
        for (name, continuous) in [("", false), ("_continuous", true)] {
            let options = JointOptions {
                continuous,
                ..JointOptions::default()
            };
            group.bench_function(format!("{preset}{name}"), |b| {
                b.iter(|| {
                    black_box(
                        joint_angles(
                            black_box(&proximal),
                            black_box(&distal),
                            &convention,
                            Side::Right,
                            &options,
                        )
                        .expect("valid frames"),
                    )
                });
            });
            // the streaming form into the caller's buffer (reused): the kernel without the
            // result's allocation and page faults
            let mut angles = vec![[0.0; 3]; FRAMES];
            group.bench_function(format!("{preset}{name}_each"), |b| {
                b.iter(|| {
                    joint_angles_each(
                        black_box(&proximal),
                        black_box(&distal),
                        &convention,
                        Side::Right,
                        &options,
                        |s, sample| angles[s] = sample.map_or([f64::NAN; 3], |j| j.angles),
                    )
                    .expect("valid frames");
                    black_box(&angles);
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
