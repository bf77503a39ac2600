//! The dual transformation matrix: (A.8), projection and conversions (conventions §3).

mod support;

use approx::assert_relative_eq;
use dualeuler_core::{
    DualMatrix3, DualVector3, ORTHOGONALITY_TOLERANCE, RotationError, nearest_rotation, skew, vee,
};
use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, UnitDualQuaternion, Vector3};
use proptest::prelude::*;
use support::*;

proptest! {
    #[test]
    fn a8_identities_hold_for_rigid_motions(r in rotation(), t in translation()) {
        let m = DualMatrix3::from_rotation_translation(&r, &t);
        let (e1, e2) = m.orthogonality_residuals();
        prop_assert!(e1 < 1e-14 && e2 < 1e-11);
        // R̂ R̂ᵀ = I as a dual matrix
        let p = m * m.transpose();
        prop_assert!((p.real - Matrix3::identity()).norm() < 1e-14 && p.dual.norm() < 1e-11);
        prop_assert!(rel_err_vec(&t, &m.translation()) < 1e-14);
    }

    #[test]
    fn line_vectors_move_as_section_2_1(r in rotation(), t in translation(), v in unit_vector3(), p in translation()) {
        // V′ = R V, W′ = R W + t × (R V): the moved line passes through R p + t
        let m = DualMatrix3::from_rotation_translation(&r, &t);
        let line = DualVector3::from_line(v.into_inner(), Point3::from(p));
        let moved = m * line;
        let expected = DualVector3::from_line(r * v.into_inner(), Point3::from(r * p + t));
        prop_assert!((moved.real - expected.real).norm() < 1e-12);
        prop_assert!((moved.dual - expected.dual).norm() < 1e-9);
    }

    #[test]
    fn product_is_composition_of_motions(r1 in rotation(), t1 in translation(), r2 in rotation(), t2 in translation()) {
        let a = DualMatrix3::from_rotation_translation(&r1, &t1);
        let b = DualMatrix3::from_rotation_translation(&r2, &t2);
        let ab = a * b;
        let iso = Isometry3::from(a.to_isometry()) * b.to_isometry();
        let expected = DualMatrix3::from(iso);
        prop_assert!((ab.real - expected.real).norm() < 1e-12);
        prop_assert!(rel_err_vec(&expected.translation(), &ab.translation()) < 1e-12);
    }

    #[test]
    fn conversions_round_trip(r in rotation(), t in translation()) {
        let m = DualMatrix3::from_rotation_translation(&r, &t);
        let iso = m.to_isometry();
        let back = DualMatrix3::from(iso);
        prop_assert!((back.real - r).norm() < 1e-12 && rel_err_vec(&t, &back.translation()) < 1e-12);
        let q: UnitDualQuaternion<f64> = m.to_unit_dual_quaternion();
        let back = DualMatrix3::from(q);
        prop_assert!((back.real - r).norm() < 1e-12 && rel_err_vec(&t, &back.translation()) < 1e-12);
        let h = m.to_homogeneous();
        prop_assert!((h - iso.to_homogeneous()).norm() < 1e-9);
        let back = DualMatrix3::try_from_homogeneous(&h, 1e-9).unwrap();
        prop_assert!((back.real - r).norm() < 1e-12);
        let back = DualMatrix3::from_dual_entries(&m.to_dual_entries());
        prop_assert_eq!(back, m);
    }

    #[test]
    fn projection_recovers_a_perturbed_motion(r in rotation(), t in translation(), noise in prop::array::uniform9(-1e-3..1e-3f64)) {
        let m = DualMatrix3::from_rotation_translation(&r, &t);
        let perturbed = DualMatrix3::from_real_and_dual(m.real + Matrix3::from_row_slice(&noise), m.dual);
        let p = perturbed.project();
        prop_assert!(p.is_proper_dual_rotation(1e-10));
        // the projection of the real part is the SVD polar factor, independent of the dual part
        prop_assert!((p.real - nearest_rotation(&perturbed.real)).norm() < 1e-14);
        prop_assert!((p.real - r).norm() < 1e-2);
    }
}

#[test]
fn nearest_rotation_guards_against_reflections() {
    let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    let r = nearest_rotation(&reflection);
    assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-12);
}

#[test]
fn skew_and_vee_are_inverse() {
    let v = Vector3::new(1.0, -2.0, 3.0);
    assert_eq!(vee(&skew(&v)), v);
    assert_eq!(skew(&v) * Vector3::x(), v.cross(&Vector3::x()));
}

#[test]
fn measured_input_is_validated_with_typed_errors() {
    let r = *nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3).matrix();
    let t = Vector3::new(1.0, 2.0, 3.0);
    let tol = ORTHOGONALITY_TOLERANCE;
    assert!(DualMatrix3::try_from_rigid_motion(&r, &t, tol).is_ok());
    let mut nan = r;
    nan[(0, 0)] = f64::NAN;
    assert_eq!(
        DualMatrix3::try_from_rigid_motion(&nan, &t, tol),
        Err(RotationError::NotFinite)
    );
    assert_eq!(
        DualMatrix3::try_from_rigid_motion(&r, &Vector3::new(f64::INFINITY, 0.0, 0.0), tol),
        Err(RotationError::NotFinite)
    );
    assert!(matches!(
        DualMatrix3::try_from_rigid_motion(&(r * 2.0), &t, tol),
        Err(RotationError::NotOrthogonal { .. })
    ));
    assert_eq!(
        DualMatrix3::try_from_rigid_motion(&-r, &t, tol),
        Err(RotationError::Reflection)
    );
    let mut h = Matrix4::identity();
    h[(3, 0)] = 0.5;
    assert!(matches!(
        DualMatrix3::try_from_homogeneous(&h, tol),
        Err(RotationError::NotOrthogonal { .. })
    ));
    // float32 storage: accepted, re-orthonormalised
    let single = r.map(|x| f64::from(x as f32));
    let m = DualMatrix3::try_from_rigid_motion(&single, &t, tol).unwrap();
    assert!(m.is_proper_dual_rotation(1e-14));
    assert!((m.real - r).norm() < 1e-6);
    let message = RotationError::NotOrthogonal {
        error: 0.5,
        tolerance: 1e-4,
    }
    .to_string();
    assert!(
        message.contains("5e-1") && message.contains("1e-4"),
        "{message}"
    );
}

#[test]
fn dual_vector_products_give_the_common_normal() {
    // x axis through the origin and the y direction through (0, 0, 2): common normal along z
    let a = DualVector3::from_line(Vector3::x(), Point3::origin());
    let b = DualVector3::from_line(Vector3::y(), Point3::new(0.0, 0.0, 2.0));
    let cos = a.dot(&b); // cos(θ + εd) = cos θ − ε d sin θ: θ = 90°, d = 2
    assert_relative_eq!(cos.real, 0.0);
    assert_relative_eq!(cos.dual, -2.0);
    let n = a.cross(&b);
    assert_eq!(n.real, Vector3::z());
    assert_eq!(n.try_point_on_line().unwrap(), Point3::origin());
    assert!(
        DualVector3::<f64>::from_real_and_dual(Vector3::zeros(), Vector3::x())
            .try_point_on_line()
            .is_none()
    );
}

#[test]
fn huge_entries_do_not_overflow() {
    let r = *nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3).matrix();
    let huge = r * 1e307;
    assert!((nearest_rotation(&huge) - r).norm() < 1e-12);
    let s = skew(&Vector3::new(1e308, -1e308, 1e308));
    assert_eq!(vee(&s), Vector3::new(1e308, -1e308, 1e308));
}
