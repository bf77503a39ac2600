//! `dualeuler::anatomy` against hand-built landmark sets whose frames are known, physically
//! defined foot motions (where the toe and the sole go), and a direct rigid-body simulation of
//! the sensor chain that does not use Appendix B's formulas.

use approx::assert_relative_eq;
use dualeuler::anatomy::{
    AnatomyError, FootMarkers, Landmark, SensorToSegment, ShankLandmarks, Side, shank_frame,
};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// Frames built from exact landmark coordinates: a few cross products and normalisations.
const EPS_FRAME: f64 = 1e-12;
/// Poses composed through several isometries at ~300 mm.
const EPS_CHAIN_MM: f64 = 1e-9;

// Lab frame of a standing subject: e1 anterior, e2 superior, e3 to the subject's right (mm).
fn anterior() -> Vector3<f64> {
    Vector3::x()
}
fn superior() -> Vector3<f64> {
    Vector3::y()
}
fn right() -> Vector3<f64> {
    Vector3::z()
}

/// Mirror through the sagittal mid-plane (right ↔ left).
fn mirror(p: Point3<f64>) -> Point3<f64> {
    Point3::new(p.x, p.y, -p.z)
}

/// A right shank with its frontal plane exactly the plane x = 0.
fn right_symmetric() -> ShankLandmarks {
    ShankLandmarks {
        mm: Point3::new(0.0, 0.0, -35.0),
        lm: Point3::new(0.0, 0.0, 35.0),
        hf: Point3::new(0.0, 380.0, 30.0),
        tt: Point3::new(30.0, 370.0, 0.0),
    }
}

/// A realistic right shank: LM posterior and distal of MM, HF posterolateral, TT anterior.
fn right_realistic() -> ShankLandmarks {
    ShankLandmarks {
        mm: Point3::new(10.0, 0.0, -35.0),
        lm: Point3::new(-5.0, -10.0, 35.0),
        hf: Point3::new(-10.0, 380.0, 30.0),
        tt: Point3::new(35.0, 370.0, 0.0),
    }
}

/// Every landmark of `l` mapped by `f` (a mirror, a rigid motion).
fn mapped(l: &ShankLandmarks, f: impl Fn(Point3<f64>) -> Point3<f64>) -> ShankLandmarks {
    ShankLandmarks {
        mm: f(l.mm),
        lm: f(l.lm),
        hf: f(l.hf),
        tt: f(l.tt),
    }
}

fn mirrored(l: &ShankLandmarks) -> ShankLandmarks {
    mapped(l, mirror)
}

fn axes(frame: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let r = frame.rotation.to_rotation_matrix();
    (r * Vector3::x(), r * Vector3::y(), r * Vector3::z())
}

#[test]
fn known_landmarks_give_the_known_frame() {
    let right_frame = shank_frame(&right_symmetric(), Side::Right).unwrap();
    let (x, y, z) = axes(&right_frame);
    assert_relative_eq!(
        right_frame.translation.vector,
        Vector3::zeros(),
        epsilon = EPS_FRAME
    );
    assert_relative_eq!(x, -superior(), epsilon = EPS_FRAME); // distal
    assert_relative_eq!(y, anterior(), epsilon = EPS_FRAME);
    assert_relative_eq!(z, right(), epsilon = EPS_FRAME); // lateral
    let left_frame = shank_frame(&mirrored(&right_symmetric()), Side::Left).unwrap();
    let (x, y, z) = axes(&left_frame);
    assert_relative_eq!(x, superior(), epsilon = EPS_FRAME); // proximal
    assert_relative_eq!(y, -anterior(), epsilon = EPS_FRAME); // posterior
    assert_relative_eq!(z, right(), epsilon = EPS_FRAME); // medial
}

#[test]
fn frame_follows_the_paper_definition_on_realistic_landmarks() {
    for (side, l) in [
        (Side::Right, right_realistic()),
        (Side::Left, mirrored(&right_realistic())),
    ] {
        let f = shank_frame(&l, side).unwrap();
        let (x, y, z) = axes(&f);
        let o = Point3::from((l.mm.coords + l.lm.coords) / 2.0);
        assert_relative_eq!(f.translation.vector, o.coords, epsilon = EPS_FRAME);
        // Y ⟂ plane(MM, LM, HF)
        assert_relative_eq!(y.dot(&(l.lm - l.mm)), 0.0, epsilon = 1e-9);
        assert_relative_eq!(y.dot(&(l.hf - l.mm)), 0.0, epsilon = 1e-9);
        // Z ⟂ plane(Y axis through O, TT)
        assert_relative_eq!(z.dot(&y), 0.0, epsilon = EPS_FRAME);
        assert_relative_eq!(z.dot(&(l.tt - o)), 0.0, epsilon = 1e-9);
        // right-handed X = Y × Z, orthonormal
        assert_relative_eq!(x, y.cross(&z), epsilon = EPS_FRAME);
        let r = Matrix3::from_columns(&[x, y, z]);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = EPS_FRAME);
        // directions per the documented table
        let sign = if side == Side::Right { 1.0 } else { -1.0 };
        assert!(y.dot(&anterior()) * sign > 0.95);
        assert!(z.dot(&right()) > 0.95);
        assert!(x.dot(&superior()) * sign < -0.95);
    }
}

#[test]
fn frame_moves_with_the_landmarks() {
    let g = Isometry3::from_parts(
        Translation3::new(312.0, -41.0, 88.0),
        UnitQuaternion::from_euler_angles(0.4, -1.2, 2.5),
    );
    let l = right_realistic();
    let moved = mapped(&l, |p| g * p);
    let f0 = shank_frame(&l, Side::Right).unwrap();
    let f1 = shank_frame(&moved, Side::Right).unwrap();
    let expected = g * f0;
    assert_relative_eq!(
        f1.translation.vector,
        expected.translation.vector,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        f1.rotation.to_rotation_matrix().into_inner(),
        expected.rotation.to_rotation_matrix().into_inner(),
        epsilon = 1e-12
    );
}

/// Foot relative to shank after a lab-frame rotation `w` about the ankle origin and a lab
/// translation `shift`, the foot frame starting at the shank frame (neutral).
fn relative_motion(
    frame: &Isometry3<f64>,
    w: UnitQuaternion<f64>,
    shift: Vector3<f64>,
) -> Isometry3<f64> {
    let o = frame.translation.vector;
    let about_ankle = Translation3::from(o + shift) * w * Translation3::from(-o);
    frame.inverse() * (about_ankle * frame)
}

#[test]
fn positive_rotations_mean_the_same_clinical_motion_on_both_legs() {
    let angle = 10f64.to_radians();
    let toe = Vector3::new(150.0, -60.0, 0.0); // relative to the ankle
    let sole_normal = -superior();
    for side in [Side::Right, Side::Left] {
        let landmarks = match side {
            Side::Right => right_symmetric(),
            Side::Left => mirrored(&right_symmetric()),
        };
        let frame = shank_frame(&landmarks, side).unwrap();
        let medial = match side {
            Side::Right => -right(),
            Side::Left => right(),
        };
        // dorsiflexion: the toe rises
        let dorsi = UnitQuaternion::from_axis_angle(&Unit::new_normalize(right()), angle);
        assert!((dorsi * toe - toe).dot(&superior()) > 0.0);
        // inversion: the sole turns to face medially
        let inversion =
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(medial.cross(&superior())), angle);
        assert!((inversion * sole_normal).dot(&medial) > 0.0);
        // external rotation: the toe turns laterally
        let external = UnitQuaternion::from_axis_angle(
            &Unit::new_normalize(superior() * medial.dot(&right())),
            angle,
        );
        assert!((external * toe - toe).dot(&-medial) > 0.0);
        for (motion, axis) in [
            (dorsi, Vector3::z()),
            (inversion, Vector3::y()),
            (external, Vector3::x()),
        ] {
            let rel = relative_motion(&frame, motion, Vector3::zeros());
            assert_relative_eq!(
                rel.rotation.scaled_axis(),
                angle * axis,
                epsilon = EPS_FRAME
            );
            assert_relative_eq!(rel.translation.vector, Vector3::zeros(), epsilon = 1e-9);
        }
    }
}

#[test]
fn translations_are_mirrored_between_legs() {
    let shift = 2.0;
    for side in [Side::Right, Side::Left] {
        let (landmarks, s) = match side {
            Side::Right => (right_symmetric(), 1.0),
            Side::Left => (mirrored(&right_symmetric()), -1.0),
        };
        let frame = shank_frame(&landmarks, side).unwrap();
        let lateral = right() * s;
        let none = UnitQuaternion::identity();
        // lateral shift: +z on the right, −z (z is medial) on the left
        let rel = relative_motion(&frame, none, shift * lateral);
        assert_relative_eq!(
            rel.translation.vector,
            s * shift * Vector3::z(),
            epsilon = 1e-9
        );
        // anterior drawer: +y on the right, −y on the left
        let rel = relative_motion(&frame, none, shift * anterior());
        assert_relative_eq!(
            rel.translation.vector,
            s * shift * Vector3::y(),
            epsilon = 1e-9
        );
        // distraction (foot moves distally): +x on the right, −x on the left
        let rel = relative_motion(&frame, none, -shift * superior());
        assert_relative_eq!(
            rel.translation.vector,
            s * shift * Vector3::x(),
            epsilon = 1e-9
        );
    }
}

#[test]
fn degenerate_landmarks_are_errors() {
    let good = right_realistic();
    let f = shank_frame(&good, Side::Right).unwrap();
    let (_, y, _) = axes(&f);
    let on_frontal_normal = Point3::from(f.translation.vector + 40.0 * y); // on the Y axis
    // each case spoils one landmark of the good set (the point on the Y axis for the one
    // that needs it)
    type Spoil = fn(&mut ShankLandmarks, Point3<f64>);
    let cases: [(Spoil, AnatomyError); 5] = [
        (
            |l, _| l.lm = l.mm,
            AnatomyError::Coincident {
                first: Landmark::MedialMalleolus,
                second: Landmark::LateralMalleolus,
            },
        ),
        (
            |l, _| l.tt = l.hf,
            AnatomyError::Coincident {
                first: Landmark::HeadOfFibula,
                second: Landmark::TibialTuberosity,
            },
        ),
        (
            |l, _| l.hf = l.mm + 3.0 * (l.lm - l.mm), // on the malleolar line
            AnatomyError::MalleoliAndFibulaCollinear,
        ),
        (
            |l, on_frontal_normal| l.tt = on_frontal_normal,
            AnatomyError::TuberosityOnFrontalNormal,
        ),
        (
            |l, _| l.hf.y = f64::NAN,
            AnatomyError::NonFiniteLandmark {
                landmark: Landmark::HeadOfFibula,
            },
        ),
    ];
    for (spoil, error) in cases {
        let mut l = good;
        spoil(&mut l, on_frontal_normal);
        assert_eq!(shank_frame(&l, Side::Right), Err(error));
    }
}

#[test]
fn swapped_malleoli_or_wrong_side_are_detected() {
    let good = right_realistic();
    let swapped = ShankLandmarks {
        mm: good.lm,
        lm: good.mm,
        ..good
    };
    assert_eq!(
        shank_frame(&swapped, Side::Right),
        Err(AnatomyError::SideMismatch { given: Side::Right })
    );
    assert_eq!(
        shank_frame(&good, Side::Left),
        Err(AnatomyError::SideMismatch { given: Side::Left })
    );
    assert!(
        AnatomyError::SideMismatch { given: Side::Left }
            .to_string()
            .contains("left")
    );
}

fn pose(t: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

#[test]
fn markers_in_shank_match_a_direct_rigid_body_simulation() {
    // neutral: landmarks and foot markers digitised in transmitter coordinates
    let t_lab = pose([280.0, -60.0, 40.0], [0.1, -0.3, 0.7]); // lab → transmitter
    let l = right_realistic();
    let landmarks = mapped(&l, |p| t_lab * p);
    let n = shank_frame(&landmarks, Side::Right).unwrap();
    let markers_lab = [
        Point3::new(120.0, -50.0, 10.0),
        Point3::new(60.0, -70.0, 40.0),
        Point3::new(-40.0, -60.0, 30.0),
        Point3::new(90.0, -30.0, -25.0),
    ];
    let markers_t: Vec<Point3<f64>> = markers_lab.iter().map(|p| t_lab * p).collect();
    let shank_sensor_n = t_lab * pose([0.0, 200.0, 45.0], [0.2, 0.0, -0.1]);
    let foot_sensor_n = t_lab * pose([-60.0, -40.0, 45.0], [-0.3, 0.5, 0.2]);
    let chain = FootMarkers::from_neutral(&n, &shank_sensor_n, &foot_sensor_n, &markers_t).unwrap();
    // motion: the shank sways, the foot plantarflexes, everts, rotates and slides
    let mut shank_sensor = Vec::new();
    let mut foot_sensor = Vec::new();
    let mut expected = Vec::new();
    for i in 0..12 {
        let s = f64::from(i) / 11.0;
        let shank_motion = pose([5.0 * s, -3.0 * s, 8.0 * s], [0.2 * s, -0.1 * s, 0.3 * s]);
        let foot_motion =
            shank_motion * pose([1.0 * s, -2.0 * s, 0.5 * s], [-0.2 * s, 0.4 * s, -0.6 * s]);
        // sensors and markers ride rigidly on their segments (transmitter-frame motions)
        shank_sensor.push(shank_motion * shank_sensor_n);
        foot_sensor.push(foot_motion * foot_sensor_n);
        let shank_frame_i = shank_motion * n;
        expected.push(
            markers_t
                .iter()
                .map(|p| shank_frame_i.inverse() * (foot_motion * p))
                .collect::<Vec<_>>(),
        );
    }
    let tracked = chain.track(&shank_sensor, &foot_sensor).unwrap();
    for (got, want) in tracked.iter().zip(&expected) {
        for (g, w) in got.iter().zip(want) {
            assert_relative_eq!(g, w, epsilon = EPS_CHAIN_MM);
        }
    }
    // at neutral the markers are the digitised ones in the shank frame (B.2)
    for (m, t) in chain.markers_in_foot().iter().zip(&markers_t) {
        assert_relative_eq!(*m, n.inverse() * t, epsilon = EPS_CHAIN_MM);
    }
    // the paper's printed (B.4) rotation [R_F][R_S]⁻¹ gives different markers here
    let last = 11;
    let rs = chain
        .foot_in_shank(&shank_sensor[last], &foot_sensor[last])
        .unwrap();
    let shank_seg = SensorToSegment::from_neutral(&shank_sensor_n, &n).unwrap();
    let foot_seg = SensorToSegment::from_neutral(&foot_sensor_n, &n).unwrap();
    let a_s = shank_seg.segment_pose(&shank_sensor[last]);
    let a_f = foot_seg.segment_pose(&foot_sensor[last]);
    let printed_r = a_f.rotation * a_s.rotation.inverse();
    let m_f = chain.markers_in_foot()[0];
    let printed = printed_r * m_f + rs.translation.vector;
    assert!((printed - expected[last][0]).norm() > 1.0);
}

#[test]
fn chain_input_errors() {
    let n = Isometry3::identity();
    let mut bad = n;
    bad.translation.vector.x = f64::NAN;
    assert_eq!(
        FootMarkers::from_neutral(&bad, &n, &n, &[]),
        Err(AnatomyError::NonFinitePose { frame: 2 })
    );
    assert_eq!(
        FootMarkers::from_neutral(&n, &n, &bad, &[]),
        Err(AnatomyError::NonFinitePose { frame: 1 })
    );
    assert_eq!(
        FootMarkers::from_neutral(&n, &n, &n, &[Point3::new(0.0, f64::INFINITY, 0.0)]),
        Err(AnatomyError::NonFiniteMarker { marker: 0 })
    );
    let chain = FootMarkers::from_neutral(&n, &n, &n, &[Point3::origin()]).unwrap();
    assert_eq!(
        chain.track(&[n, n], &[n]),
        Err(AnatomyError::FrameCountMismatch { shank: 2, foot: 1 })
    );
    assert_eq!(
        chain.track(&[n, n, n], &[n, bad, n]),
        Err(AnatomyError::NonFinitePose { frame: 1 })
    );
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn rigid_motion() -> impl Strategy<Value = Isometry3<f64>> {
        (
            -500.0..500.0,
            -500.0..500.0,
            -500.0..500.0,
            -3.1..3.1,
            -1.5..1.5,
            -3.1..3.1,
        )
            .prop_map(|(x, y, z, a, b, c)| pose([x, y, z], [a, b, c]))
    }

    proptest! {
        /// Laws: the frame is right-handed and orthonormal and moves with the landmarks, and
        /// mirroring a right leg gives a left leg whose axes are the mirrored axes reversed.
        #[test]
        fn frame_laws(g in rigid_motion(), dx in -15.0..15.0, dy in -15.0..15.0) {
            let base = right_realistic();
            let l = ShankLandmarks { tt: base.tt + Vector3::new(dx, dy, 0.0), ..base };
            let moved = mapped(&l, |p| g * p);
            let f = shank_frame(&moved, Side::Right).unwrap();
            let r = f.rotation.to_rotation_matrix().into_inner();
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
            let f0 = shank_frame(&l, Side::Right).unwrap();
            prop_assert!(((g * f0).translation.vector - f.translation.vector).norm() < 1e-9);
            let fl = shank_frame(&mirrored(&l), Side::Left).unwrap();
            let m = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
            let r0 = f0.rotation.to_rotation_matrix().into_inner();
            let rl = fl.rotation.to_rotation_matrix().into_inner();
            prop_assert!((rl + m * r0).norm() < 1e-12);
        }
    }
}

/// Through the core's "ZYX" dual Euler extraction (the paper's z, y′, x″): a combined motion
/// of the right foot and its mirror image on the left foot give equal rotations and opposite
/// translations, and single-axis clinical motions come out with the documented signs.
#[test]
fn dual_euler_angles_of_mirrored_motions() {
    use dualeuler_core::{DualMatrix3, ExtractOptions, Sequence, extract};
    let zyx: Sequence = "ZYX".parse().unwrap();
    let angles_of = |rel: &Isometry3<f64>| {
        let m = DualMatrix3::from_rotation_translation(
            &rel.rotation.to_rotation_matrix().into_inner(),
            &rel.translation.vector,
        );
        let e = extract(zyx, &m, &ExtractOptions::default());
        (e.angles.angles(), e.angles.displacements())
    };
    let mirror_motion = |w: UnitQuaternion<f64>, t: Vector3<f64>| {
        // M R M for the reflection M = diag(1, 1, −1): axis (x, y, z) → (−x, −y, z), same angle
        let (axis, angle) = w.axis_angle().unwrap();
        let a = Vector3::new(-axis.x, -axis.y, axis.z);
        (
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(a), angle),
            Vector3::new(t.x, t.y, -t.z),
        )
    };
    let right_frame = shank_frame(&right_realistic(), Side::Right).unwrap();
    let left_frame = shank_frame(&mirrored(&right_realistic()), Side::Left).unwrap();
    // plantarflexion with eversion, internal rotation and some slide, in lab axes
    let w = UnitQuaternion::from_euler_angles(-0.12, 0.2, -0.45);
    let t = Vector3::new(2.0, -1.5, 0.8);
    let (wl, tl) = mirror_motion(w, t);
    let (ar, dr) = angles_of(&relative_motion(&right_frame, w, t));
    let (al, dl) = angles_of(&relative_motion(&left_frame, wl, tl));
    for k in 0..3 {
        assert_relative_eq!(al[k], ar[k], epsilon = 1e-12);
        assert_relative_eq!(dl[k], -dr[k], epsilon = 1e-9);
    }
    // dorsiflexion 15° of the right foot: γ = +15°, β = α = 0
    let dorsi = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 15f64.to_radians());
    let sym = shank_frame(&right_symmetric(), Side::Right).unwrap();
    let (a, _) = angles_of(&relative_motion(&sym, dorsi, Vector3::zeros()));
    assert_relative_eq!(a[0], 15f64.to_radians(), epsilon = 1e-12);
    assert_relative_eq!(a[1], 0.0, epsilon = 1e-12);
    assert_relative_eq!(a[2], 0.0, epsilon = 1e-12);
}
