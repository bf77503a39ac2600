//! The one estimator (conventions §7): its names, and its batch fit against the core's batch
//! fit (closed form) and the SQP solver frame by frame (paper), statuses included.

use dualeuler::estimator::{ESTIMATOR_NAMES, Estimator, FitStatus, FrameFit, rms_residual};
use dualeuler::sqp::{SqpOptions, SqpSolver};
use dualeuler_core::{BatchOutput, FitError, FitOptions, FitReference, FrameStatus};
use nalgebra::{Matrix3, Vector3};

mod support;
use support::Rng;
use support::cluster::marker_cluster;

/// `frames` noisy frames of the reference; frame 3 misses two markers, frame 5 one (when there
/// are that many).
fn markers(frames: usize) -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(10);
    let mut out = Vec::new();
    for _ in 0..frames {
        let (r, t) = (rng.rotation(), rng.vector(100.0));
        out.extend(marker_cluster().iter().map(|p| r * p + t + rng.vector(0.5)));
    }
    let len = out.len();
    for i in [12, 13, 21].into_iter().filter(|&i| i < len) {
        out[i] = Vector3::repeat(f64::NAN);
    }
    out
}

fn fits(estimator: &Estimator, markers: &[Vector3<f64>]) -> Vec<FrameFit> {
    let mut out = Vec::new();
    estimator
        .fit_frames(&marker_cluster(), markers, |n, fit| {
            assert_eq!(n, out.len());
            out.push(fit);
        })
        .unwrap();
    out
}

#[test]
fn names_come_from_one_table() {
    for name in ESTIMATOR_NAMES {
        let e: Estimator = name.parse().unwrap();
        assert_eq!(e.to_string(), name);
        assert_eq!(e.name(), name);
    }
    assert_eq!(
        "closed-form".parse::<Estimator>().unwrap(),
        Estimator::ClosedForm(FitOptions::default())
    );
    assert_eq!(
        "paper".parse::<Estimator>().unwrap(),
        Estimator::Paper(SqpOptions::default())
    );
    assert_eq!(Estimator::default(), "closed-form".parse().unwrap());
    let error = "Paper".parse::<Estimator>().unwrap_err();
    assert_eq!(
        error.to_string(),
        "unknown estimator \"Paper\" (closed-form or paper)"
    );
}

/// Frames of more than one chunk (256) and a remainder: the same numbers as one call of the
/// core's batch fit.
#[test]
fn closed_form_is_the_cores_batch_fit() {
    let frames = 300;
    let markers = markers(frames);
    let got = fits(&Estimator::default(), &markers);
    let (mut rotations, mut translations) = (
        vec![Matrix3::zeros(); frames],
        vec![Vector3::zeros(); frames],
    );
    let (mut rms, mut status) = (vec![0.0; frames], vec![FrameStatus::Valid; frames]);
    FitReference::new(&marker_cluster(), None, &FitOptions::default())
        .unwrap()
        .fit_batch(
            &markers,
            BatchOutput {
                rotations: &mut rotations,
                translations: &mut translations,
                rms: &mut rms,
                status: &mut status,
                residuals: None,
            },
        )
        .unwrap();
    assert_eq!(got.len(), frames);
    for (n, fit) in got.iter().enumerate() {
        assert_eq!(fit.status, FitStatus::from(status[n]), "frame {n}");
        if fit.status.is_valid() {
            assert_eq!(
                (fit.rotation, fit.translation, fit.rms),
                (rotations[n], translations[n], rms[n])
            );
        }
    }
    assert_eq!(got[3].status, FitStatus::TooFewMarkers);
    assert!(!got[3].status.has_fit() && got[3].rms.is_nan());
    assert_eq!(got[5].status, FitStatus::Valid);
}

/// The paper's estimator: one solver reused over the frames gives the solver's own reports; its
/// RMS is that of the residual distances; frame errors are statuses.
#[test]
fn paper_is_the_solver_frame_by_frame() {
    let frames = 8;
    let markers = markers(frames);
    let got = fits(&Estimator::Paper(SqpOptions::default()), &markers);
    let mut solver = SqpSolver::new(SqpOptions::default());
    for (n, fit) in got.iter().enumerate() {
        let frame = &markers[4 * n..4 * n + 4];
        match solver.fit(&marker_cluster(), frame) {
            Ok(report) => {
                assert_eq!(fit.status, FitStatus::Valid, "frame {n}");
                assert_eq!(fit.rotation, report.rotation());
                assert_eq!(fit.iterations, report.iterations);
                assert_eq!(fit.constraint_violation, report.constraint_violation);
                // the RMS from its definition: present markers only
                let present: Vec<f64> = (0..4)
                    .map(|i| {
                        frame[i] - (report.rotation() * marker_cluster()[i] + report.translation())
                    })
                    .filter(|e| e.x.is_finite())
                    .map(|e| e.norm_squared())
                    .collect();
                let rms = (present.iter().sum::<f64>() / present.len() as f64).sqrt();
                assert!((fit.rms - rms).abs() <= 1e-12 * rms.max(1.0), "frame {n}");
            }
            Err(_) => assert_eq!(fit.status, FitStatus::TooFewMarkers, "frame {n}"),
        }
    }
    assert_eq!(got[3].status, FitStatus::TooFewMarkers);
}

#[test]
fn errors_of_the_whole_call() {
    let e = Estimator::default();
    let two = &marker_cluster()[..2];
    assert!(matches!(
        e.fit_frames(two, &markers(1)[..2], |_, _| ()),
        Err(FitError::TooFewMarkers { .. })
    ));
    // not whole frames
    assert!(matches!(
        Estimator::Paper(SqpOptions::default()).fit_frames(
            &marker_cluster(),
            &markers(2)[..6],
            |_, _| ()
        ),
        Err(FitError::LengthMismatch { .. })
    ));
    let mut infinite = markers(2);
    infinite[1].x = f64::INFINITY;
    for e in [
        Estimator::default(),
        Estimator::Paper(SqpOptions::default()),
    ] {
        assert!(matches!(
            e.fit_frames(&marker_cluster(), &infinite, |_, _| ()),
            Err(FitError::NotFinite { .. })
        ));
    }
}

#[test]
fn rms_residual_writes_the_distances() {
    let reference = marker_cluster();
    let t = Vector3::new(1.0, 2.0, 2.0); // |t| = 3
    let mut frame: Vec<_> = reference.iter().map(|p| p + t).collect();
    frame[2] = Vector3::repeat(f64::NAN);
    let mut out = [0.0; 4];
    let rms = rms_residual(
        &reference,
        &frame,
        &Matrix3::identity(),
        &Vector3::zeros(),
        Some(&mut out),
    );
    assert!((rms - 3.0).abs() < 1e-12);
    assert!(out[2].is_nan() && (out[0] - 3.0).abs() < 1e-12);
}
