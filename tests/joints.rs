//! Bad input to the joint functions: typed errors or flagged samples, never a silent number;
//! conventions by name.

use dualeuler::anatomy::Side;
use dualeuler::convention::{Convention, PRESETS, UnknownConvention};
use dualeuler::frames::{FrameError, Frames, segment_frame};
use dualeuler::jcs::{JcsError, jcs};
use dualeuler::joint::{Culprit, JointError, JointOptions, joint_angles};
use dualeuler_core::{Axis, ORTHOGONALITY_TOLERANCE, RotationError, Sequence};
use nalgebra::{Matrix3, Vector3};

fn identity(n: usize) -> Frames {
    Frames::new(vec![Matrix3::identity(); n], vec![Vector3::zeros(); n]).unwrap()
}

#[test]
fn every_sequence_and_preset_parses_and_nothing_else() {
    for s in Sequence::all() {
        let c: Convention = s.to_string().parse().unwrap();
        assert_eq!(c.sequence, s);
    }
    for p in PRESETS {
        assert!(p.parse::<Convention>().is_ok(), "{p}");
    }
    let err = "isb-knee".parse::<Convention>().unwrap_err();
    assert_eq!(err, UnknownConvention("isb-knee".into()));
    assert!(err.to_string().contains("grood-suntay-knee"));
}

#[test]
fn segment_frame_rejects_bad_definitions_and_flags_bad_samples() {
    let one = [Vector3::x()];
    assert_eq!(
        segment_frame(&one, (Axis::X, &one), (Axis::X, &one)),
        Err(FrameError::SameAxis(Axis::X))
    );
    let two = [Vector3::y(); 2];
    let three = [Vector3::z(); 3];
    assert!(matches!(
        segment_frame(&one, (Axis::X, &two), (Axis::Y, &three)),
        Err(FrameError::Length { got: 2, .. })
    ));
    // NaN, zero and exactly parallel inputs give invalid frames, not NaN-valued valid ones
    let axis = [
        Vector3::x(),
        Vector3::repeat(f64::NAN),
        Vector3::zeros(),
        Vector3::x(),
    ];
    let plane = [Vector3::y(), Vector3::y(), Vector3::y(), Vector3::x() * 3.0];
    let f = segment_frame(&one, (Axis::X, &axis), (Axis::Y, &plane)).unwrap();
    assert_eq!(f.valid, [true, false, false, false]);
    assert!(f.rotation[1..].iter().all(|r| r.iter().all(|v| v.is_nan())));
}

#[test]
fn joint_functions_reject_mismatched_lengths_and_non_rotations() {
    let sequence = Convention::of_sequence(Sequence::ZYX);
    let options = JointOptions::default();
    assert_eq!(
        joint_angles(&identity(2), &identity(3), &sequence, Side::Right, &options),
        Err(JointError::Length {
            proximal: 2,
            distal: 3
        })
    );
    // the error names the frame that is not a rotation: the distal one here, at sample 2
    let mut distal = identity(4);
    distal.rotation[2] *= 2.0;
    assert!(matches!(
        joint_angles(&identity(4), &distal, &sequence, Side::Right, &options),
        Err(JointError::NotRotation {
            sample: 2,
            culprit: Culprit::Distal,
            error: RotationError::NotOrthogonal { .. }
        })
    ));
    let proximal = Frames::new(vec![Matrix3::identity() * 2.0], vec![Vector3::zeros()]).unwrap();
    let err = joint_angles(&proximal, &identity(4), &sequence, Side::Right, &options).unwrap_err();
    assert!(matches!(
        err,
        JointError::NotRotation {
            sample: 0,
            culprit: Culprit::Proximal,
            ..
        }
    ));
    assert!(
        err.to_string()
            .starts_with("sample 0: the proximal frame's rotation is not")
    );
    // each frame within the tolerance, ‖RᵀR − I‖_F = 2√3 ε (1 + ε/2) at R = (1 + ε) I, their
    // product (1 + ε)² I beyond it: only the relative rotation is at fault
    let epsilon = 0.8 * ORTHOGONALITY_TOLERANCE / (2.0 * 3f64.sqrt());
    let near = Frames::new(
        vec![Matrix3::identity() * (1.0 + epsilon)],
        vec![Vector3::zeros()],
    )
    .unwrap();
    assert!(matches!(
        joint_angles(&near, &near, &sequence, Side::Right, &options),
        Err(JointError::NotRotation {
            culprit: Culprit::Relative,
            error: RotationError::NotOrthogonal { .. },
            ..
        })
    ));
    assert!(matches!(
        jcs(
            &identity(1),
            &identity(1),
            Vector3::z(),
            Vector3::z() * 2.0,
            Side::Right
        ),
        Err(JcsError::Axes { .. })
    ));
}

#[test]
fn invalid_frames_give_invalid_samples() {
    let mut distal = identity(3);
    distal.origin[1] = Vector3::repeat(f64::NAN);
    distal.valid[1] = false;
    let sequence = Convention::of_sequence(Sequence::ZYX);
    let j = joint_angles(
        &identity(1),
        &distal,
        &sequence,
        Side::Left,
        &JointOptions::default(),
    )
    .unwrap();
    assert_eq!(j.valid, [true, false, true]);
    assert!(j.angles[1].iter().all(|a| a.is_nan()) && j.conditioning[1].is_nan());
    assert_eq!(j.angles[0], [0.0; 3]);
    assert_eq!(j.amplified(10.0), 0);
}
