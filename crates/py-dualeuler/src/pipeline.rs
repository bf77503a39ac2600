//! `dual_euler_angles`: the measurement chain marker fit → dual Euler angles in one pass.
//!
//! The root package's `pipeline::dual_euler_angles_with` fits and extracts the frames,
//! detached; each chunk of its results is written straight into the numpy arrays of the
//! `Extraction`. No heap buffers beyond the outputs and one chunk of extractions.

use dualeuler::pipeline::{PipelineError, dual_euler_angles_with};
use dualeuler_core::{DEFAULT_COLLINEARITY_TOLERANCE, ORTHOGONALITY_TOLERANCE};
use pyo3::prelude::*;

use crate::error::batch_error;
use crate::extraction::{ExtractSettings, Extraction, ExtractionArrays, default_lock_threshold};
use crate::fit::{Failures, FitArgs, estimator};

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
    let estimator = estimator(method, global_search, collinearity_tolerance)?;
    let args = FitArgs::new(reference, markers, weights, estimator)?;
    let job = args.job()?;
    let arrays = ExtractionArrays::new(py, job.count, job.batched)?;
    let (result, written) = arrays.fill(&settings, |out| {
        let mut failures = Failures::default();
        dual_euler_angles_with(
            job.reference,
            job.markers,
            settings.seq,
            &job.estimator,
            &settings.options,
            job.extras(None),
            |fits, extractions| {
                for (i, e) in extractions.iter().enumerate() {
                    let n = fits.first + i;
                    match e {
                        Some(e) => out.put(n, e),
                        None => {
                            out.put_invalid(n);
                            failures.add(n, fits.status[i]);
                        }
                    }
                }
            },
        )
        .map(|()| failures)
    })?;
    let failures = result.map_err(|error| match error {
        PipelineError::Fit(e) => job.fit_error(&e),
        PipelineError::Extract(e) => batch_error(&e, "the fitted rotation", job.batched),
        PipelineError::WeightedPaper => job.weighted_paper(),
    })?;
    failures.report(py, &job)?;
    arrays.finish(&settings, written)
}
