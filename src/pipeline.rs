//! Markers → dual Euler angles (conventions §5, §7): each frame fitted by the chosen
//! [`Estimator`], the frames with a fit extracted in the given sequence, the continuity option
//! carried across the whole series ([`Continuity`]). The one fit-then-extract path of the ankle
//! study, the marker trials, the command line and the Python binding.

use dualeuler_core::{
    BatchError, Continuity, DualEulerExtraction, ExtractOptions, FitError, Sequence, extract_each,
};
use nalgebra::{Matrix3, Vector3};

use crate::estimator::{Estimator, FitExtras, FrameFit, FramesError};

/// Frames extracted at a time (the core's batch extraction runs over them).
const CHUNK: usize = 256;

/// Why [`dual_euler_angles`] stopped.
#[derive(Clone, Copy, PartialEq, Debug, thiserror::Error)]
pub enum PipelineError {
    /// The fit's errors of the whole call (the reference, lengths, an infinite coordinate).
    #[error("marker fit: {0}")]
    Fit(#[from] FitError),
    /// A fitted motion was rejected by the extraction (not a rigid motion: a non-finite
    /// translation).
    #[error("dual Euler extraction: {0}")]
    Extract(#[from] BatchError),
    /// Weights were given to the paper's estimator ([`FramesError::WeightedPaper`]).
    #[error("marker fit: {}", FramesError::WeightedPaper)]
    WeightedPaper,
}

impl From<FramesError> for PipelineError {
    fn from(error: FramesError) -> Self {
        match error {
            FramesError::Fit(e) => Self::Fit(e),
            FramesError::WeightedPaper => Self::WeightedPaper,
        }
    }
}

/// The dual Euler angles of every frame of `markers` (frame-major, `reference.len()` markers a
/// frame, NaN for missing ones) relative to `reference`: each frame is fitted by `estimator`;
/// the frames with a fit ([`FitStatus::has_fit`](crate::estimator::FitStatus::has_fit)) are
/// extracted in `sequence` with `options` (continuity across the frames with a fit). Each frame
/// goes to `sink(frame, fit, extraction)` in frame order, `extraction` `None` where there is no
/// fit.
///
/// # Errors
/// [`PipelineError::Fit`] for the fit's errors of the whole call, [`PipelineError::Extract`]
/// (with the frame's index) when a fitted motion is not a rigid motion; `sink` has then seen
/// the frames before.
///
/// # Examples
/// ```
/// use dualeuler::estimator::Estimator;
/// use dualeuler::pipeline::dual_euler_angles;
/// use dualeuler_core::{ExtractOptions, Sequence};
/// use nalgebra::{Rotation3, Vector3};
/// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
///                  Vector3::new(0.0, 30.0, 0.0), Vector3::new(10.0, 10.0, 25.0)];
/// let r = Rotation3::from_euler_angles(0.1, -0.2, 0.3); // about x, y, z: ZYX angles (0.3, −0.2, 0.1)
/// let markers: Vec<_> = reference.iter().map(|p| r * p + Vector3::new(5.0, 0.0, 0.0)).collect();
/// let mut angles = Vec::new();
/// dual_euler_angles(&reference, &markers, Sequence::ZYX, &"paper".parse().unwrap(),
///                   &ExtractOptions::default(), |_, fit, e| {
///     assert!(fit.status.is_valid());
///     angles.push(e.unwrap().angles.angles());
/// }).unwrap();
/// assert!((angles[0][0] - 0.3).abs() < 1e-9 && (angles[0][2] - 0.1).abs() < 1e-9);
/// ```
pub fn dual_euler_angles(
    reference: &[Vector3<f64>],
    markers: &[Vector3<f64>],
    sequence: Sequence,
    estimator: &Estimator,
    options: &ExtractOptions<f64>,
    sink: impl FnMut(usize, &FrameFit, Option<&DualEulerExtraction<f64>>),
) -> Result<(), PipelineError> {
    dual_euler_angles_with(
        reference,
        markers,
        sequence,
        estimator,
        options,
        FitExtras::default(),
        sink,
    )
}

/// [`dual_euler_angles`] with the fit's weights and per-marker residuals
/// ([`Estimator::fit_frames_with`]).
///
/// # Errors
/// As [`dual_euler_angles`], and [`PipelineError::WeightedPaper`] for weights with the paper's
/// estimator.
pub fn dual_euler_angles_with(
    reference: &[Vector3<f64>],
    markers: &[Vector3<f64>],
    sequence: Sequence,
    estimator: &Estimator,
    options: &ExtractOptions<f64>,
    extras: FitExtras<'_>,
    mut sink: impl FnMut(usize, &FrameFit, Option<&DualEulerExtraction<f64>>),
) -> Result<(), PipelineError> {
    let mut series = Series {
        sequence,
        options: ExtractOptions {
            continuous: false,
            ..*options
        },
        continuity: Continuity::new(options.continuous),
        pending: Vec::with_capacity(CHUNK),
        fitted: Vec::with_capacity(CHUNK),
        rotations: Vec::with_capacity(CHUNK),
        translations: Vec::with_capacity(CHUNK),
        extractions: Vec::with_capacity(CHUNK),
    };
    let mut failed = None;
    estimator.fit_frames_with(reference, markers, extras, |n, fit| {
        if failed.is_none() {
            series.pending.push((n, fit));
            if series.pending.len() == CHUNK {
                failed = series.flush(&mut sink).err();
            }
        }
    })?;
    if let Some(error) = failed {
        return Err(error.into());
    }
    Ok(series.flush(&mut sink)?)
}

/// The frames fitted but not yet extracted, the extraction's state across them, and the
/// buffers of one chunk's extraction (reused from chunk to chunk).
struct Series {
    sequence: Sequence,
    /// The options of each chunk's extraction (continuity is [`Self::continuity`]'s).
    options: ExtractOptions<f64>,
    continuity: Continuity<f64>,
    pending: Vec<(usize, FrameFit)>,
    /// The indices into `pending` of the frames with a fit, and their motions and extractions.
    fitted: Vec<usize>,
    rotations: Vec<Matrix3<f64>>,
    translations: Vec<Vector3<f64>>,
    extractions: Vec<DualEulerExtraction<f64>>,
}

impl Series {
    /// Extracts the pending frames with a fit and hands every pending frame to `sink`.
    fn flush(
        &mut self,
        sink: &mut impl FnMut(usize, &FrameFit, Option<&DualEulerExtraction<f64>>),
    ) -> Result<(), BatchError> {
        let Self {
            sequence,
            options,
            continuity,
            pending,
            fitted,
            rotations,
            translations,
            extractions,
        } = self;
        fitted.clear();
        rotations.clear();
        translations.clear();
        extractions.clear();
        for (i, (_, fit)) in pending.iter().enumerate() {
            if fit.status.has_fit() {
                fitted.push(i);
                rotations.push(fit.rotation);
                translations.push(fit.translation);
            }
        }
        extract_each(*sequence, rotations, translations, options, |_, e| {
            extractions.push(continuity.next(e));
        })
        .map_err(|error| match error {
            BatchError::Frame { index, error } => BatchError::Frame {
                index: pending[fitted[index]].0,
                error,
            },
            other @ BatchError::LengthMismatch { .. } => other,
        })?;
        let mut extracted = fitted.iter().zip(extractions.iter()).peekable();
        for (i, (n, fit)) in pending.iter().enumerate() {
            let e = extracted.next_if(|(j, _)| **j == i).map(|(_, e)| e);
            sink(*n, fit, e);
        }
        pending.clear();
        Ok(())
    }
}
