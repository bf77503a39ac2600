//! The screw axis (Chasles) of a motion, including pure translation and no motion.

mod support;

use approx::assert_relative_eq;
use dualeuler_core::{DualMatrix3, ScrewKind, ScrewMotion};
use nalgebra::{Matrix3, Point3, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use support::*;

proptest! {
    #[test]
    fn screw_of_a_motion_reproduces_it(r in rotation(), t in translation()) {
        let s = ScrewMotion::from_rigid_motion(&r, &t);
        prop_assume!(s.kind() == ScrewKind::Screw && s.angle.real > 1e-3);
        let m = s.to_dual_matrix();
        prop_assert!((m.real - r).norm() < 1e-10);
        prop_assert!(rel_err_vec(&t, &m.translation()) < 1e-9);
        // every point of the axis moves along it by d (the invariant line)
        let p = s.point_on_axis();
        let moved = r * p.coords + t;
        let along = moved - p.coords;
        prop_assert!((along - s.direction.into_inner() * s.angle.dual).norm() < 1e-8 * t.norm().max(1.0));
        // the inverse screw undoes the motion
        let back = s.inverse().to_dual_matrix() * m;
        prop_assert!((back.real - Matrix3::identity()).norm() < 1e-10 && back.translation().norm() < 1e-8);
        let iso = s.to_isometry();
        prop_assert!((iso.rotation.to_rotation_matrix().matrix() - r).norm() < 1e-10);
    }
}

#[test]
fn known_screw_about_a_shifted_axis() {
    let axis = Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0));
    let point = Point3::new(5.0, 0.0, 0.0);
    let s = ScrewMotion::from_axis_point(axis, point, 2.0, -3.0);
    let back = ScrewMotion::from_dual_matrix(&s.to_dual_matrix());
    assert_relative_eq!(
        back.direction.into_inner(),
        axis.into_inner(),
        epsilon = 1e-12
    );
    assert_relative_eq!(back.angle.real, 2.0, epsilon = 1e-12);
    assert_relative_eq!(back.angle.dual, -3.0, epsilon = 1e-12);
    assert_relative_eq!(back.point_on_axis(), point, epsilon = 1e-12);
    assert_relative_eq!(back.pitch().unwrap(), -1.5, epsilon = 1e-12);
}

#[test]
fn half_turn_has_a_finite_axis() {
    let r = *Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI).matrix();
    let t = Vector3::new(2.0, 0.0, 1.0); // axis through (1, 0), 1 along z
    let s = ScrewMotion::from_rigid_motion(&r, &t);
    assert_relative_eq!(
        s.point_on_axis(),
        Point3::new(1.0, 0.0, 0.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(s.angle.dual, 1.0, epsilon = 1e-12);
}

#[test]
fn pure_translation_and_no_motion() {
    let t = Vector3::new(0.0, 3.0, 4.0);
    let s = ScrewMotion::from_rigid_motion(&Matrix3::identity(), &t);
    assert_eq!(s.kind(), ScrewKind::PureTranslation);
    assert_eq!(s.pitch(), None);
    assert_relative_eq!(s.direction.into_inner(), t / 5.0);
    assert_eq!(s.angle.dual, 5.0);
    assert_relative_eq!(s.to_dual_matrix().translation(), t, epsilon = 1e-12);
    let none = ScrewMotion::from_dual_matrix(&DualMatrix3::identity());
    assert_eq!(none.kind(), ScrewKind::Identity);
    assert_eq!(none, ScrewMotion::identity());
    assert!(none.to_dual_matrix().is_proper_dual_rotation(0.0));
}

#[test]
fn measured_input_is_checked() {
    let t = Vector3::new(1.0, 2.0, 3.0);
    assert!(ScrewMotion::try_from_rigid_motion(&(Matrix3::identity() * 2.0), &t, 1e-4).is_err());
    assert!(
        ScrewMotion::try_from_rigid_motion(&Matrix3::identity(), &(t * f64::NAN), 1e-4).is_err()
    );
    let s = ScrewMotion::try_from_rigid_motion(&Matrix3::identity(), &t, 1e-4).unwrap();
    assert_eq!(s.kind(), ScrewKind::PureTranslation);
}
