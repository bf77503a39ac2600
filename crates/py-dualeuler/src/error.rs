//! The Python exception classes and the mapping of core errors onto them (style guide §8).
//!
//! Every class derives from `DualEulerError`, itself a `ValueError`, so `except ValueError`
//! keeps working for callers that do not know the package. Wrong dtypes are a `TypeError`,
//! as in numpy. The orphan rule forbids `From<RotationError> for PyErr` here, so the mapping
//! is the local trait [`ToPyErr`].

use std::panic::{AssertUnwindSafe, catch_unwind};

use dualeuler_core::{
    BatchError, RotationError as CoreRotationError, SequenceError as CoreSequenceError,
};
use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    dualeuler._core,
    DualEulerError,
    PyValueError,
    "Base class of the errors raised by dualeuler; a subclass of ValueError."
);
create_exception!(
    dualeuler._core,
    ShapeError,
    DualEulerError,
    "An array has the wrong shape, is empty, or the frame counts of two arrays do not match."
);
create_exception!(
    dualeuler._core,
    NonFiniteError,
    DualEulerError,
    "An input contains NaN or infinity."
);
create_exception!(
    dualeuler._core,
    SequenceError,
    DualEulerError,
    "A sequence string is not one of the 24 conventions (\"ZYX\" intrinsic, \"zyx\" extrinsic, ...)."
);
create_exception!(
    dualeuler._core,
    RotationError,
    DualEulerError,
    "A matrix is not a proper rotation within the tolerance (not orthogonal, or a reflection)."
);
create_exception!(
    dualeuler._core,
    FitError,
    DualEulerError,
    "Markers cannot be fitted: too few, (nearly) collinear, degenerate, or bad weights."
);
create_exception!(
    dualeuler._core,
    TrialError,
    DualEulerError,
    "A marker file is truncated, corrupt, not of its format, or has unsupported units or rate."
);
create_exception!(
    dualeuler._core,
    FitWarning,
    PyUserWarning,
    "Issued once per fit call when frames of a batch could not be fitted (they are flagged)."
);
create_exception!(
    dualeuler._core,
    GimbalLockWarning,
    PyUserWarning,
    "Issued once per call when frames are at the (dual) gimbal lock of their sequence."
);

/// Conversion of a core error into the matching Python exception.
pub(crate) trait ToPyErr {
    /// The Python exception; `subject` names the offending input (e.g. `"R[4]"`).
    fn to_py_err(&self, subject: &str) -> PyErr;
}

impl ToPyErr for CoreSequenceError {
    fn to_py_err(&self, subject: &str) -> PyErr {
        SequenceError::new_err(format!("invalid sequence {subject}: {self}"))
    }
}

impl ToPyErr for CoreRotationError {
    fn to_py_err(&self, subject: &str) -> PyErr {
        match self {
            CoreRotationError::NotFinite => {
                NonFiniteError::new_err(format!("{subject} contains NaN or infinity"))
            }
            CoreRotationError::NotOrthogonal { .. } | CoreRotationError::Reflection => {
                RotationError::new_err(format!("{subject}: {self}"))
            }
        }
    }
}

/// A rotation error of frame `index` of the input named `name`; the index is left out when
/// the caller passed a single frame.
pub(crate) fn frame_error(
    error: &CoreRotationError,
    name: &str,
    index: usize,
    batched: bool,
) -> PyErr {
    if batched {
        error.to_py_err(&format!("{name}[{index}]"))
    } else {
        error.to_py_err(name)
    }
}

/// A batch error; `name` is the rotation input's name.
pub(crate) fn batch_error(error: &BatchError, name: &str, batched: bool) -> PyErr {
    match error {
        BatchError::Frame { index, error } => frame_error(error, name, *index, batched),
        BatchError::LengthMismatch { .. } => ShapeError::new_err(error.to_string()),
    }
}

/// Runs `f`, turning a Rust panic into a `RuntimeError` instead of pyo3's `PanicException`
/// (a `BaseException` that `except Exception` would not catch). The bindings are written
/// not to panic; this is the safety net, and the message asks for a report.
pub(crate) fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, PyErr> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_owned());
        PyRuntimeError::new_err(format!(
            "internal error in dualeuler (please report): {what}"
        ))
    })
}
