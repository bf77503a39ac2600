//! The estimator's weights and per-marker residuals ([`Estimator::fit_frames_with`],
//! [`dual_euler_angles_with`]) against independent oracles: the residuals recomputed from the
//! returned motion, and integer weights against the unweighted fit of duplicated markers.

use dualeuler::estimator::{CHUNK, Estimator, FitExtras, FrameFit, FramesError};
use dualeuler::pipeline::{PipelineError, dual_euler_angles_with};
use dualeuler_core::{ExtractOptions, FitError, FitInput, Sequence};
use nalgebra::Vector3;

mod support;
use support::Rng;

/// Four markers of a shank cluster (mm), not coplanar.
fn reference() -> Vec<Vector3<f64>> {
    [
        [5.0, -3.0, 0.0],
        [42.0, 4.0, 6.0],
        [-2.0, 37.0, -4.0],
        [14.0, 9.0, 31.0],
    ]
    .iter()
    .map(|p| Vector3::from_row_slice(p))
    .collect()
}

/// `frames` noisy frames of `reference`; frame 3 misses two markers (no fit), frame 5 one.
fn markers(reference: &[Vector3<f64>], frames: usize) -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(11);
    let mut out = Vec::new();
    for _ in 0..frames {
        let (r, t) = (rng.rotation(), rng.vector(100.0));
        out.extend(reference.iter().map(|p| r * p + t + rng.vector(0.5)));
    }
    let m = reference.len();
    for i in [3 * m, 3 * m + 1, 5 * m + 2] {
        out[i] = Vector3::repeat(f64::NAN);
    }
    out
}

/// The fits and the residuals of `fit_frames_with`.
fn fit_with(
    estimator: &Estimator,
    reference: &[Vector3<f64>],
    markers: &[Vector3<f64>],
    weights: Option<&[f64]>,
) -> (Vec<FrameFit>, Vec<f64>) {
    let mut residuals = vec![0.0; markers.len()];
    let mut fits = Vec::new();
    estimator
        .fit_frames_with(
            reference,
            markers,
            FitExtras {
                weights,
                residuals: Some(&mut residuals),
            },
            |chunk| {
                assert_eq!(chunk.first, fits.len());
                assert!(!chunk.is_empty() && chunk.len() <= CHUNK);
                fits.extend((0..chunk.len()).map(|i| chunk.frame(i)));
            },
        )
        .unwrap();
    (fits, residuals)
}

/// Residuals of every frame equal `‖rᵢ − (R r0ᵢ + t)‖` of the returned motion (NaN for a
/// missing marker, every marker of a frame without a fit), across the closed form's chunks.
#[test]
fn residuals_are_the_distances_of_the_returned_motion() {
    let reference = reference();
    for (estimator, frames) in [(Estimator::default(), 600), ("paper".parse().unwrap(), 12)] {
        let markers = markers(&reference, frames);
        let (fits, residuals) = fit_with(&estimator, &reference, &markers, None);
        assert_eq!(fits.len(), frames);
        for (n, fit) in fits.iter().enumerate() {
            for (i, r0) in reference.iter().enumerate() {
                let (r, got) = (markers[4 * n + i], residuals[4 * n + i]);
                if !fit.status.has_fit() || r.x.is_nan() {
                    assert!(got.is_nan(), "{estimator} frame {n} marker {i}: {got}");
                    continue;
                }
                let expected = (r - (fit.rotation * r0 + fit.translation)).norm();
                assert!((got - expected).abs() < 1e-9, "{estimator} {n} {i}");
                assert!(got > 0.0, "noisy markers have non-zero residuals");
            }
        }
        assert!(!fits[3].status.has_fit() && fits[5].status.is_valid());
    }
}

/// Integer weights fit as the unweighted fit of each marker repeated weight times.
#[test]
fn weights_equal_duplicated_markers() {
    let reference = reference();
    let weights = [2.0, 1.0, 3.0, 1.0];
    let repeated: Vec<usize> = (0..4).flat_map(|i| vec![i; weights[i] as usize]).collect();
    let markers = markers(&reference, 300);
    let dup_reference: Vec<_> = repeated.iter().map(|&i| reference[i]).collect();
    let dup_markers: Vec<_> = markers
        .chunks_exact(4)
        .flat_map(|frame| repeated.iter().map(|&i| frame[i]))
        .collect();
    let (weighted, residuals) =
        fit_with(&Estimator::default(), &reference, &markers, Some(&weights));
    let (duplicated, dup_residuals) =
        fit_with(&Estimator::default(), &dup_reference, &dup_markers, None);
    let (unweighted, _) = fit_with(&Estimator::default(), &reference, &markers, None);
    for (n, (w, d)) in weighted.iter().zip(&duplicated).enumerate() {
        // a frame missing markers may fail differently (duplicates count as markers)
        assert_eq!(w.status.has_fit(), d.status.has_fit(), "frame {n}");
        if !w.status.has_fit() {
            continue;
        }
        assert!((w.rotation - d.rotation).abs().max() < 1e-9, "frame {n}");
        assert!((w.translation - d.translation).norm() < 1e-9, "frame {n}");
        assert!((w.rms - d.rms).abs() < 1e-9, "frame {n}");
        assert!(
            (w.rotation - unweighted[n].rotation).abs().max() > 1e-6,
            "weights matter"
        );
        for (k, &i) in repeated.iter().enumerate() {
            let (a, b) = (residuals[4 * n + i], dup_residuals[repeated.len() * n + k]);
            assert!(
                a.is_nan() && b.is_nan() || (a - b).abs() < 1e-9,
                "frame {n} marker {i}"
            );
        }
    }
}

#[test]
fn bad_extras_are_typed_errors() {
    let reference = reference();
    let markers = markers(&reference, 8);
    let paper: Estimator = "paper".parse().unwrap();
    let weights = [1.0; 4];
    let weighted = || FitExtras {
        weights: Some(&weights),
        residuals: None,
    };
    assert_eq!(
        paper.fit_frames_with(&reference, &markers, weighted(), |_| ()),
        Err(FramesError::WeightedPaper)
    );
    let options = ExtractOptions::default();
    let pipeline = |extras| {
        dual_euler_angles_with(
            &reference,
            &markers,
            Sequence::ZYX,
            &paper,
            &options,
            extras,
            |_, _| (),
        )
    };
    assert_eq!(pipeline(weighted()), Err(PipelineError::WeightedPaper));
    let mut short = vec![0.0; markers.len() - 1];
    let result = Estimator::default().fit_frames_with(
        &reference,
        &markers,
        FitExtras {
            weights: None,
            residuals: Some(&mut short),
        },
        |_| (),
    );
    assert_eq!(
        result,
        Err(FramesError::Fit(FitError::LengthMismatch {
            input: FitInput::Residuals,
            expected: markers.len(),
            got: markers.len() - 1,
        }))
    );
    assert!(matches!(
        Estimator::default().fit_frames_with(
            &reference,
            &markers,
            FitExtras {
                weights: Some(&[-1.0, 1.0, 1.0, 1.0]),
                residuals: None,
            },
            |_| ()
        ),
        Err(FramesError::Fit(FitError::NegativeWeight { index: 0 }))
    ));
}

/// An infinite coordinate's index counts from the first marker of the call, past the closed
/// form's first chunk and frame by frame for the paper's estimator.
#[test]
fn infinite_coordinate_index_is_global() {
    let reference = reference();
    for (estimator, frames, frame) in [
        (Estimator::default(), 600, 300),
        ("paper".parse().unwrap(), 8, 6),
    ] {
        let mut markers = markers(&reference, frames);
        markers[4 * frame + 1].y = f64::INFINITY;
        let result = estimator.fit_frames(&reference, &markers, |_, _| ());
        assert!(
            matches!(result, Err(FitError::NotFinite { index, .. }) if index == 4 * frame + 1),
            "{estimator}: {result:?}"
        );
    }
}

/// The pipeline fits with the weights and writes the residuals: its extractions are those of
/// the weighted fits.
#[test]
fn pipeline_passes_weights_and_residuals() {
    let reference = reference();
    let markers = markers(&reference, 40);
    let weights = [2.0, 1.0, 3.0, 1.0];
    let (fits, expected) = fit_with(&Estimator::default(), &reference, &markers, Some(&weights));
    let mut residuals = vec![0.0; markers.len()];
    let mut seen = 0;
    dual_euler_angles_with(
        &reference,
        &markers,
        Sequence::ZYX,
        &Estimator::default(),
        &ExtractOptions::default(),
        FitExtras {
            weights: Some(&weights),
            residuals: Some(&mut residuals),
        },
        |chunk, extractions| {
            assert_eq!((chunk.first, extractions.len()), (seen, chunk.len()));
            for (i, extraction) in extractions.iter().enumerate() {
                let (fit, n) = (chunk.frame(i), chunk.first + i);
                assert_eq!(fit.status, fits[n].status);
                if fit.status.has_fit() {
                    assert_eq!(fit, fits[n]);
                }
                assert_eq!(extraction.is_some(), fit.status.has_fit());
                seen += 1;
            }
        },
    )
    .unwrap();
    assert_eq!(seen, 40);
    for (a, b) in residuals.iter().zip(&expected) {
        assert!(a.is_nan() && b.is_nan() || a == b);
    }
}
