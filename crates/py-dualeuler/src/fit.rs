//! `fit`: the closed-form marker fit (conventions §7 `closed-form`) and its result class
//! `FitReport`.
//!
//! As in [`crate::kinematics`], `fit_py` converts, releases the interpreter and calls the pure
//! functions [`fit_single`] / [`fit_frames`] beside it, which call `dualeuler-core`'s
//! `FitReference`.

use std::ffi::CString;

use dualeuler_core::{
    BatchOutput, DEFAULT_COLLINEARITY_TOLERANCE, DualMatrix3, FitError as CoreFitError, FitOptions,
    FitReference, FrameStatus,
};
use nalgebra::{Matrix3, Vector3};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyIterator, PyList, PyTuple};

use crate::convert::{
    FrameShape, Frames, Layout, Nan, frames_with, non_negative, real_array, to_array, write_rows,
};
use crate::error::{FitError, FitWarning, NonFiniteError, ShapeError, guarded};

/// A float64 numpy array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The fit of `count` frames of `markers` markers as flat arrays; NaN outputs for frames that
/// are not valid.
#[derive(Clone, PartialEq, Debug)]
pub(crate) struct Fitted {
    /// `count × 9` rotation entries, C order.
    pub rotations: Vec<f64>,
    /// `count × 3` translations.
    pub translations: Vec<f64>,
    /// `count × 9` dual parts `[t]× R`, C order.
    pub dual: Vec<f64>,
    /// `count` weighted RMS residuals.
    pub rms: Vec<f64>,
    /// `count × markers` distances `‖rᵢ − (R r0ᵢ + t)‖` (NaN for missing markers).
    pub residuals: Vec<f64>,
    /// `count` frame outcomes.
    pub status: Vec<FrameStatus>,
}

impl Fitted {
    fn new(count: usize, markers: usize) -> Self {
        Self {
            rotations: Vec::with_capacity(9 * count),
            translations: Vec::with_capacity(3 * count),
            dual: Vec::with_capacity(9 * count),
            rms: Vec::with_capacity(count),
            residuals: Vec::with_capacity(markers * count),
            status: Vec::with_capacity(count),
        }
    }

    fn push(&mut self, rotation: &Matrix3<f64>, translation: &Vector3<f64>, rms: f64) {
        let m = DualMatrix3::from_rotation_translation(rotation, translation);
        write_rows(rotation, &mut self.rotations);
        self.translations.extend(translation.iter());
        write_rows(&m.dual, &mut self.dual);
        self.rms.push(rms);
    }
}

/// Marker coordinates as vectors.
fn vectors(frames: &Frames) -> Vec<Vector3<f64>> {
    frames
        .data
        .chunks_exact(3)
        .map(Vector3::from_column_slice)
        .collect()
}

/// The fit of one frame.
///
/// # Errors
/// The core's [`CoreFitError`] for a reference or a frame that cannot be fitted.
pub(crate) fn fit_single(
    reference: &Frames,
    current: &Frames,
    weights: Option<&Frames>,
    options: &FitOptions,
) -> Result<Fitted, CoreFitError> {
    let r0 = vectors(reference);
    let r = vectors(current);
    let fitter = FitReference::new(&r0, weights.map(|w| w.data.as_slice()), options)?;
    let mut out = Fitted::new(1, r0.len());
    out.residuals.resize(r0.len(), 0.0);
    let report = fitter.fit(&r, Some(&mut out.residuals))?;
    out.push(report.rotation.matrix(), &report.translation, report.rms);
    out.status.push(FrameStatus::Valid);
    Ok(out)
}

/// The fit of every frame of `current` against `reference`; frames that cannot be fitted are
/// flagged in [`Fitted::status`].
///
/// # Errors
/// The core's [`CoreFitError`] for a reference that cannot be fitted.
pub(crate) fn fit_frames(
    reference: &Frames,
    current: &Frames,
    weights: Option<&Frames>,
    options: &FitOptions,
) -> Result<Fitted, CoreFitError> {
    let r0 = vectors(reference);
    let r = vectors(current);
    let fitter = FitReference::new(&r0, weights.map(|w| w.data.as_slice()), options)?;
    let n = current.count;
    let mut rotations = vec![Matrix3::zeros(); n];
    let mut translations = vec![Vector3::zeros(); n];
    let mut rms = vec![0.0; n];
    let mut status = vec![FrameStatus::Valid; n];
    let mut out = Fitted::new(n, r0.len());
    out.residuals.resize(n * r0.len(), 0.0);
    fitter.fit_batch(
        &r,
        BatchOutput {
            rotations: &mut rotations,
            translations: &mut translations,
            rms: &mut rms,
            status: &mut status,
            residuals: Some(&mut out.residuals),
        },
    )?;
    for k in 0..n {
        out.push(&rotations[k], &translations[k], rms[k]);
    }
    out.status = status;
    Ok(out)
}

/// The Python name of a frame outcome.
const fn status_name(status: FrameStatus) -> &'static str {
    match status {
        FrameStatus::Valid => "valid",
        FrameStatus::TooFewMarkers => "too_few_markers",
        FrameStatus::Collinear => "collinear",
        FrameStatus::Degenerate => "degenerate",
    }
}

/// The Python exception of a core fit error.
fn fit_error(error: &CoreFitError) -> PyErr {
    match error {
        CoreFitError::NotFinite { .. } => NonFiniteError::new_err(error.to_string()),
        CoreFitError::LengthMismatch { .. } => ShapeError::new_err(error.to_string()),
        _ => FitError::new_err(error.to_string()),
    }
}

/// The closed-form fit of rigid motions to marker coordinates.
///
/// Unpacks as ``R, t = fit(...)``. Pickles. Frames that could not be fitted (batch form only)
/// have ``valid`` False, their reason in ``status`` and NaN in every other output.
///
/// Attributes
/// ----------
/// rotations : ndarray, shape (N, 3, 3) or (3, 3)
///     Fitted rotations ``R``.
/// translations : ndarray, shape (N, 3) or (3,)
///     Fitted translations ``t``: ``current ~ R reference + t``.
/// dual : ndarray, shape (N, 3, 3) or (3, 3)
///     Dual parts ``S = [t]x R`` of the dual transformation matrices ``R + eps S``.
/// rms : ndarray, shape (N,) or ()
///     Weighted RMS residual over the markers used.
/// residuals : ndarray, shape (N, M) or (M,)
///     Per-marker distances ``||r_i - (R r0_i + t)||``; NaN for missing markers.
/// valid : ndarray of bool, shape (N,) or ()
///     Whether the frame was fitted.
/// status : ndarray of str, shape (N,) or ()
///     ``"valid"``, ``"too_few_markers"``, ``"collinear"`` or ``"degenerate"``.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30]])
/// >>> current = np.stack([reference + [5.0, 0, 0], reference])
/// >>> current[1, :2] = np.nan  # frame 1 misses two markers
/// >>> import warnings
/// >>> with warnings.catch_warnings():
/// ...     warnings.simplefilter("ignore", dualeuler.FitWarning)
/// ...     report = dualeuler.fit(reference, current)
/// >>> report.status.tolist(), report.valid.tolist()
/// (['valid', 'too_few_markers'], [True, False])
/// >>> report.translations[0].round(12).tolist()
/// [5.0, 0.0, 0.0]
#[pyclass(frozen, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct FitReport {
    rotations: Py<PyArrayDyn<f64>>,
    translations: Py<PyArrayDyn<f64>>,
    dual: Py<PyArrayDyn<f64>>,
    rms: Py<PyArrayDyn<f64>>,
    residuals: Py<PyArrayDyn<f64>>,
    valid: Py<PyArrayDyn<bool>>,
    status: Py<PyUntypedArray>,
}

#[pymethods]
impl FitReport {
    /// Builds a report from its arrays (used by pickle); the shapes must agree.
    #[new]
    #[pyo3(signature = (rotations, translations, dual, rms, residuals, valid, status))]
    fn new(
        rotations: Bound<'_, PyArrayDyn<f64>>,
        translations: Bound<'_, PyArrayDyn<f64>>,
        dual: Bound<'_, PyArrayDyn<f64>>,
        rms: Bound<'_, PyArrayDyn<f64>>,
        residuals: Bound<'_, PyArrayDyn<f64>>,
        valid: Bound<'_, PyArrayDyn<bool>>,
        status: Bound<'_, PyUntypedArray>,
    ) -> PyResult<Self> {
        let lead = rms.shape().to_vec();
        let with = |tail: &[usize]| [lead.as_slice(), tail].concat();
        let consistent = lead.len() <= 1
            && rotations.shape() == with(&[3, 3])
            && dual.shape() == with(&[3, 3])
            && translations.shape() == with(&[3])
            && residuals.ndim() == lead.len() + 1
            && residuals.shape()[..lead.len()] == *lead
            && valid.shape() == lead.as_slice()
            && status.shape() == lead.as_slice()
            && status.dtype().kind() == b'U';
        if !consistent {
            return Err(ShapeError::new_err(
                "FitReport arrays must have shapes (N, 3, 3), (N, 3), (N, 3, 3), (N,), (N, M), \
                 (N,), (N,) (str) or the same without the frame axis",
            ));
        }
        Ok(Self {
            rotations: rotations.unbind(),
            translations: translations.unbind(),
            dual: dual.unbind(),
            rms: rms.unbind(),
            residuals: residuals.unbind(),
            valid: valid.unbind(),
            status: status.unbind(),
        })
    }

    /// Fitted rotations, shape (N, 3, 3) or (3, 3).
    #[getter]
    fn rotations<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.rotations.bind(py).clone()
    }

    /// Fitted translations, shape (N, 3) or (3,).
    #[getter]
    fn translations<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.translations.bind(py).clone()
    }

    /// Dual parts ``[t]x R``, shape (N, 3, 3) or (3, 3).
    #[getter]
    fn dual<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.dual.bind(py).clone()
    }

    /// Weighted RMS residuals, shape (N,) or ().
    #[getter]
    fn rms<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.rms.bind(py).clone()
    }

    /// Per-marker residual distances, shape (N, M) or (M,).
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.residuals.bind(py).clone()
    }

    /// Whether each frame was fitted, shape (N,) or ().
    #[getter]
    fn valid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        self.valid.bind(py).clone()
    }

    /// Frame outcomes, shape (N,) or ().
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> Bound<'py, PyUntypedArray> {
        self.status.bind(py).clone()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyTuple::new(py, [self.rotations(py), self.translations(py)])?.try_iter()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let args = (
            this.rotations(py),
            this.translations(py),
            this.dual(py),
            this.rms(py),
            this.residuals(py),
            this.valid(py),
            this.status(py),
        );
        (slf.get_type(), args).into_pyobject(py)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let valid = self.valid.bind(py);
        let count = valid.readonly().as_array().iter().filter(|&&v| v).count();
        if valid.ndim() == 0 {
            "FitReport(single frame)".to_owned()
        } else {
            format!("FitReport(frames={}, valid={count})", valid.len())
        }
    }
}

/// Fits rigid motions ``current ~ R reference + t`` to marker coordinates (closed form).
///
/// Minimises ``sum_i w_i ||r_i - (R r0_i + t)||^2`` over proper rotations ``R`` and
/// translations ``t`` (Horn's quaternion method with an SVD fallback and a reflection guard;
/// conventions §7 ``closed-form``).
///
/// Parameters
/// ----------
/// reference : array_like, shape (M, 3)
///     Reference coordinates ``r0_i`` of the ``M`` markers. NaN marks a marker without a
///     reference; it is left out of every frame.
/// current : array_like, shape (N, M, 3) or (M, 3)
///     Current coordinates ``r_i``, frame after frame. NaN marks a missing marker; the frame is
///     fitted from the others.
/// weights : array_like, shape (M,), optional
///     Non-negative marker weights, not all zero (default all 1).
/// collinearity_tolerance : float, optional
///     Markers count as (nearly) collinear when ``sigma2 / sigma1`` of the centred weighted
///     reference cloud is below this (default ``DEFAULT_COLLINEARITY_TOLERANCE = 0.01``).
///
/// Returns
/// -------
/// FitReport
///     ``.rotations``, ``.translations``, ``.dual``, ``.rms``, ``.residuals``, ``.valid``,
///     ``.status``; unpacks as ``R, t``.
///
/// Raises
/// ------
/// FitError
///     If the reference has fewer than 3 usable markers or they are collinear, for negative or
///     all-zero weights, and for a single frame (``current`` of shape (M, 3)) that cannot be
///     fitted (too few markers present, collinear, or degenerate).
/// ShapeError, NonFiniteError, TypeError
///     For wrong shapes, infinities (or NaN weights), or a dtype that is not real.
///
/// Warns
/// -----
/// FitWarning
///     Once per call when frames of a batch could not be fitted; they are flagged, not raised.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30]])
/// >>> R, t = dualeuler.compose("ZYX", [0.3, -0.2, 0.1], [1.0, 2.0, 3.0])
/// >>> current = reference @ R.T + t
/// >>> report = dualeuler.fit(reference, current)
/// >>> np.allclose(report.rotations, R), np.allclose(report.translations, t)
/// (True, True)
/// >>> bool(report.rms < 1e-12)
/// True
#[pyfunction(name = "fit")]
#[pyo3(signature = (
    reference, current, *, weights = None,
    collinearity_tolerance = DEFAULT_COLLINEARITY_TOLERANCE
))]
pub(crate) fn fit_py<'py>(
    py: Python<'py>,
    reference: &Bound<'py, PyAny>,
    current: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    collinearity_tolerance: f64,
) -> PyResult<FitReport> {
    let reference_array = real_array(reference, "reference")?;
    let markers = match reference_array.shape() {
        [m, 3] => *m,
        dims => {
            return Err(ShapeError::new_err(format!(
                "reference must have shape (M, 3), got {}",
                crate::convert::shape_text(dims)
            )));
        }
    };
    let shape = FrameShape::Markers(markers);
    let reference = frames_with(
        &reference_array,
        "reference",
        shape,
        Layout::Single,
        Nan::Missing,
    )?;
    let current = frames_with(
        &real_array(current, "current")?,
        "current",
        shape,
        Layout::Frames,
        Nan::Missing,
    )?;
    let weights = weights
        .map(|w| {
            frames_with(
                &real_array(w, "weights")?,
                "weights",
                FrameShape::PerMarker(markers),
                Layout::Single,
                Nan::Rejected,
            )
        })
        .transpose()?;
    let options = FitOptions {
        collinearity_tolerance: non_negative(collinearity_tolerance, "collinearity_tolerance")?,
    };
    let (count, batched) = (current.count, current.batched);
    let fitted = py
        .detach(|| {
            guarded(|| {
                if batched {
                    fit_frames(&reference, &current, weights.as_ref(), &options)
                } else {
                    fit_single(&reference, &current, weights.as_ref(), &options)
                }
            })
        })?
        .map_err(|e| fit_error(&e))?;
    ensure_valid_frames_finite(&fitted)?;
    let invalid = fitted.status.iter().filter(|s| !s.is_valid()).count();
    if invalid > 0 {
        warn_invalid(py, &fitted.status, invalid)?;
    }
    let valid: Vec<bool> = fitted.status.iter().map(|s| s.is_valid()).collect();
    let names: Vec<&str> = fitted.status.iter().map(|&s| status_name(s)).collect();
    let numpy = py.import("numpy")?;
    let mut status = numpy
        .getattr("asarray")?
        .call1((PyList::new(py, names)?,))?;
    if !batched {
        status = status.call_method1("reshape", (PyTuple::empty(py),))?;
    }
    let matrix = [3, 3];
    FitReport::new(
        to_array(py, fitted.rotations, count, batched, &matrix)?,
        to_array(py, fitted.translations, count, batched, &[3])?,
        to_array(py, fitted.dual, count, batched, &matrix)?,
        to_array(py, fitted.rms, count, batched, &[])?,
        to_array(py, fitted.residuals, count, batched, &[markers])?,
        to_array(py, valid, count, batched, &[])?,
        status.cast_into::<PyUntypedArray>()?,
    )
}

/// Valid frames must have finite outputs: an overflow (coordinates near `f64::MAX`) is an
/// error, not a silent infinity. Invalid frames are NaN by design.
fn ensure_valid_frames_finite(f: &Fitted) -> PyResult<()> {
    let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
    for (k, status) in f.status.iter().enumerate() {
        if status.is_valid()
            && !(finite(&f.rotations[9 * k..9 * k + 9])
                && finite(&f.translations[3 * k..3 * k + 3])
                && finite(&f.dual[9 * k..9 * k + 9])
                && f.rms[k].is_finite())
        {
            return Err(NonFiniteError::new_err(format!(
                "the fit of frame {k} is not finite: the coordinates are too large (overflow)"
            )));
        }
    }
    Ok(())
}

/// Issues the one `FitWarning` of a `fit` call.
fn warn_invalid(py: Python<'_>, status: &[FrameStatus], invalid: usize) -> PyResult<()> {
    let count = |which: FrameStatus| status.iter().filter(|&&s| s == which).count();
    let first = status.iter().position(|s| !s.is_valid()).unwrap_or(0);
    let message = format!(
        "{invalid} of {} frames could not be fitted (too few markers: {}, collinear: {}, \
         degenerate: {}; first at frame {first}): their outputs are NaN; see .valid and .status",
        status.len(),
        count(FrameStatus::TooFewMarkers),
        count(FrameStatus::Collinear),
        count(FrameStatus::Degenerate),
    );
    let message = CString::new(message).map_err(|err| PyValueError::new_err(err.to_string()))?;
    PyErr::warn(py, &py.get_type::<FitWarning>(), &message, 1)
}
