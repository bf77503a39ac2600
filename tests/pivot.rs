//! `dualeuler::pivot` on synthetic stylus poses generated from a known tip offset and
//! landmark (the generator uses only `p_k = L − R_k t`, never the solver).

mod support;

use std::f64::consts::PI;

use approx::assert_relative_eq;
use dualeuler::pivot::{PivotError, PivotOptions, pivot_calibration};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Noise-free recovery: a 3K × 6 QR on well-conditioned data.
const EPS_EXACT: f64 = 1e-9;

const TIP: Vector3<f64> = Vector3::new(1.5, -2.0, -135.0);
const LANDMARK: Point3<f64> = Point3::new(210.0, -35.0, 80.0);

/// A stylus pivoting on a cone of half-angle `tilt` (rad) about a base orientation, plus a
/// spin about its own axis, `k` samples.
fn cone_poses(k: usize, tilt: f64) -> Vec<Isometry3<f64>> {
    let base = UnitQuaternion::from_euler_angles(0.3, -0.5, 1.1);
    (0..k)
        .map(|i| {
            let phi = 2.0 * PI * i as f64 / k as f64;
            let axis = nalgebra::Unit::new_normalize(Vector3::new(phi.cos(), phi.sin(), 0.0));
            let r = base
                * UnitQuaternion::from_axis_angle(&axis, tilt)
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3 * phi.sin());
            Isometry3::from_parts(Translation3::from(LANDMARK.coords - r * TIP), r)
        })
        .collect()
}

#[test]
fn recovers_known_tip_and_landmark_exactly() {
    let poses = cone_poses(24, 25f64.to_radians());
    let cal = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    assert_relative_eq!(cal.tip_offset, TIP, epsilon = EPS_EXACT);
    assert_relative_eq!(cal.landmark, LANDMARK, epsilon = EPS_EXACT);
    assert!(cal.rms_residual < EPS_EXACT);
    assert_eq!(cal.residuals.len(), 24);
    // the calibrated tip lands on the landmark from any pose
    for p in &poses {
        assert_relative_eq!(cal.tip_position(p), LANDMARK, epsilon = EPS_EXACT);
    }
    // excitation ≈ RMS tilt for a cone: sin(25°)/√2 about each tilt axis direction
    assert!(
        cal.excitation > 0.2 && cal.excitation < 0.45,
        "{}",
        cal.excitation
    );
}

#[test]
fn noisy_positions_stay_within_the_predicted_error() {
    // 0.5 mm Gaussian noise on every position coordinate (FOB-like), 200 poses, ±25° cone
    let sigma = 0.5;
    let k = 200;
    let mut poses = cone_poses(k, 25f64.to_radians());
    let noise = support::Rng::new(1999).normals(3 * k);
    for (i, p) in poses.iter_mut().enumerate() {
        p.translation.vector +=
            sigma * Vector3::new(noise[3 * i], noise[3 * i + 1], noise[3 * i + 2]);
    }
    let cal = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    // predicted standard error of each offset component ≈ σ / (e √K); allow 4 of them
    let tol = 4.0 * sigma / (cal.excitation * (k as f64).sqrt());
    assert!(tol < 1.0, "tolerance {tol} mm");
    assert!(
        (cal.tip_offset - TIP).amax() < tol,
        "{:?}",
        cal.tip_offset - TIP
    );
    assert!((cal.landmark - LANDMARK).amax() < tol);
    // residual RMS estimates the noise: E‖e‖² = σ²·3(K − 2)/K
    let expected = sigma * (3.0 * (k as f64 - 2.0) / k as f64).sqrt();
    assert_relative_eq!(cal.rms_residual, expected, max_relative = 0.15);
}

#[test]
fn rotation_about_one_axis_only_is_refused() {
    let poses: Vec<Isometry3<f64>> = (0..20)
        .map(|i| {
            let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.05 * i as f64);
            Isometry3::from_parts(Translation3::from(LANDMARK.coords - r * TIP), r)
        })
        .collect();
    match pivot_calibration(&poses, &PivotOptions::default()) {
        Err(PivotError::InsufficientRotation {
            excitation,
            required,
        }) => {
            assert!(excitation < 1e-6);
            assert_eq!(required, 0.05);
        }
        other => panic!("expected InsufficientRotation, got {other:?}"),
    }
}

#[test]
fn too_small_a_pivot_is_refused_and_the_threshold_is_settable() {
    let poses = cone_poses(30, 1f64.to_radians());
    let err = pivot_calibration(&poses, &PivotOptions::default()).unwrap_err();
    assert!(matches!(err, PivotError::InsufficientRotation { .. }));
    assert!(err.to_string().contains("pivot further"));
    let lenient = PivotOptions {
        min_excitation: 1e-3,
    };
    let cal = pivot_calibration(&poses, &lenient).unwrap();
    assert_relative_eq!(cal.tip_offset, TIP, epsilon = 1e-6);
}

#[test]
fn bad_input_is_an_error() {
    let poses = cone_poses(10, 0.4);
    assert_eq!(
        pivot_calibration(&poses[..2], &PivotOptions::default()),
        Err(PivotError::TooFewPoses { needed: 3, got: 2 })
    );
    let mut bad = poses.clone();
    bad[4].translation.vector.y = f64::NAN;
    assert_eq!(
        pivot_calibration(&bad, &PivotOptions::default()),
        Err(PivotError::NonFinitePose { index: 4 })
    );
    let nan_threshold = PivotOptions {
        min_excitation: f64::NAN,
    };
    assert!(matches!(
        pivot_calibration(&poses, &nan_threshold),
        Err(PivotError::InvalidThreshold { .. })
    ));
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn vector(range: f64) -> impl Strategy<Value = Vector3<f64>> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    fn rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
        (-PI..PI, -1.5..1.5, -PI..PI)
            .prop_map(|(a, b, c)| UnitQuaternion::from_euler_angles(a, b, c))
    }

    proptest! {
        /// Law: any tip offset and landmark are recovered from noise-free pivoting about two
        /// axes of any base orientation.
        #[test]
        fn recovers_any_tip_and_landmark(
            tip in vector(200.0),
            landmark in vector(500.0),
            base in rotation(),
            tilt in 0.15f64..0.8,
        ) {
            let poses: Vec<Isometry3<f64>> = (0..8)
                .map(|i| {
                    let phi = 2.0 * PI * f64::from(i) / 8.0;
                    let axis = nalgebra::Unit::new_normalize(Vector3::new(phi.cos(), phi.sin(), 0.0));
                    let r = base * UnitQuaternion::from_axis_angle(&axis, tilt);
                    Isometry3::from_parts(Translation3::from(landmark - r * tip), r)
                })
                .collect();
            let cal = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
            prop_assert!((cal.tip_offset - tip).norm() < 1e-8);
            prop_assert!((cal.landmark.coords - landmark).norm() < 1e-8);
        }
    }
}
