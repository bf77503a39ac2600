//! Markers → dual Euler angles through one estimator: against the prescribed motions (the
//! angles and translations the markers were moved by), continuity across chunks and frames
//! without a fit, and the errors.

use dualeuler::estimator::{Estimator, FitStatus};
use dualeuler::pipeline::{PipelineError, dual_euler_angles};
use dualeuler::sqp::SqpOptions;
use dualeuler_core::{DualEulerAngles, ExtractOptions, Sequence, compose};
use nalgebra::Vector3;

mod support;
use support::cluster::marker_cluster;

/// The prescribed ZYX dual angles of frame `k`: the first angle turns past π (continuity
/// needed), the others and the translations move slowly.
fn prescribed(k: usize) -> DualEulerAngles<f64> {
    let s = k as f64;
    DualEulerAngles::from_parts(
        Sequence::ZYX,
        [2.0 + 0.01 * s, 0.3 - 0.0005 * s, -0.2 + 0.001 * s],
        [5.0, -3.0 + 0.01 * s, 2.0],
    )
}

/// Markers moved by the prescribed motions; frame 300 (if any) misses two markers.
fn markers(frames: usize) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    for k in 0..frames {
        let p = prescribed(k);
        let m = compose(Sequence::ZYX, p.angles(), p.displacements());
        let (r, t) = (m.real, m.translation());
        out.extend(marker_cluster().iter().map(|p| r * p + t));
    }
    if frames > 300 {
        out[4 * 300] = Vector3::repeat(f64::NAN);
        out[4 * 300 + 1] = Vector3::repeat(f64::NAN);
    }
    out
}

fn continuous() -> ExtractOptions<f64> {
    ExtractOptions {
        continuous: true,
        ..ExtractOptions::default()
    }
}

/// Over 600 frames (more than two chunks), continuous: every fitted frame gives the prescribed
/// angles and translations, through the frame without a fit.
#[test]
fn recovers_the_prescribed_motion_continuously() {
    let frames = 600;
    let markers = markers(frames);
    for estimator in [
        Estimator::default(),
        Estimator::Paper(SqpOptions::default()),
    ] {
        // the SQP on every tenth frame only (debug builds are slow)
        let step = if matches!(estimator, Estimator::Paper(_)) {
            10
        } else {
            1
        };
        let picked: Vec<Vector3<f64>> = markers
            .chunks_exact(4)
            .step_by(step)
            .flatten()
            .copied()
            .collect();
        let mut seen = 0;
        dual_euler_angles(
            &marker_cluster(),
            &picked,
            Sequence::ZYX,
            &estimator,
            &continuous(),
            |n, fit, e| {
                assert_eq!(n, seen);
                seen += 1;
                let k = n * step;
                if k == 300 {
                    assert_eq!(fit.status, FitStatus::TooFewMarkers);
                    assert!(e.is_none());
                    return;
                }
                let e = e.expect("a fit");
                let truth = prescribed(k);
                for i in 0..3 {
                    assert!(
                        (e.angles.angles()[i] - truth.angles()[i]).abs() < 1e-9,
                        "{estimator} frame {k}: {:?} {:?}",
                        e.angles.angles(),
                        truth.angles()
                    );
                    assert!((e.angles.displacements()[i] - truth.displacements()[i]).abs() < 1e-8);
                }
                assert!(fit.rms < 1e-9);
            },
        )
        .unwrap();
        assert_eq!(seen, picked.len() / 4);
    }
}

/// Without continuity the first angle stays in (−π, π]: the prescribed one less a turn.
#[test]
fn without_continuity_angles_stay_in_range() {
    let markers = markers(400);
    let mut last = None;
    dual_euler_angles(
        &marker_cluster(),
        &markers,
        Sequence::ZYX,
        &Estimator::default(),
        &ExtractOptions::default(),
        |_, _, e| {
            if let Some(e) = e {
                last = Some(e.angles.angles()[0]);
            }
        },
    )
    .unwrap();
    let expected = prescribed(399).angles()[0] - std::f64::consts::TAU;
    assert!((last.unwrap() - expected).abs() < 1e-9);
}

#[test]
fn errors_of_the_whole_call() {
    let mut markers = markers(4);
    markers[2].y = f64::INFINITY;
    let result = dual_euler_angles(
        &marker_cluster(),
        &markers,
        Sequence::ZYX,
        &Estimator::default(),
        &continuous(),
        |_, _, _| (),
    );
    assert!(matches!(result, Err(PipelineError::Fit(_))));
    assert!(result.unwrap_err().to_string().starts_with("marker fit: "));
}
