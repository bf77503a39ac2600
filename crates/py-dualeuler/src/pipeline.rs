//! `dual_euler_angles`: the measurement chain marker fit → dual Euler angles in one pass.
//!
//! Each frame is fitted ([`Fitter::fit`]) and extracted ([`extract_frame`]) in turn, inside one
//! detached loop, and written straight into the numpy arrays of the `Extraction`: no
//! intermediate per-frame buffers.

use dualeuler_core::{BatchError, DEFAULT_COLLINEARITY_TOLERANCE, ORTHOGONALITY_TOLERANCE};
use nalgebra::Vector3;
use pyo3::prelude::*;

use crate::error::batch_error;
use crate::extraction::{
    Continuity, ExtractSettings, Extraction, ExtractionArrays, ExtractionOut,
    default_lock_threshold, extract_frame,
};
use crate::fit::{Failures, FitArgs, Fitter, FrameFailure, frame_fit_error};

/// Why the loop stopped.
#[derive(Clone, PartialEq, Debug)]
enum Stop {
    /// A marker error (an infinite coordinate) in frame `n`.
    Fit(usize, dualeuler_core::FitError),
    /// An extraction error (should not happen: fitted rotations are proper).
    Extract(BatchError),
}

/// Fits and extracts every frame of `markers` (`m` per frame) into `out`.
fn fit_and_extract(
    fitter: &Fitter<'_>,
    settings: &ExtractSettings,
    markers: &[Vector3<f64>],
    m: usize,
    out: &mut ExtractionOut<'_>,
) -> Result<Failures, Stop> {
    let mut continuity = Continuity::new(settings.continuous);
    let mut failures = Failures::default();
    for (n, frame) in markers.chunks_exact(m).enumerate() {
        match fitter.fit(frame, None) {
            Ok(fit) => extract_frame(
                settings,
                &mut continuity,
                n,
                &fit.rotation,
                &fit.translation,
                |e| out.put(n, e),
            )
            .map_err(Stop::Extract)?,
            Err(FrameFailure::Flagged(status, message)) => {
                out.put_invalid(n);
                failures.add(n, status, message);
            }
            Err(FrameFailure::Fatal(e)) => return Err(Stop::Fit(n, e)),
        }
    }
    Ok(failures)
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
    lock_threshold = default_lock_threshold()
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
) -> PyResult<Extraction> {
    let settings = ExtractSettings::new(
        seq,
        degrees,
        continuous,
        lock_threshold,
        ORTHOGONALITY_TOLERANCE,
    )?;
    let args = FitArgs::new(reference, markers, weights, collinearity_tolerance, method)?;
    let fitter = args.fitter()?;
    let (count, batched, m) = (args.markers.count, args.markers.batched, args.count);
    let markers = args.markers.vectors()?;
    let arrays = ExtractionArrays::new(py, count, batched);
    let (result, overflow) = arrays.fill(settings.unit, |out| {
        fit_and_extract(&fitter, &settings, markers, m, out)
    })?;
    let failures = result.map_err(|stop| match stop {
        Stop::Fit(n, e) => frame_fit_error(n, &e, batched),
        Stop::Extract(e) => batch_error(&e, "the fitted rotation", batched),
    })?;
    failures.report(py, count, batched)?;
    arrays.finish(&settings, overflow)
}
