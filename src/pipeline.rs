//! Markers → dual Euler angles (conventions §5, §7): each frame fitted by the chosen
//! [`Estimator`], the frames with a fit extracted in the given sequence, the continuity option
//! carried across the whole series ([`Continuity`]). The one fit-then-extract path of the ankle
//! study, the marker trials, the command line and the Python binding.

use dualeuler_core::{
    BatchError, Continuity, DualEulerExtraction, ExtractOptions, FitError, Sequence,
    extract_each_continuing,
};
use nalgebra::Vector3;

use crate::estimator::{CHUNK, Estimator, FitChunk, FitExtras, FrameFit, FramesError};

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
    mut sink: impl FnMut(usize, &FrameFit, Option<&DualEulerExtraction<f64>>),
) -> Result<(), PipelineError> {
    dual_euler_angles_with(
        reference,
        markers,
        sequence,
        estimator,
        options,
        FitExtras::default(),
        |fits, extractions| {
            for (i, e) in extractions.iter().enumerate() {
                sink(fits.first + i, &fits.frame(i), e.as_ref());
            }
        },
    )
}

/// [`dual_euler_angles`] with the fit's weights and per-marker residuals
/// ([`Estimator::fit_frames_with`]), handing over a chunk of consecutive frames at a time, in
/// frame order: `sink(fits, extractions)`, `extractions[i]` the extraction of frame
/// `fits.first + i` (`None` where there is no fit), for callers that write whole chunks at
/// once.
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
    mut sink: impl FnMut(&FitChunk<'_>, &[Option<DualEulerExtraction<f64>>]),
) -> Result<(), PipelineError> {
    let mut series = Series {
        sequence,
        options: *options,
        continuity: Continuity::new(options.continuous),
        extractions: Vec::with_capacity(CHUNK),
    };
    let mut failed = None;
    estimator.fit_frames_with(reference, markers, extras, |chunk| {
        if failed.is_none() {
            match series.extract(chunk) {
                Ok(extractions) => sink(chunk, extractions),
                Err(error) => failed = Some(error),
            }
        }
    })?;
    failed.map_or(Ok(()), |error| Err(error.into()))
}

/// The extraction's state across the chunks of a call, and the buffer of one chunk's
/// extractions (reused from chunk to chunk).
struct Series {
    sequence: Sequence,
    /// The options of each chunk's extraction.
    options: ExtractOptions<f64>,
    continuity: Continuity<f64>,
    extractions: Vec<Option<DualEulerExtraction<f64>>>,
}

impl Series {
    /// The extractions of the chunk's frames (`None` without a fit): the core's
    /// `extract_each` over each run of frames with a fit, straight from the chunk's motions.
    fn extract(
        &mut self,
        chunk: &FitChunk<'_>,
    ) -> Result<&[Option<DualEulerExtraction<f64>>], BatchError> {
        let Self {
            sequence,
            options,
            continuity,
            extractions,
        } = self;
        extractions.clear();
        let k = chunk.len();
        let mut start = 0;
        while start < k {
            if !chunk.status[start].has_fit() {
                extractions.push(None);
                start += 1;
                continue;
            }
            let end = chunk.status[start..]
                .iter()
                .position(|s| !s.has_fit())
                .map_or(k, |p| start + p);
            let run = start..end;
            extract_each_continuing(
                *sequence,
                &chunk.rotations[run.clone()],
                &chunk.translations[run],
                options,
                continuity,
                |_, e| extractions.push(Some(e)),
            )
            .map_err(|error| match error {
                BatchError::Frame { index, error } => BatchError::Frame {
                    index: chunk.first + start + index,
                    error,
                },
                other @ BatchError::LengthMismatch { .. } => other,
            })?;
            start = end;
        }
        Ok(extractions)
    }
}
