//! `fit` (the closed-form marker fit, conventions §7 `closed-form`, and the paper's SQP
//! estimator, `method="paper"`) and its result class `FitReport`.
//!
//! `method=` names the root package's `Estimator` (its name table), and the per-frame
//! statuses are its `FitStatus`. `fit_py` and `dual_euler_angles` ([`crate::pipeline`]) hand
//! the caller's marker array (borrowed, not copied) to the root package's batch fit
//! (`Estimator::fit_frames_with`, and the pipeline over it) and write each chunk of its results
//! straight into numpy arrays.

use std::ffi::CString;

use dualeuler::estimator::{
    ESTIMATOR_NAMES, Estimator, FitChunk, FitExtras, FitStatus, FramesError,
};
use dualeuler::sqp::{Escape, SqpOptions};
use dualeuler_core::{
    DEFAULT_COLLINEARITY_TOLERANCE, DualMatrix3, FitError as CoreFitError, FitInput, FitOptions,
    FitReference,
};
use nalgebra::Vector3;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{
    Borrowed, FrameShape, Frames, Layout, Nan, borrow_with, field_array, flag_field, frames_with,
    internal, lead_field, non_negative, not_contiguous, output, put_rows, real_array, real_field,
    shape_text, typed_array,
};
use crate::error::{FitError, FitWarning, NonFiniteError, ShapeError, guarded};
use crate::protocols::{pickles_as, unpacks_as};

/// A float64 numpy array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The `status` strings, indexed by [`status_index`].
const STATUS_NAMES: [&str; 7] = [
    "valid",
    "too_few_markers",
    "collinear",
    "degenerate",
    "iteration_limit",
    "stalled",
    "qp_failed",
];

/// The characters of a `status` string: numpy's `U15` (the longest name) holds 15 UCS-4 code
/// points per element, zero-padded.
const STATUS_WIDTH: usize = 15;

/// [`STATUS_NAMES`] as numpy stores them in a `U15` array (the names are ASCII).
const STATUS_TEXT: [[u32; STATUS_WIDTH]; 7] = {
    let mut text = [[0; STATUS_WIDTH]; 7];
    let mut k = 0;
    while k < STATUS_NAMES.len() {
        let name = STATUS_NAMES[k].as_bytes();
        assert!(name.len() <= STATUS_WIDTH);
        let mut i = 0;
        while i < name.len() {
            assert!(name[i].is_ascii());
            text[k][i] = name[i] as u32;
            i += 1;
        }
        k += 1;
    }
    text
};

/// The index of `status` in [`STATUS_NAMES`] (and the failure counts).
pub(crate) const fn status_index(status: FitStatus) -> usize {
    match status {
        FitStatus::Valid => 0,
        FitStatus::TooFewMarkers => 1,
        FitStatus::Collinear => 2,
        FitStatus::Degenerate => 3,
        FitStatus::IterationLimit => 4,
        FitStatus::Stalled => 5,
        FitStatus::SubproblemFailed => 6,
    }
}

/// A short reason for a frame's status, for messages.
pub(crate) const fn describe(status: FitStatus) -> &'static str {
    match status {
        FitStatus::Valid => "fitted",
        FitStatus::TooFewMarkers => "too few markers (fewer than 3 usable)",
        FitStatus::Collinear => "the usable reference markers are (nearly) collinear",
        FitStatus::Degenerate => "the markers do not determine a unique rotation",
        FitStatus::IterationLimit => "the SQP reached its iteration limit",
        FitStatus::Stalled => "the SQP stalled",
        FitStatus::SubproblemFailed => "a QP subproblem failed",
    }
}

/// The estimator named by `method=` (the root package's names) with default settings but the
/// collinearity tolerance, the paper's with its global-minimum search as `global_search=` says.
///
/// # Errors
/// `ValueError` naming the accepted methods, for `global_search` with the closed form, or for
/// the tolerance.
pub(crate) fn estimator(
    method: &str,
    global_search: Option<bool>,
    collinearity_tolerance: f64,
) -> PyResult<Estimator> {
    let mut estimator = match (method.parse(), global_search) {
        (Ok(Estimator::ClosedForm(_)), Some(_)) => Err(PyValueError::new_err(
            "global_search applies to method=\"paper\" only",
        )),
        (Ok(Estimator::Paper(sqp)), Some(false)) => Ok(Estimator::Paper(SqpOptions {
            escape: Escape::Never,
            ..sqp
        })),
        (Ok(estimator), _) => Ok(estimator),
        (Err(_), _) => Err(PyValueError::new_err(format!(
            "method must be {}, got {method:?}",
            ESTIMATOR_NAMES.map(|name| format!("{name:?}")).join(" or ")
        ))),
    }?;
    let fit = FitOptions {
        collinearity_tolerance: non_negative(collinearity_tolerance, "collinearity_tolerance")?,
    };
    match &mut estimator {
        Estimator::ClosedForm(options) => *options = fit,
        Estimator::Paper(options) => options.fit = fit,
    }
    Ok(estimator)
}

/// The Python exception of a core fit error.
pub(crate) fn fit_error(error: &CoreFitError) -> PyErr {
    match error {
        CoreFitError::NotFinite { .. } => NonFiniteError::new_err(error.to_string()),
        CoreFitError::LengthMismatch { .. } => ShapeError::new_err(error.to_string()),
        _ => FitError::new_err(error.to_string()),
    }
}

/// The checked arguments of `fit` and `dual_euler_angles`: the reference (small, copied and
/// checked), the markers (borrowed), the weights.
#[derive(Debug)]
pub(crate) struct FitArgs<'py> {
    /// `(M, 3)` reference coordinates.
    pub reference: Vec<Vector3<f64>>,
    /// `(N, M, 3)` or `(M, 3)` current coordinates; NaN marks a missing marker (infinities
    /// are reported by the core per frame).
    pub markers: Borrowed<'py>,
    /// `(M,)` weights.
    pub weights: Option<Frames>,
    /// `M`.
    pub count: usize,
    /// The estimator with its settings (`method=`, `collinearity_tolerance=`,
    /// `global_search=`).
    pub estimator: Estimator,
}

impl<'py> FitArgs<'py> {
    /// Converts and checks the arguments, for `estimator` (from [`estimator`]).
    ///
    /// # Errors
    /// `ShapeError` (naming both shapes when the marker count disagrees), `TypeError`,
    /// `NonFiniteError`.
    pub(crate) fn new(
        reference: &Bound<'py, PyAny>,
        markers: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
        estimator: Estimator,
    ) -> PyResult<Self> {
        let reference_array = real_array(reference, "reference")?;
        let count = match reference_array.shape() {
            [m, 3] => *m,
            dims => {
                return Err(ShapeError::new_err(format!(
                    "reference must have shape (M, 3), got {}",
                    shape_text(dims)
                )));
            }
        };
        let shape = FrameShape::Markers(count);
        let reference = frames_with(
            &reference_array,
            "reference",
            shape,
            Layout::Single,
            Nan::Missing,
        )?;
        let markers_array = real_array(markers, "markers")?;
        let dims = markers_array.shape();
        let fits = matches!(dims, [m, 3] | [_, m, 3] if *m == count);
        if !fits {
            return Err(ShapeError::new_err(format!(
                "markers must have shape (N, M, 3) with M == {count} to match reference, got {} \
                 (or (M, 3) for a single frame)",
                shape_text(dims)
            )));
        }
        let markers = borrow_with(&markers_array, "markers", shape, Layout::Frames)?;
        let weights = weights
            .map(|w| {
                frames_with(
                    &real_array(w, "weights")?,
                    "weights",
                    FrameShape::PerMarker(count),
                    Layout::Single,
                    Nan::Rejected,
                )
            })
            .transpose()?;
        Ok(Self {
            reference: reference
                .data
                .chunks_exact(3)
                .map(Vector3::from_column_slice)
                .collect(),
            markers,
            weights,
            count,
            estimator,
        })
    }

    /// What the detached fit needs: the slices of the arguments and the estimator.
    ///
    /// # Errors
    /// Only if the markers cannot be viewed as coordinates.
    pub(crate) fn job(&self) -> PyResult<FitJob<'_>> {
        Ok(FitJob {
            reference: &self.reference,
            markers: self.markers.vectors()?,
            weights: self.weights.as_ref().map(|w| w.data.as_slice()),
            estimator: self.estimator,
            m: self.count,
            count: self.markers.axis.count,
            batched: self.markers.axis.batched,
        })
    }
}

/// The frames to fit, and how (from [`FitArgs::job`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FitJob<'a> {
    /// The reference markers.
    pub reference: &'a [Vector3<f64>],
    /// The marker coordinates, `m` per frame.
    pub markers: &'a [Vector3<f64>],
    /// The closed form's marker weights.
    pub weights: Option<&'a [f64]>,
    /// The estimator with its settings.
    pub estimator: Estimator,
    /// `M`.
    pub m: usize,
    /// The number of frames.
    pub count: usize,
    /// Whether the caller passed a frame axis.
    pub batched: bool,
}

impl<'a> FitJob<'a> {
    /// The weights, and `residuals` to receive the per-marker residuals.
    pub(crate) fn extras<'r>(&self, residuals: Option<&'r mut [f64]>) -> FitExtras<'r>
    where
        'a: 'r,
    {
        FitExtras {
            weights: self.weights,
            residuals,
        }
    }

    /// The Python exception of an error of the whole call: an infinite coordinate (naming its
    /// frame in a batch) or the reference's and weights' errors.
    pub(crate) fn fit_error(&self, error: &CoreFitError) -> PyErr {
        match error {
            CoreFitError::NotFinite {
                input: FitInput::Current,
                index,
            } if self.batched => NonFiniteError::new_err(format!(
                "markers contain infinity (frame {}; NaN marks a missing marker)",
                index / self.m
            )),
            CoreFitError::NotFinite {
                input: FitInput::Current,
                ..
            } => NonFiniteError::new_err(
                "markers contain infinity (NaN marks a missing marker)".to_owned(),
            ),
            other => fit_error(other),
        }
    }

    /// The `ValueError` of weights with the paper's method (its objective (A.8) has none).
    pub(crate) fn weighted_paper(&self) -> PyErr {
        PyValueError::new_err(
            "weights are not supported by method=\"paper\" (the paper's objective is unweighted)",
        )
    }

    /// The reason of frame `n`'s `status` for messages: the core's (as the closed form's
    /// checks, which the paper's estimator applies first, word it) for a single frame and for
    /// the paper's method, the short one ([`describe`]) for a batch of the closed form.
    fn reason(&self, n: usize, status: FitStatus) -> String {
        if self.batched && matches!(self.estimator, Estimator::ClosedForm(_)) {
            return describe(status).to_owned();
        }
        let frame = &self.markers[n * self.m..(n + 1) * self.m];
        match FitReference::new(self.reference, self.weights, self.estimator.fit_options())
            .and_then(|reference| reference.fit(frame, None))
        {
            Err(e) if FitStatus::of_frame_error(&e) == Some(status) => e.to_string(),
            _ => describe(status).to_owned(),
        }
    }
}

/// The frames that could not be fitted in one call.
#[derive(Clone, PartialEq, Debug, Default)]
pub(crate) struct Failures {
    /// How many, per status ([`status_index`]).
    pub counts: [usize; 7],
    /// The first one: its index and status.
    pub first: Option<(usize, FitStatus)>,
}

impl Failures {
    /// Records that frame `n` was flagged with `status`.
    pub(crate) fn add(&mut self, n: usize, status: FitStatus) {
        self.counts[status_index(status)] += 1;
        if self.first.is_none() {
            self.first = Some((n, status));
        }
    }

    /// The error of a single frame of `job` without a fit, or the one `FitWarning` of a batch.
    ///
    /// # Errors
    /// `FitError` for a single frame; an exception raised by the warning filter.
    pub(crate) fn report(&self, py: Python<'_>, job: &FitJob<'_>) -> PyResult<()> {
        let Some((first, status)) = self.first else {
            return Ok(());
        };
        let message = job.reason(first, status);
        if !job.batched {
            return Err(FitError::new_err(message));
        }
        let total: usize = self.counts.iter().sum();
        let reasons: Vec<String> = STATUS_NAMES
            .iter()
            .zip(self.counts)
            .filter(|&(_, c)| c > 0)
            .map(|(name, c)| format!("{}: {c}", name.replace('_', " ")))
            .collect();
        let message = format!(
            "{total} of {frames} frames could not be fitted ({}; first at frame {first}: \
             {message}): their outputs are NaN; see .valid and .status",
            reasons.join(", "),
            frames = job.count,
        );
        let message =
            CString::new(message).map_err(|err| PyValueError::new_err(err.to_string()))?;
        PyErr::warn(py, &py.get_type::<FitWarning>(), &message, 1)
    }
}

/// The result of `fit`.
///
/// Unpacks as ``R, t = fit(...)``. Pickles. Frames that could not be fitted (batch form only)
/// have ``valid`` False, their reason in ``status`` and NaN in every other output.
///
/// Attributes
/// ----------
/// rotation : ndarray, shape (N, 3, 3) or (3, 3)
///     Fitted rotations ``R``.
/// translation : ndarray, shape (N, 3) or (3,)
///     Fitted translations ``t``: ``markers ~ R reference + t``.
/// dual_matrix : tuple of ndarray
///     ``(R, S)``: the dual transformation matrices ``R + eps S`` with ``S = [t]x R``.
/// rms : ndarray, shape (N,) or ()
///     Weighted RMS residual over the markers used.
/// residuals : ndarray, shape (N, M) or (M,)
///     Per-marker distances ``||r_i - (R r0_i + t)||``; NaN for missing markers.
/// valid : ndarray of bool, shape (N,) or ()
///     Whether the frame has a fit.
/// status : ndarray of str, shape (N,) or ()
///     ``"valid"``, ``"too_few_markers"``, ``"collinear"``, ``"degenerate"``; with
///     ``method="paper"`` also ``"iteration_limit"`` and ``"stalled"`` (valid, the last or
///     best iterate) and ``"qp_failed"`` (not valid).
/// iterations : ndarray of int64, shape (N,) or (), or None
///     ``method="paper"``: QP subproblems solved per frame; None for the closed form.
/// constraint_violation : ndarray, shape (N,) or (), or None
///     ``method="paper"``: ``max |c(x)|`` of the paper's 12 constraints (A.8) at the result;
///     None for the closed form.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30]])
/// >>> markers = np.stack([reference + [5.0, 0, 0], reference])
/// >>> markers[1, :2] = np.nan  # frame 1 misses two markers
/// >>> import warnings
/// >>> with warnings.catch_warnings():
/// ...     warnings.simplefilter("ignore", dualeuler.FitWarning)
/// ...     report = dualeuler.fit(reference, markers)
/// >>> report.status.tolist(), report.valid.tolist()
/// (['valid', 'too_few_markers'], [True, False])
/// >>> report.translation[0].round(12).tolist()
/// [5.0, 0.0, 0.0]
#[pyclass(frozen, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct FitReport {
    /// Fitted rotations, shape (N, 3, 3) or (3, 3).
    #[pyo3(get)]
    rotation: Py<PyArrayDyn<f64>>,
    /// Fitted translations, shape (N, 3) or (3,).
    #[pyo3(get)]
    translation: Py<PyArrayDyn<f64>>,
    /// The dual parts ``S = [t]x R`` (read through ``dual_matrix``).
    dual: Py<PyArrayDyn<f64>>,
    /// Weighted RMS residuals, shape (N,) or ().
    #[pyo3(get)]
    rms: Py<PyArrayDyn<f64>>,
    /// Per-marker residual distances, shape (N, M) or (M,).
    #[pyo3(get)]
    residuals: Py<PyArrayDyn<f64>>,
    /// Whether each frame has a fit, shape (N,) or ().
    #[pyo3(get)]
    valid: Py<PyArrayDyn<bool>>,
    /// Frame outcomes, shape (N,) or ().
    #[pyo3(get)]
    status: Py<PyUntypedArray>,
    /// QP subproblems per frame (``method="paper"``), else None.
    #[pyo3(get)]
    iterations: Option<Py<PyArrayDyn<i64>>>,
    /// Constraint violation per frame (``method="paper"``), else None.
    #[pyo3(get)]
    constraint_violation: Option<Py<PyArrayDyn<f64>>>,
}

unpacks_as!(FitReport: rotation, translation);
pickles_as!(
    FitReport: rotation, translation, dual, rms, residuals, valid, status, iterations,
    constraint_violation
);

#[pymethods]
impl FitReport {
    /// Builds a report from its arrays (used by pickle); the shapes must agree.
    #[new]
    #[pyo3(signature = (
        rotation, translation, dual, rms, residuals, valid, status,
        iterations = None, constraint_violation = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        rotation: &Bound<'_, PyAny>,
        translation: &Bound<'_, PyAny>,
        dual: &Bound<'_, PyAny>,
        rms: &Bound<'_, PyAny>,
        residuals: &Bound<'_, PyAny>,
        valid: &Bound<'_, PyAny>,
        status: &Bound<'_, PyAny>,
        iterations: Option<&Bound<'_, PyAny>>,
        constraint_violation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rms = lead_field(rms, "rms")?;
        let lead = rms.shape().to_vec();
        let with = |tail: &[usize]| [lead.as_slice(), tail].concat();
        let rotation = real_field(rotation, "rotation", Some(&with(&[3, 3])))?;
        let dual = real_field(dual, "dual", Some(&with(&[3, 3])))?;
        let translation = real_field(translation, "translation", Some(&with(&[3])))?;
        let residuals = real_field(residuals, "residuals", None)?;
        if residuals.ndim() != lead.len() + 1 || residuals.shape()[..lead.len()] != *lead {
            return Err(ShapeError::new_err(format!(
                "residuals must have shape {} (M markers), got {}",
                if lead.is_empty() { "(M,)" } else { "(N, M)" },
                shape_text(residuals.shape())
            )));
        }
        let valid = flag_field(valid, "valid", &lead)?;
        let status = typed_array(status, "status", b"U", "strings")?;
        if status.shape() != lead.as_slice() {
            return Err(ShapeError::new_err(format!(
                "status must have shape {}, got {}",
                shape_text(&lead),
                shape_text(status.shape())
            )));
        }
        let status = status.call_method0("copy")?.cast_into::<PyUntypedArray>()?;
        let iterations = iterations
            .map(|a| field_array::<i64>(a, "iterations", b"iu", "integers", Some(&lead)))
            .transpose()?;
        let constraint_violation = constraint_violation
            .map(|a| real_field(a, "constraint_violation", Some(&lead)))
            .transpose()?;
        Ok(Self {
            rotation: rotation.unbind(),
            translation: translation.unbind(),
            dual: dual.unbind(),
            rms: rms.unbind(),
            residuals: residuals.unbind(),
            valid: valid.unbind(),
            status: status.unbind(),
            iterations: iterations.map(Bound::unbind),
            constraint_violation: constraint_violation.map(Bound::unbind),
        })
    }

    /// The dual transformation matrices ``(R, S)``, ``S = [t]x R``.
    #[getter]
    fn dual_matrix<'py>(&self, py: Python<'py>) -> (Array<'py>, Array<'py>) {
        (self.rotation.bind(py).clone(), self.dual.bind(py).clone())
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

/// The numpy arrays of a `FitReport` under construction.
#[derive(Debug)]
struct FitArrays<'py> {
    rotation: Array<'py>,
    translation: Array<'py>,
    dual: Array<'py>,
    rms: Array<'py>,
    residuals: Array<'py>,
    valid: Bound<'py, PyArrayDyn<bool>>,
    /// `(N,)` numpy strings (`U15`), with a frame axis even for a single frame: a 0-d array
    /// cannot be viewed as its code points ([`Self::finish`] drops the axis).
    status: Bound<'py, PyUntypedArray>,
    /// `status` viewed as `uint32`, [`STATUS_WIDTH`] code points per frame: the loops write
    /// the strings straight into it (no array of codes, no second pass).
    status_text: Bound<'py, PyArrayDyn<u32>>,
    /// `method="paper"`: iterations and constraint violations.
    paper: Option<(Bound<'py, PyArrayDyn<i64>>, Array<'py>)>,
    batched: bool,
}

impl<'py> FitArrays<'py> {
    /// Arrays for `count` frames of `m` markers (frame axis only when `batched`).
    ///
    /// # Errors
    /// Only if numpy fails to allocate.
    fn new(py: Python<'py>, count: usize, batched: bool, m: usize, paper: bool) -> PyResult<Self> {
        let numpy = py.import("numpy")?;
        let status = numpy
            .getattr("empty")?
            .call1((count, format!("U{STATUS_WIDTH}")))?;
        let status_text = status
            .call_method1("view", (numpy.getattr("uint32")?,))?
            .cast_into::<PyArrayDyn<u32>>()?;
        Ok(Self {
            rotation: output(py, count, batched, &[3, 3]),
            translation: output(py, count, batched, &[3]),
            dual: output(py, count, batched, &[3, 3]),
            rms: output(py, count, batched, &[]),
            residuals: output(py, count, batched, &[m]),
            valid: output(py, count, batched, &[]),
            status: status.cast_into::<PyUntypedArray>()?,
            status_text,
            paper: paper.then(|| {
                (
                    output(py, count, batched, &[]),
                    output(py, count, batched, &[]),
                )
            }),
            batched,
        })
    }

    /// Runs `f` on mutable views of the arrays (the residuals' apart, for the fit to write)
    /// while detached from the interpreter, then looks for an overflow.
    ///
    /// # Errors
    /// A `RuntimeError` for a panic inside `f`; `NonFiniteError` for a valid frame whose fit
    /// is not finite.
    fn fill<R: Send>(
        &self,
        f: impl FnOnce(&mut FitOut<'_>, &mut [f64]) -> R + Send,
    ) -> PyResult<R> {
        let py = self.rotation.py();
        let (mut r, mut t, mut d) = (
            self.rotation.readwrite(),
            self.translation.readwrite(),
            self.dual.readwrite(),
        );
        let (mut s, mut e) = (self.rms.readwrite(), self.residuals.readwrite());
        let (mut v, mut c) = (self.valid.readwrite(), self.status_text.readwrite());
        let mut paper = self
            .paper
            .as_ref()
            .map(|(i, x)| (i.readwrite(), x.readwrite()));
        let mut out = FitOut {
            rotation: r.as_slice_mut().map_err(not_contiguous)?,
            translation: bytemuck::try_cast_slice_mut(t.as_slice_mut().map_err(not_contiguous)?)
                .map_err(|e| internal(&e.to_string()))?,
            dual: d.as_slice_mut().map_err(not_contiguous)?,
            rms: s.as_slice_mut().map_err(not_contiguous)?,
            valid: v.as_slice_mut().map_err(not_contiguous)?,
            status: c.as_slice_mut().map_err(not_contiguous)?,
            paper: match &mut paper {
                Some((i, x)) => Some((
                    i.as_slice_mut().map_err(not_contiguous)?,
                    x.as_slice_mut().map_err(not_contiguous)?,
                )),
                None => None,
            },
            total: 0.0,
        };
        let residuals = e.as_slice_mut().map_err(not_contiguous)?;
        let (result, overflow) =
            py.detach(|| guarded(|| (f(&mut out, residuals), out.overflow())))?;
        match overflow {
            None => Ok(result),
            Some(n) => Err(NonFiniteError::new_err(format!(
                "the fit of frame {n} is not finite: the coordinates are too large (overflow)"
            ))),
        }
    }

    /// The report.
    ///
    /// # Errors
    /// Only if numpy fails.
    fn finish(self) -> PyResult<FitReport> {
        let py = self.status.py();
        let status = if self.batched {
            self.status
        } else {
            self.status
                .call_method1("reshape", (PyTuple::empty(py),))?
                .cast_into::<PyUntypedArray>()?
        };
        let (iterations, violation) = self.paper.unzip();
        Ok(FitReport {
            rotation: self.rotation.unbind(),
            translation: self.translation.unbind(),
            dual: self.dual.unbind(),
            rms: self.rms.unbind(),
            residuals: self.residuals.unbind(),
            valid: self.valid.unbind(),
            status: status.unbind(),
            iterations: iterations.map(Bound::unbind),
            constraint_violation: violation.map(Bound::unbind),
        })
    }
}

/// Mutable views of [`FitArrays`] but the residuals, written chunk by chunk while detached.
#[derive(Debug)]
struct FitOut<'a> {
    rotation: &'a mut [f64],
    translation: &'a mut [Vector3<f64>],
    dual: &'a mut [f64],
    rms: &'a mut [f64],
    valid: &'a mut [bool],
    status: &'a mut [u32],
    paper: Option<(&'a mut [i64], &'a mut [f64])>,
    /// The sum of the rotations and translations of the valid frames: finite unless one of
    /// them is not (an overflow) or, rarely, the sum alone overflowed ([`Self::overflow`]).
    total: f64,
}

impl FitOut<'_> {
    /// Writes the frames of `fits`: their fits, or NaN outputs where there is none (counted
    /// in `failures`).
    fn put(&mut self, fits: &FitChunk<'_>, failures: &mut Failures) {
        for i in 0..fits.len() {
            let (n, status) = (fits.first + i, fits.status[i]);
            if status.has_fit() {
                self.put_fitted(n, fits, i);
            } else {
                self.put_invalid(n, status);
                failures.add(n, status);
            }
        }
    }

    /// Frame `n`: the fit of the chunk's frame `i`, its dual part, validity and status.
    #[inline(always)]
    fn put_fitted(&mut self, n: usize, fits: &FitChunk<'_>, i: usize) {
        let (rotation, t) = (&fits.rotations[i], fits.translations[i]);
        let dual = DualMatrix3::from_rotation_translation(rotation, &t);
        put_rows(rotation, &mut self.rotation[9 * n..9 * n + 9]);
        put_rows(&dual.dual, &mut self.dual[9 * n..9 * n + 9]);
        self.translation[n] = t;
        self.rms[n] = fits.rms[i];
        self.valid[n] = true;
        self.put_status(n, fits.status[i]);
        if let Some((iterations, violation)) = &mut self.paper {
            iterations[n] = i64::try_from(fits.iterations[i]).unwrap_or(i64::MAX);
            violation[n] = fits.constraint_violation[i];
        }
        self.total += rotation.sum() + t.sum();
    }

    /// Marks frame `n` as without a fit: NaN outputs (residuals are the fitter's), not valid.
    fn put_invalid(&mut self, n: usize, status: FitStatus) {
        self.rotation[9 * n..9 * n + 9].fill(f64::NAN);
        self.dual[9 * n..9 * n + 9].fill(f64::NAN);
        self.translation[n] = Vector3::repeat(f64::NAN);
        self.rms[n] = f64::NAN;
        self.valid[n] = false;
        self.put_status(n, status);
        if let Some((_, violation)) = &mut self.paper {
            violation[n] = f64::NAN;
        }
    }

    fn put_status(&mut self, n: usize, status: FitStatus) {
        self.status[STATUS_WIDTH * n..STATUS_WIDTH * (n + 1)]
            .copy_from_slice(&STATUS_TEXT[status_index(status)]);
    }

    /// The first valid frame whose rotation or translation is not finite (searched only when
    /// the running total says there may be one).
    fn overflow(&self) -> Option<usize> {
        if self.total.is_finite() {
            return None;
        }
        let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
        (0..self.valid.len()).find(|&n| {
            self.valid[n]
                && !(finite(&self.rotation[9 * n..9 * n + 9])
                    && finite(self.translation[n].as_slice()))
        })
    }
}

/// Fits rigid motions ``markers ~ R reference + t`` to marker coordinates.
///
/// ``method="closed-form"`` minimises ``sum_i w_i ||r_i - (R r0_i + t)||^2`` over proper
/// rotations ``R`` and translations ``t`` (Horn's quaternion method with an SVD fallback and a
/// reflection guard; conventions §7 ``closed-form``). ``method="paper"`` is the paper's
/// estimator: the sequential quadratic programme on the dual transformation matrix with the
/// twelve constraints (A.8), started from the closed form (unweighted; slower by orders of
/// magnitude).
///
/// Parameters
/// ----------
/// reference : array_like, shape (M, 3)
///     Reference coordinates ``r0_i`` of the ``M`` markers. NaN marks a marker without a
///     reference; it is left out of every frame.
/// markers : array_like, shape (N, M, 3) or (M, 3)
///     Current coordinates ``r_i``, frame after frame. NaN marks a missing marker; the frame is
///     fitted from the others. C-contiguous float64 input is read in place, not copied.
/// method : {"closed-form", "paper"}, optional
///     The estimator (default ``"closed-form"``).
/// weights : array_like, shape (M,), optional
///     Non-negative marker weights, not all zero (default all 1; closed form only).
/// collinearity_tolerance : float, optional
///     Markers count as (nearly) collinear when ``sigma2 / sigma1`` of the centred weighted
///     reference cloud is below this (default ``DEFAULT_COLLINEARITY_TOLERANCE = 0.01``).
/// global_search : bool, optional
///     ``method="paper"`` only. Default True: after converging from the closed form the SQP
///     descends again from seven candidate starts and keeps the lowest ``J`` (the paper's ``J``
///     has local minima about half a turn away, and far from the origin the closed form can
///     lie in one). False: the local minimum reached from the closed form, about 1.4 times
///     faster.
///
/// Returns
/// -------
/// FitReport
///     ``.rotation``, ``.translation``, ``.dual_matrix``, ``.rms``, ``.residuals``, ``.valid``,
///     ``.status`` (and ``.iterations``, ``.constraint_violation`` for ``"paper"``); unpacks as
///     ``R, t``.
///
/// Raises
/// ------
/// FitError
///     If the reference has fewer than 3 usable markers or they are collinear, for negative or
///     all-zero weights, and for a single frame (``markers`` of shape (M, 3)) that cannot be
///     fitted (too few markers present, collinear, or degenerate).
/// ShapeError, NonFiniteError, TypeError
///     For wrong shapes, infinities (or NaN weights), or a dtype that is not real.
/// ValueError
///     For an unknown ``method``, weights with ``method="paper"``, or ``global_search`` with
///     ``method="closed-form"``.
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
/// >>> markers = reference @ R.T + t
/// >>> report = dualeuler.fit(reference, markers)
/// >>> np.allclose(report.rotation, R), np.allclose(report.translation, t)
/// (True, True)
/// >>> bool(report.rms < 1e-12)
/// True
/// >>> paper = dualeuler.fit(reference, markers, method="paper")
/// >>> np.allclose(paper.rotation, R), bool(paper.constraint_violation < 1e-12)
/// (True, True)
#[pyfunction(name = "fit")]
#[pyo3(signature = (
    reference, markers, *, method = "closed-form", weights = None,
    collinearity_tolerance = DEFAULT_COLLINEARITY_TOLERANCE, global_search = None
))]
pub(crate) fn fit_py<'py>(
    py: Python<'py>,
    reference: &Bound<'py, PyAny>,
    markers: &Bound<'py, PyAny>,
    method: &str,
    weights: Option<&Bound<'py, PyAny>>,
    collinearity_tolerance: f64,
    global_search: Option<bool>,
) -> PyResult<FitReport> {
    let estimator = estimator(method, global_search, collinearity_tolerance)?;
    let args = FitArgs::new(reference, markers, weights, estimator)?;
    let job = args.job()?;
    let arrays = FitArrays::new(
        py,
        job.count,
        job.batched,
        job.m,
        matches!(job.estimator, Estimator::Paper(_)),
    )?;
    let failures = arrays
        .fill(|out, residuals| {
            let mut failures = Failures::default();
            job.estimator
                .fit_frames_with(
                    job.reference,
                    job.markers,
                    job.extras(Some(residuals)),
                    |fits| out.put(fits, &mut failures),
                )
                .map(|()| failures)
        })?
        .map_err(|error| match error {
            FramesError::Fit(e) => job.fit_error(&e),
            FramesError::WeightedPaper => job.weighted_paper(),
        })?;
    failures.report(py, &job)?;
    arrays.finish()
}
