//! Composition and extraction of dual Euler angles for all 24 conventions.

mod support;

use approx::assert_relative_eq;
use dualeuler_core::{
    Axis, BatchError, Dual64, DualMatrix3, DualVector3, ExtractOptions, Frame, RotationError,
    Sequence, alternative, compose, compose_matrix, elementary_rotation, extract, extract_angles,
    extract_batch, nearest_to, screw_axes, skew,
};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use support::*;

fn motion_error(a: &DualMatrix3<f64>, b: &DualMatrix3<f64>) -> (f64, f64) {
    let rot = (a.real - b.real).norm();
    let ta = a.translation();
    (rot, rel_err_vec(&ta, &b.translation()))
}

/// The explicit product of elementary screws `R_k(θ) + ε d [e_k]× R_k(θ)` (conventions §3).
fn explicit_screw_product(seq: Sequence, angles: [f64; 3], d: [f64; 3]) -> DualMatrix3<f64> {
    let screws: Vec<DualMatrix3<f64>> = (0..3)
        .map(|n| {
            let axis = seq.axes()[n];
            let r = elementary_rotation::<f64, f64>(axis, angles[n]);
            let e = Vector3::ith(axis.index(), 1.0);
            DualMatrix3::from_real_and_dual(r, skew(&e) * r * d[n])
        })
        .collect();
    match seq.frame() {
        Frame::Intrinsic => screws[0] * screws[1] * screws[2],
        Frame::Extrinsic => screws[2] * screws[1] * screws[0],
    }
}

#[test]
fn composition_matches_independent_homogeneous_products() {
    let golden = euler_golden();
    assert_eq!(golden.len(), 960);
    for (seq, angles, d, r, t) in golden {
        let m = compose(seq, angles, d);
        assert!(
            (m.real - r).norm() < EPS_F64,
            "{seq}: rotation {}",
            (m.real - r).norm()
        );
        assert!(
            rel_err_vec(&t, &m.translation()) < EPS_F64,
            "{seq}: translation"
        );
    }
}

#[test]
fn extraction_matches_scipy_angles_and_independent_translations() {
    for (seq, angles, d, r, t) in euler_golden() {
        let m = DualMatrix3::try_from_rigid_motion(&r, &t, 1e-9).unwrap();
        assert_matches_golden(&extract(seq, &m, &ExtractOptions::default()), angles, d);
    }
}

/// `e` has scipy's angles and the independently composed translations of a golden row.
fn assert_matches_golden(
    e: &dualeuler_core::DualEulerExtraction<f64>,
    angles: [f64; 3],
    d: [f64; 3],
) {
    let seq = e.angles.sequence;
    assert!(!e.locked);
    for k in 0..3 {
        assert!(
            angle_diff(e.angles.angles()[k], angles[k]).abs() < 1e-10,
            "{seq} angle {k}"
        );
        assert_relative_eq!(
            e.angles.displacements()[k],
            d[k],
            epsilon = 1e-9,
            max_relative = 1e-10
        );
    }
}

fn grid_middle(seq: Sequence) -> Vec<f64> {
    if seq.is_proper_euler() {
        (1..12).map(|n| f64::from(n) * 15.0).collect()
    } else {
        (-5..=5).map(|n| f64::from(n) * 15.0).collect()
    }
}

#[test]
fn exhaustive_grid_round_trips_for_all_24_conventions() {
    let outer: Vec<f64> = (-12..=12).map(|n| f64::from(n) * 15.0).collect();
    let mut cases = 0;
    for seq in sequences() {
        for &a in &outer {
            for b in grid_middle(seq) {
                for &c in &outer {
                    let angles = [a.to_radians(), b.to_radians(), c.to_radians()];
                    let d = [3.5 + a / 10.0, -7.25 + b / 20.0, 11.0 - c / 30.0];
                    let m = compose(seq, angles, d);
                    // equality with the explicit product of elementary screws
                    let (er, et) = motion_error(&m, &explicit_screw_product(seq, angles, d));
                    assert!(er < EPS_F64 && et < EPS_F64, "{seq} {angles:?}: product");
                    // extraction: the canonical angles are the grid's (mod 2π) away from the lock
                    let e = extract(seq, &m, &ExtractOptions::default());
                    assert!(!e.locked);
                    for k in 0..3 {
                        assert!(angle_diff(e.angles.angles()[k], angles[k]).abs() < 1e-12);
                        assert!((e.angles.displacements()[k] - d[k]).abs() < EPS_F64 * 50.0);
                    }
                    let (er, et) = motion_error(&m, &e.angles.to_dual_matrix());
                    assert!(er < EPS_F64 && et < EPS_F64, "{seq} {angles:?}: round trip");
                    // the real route alone
                    let (real, cond, locked) =
                        extract_angles(seq, &m.real, &ExtractOptions::default());
                    assert!(!locked && cond > 0.2);
                    assert!(
                        (compose_matrix::<f64, f64>(seq, real.angles) - m.real).norm() < EPS_F64
                    );
                    cases += 1;
                }
            }
        }
    }
    assert_eq!(cases, 24 * 25 * 25 * 11);
}

#[test]
fn real_part_agrees_with_nalgebra_euler_angles_ordered() {
    // nalgebra's Shuster–Markley implementation takes Tait–Bryan sequences only (it asserts
    // that the first and third axes are orthogonal)
    for (seq, _, _, r, _) in euler_golden()
        .into_iter()
        .filter(|g| !g.0.is_proper_euler())
    {
        let axes = seq
            .axes()
            .map(|a| Unit::new_unchecked(Vector3::ith(a.index(), 1.0)));
        let extrinsic = seq.frame() == Frame::Extrinsic;
        let (theirs, observable) =
            Rotation3::from_matrix_unchecked(r).euler_angles_ordered(axes, extrinsic);
        assert!(observable);
        let (ours, _, _) = extract_angles(seq, &r, &ExtractOptions::default());
        // nalgebra may return the equivalent solution: compare rotations and the solution set
        let alt = alternative(&dualeuler_core::DualEulerAngles::from_parts(
            seq,
            ours.angles,
            [0.0; 3],
        ));
        let same = |x: [f64; 3]| (0..3).all(|k| angle_diff(x[k], theirs[k]).abs() < 1e-9);
        assert!(
            same(ours.angles) || same(alt.angles()),
            "{seq}: {ours:?} vs {theirs:?}"
        );
    }
}

#[test]
fn dual_route_equals_linear_solve_of_t_equals_a_d() {
    for (seq, _, _, r, t) in euler_golden() {
        let e = extract(
            seq,
            &DualMatrix3::from_rotation_translation(&r, &t),
            &ExtractOptions::default(),
        );
        let [u1, u2, u3] = screw_axes(seq, e.angles.angles());
        let a = Matrix3::from_columns(&[u1, u2, u3]);
        let d = a.lu().solve(&t).unwrap();
        for k in 0..3 {
            assert_relative_eq!(
                e.angles.displacements()[k],
                d[k],
                epsilon = 1e-9,
                max_relative = 1e-10
            );
        }
        // |det A| is the conditioning figure
        assert_relative_eq!(a.determinant().abs(), e.conditioning, epsilon = 1e-12);
    }
}

/// The middle angle at which `seq` locks, and the unit vector along axis₁ × axis₂ there.
fn lock_angle(seq: Sequence) -> f64 {
    if seq.is_proper_euler() {
        0.0
    } else {
        std::f64::consts::FRAC_PI_2
    }
}

#[test]
fn sweep_towards_the_lock_lowers_conditioning_and_never_gives_nan() {
    let options = ExtractOptions::default();
    for seq in sequences() {
        for side in [-1.0, 1.0] {
            let mut last = f64::INFINITY;
            for p in 1..=14 {
                let delta = 10f64.powi(-p);
                let beta = if seq.is_proper_euler() {
                    // lock at 0 (approached from above) and π (from below)
                    if side > 0.0 {
                        delta
                    } else {
                        std::f64::consts::PI - delta
                    }
                } else {
                    side * (lock_angle(seq) - delta)
                };
                let angles = [0.4, beta, -0.3];
                let d = [1.0, 2.0, 3.0];
                let m = compose(seq, angles, d);
                let e = extract(seq, &m, &options);
                assert!(e.conditioning < last, "{seq}: conditioning must fall");
                last = e.conditioning;
                assert_relative_eq!(
                    e.conditioning,
                    delta.sin(),
                    max_relative = 1e-6,
                    epsilon = 1e-15
                );
                let parts = e
                    .angles
                    .angles()
                    .into_iter()
                    .chain(e.angles.displacements());
                assert!(
                    parts
                        .chain(e.unrepresented.iter().copied())
                        .all(f64::is_finite),
                    "{seq} NaN"
                );
                assert_eq!(
                    e.locked,
                    e.conditioning < options.lock_threshold,
                    "{seq} flag"
                );
                let back = e.angles.to_dual_matrix();
                if e.locked {
                    assert_eq!(e.angles.angles()[2], 0.0);
                    assert_eq!(e.angles.displacements()[2], 0.0);
                    // the rotation is kept up to the lock tolerance; t up to the unrepresented part
                    assert!((back.real - m.real).norm() < 1e-6, "{seq} locked rotation");
                    let t = m.translation();
                    assert!((back.translation() + e.unrepresented - t).norm() < 1e-5);
                } else {
                    assert!((back.real - m.real).norm() < 1e-12);
                    // translations grow like 1/conditioning, the motion is still reproduced
                    assert!(
                        rel_err_vec(&m.translation(), &back.translation())
                            < 1e-12 / e.conditioning.max(1e-12) * 10.0
                    );
                }
            }
        }
    }
}

#[test]
fn at_the_lock_the_unrepresentable_part_is_along_axis1_cross_axis2() {
    for seq in sequences() {
        let beta = lock_angle(seq);
        let angles = [0.7, beta, 0.0];
        let r = compose_matrix::<f64, f64>(seq, angles);
        let t = Vector3::new(10.0, -20.0, 30.0);
        let e = extract(
            seq,
            &DualMatrix3::from_rotation_translation(&r, &t),
            &ExtractOptions::default(),
        );
        assert!(e.locked);
        assert!(e.conditioning < 1e-15);
        let [u1, u2, _] = screw_axes(seq, e.angles.angles());
        let n = u1.cross(&u2).normalize();
        assert_relative_eq!(e.unrepresented, n * t.dot(&n), epsilon = 1e-9);
        let back = e.angles.to_dual_matrix();
        assert!((back.real - r).norm() < 1e-12, "{seq}: exact at the lock");
        assert!((back.translation() + e.unrepresented - t).norm() < 1e-9);
    }
}

#[test]
fn paper_fig7_example_sits_on_the_zyx_singularity() {
    // conventions §6: β = −90° in z-y′-x″ is this sequence's gimbal lock
    let m = compose(
        Sequence::ZYX,
        [0.3, -std::f64::consts::FRAC_PI_2, 0.2],
        [1.0, 2.0, 3.0],
    );
    let e = extract(Sequence::ZYX, &m, &ExtractOptions::default());
    assert!(e.locked);
}

#[test]
fn continuity_unwraps_across_pi_and_keeps_the_motion() {
    let seq = Sequence::ZYX;
    let n = 200;
    let rotations: Vec<Matrix3<f64>> = (0..n)
        .map(|k| compose_matrix::<f64, f64>(seq, [2.5 + 0.01 * f64::from(k), 0.2, -0.1]))
        .collect();
    let translations = vec![Vector3::new(1.0, 2.0, 3.0); n as usize];
    let options = ExtractOptions {
        tolerance: 1e-9,
        continuous: true,
        ..ExtractOptions::default()
    };
    let mut out =
        vec![extract(seq, &DualMatrix3::identity(), &ExtractOptions::default()); n as usize];
    extract_batch(seq, &rotations, &translations, &options, &mut out).unwrap();
    for (k, e) in out.iter().enumerate() {
        assert_relative_eq!(e.angles.angles()[0], 2.5 + 0.01 * k as f64, epsilon = 1e-12);
    }
    assert!(out.last().unwrap().angles.angles()[0] > std::f64::consts::PI);
    // the sink form sees the same results in order
    let mut seen = Vec::new();
    dualeuler_core::extract_each(seq, &rotations, &translations, &options, |i, e| {
        seen.push((i, e))
    })
    .unwrap();
    assert!(
        seen.iter()
            .enumerate()
            .all(|(k, (i, e))| k == *i && *e == out[k])
    );
    let mut plain = out.clone();
    extract_batch(
        seq,
        &rotations,
        &translations,
        &ExtractOptions {
            tolerance: 1e-9,
            ..ExtractOptions::default()
        },
        &mut plain,
    )
    .unwrap();
    assert!(plain.last().unwrap().angles.angles()[0] < 0.0);
}

/// `extract_batch` of `rotations` and `translations`, with the default options.
fn batch(
    seq: Sequence,
    rotations: &[Matrix3<f64>],
    translations: &[Vector3<f64>],
) -> Vec<dualeuler_core::DualEulerExtraction<f64>> {
    let options = ExtractOptions::default();
    let mut out = vec![extract(seq, &DualMatrix3::identity(), &options); rotations.len()];
    extract_batch(seq, rotations, translations, &options, &mut out).unwrap();
    out
}

#[test]
fn batch_extraction_matches_scipy_angles_and_independent_translations() {
    // 40 golden rows per convention: five full groups of the vectorised kernel
    for seq in sequences() {
        let rows: Vec<_> = euler_golden()
            .into_iter()
            .filter(|row| row.0 == seq)
            .collect();
        assert_eq!(rows.len(), 40);
        let rotations: Vec<_> = rows.iter().map(|row| row.3).collect();
        let translations: Vec<_> = rows.iter().map(|row| row.4).collect();
        for (e, (_, angles, d, _, _)) in batch(seq, &rotations, &translations).iter().zip(&rows) {
            assert_matches_golden(e, *angles, *d);
        }
    }
}

#[test]
fn batch_lanes_give_the_frame_by_frame_results_on_every_kind_of_frame() {
    let pi = std::f64::consts::PI;
    for seq in sequences() {
        let lock = lock_angle(seq);
        // regular frames, the lock and its neighbourhood, outer angles at ±π, zero angles
        // (exact zero entries), float32-rounded rotations (re-orthonormalised), no translation
        let angles = [
            [0.3, -0.4, 1.1],
            [0.0, 0.0, 0.0],
            [pi, 0.3, -pi],
            [0.2, lock, 0.7],
            [0.2, lock + 1e-9, 0.7],
            [-2.9, lock - 1e-3, 3.0],
            [1.0, 0.5, -1.5],
            [-pi / 2.0, 0.25, pi / 2.0],
        ];
        let mut rotations = Vec::new();
        let mut translations = Vec::new();
        for n in 0..35 {
            let a = angles[n % angles.len()];
            let mut r = compose_matrix::<f64, f64>(seq, [a[0] + 0.01 * n as f64, a[1], a[2]]);
            if n % 5 == 4 {
                r = r.map(|x| f64::from(x as f32));
            }
            rotations.push(r);
            let t = if n % 3 == 0 { 0.0 } else { n as f64 - 12.5 };
            translations.push(Vector3::new(t, 2.0 * t, -t));
        }
        let together = batch(seq, &rotations, &translations);
        for (n, e) in together.iter().enumerate() {
            // one frame at a time never fills a group: the scalar kernel
            let alone = batch(seq, &rotations[n..=n], &translations[n..=n]);
            assert_eq!(*e, alone[0], "{seq} frame {n}");
        }
        assert!(together.iter().any(|e| e.locked), "{seq}");
    }
}

#[test]
fn extrinsic_is_the_reversed_intrinsic() {
    let e: Sequence = "xyz".parse().unwrap();
    let i: Sequence = "ZYX".parse().unwrap();
    let a = compose(e, [0.1, 0.2, 0.3], [1.0, 2.0, 3.0]);
    let b = compose(i, [0.3, 0.2, 0.1], [3.0, 2.0, 1.0]);
    assert_relative_eq!(a, b, epsilon = 1e-15);
    assert_eq!(e.to_intrinsic(), i);
}

#[test]
fn batch_reports_typed_errors_and_accepts_float32_rotations() {
    let seq = Sequence::ZYX;
    let good = compose_matrix::<f64, f64>(seq, [0.1, 0.2, 0.3]);
    let t = Vector3::new(1.0, 2.0, 3.0);
    let options = ExtractOptions::default();
    let mut out = vec![extract(seq, &DualMatrix3::identity(), &options); 2];
    assert!(matches!(
        extract_batch(seq, &[good], &[t, t], &options, &mut out),
        Err(BatchError::LengthMismatch {
            rotations: 1,
            translations: 2,
            output: 2
        })
    ));
    let mut nan = good;
    nan[(1, 1)] = f64::NAN;
    assert!(matches!(
        extract_batch(seq, &[good, nan], &[t, t], &options, &mut out),
        Err(BatchError::Frame {
            index: 1,
            error: RotationError::NotFinite
        })
    ));
    let skewed = good * 1.01;
    assert!(matches!(
        extract_batch(seq, &[skewed, good], &[t, t], &options, &mut out),
        Err(BatchError::Frame {
            index: 0,
            error: RotationError::NotOrthogonal { .. }
        })
    ));
    let reflection = -good;
    assert!(matches!(
        extract_batch(seq, &[good, reflection], &[t, t], &options, &mut out),
        Err(BatchError::Frame {
            index: 1,
            error: RotationError::Reflection
        })
    ));
    let mut inf_t = t;
    inf_t.x = f64::INFINITY;
    assert!(matches!(
        extract_batch(seq, &[good, good], &[t, inf_t], &options, &mut out),
        Err(BatchError::Frame {
            index: 1,
            error: RotationError::NotFinite
        })
    ));
    // a rotation stored as float32 (orthogonal to ~1e-7) is accepted and re-orthonormalised
    let single = good.map(|x| f64::from(x as f32));
    assert!((single.transpose() * single - Matrix3::identity()).norm() > 1e-9);
    extract_batch(seq, &[single, good], &[t, t], &options, &mut out).unwrap();
    for k in 0..3 {
        assert!((out[0].angles.angles()[k] - [0.1, 0.2, 0.3][k]).abs() < 1e-6);
    }
}

#[test]
fn dual_angles_are_screws_on_line_vectors() {
    // A screw about z by θ + εd moves the x axis to the line at height d, turned by θ.
    let m = compose(Sequence::ZYX, [0.5, 0.0, 0.0], [2.0, 0.0, 0.0]);
    let x_axis = DualVector3::from_line(Vector3::x(), nalgebra::Point3::origin());
    let moved = m * x_axis;
    let expected = DualVector3::from_line(
        Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0),
        nalgebra::Point3::new(0.0, 0.0, 2.0),
    );
    assert_relative_eq!(moved, expected, epsilon = 1e-15);
    let _ = Dual64::ZERO;
    let _ = Axis::X;
}

proptest! {
    #[test]
    fn compose_extract_round_trip_for_every_choice(
        seq in sequence(), r in rotation(), t in translation(),
        previous in prop::array::uniform3(-10.0..10.0f64),
    ) {
        let m = DualMatrix3::from_rotation_translation(&r, &t);
        let e = extract(seq, &m, &ExtractOptions::default());
        prop_assume!(e.conditioning > 1e-3);
        for choice in [e.angles, alternative(&e.angles), nearest_to(&e.angles, &previous)] {
            let back = choice.to_dual_matrix();
            prop_assert!((back.real - r).norm() < 1e-12);
            prop_assert!(rel_err_vec(&t, &back.translation()) < 1e-12 / e.conditioning);
        }
    }

    #[test]
    fn nearest_to_is_the_nearest_of_every_solution_and_shift(
        seq in sequence(), r in rotation(), t in translation(),
        previous in prop::array::uniform3(-20.0..20.0f64),
    ) {
        // the oracle: both solutions, each angle shifted by every 2πn, |n| ≤ 5, nearest kept
        // (the squared distance is a sum over the angles, so each angle's shift is its own)
        let e = extract(seq, &DualMatrix3::from_rotation_translation(&r, &t), &ExtractOptions::default()).angles;
        let two_pi = std::f64::consts::TAU;
        let nearest_shifts = |angles: [f64; 3]| -> ([f64; 3], f64) {
            let best: [f64; 3] = std::array::from_fn(|i| {
                (-5..=5)
                    .map(|n| angles[i] + two_pi * f64::from(n))
                    .min_by(|a, b| (a - previous[i]).abs().total_cmp(&(b - previous[i]).abs()))
                    .unwrap()
            });
            let distance = (0..3).map(|i| (best[i] - previous[i]).powi(2)).sum();
            (best, distance)
        };
        let candidates = [e, alternative(&e)].map(|c| (c, nearest_shifts(c.angles())));
        let chosen = nearest_to(&e, &previous);
        let distance: f64 = (0..3).map(|i| (chosen.angles()[i] - previous[i]).powi(2)).sum();
        let least = candidates[0].1.1.min(candidates[1].1.1);
        prop_assert!(distance <= least + 1e-9, "{distance} > {least}");
        // where one solution is clearly the nearer, it is the one chosen, translations and all
        if (candidates[0].1.1 - candidates[1].1.1).abs() > 1e-6 {
            let (solution, (angles, _)) = if candidates[0].1.1 < candidates[1].1.1 { candidates[0] } else { candidates[1] };
            for (got, want) in chosen.angles().iter().zip(angles) {
                prop_assert!((got - want).abs() < 1e-12);
            }
            prop_assert_eq!(chosen.displacements(), solution.displacements());
        }
    }

    #[test]
    fn composition_is_orthogonal_dual_rotation(seq in sequence(), a in prop::array::uniform3(-4.0..4.0f64), d in prop::array::uniform3(-100.0..100.0f64)) {
        let m = compose(seq, a, d);
        let (e1, e2) = m.orthogonality_residuals();
        prop_assert!(e1 < 1e-14 && e2 < 1e-12);
        // S = [t]× R for the one t of (A.8)
        prop_assert!((m.dual - skew(&m.translation()) * m.real).norm() < 1e-12);
    }
}

/// Rotations within `delta` (radians) of `seq`'s lock, with the absolute rounding errors of a
/// product of rotations in every entry (as scipy's quaternion-made matrices have): the lock
/// poses of scipy's `test_as_euler_degenerate_*` (degrees) turned by `delta` about random axes.
fn near_lock_rotations(seq: Sequence, delta: f64) -> Vec<Matrix3<f64>> {
    let lock =
        |outer: [f64; 2], middle: f64| [outer[0].to_radians(), middle, outer[1].to_radians()];
    let beta = lock_angle(seq);
    let poses = if seq.is_proper_euler() {
        [
            lock([15.0, 60.0], 0.0),
            lock([35.0, 75.0], 0.0),
            lock([60.0, 35.0], std::f64::consts::PI),
            lock([15.0, 25.0], std::f64::consts::PI),
        ]
    } else {
        [
            lock([45.0, 35.0], beta),
            lock([35.0, 20.0], -beta),
            lock([35.0, 25.0], beta),
            lock([25.0, 15.0], -beta),
        ]
    };
    let axes = [
        Vector3::new(0.36, -0.48, 0.8),
        Vector3::new(-0.6, 0.0, 0.8),
        Vector3::new(0.48, 0.6, -0.64),
    ];
    poses
        .iter()
        .flat_map(|&angles| {
            let r0 = compose_matrix::<f64, f64>(seq, angles);
            axes.iter().map(move |axis| {
                r0 * Rotation3::from_axis_angle(&Unit::new_normalize(*axis), delta).matrix()
            })
        })
        .collect()
}

#[test]
fn near_the_lock_rebuilding_the_rotation_is_exact_to_rounding() {
    // scipy's test_as_euler_degenerate_* compare the rebuilt matrix at atol 1e-12; scipy itself
    // stays near 1e-15 for 1.1e-7 < conditioning < 1e-4 on such matrices, the bound here
    let options = ExtractOptions::default();
    for seq in sequences() {
        for delta in [1e-4, 1e-5, 1e-6, 3e-7, 1.5e-7] {
            for r in near_lock_rotations(seq, delta) {
                let t = Vector3::new(12.0, -30.0, 7.0);
                let m = DualMatrix3::from_rotation_translation(&r, &t);
                let e = extract(seq, &m, &options);
                if e.locked {
                    continue;
                }
                let back = compose_matrix::<f64, f64>(seq, e.angles.angles());
                let worst = (back - r).abs().max();
                assert!(worst < 4e-15, "{seq} κ = {:e}: {worst:e}", e.conditioning);
                let (angles, _, _) = extract_angles(seq, &r, &options);
                assert_eq!(angles.angles, e.angles.angles(), "{seq}: real kernel");
                // the translations: t = A(θ) d with the extracted angles, to rounding of the
                // amplified translations (|d| ≈ |t| / conditioning): at most 1.6e-13 (yxz),
                // mostly 1e-15; α from R[j][k], R[k][k] gave 3e-10 in the rotation and up to
                // 2.5e-7 here
                let [u1, u2, u3] = screw_axes(seq, e.angles.angles());
                let d = e.angles.displacements();
                let rebuilt = u1 * d[0] + u2 * d[1] + u3 * d[2];
                let scale = d.iter().map(|x| x.abs()).fold(t.norm(), f64::max);
                let residual = (rebuilt - t).norm() / scale;
                assert!(
                    residual < 3e-13,
                    "{seq} κ = {:e}: t residual {residual:e}",
                    e.conditioning
                );
            }
            // the 8-lane kernels share the formulas (their dual entries [t]×R are made on
            // demand, so the translations agree to rounding)
            let rs = near_lock_rotations(seq, delta);
            let ts = vec![Vector3::new(12.0, -30.0, 7.0); rs.len()];
            for (k, (lane, r)) in batch(seq, &rs, &ts).iter().zip(&rs).enumerate() {
                let one = extract(
                    seq,
                    &DualMatrix3::from_rotation_translation(r, &ts[k]),
                    &options,
                );
                assert_eq!(
                    lane.angles.angles(),
                    one.angles.angles(),
                    "{seq}: frame {k}"
                );
                for (a, b) in lane
                    .angles
                    .displacements()
                    .iter()
                    .zip(one.angles.displacements())
                {
                    assert_relative_eq!(*a, b, max_relative = 1e-12, epsilon = 1e-9);
                }
            }
        }
    }
}
