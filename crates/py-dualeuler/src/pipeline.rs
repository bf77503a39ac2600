//! `dual_euler_angles`: the measurement chain marker fit → dual Euler angles in one pass.
//!
//! One detached loop fits and extracts the frames and writes the results straight into the
//! numpy arrays of the `Extraction`: for the closed form [`CHUNK`] frames at a time (the core's
//! `fit_batch` into stack buffers, then its `extract_each` over each run of valid frames), for
//! the paper's method frame by frame. No heap buffers beyond the outputs.

use std::slice;

use dualeuler::estimator::FitStatus;
use dualeuler_core::{
    BatchError, BatchOutput, DEFAULT_COLLINEARITY_TOLERANCE, FitError as CoreFitError,
    FitReference, FrameStatus, ORTHOGONALITY_TOLERANCE,
};
use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;

use crate::error::batch_error;
use crate::extraction::{
    CHUNK, ExtractSettings, Extraction, ExtractionArrays, ExtractionOut, default_lock_threshold,
};
use crate::fit::{
    Failures, FitArgs, FitJob, Fitter, FrameFailure, describe, fit_chunk, frame_fit_error,
};

/// Why the loop stopped.
#[derive(Clone, PartialEq, Debug)]
enum Stop {
    /// A marker error (an infinite coordinate) in frame `n`.
    Fit(usize, CoreFitError),
    /// An extraction error (should not happen: fitted rotations are proper).
    Extract(BatchError),
}

/// The extraction arrays with the frames that could not be fitted.
struct Results<'o, 'a> {
    out: &'o mut ExtractionOut<'a>,
    failures: Failures,
}

impl Results<'_, '_> {
    /// Frame `n` could not be fitted: NaN outputs, counted for the warning.
    fn failed(&mut self, n: usize, status: FitStatus, message: String) {
        self.out.put_invalid(n);
        self.failures.add(n, status, message);
    }
}

/// Fits and extracts every frame of `markers` (`m` per frame) into `out`: for the closed form
/// of a batch [`CHUNK`] frames at a time, otherwise frame by frame (the paper's method, and a
/// single frame, whose error message is the core's).
fn fit_and_extract(job: &mut FitJob<'_>, out: &mut ExtractionOut<'_>) -> Result<Failures, Stop> {
    let mut results = Results {
        out,
        failures: Failures::default(),
    };
    match &mut job.fitter {
        Fitter::ClosedForm(reference) if job.batched => {
            fit_and_extract_chunks(reference, job.markers, job.m, &mut results)?;
        }
        fitter => fit_and_extract_frames(fitter, job.markers, job.m, &mut results)?,
    }
    Ok(results.failures)
}

/// [`fit_and_extract`] frame by frame.
fn fit_and_extract_frames(
    fitter: &mut Fitter<'_>,
    markers: &[Vector3<f64>],
    m: usize,
    results: &mut Results<'_, '_>,
) -> Result<(), Stop> {
    for (n, frame) in markers.chunks_exact(m).enumerate() {
        match fitter.fit(frame, None) {
            Ok(fit) => results
                .out
                .extract(
                    n,
                    slice::from_ref(&fit.rotation),
                    slice::from_ref(&fit.translation),
                )
                .map_err(Stop::Extract)?,
            Err(FrameFailure::Flagged(status, message)) => results.failed(n, status, message),
            Err(FrameFailure::Fatal(e)) => return Err(Stop::Fit(n, e)),
        }
    }
    Ok(())
}

/// [`fit_and_extract`] for the closed form, [`CHUNK`] frames at a time: the core's
/// `fit_batch` into stack buffers, then `extract_each` over each run of valid frames.
fn fit_and_extract_chunks(
    reference: &FitReference<'_, f64>,
    markers: &[Vector3<f64>],
    m: usize,
    results: &mut Results<'_, '_>,
) -> Result<(), Stop> {
    let mut rotations = [Matrix3::zeros(); CHUNK];
    let mut translations = [Vector3::zeros(); CHUNK];
    let mut rms = [0.0; CHUNK];
    let mut status = [FrameStatus::Valid; CHUNK];
    for (c, block) in markers.chunks(CHUNK * m).enumerate() {
        let (first, k) = (c * CHUNK, block.len() / m);
        fit_chunk(
            reference,
            first,
            block,
            BatchOutput {
                rotations: &mut rotations[..k],
                translations: &mut translations[..k],
                rms: &mut rms[..k],
                status: &mut status[..k],
                residuals: None,
            },
        )
        .map_err(|(n, e)| Stop::Fit(n, e))?;
        let mut start = 0;
        while start < k {
            let end = status[start..k]
                .iter()
                .position(|s| !s.is_valid())
                .map_or(k, |p| start + p);
            results
                .out
                .extract(
                    first + start,
                    &rotations[start..end],
                    &translations[start..end],
                )
                .map_err(Stop::Extract)?;
            if end < k {
                let failed = FitStatus::from(status[end]);
                results.failed(first + end, failed, describe(failed).to_owned());
            }
            start = end + 1;
        }
    }
    Ok(())
}

/// Dual Euler angles straight from marker coordinates: ``fit`` then ``extract`` in one pass.
///
/// Equivalent to ``extract(seq, *fit(reference, markers, method=method), ...)`` with
/// ``continuous=True`` by default, but without intermediate arrays: each frame is fitted and
/// decomposed in turn and written into the result.
///
/// Parameters
/// ----------
/// reference : array_like, shape (M, 3)
///     Reference coordinates of the ``M`` markers (NaN: no reference for that marker).
/// markers : array_like, shape (N, M, 3) or (M, 3)
///     Current coordinates; NaN marks a missing marker. C-contiguous float64 input is read in
///     place, not copied.
/// seq : str, optional
///     The sequence, scipy style (default ``"ZYX"``, the paper's z, y', x'').
/// method : {"closed-form", "paper"}, optional
///     The marker fit (see ``fit``).
/// degrees : bool, optional
///     Return angles in degrees.
/// continuous : bool, optional
///     Default True: of the two equivalent solutions and their 2 pi shifts take the one
///     nearest the previous valid frame's.
/// weights : array_like, shape (M,), optional
///     Marker weights (closed form only).
/// collinearity_tolerance : float, optional
///     As for ``fit``.
/// global_search : bool, optional
///     As for ``fit`` (``method="paper"`` only).
/// lock_threshold : float, optional
///     As for ``extract``.
///
/// Returns
/// -------
/// Extraction
///     As from ``extract``; frames that could not be fitted have ``valid`` False and NaN
///     outputs.
///
/// Raises
/// ------
/// FitError
///     For a reference or weights that cannot be fitted, and for a single frame that cannot be.
/// ShapeError, NonFiniteError, SequenceError, TypeError, ValueError
///     As for ``fit`` and ``extract``.
///
/// Warns
/// -----
/// FitWarning
///     Once per call when frames of a batch could not be fitted.
/// GimbalLockWarning
///     Once per call when frames are locked.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30]])
/// >>> R, t = dualeuler.compose("ZYX", [[0.3, -0.2, 0.1]] * 5, [1.0, 2.0, 3.0])
/// >>> markers = reference @ R.transpose(0, 2, 1) + t[:, None, :]   # (5, 4, 3)
/// >>> result = dualeuler.dual_euler_angles(reference, markers, "ZYX")
/// >>> result.angles[0].round(12).tolist(), result.translations[0].round(9).tolist()
/// ([0.3, -0.2, 0.1], [1.0, 2.0, 3.0])
/// >>> result.valid.all()
/// np.True_
#[pyfunction(name = "dual_euler_angles")]
#[pyo3(signature = (
    reference, markers, seq = "ZYX", *, method = "closed-form", degrees = false,
    continuous = true, weights = None, collinearity_tolerance = DEFAULT_COLLINEARITY_TOLERANCE,
    lock_threshold = default_lock_threshold(), global_search = None
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dual_euler_angles_py<'py>(
    py: Python<'py>,
    reference: &Bound<'py, PyAny>,
    markers: &Bound<'py, PyAny>,
    seq: &str,
    method: &str,
    degrees: bool,
    continuous: bool,
    weights: Option<&Bound<'py, PyAny>>,
    collinearity_tolerance: f64,
    lock_threshold: f64,
    global_search: Option<bool>,
) -> PyResult<Extraction> {
    let settings = ExtractSettings::new(
        seq,
        degrees,
        continuous,
        lock_threshold,
        ORTHOGONALITY_TOLERANCE,
    )?;
    let args = FitArgs::new(
        reference,
        markers,
        weights,
        collinearity_tolerance,
        method,
        global_search,
    )?;
    let mut job = args.job()?;
    let (count, batched) = (job.count, job.batched);
    let arrays = ExtractionArrays::new(py, count, batched)?;
    let (result, written) = arrays.fill(&settings, |out| fit_and_extract(&mut job, out))?;
    let failures = result.map_err(|stop| match stop {
        Stop::Fit(n, e) => frame_fit_error(n, &e, batched),
        Stop::Extract(e) => batch_error(&e, "the fitted rotation", batched),
    })?;
    failures.report(py, count, batched)?;
    arrays.finish(&settings, written)
}
