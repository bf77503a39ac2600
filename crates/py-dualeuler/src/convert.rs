//! Conversions between Python array-likes and the plain Rust data the kernels work on.
//!
//! One place only (style guide §14.5): every array argument goes through [`real_array`]
//! (`numpy.asarray` and a real-dtype check) and [`frames_with`] ([`frames`] in the common case),
//! which check the shape, emptiness and finiteness and copy the data into an owned C-order
//! `Vec<f64>` while the interpreter is attached, so the kernels can then run detached. Outputs
//! go back through [`to_array`] / [`finite_array`].
//!
//! Storage trap (style guide §7.2): nalgebra's `Matrix3` is column-major, numpy's C order is
//! row-major. [`matrix_from_rows`], [`write_rows`] and [`put_rows`] are the only places that
//! cross between the two; only `(…, 3)` buffers are reinterpreted (as `Vector3` slices, which
//! have no storage order: [`Borrowed::vectors`]).

use dualeuler_core::Sequence;
use nalgebra::{Matrix3, Vector3};
use numpy::ndarray::IxDyn;
use numpy::{
    Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::error::{NonFiniteError, ShapeError, ToPyErr};

/// The shape of one frame of an input.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum FrameShape {
    /// `(3,)`: an angle triple or a vector.
    Vector,
    /// `(3, 3)`: a matrix.
    Matrix,
    /// `(M, 3)`: the coordinates of `M` markers.
    Markers(usize),
    /// `(M,)`: one value per marker (weights).
    PerMarker(usize),
}

impl FrameShape {
    /// The array dimensions of one frame.
    pub(crate) fn dims(self) -> Vec<usize> {
        match self {
            Self::Vector => vec![3],
            Self::Matrix => vec![3, 3],
            Self::Markers(m) => vec![m, 3],
            Self::PerMarker(m) => vec![m],
        }
    }

    /// The number of values in one frame (without allocating: it is called per frame).
    pub(crate) const fn len(self) -> usize {
        match self {
            Self::Vector => 3,
            Self::Matrix => 9,
            Self::Markers(m) => 3 * m,
            Self::PerMarker(m) => m,
        }
    }

    /// `"(N, 3) or (3,)"` (or only `"(3,)"` without a frame axis), for error messages.
    fn expected(self, layout: Layout) -> String {
        let dims = self.dims();
        let single = shape_text(&dims);
        match layout {
            Layout::Frames => {
                let parts: Vec<String> = dims.iter().map(usize::to_string).collect();
                format!("(N, {}) or {single}", parts.join(", "))
            }
            Layout::Single => single,
        }
    }
}

/// Whether an argument may carry a frame axis.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Layout {
    /// One frame or `N` frames.
    Frames,
    /// Exactly one frame (a marker reference, weights).
    Single,
}

/// What NaN means in an argument.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Nan {
    /// NaN and infinities are errors.
    Rejected,
    /// NaN marks a missing marker; infinities are errors.
    Missing,
}

/// The frame axis of one array argument, for error messages and [`broadcast`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct FrameAxis {
    /// The argument's name.
    pub name: &'static str,
    /// The number of frames (1 for a single frame).
    pub count: usize,
    /// Whether the caller passed a frame axis (`(N, 3)` rather than `(3,)`).
    pub batched: bool,
}

/// One array argument: a single frame or `count` frames of `shape`, as owned C-order data.
#[derive(Clone, PartialEq, Debug)]
pub(crate) struct Frames {
    /// The name and frame axis.
    pub axis: FrameAxis,
    /// The values, frame after frame, each frame in C (row-major) order.
    pub data: Vec<f64>,
    /// The shape of one frame.
    pub shape: FrameShape,
}

impl AsRef<FrameAxis> for Frames {
    fn as_ref(&self) -> &FrameAxis {
        &self.axis
    }
}

impl Frames {
    /// Frame `index`; a single frame (count 1) broadcasts to every index.
    pub(crate) fn frame(&self, index: usize) -> &[f64] {
        let len = self.shape.len();
        let start = if self.axis.count == 1 { 0 } else { index * len };
        &self.data[start..start + len]
    }

    /// Frame `index` as a vector.
    pub(crate) fn vector(&self, index: usize) -> Vector3<f64> {
        Vector3::from_column_slice(self.frame(index))
    }

    /// Frame `index` as a matrix.
    pub(crate) fn matrix(&self, index: usize) -> Matrix3<f64> {
        matrix_from_rows(self.frame(index))
    }
}

/// The matrix whose rows are `rows[0..3]`, `rows[3..6]`, `rows[6..9]` (numpy C order).
pub(crate) fn matrix_from_rows(rows: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(rows)
}

/// Appends `m` to `out` in numpy C order (row after row).
pub(crate) fn write_rows(m: &Matrix3<f64>, out: &mut Vec<f64>) {
    out.extend(m.transpose().iter());
}

/// Writes `m` into `out` (9 values) in numpy C order (row after row).
pub(crate) fn put_rows(m: &Matrix3<f64>, out: &mut [f64]) {
    out.copy_from_slice(m.transpose().as_slice());
}

/// The shape as numpy prints it: `(5, 3)`, `(3,)`, `()`.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Converts the array-like `obj`, the argument `name`, into checked [`Frames`] of `shape`:
/// one frame or `N ≥ 1` frames, all finite.
///
/// # Errors
/// `ShapeError` for a ragged or wrongly shaped input or one without frames, `TypeError` for a
/// dtype that is not real (complex, bool, str, object, ...), `NonFiniteError` for NaN or ±inf.
pub(crate) fn frames(
    obj: &Bound<'_, PyAny>,
    name: &'static str,
    shape: FrameShape,
) -> PyResult<Frames> {
    frames_with(
        &real_array(obj, name)?,
        name,
        shape,
        Layout::Frames,
        Nan::Rejected,
    )
}

/// `numpy.asarray(obj)`, checked to have a real (integer or floating) dtype.
///
/// # Errors
/// `ShapeError` for ragged nested sequences, `TypeError` for any other dtype.
pub(crate) fn real_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    typed_array(obj, name, REAL, "real numbers")
}

/// The numpy dtype kinds of real numbers: floating, signed and unsigned integers.
pub(crate) const REAL: &[u8] = b"fiu";

/// `numpy.asarray(obj)`, checked to have one of the dtype `kinds` (`what` they are, for the
/// message).
///
/// # Errors
/// `ShapeError` for ragged nested sequences, `TypeError` for any other dtype.
pub(crate) fn typed_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    kinds: &[u8],
    what: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = obj.py();
    let array = py
        .import("numpy")?
        .getattr("asarray")?
        .call1((obj,))
        .map_err(|e| {
            if e.is_instance_of::<PyValueError>(py) {
                ShapeError::new_err(format!("{name} must be a rectangular array: {e}"))
            } else {
                e
            }
        })?;
    let untyped = array.cast_into::<PyUntypedArray>()?;
    let dtype = untyped.dtype();
    if !kinds.contains(&dtype.kind()) {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of {what}, got dtype {}",
            dtype.str()?
        )));
    }
    Ok(untyped)
}

/// [`field_array`] of real numbers as float64.
///
/// # Errors
/// As [`field_array`].
pub(crate) fn real_field<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dims: Option<&[usize]>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    field_array(obj, name, REAL, "real numbers", dims)
}

/// [`real_field`] of one value per frame, shape `(N,)` or `()`: the field whose shape gives
/// the frame axis of the others.
///
/// # Errors
/// As [`field_array`]; `ShapeError` for more than one axis.
pub(crate) fn lead_field<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array = real_field(obj, name, None)?;
    if array.ndim() > 1 {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape (N,) or (), got {}",
            shape_text(array.shape())
        )));
    }
    Ok(array)
}

/// [`field_array`] of booleans of shape `dims`.
///
/// # Errors
/// As [`field_array`].
pub(crate) fn flag_field<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
    field_array(obj, name, b"b", "booleans", Some(dims))
}

/// A field of a result class built by its constructor (pickle): a C-order copy of the
/// array-like `obj` as `T` (of dtype `kinds`, see [`typed_array`]), of shape `dims` when given.
/// A copy, so that the caller's array and the result do not alias.
///
/// # Errors
/// As [`typed_array`]; `ShapeError` naming `name` for another shape.
pub(crate) fn field_array<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    kinds: &[u8],
    what: &str,
    dims: Option<&[usize]>,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let py = obj.py();
    let array = typed_array(obj, name, kinds, what)?;
    if let Some(dims) = dims.filter(|dims| array.shape() != *dims) {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape {}, got {}",
            shape_text(dims),
            shape_text(array.shape())
        )));
    }
    let options = pyo3::types::PyDict::new(py);
    options.set_item("dtype", T::get_dtype(py))?;
    options.set_item("order", "C")?;
    Ok(py
        .import("numpy")?
        .getattr("array")?
        .call((array,), Some(&options))?
        .cast_into::<PyArrayDyn<T>>()?)
}

/// A C-contiguous float64 argument borrowed from numpy without copying: a single frame or
/// `count` frames of `shape`. Finiteness is not checked here: the kernels check their frames
/// (and name the first bad one), so the data is read once.
///
/// The numpy borrow flag guards against aliasing mutable borrows from Rust; as with any numpy
/// function that releases the interpreter, another Python thread writing into the same array
/// during the call races with it.
#[derive(Debug)]
pub(crate) struct Borrowed<'py> {
    /// The name and frame axis.
    pub axis: FrameAxis,
    /// The float64, C-contiguous array (the caller's own when it already was one).
    pub array: PyReadonlyArrayDyn<'py, f64>,
}

impl AsRef<FrameAxis> for Borrowed<'_> {
    fn as_ref(&self) -> &FrameAxis {
        &self.axis
    }
}

impl Borrowed<'_> {
    /// The values, frame after frame, each frame in C (row-major) order.
    ///
    /// # Errors
    /// Only if the array is not contiguous (an internal error: it was made contiguous).
    pub(crate) fn values(&self) -> PyResult<&[f64]> {
        self.array.as_slice().map_err(not_contiguous)
    }

    /// The values as 3-vectors (`(…, 3)` arrays: frames of vectors or of markers). A C-order
    /// `(…, 3)` buffer is exactly a sequence of `Vector3` (no storage-order issue for vectors).
    ///
    /// # Errors
    /// Only for a length that is not a multiple of 3 (an internal error).
    pub(crate) fn vectors(&self) -> PyResult<&[Vector3<f64>]> {
        bytemuck::try_cast_slice(self.values()?).map_err(|e| internal(&e.to_string()))
    }
}

/// The `RuntimeError` of a broken internal invariant.
pub(crate) fn internal(what: &str) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!(
        "internal error in dualeuler (please report): {what}"
    ))
}

/// The internal error of a numpy array that should have been contiguous.
pub(crate) fn not_contiguous(error: impl std::fmt::Display) -> PyErr {
    internal(&error.to_string())
}

/// The argument `name` of array `array` (from [`real_array`]) as [`Borrowed`] frames of
/// `shape`: the shape and frame-count checks, then `numpy.ascontiguousarray(array, float64)`,
/// which returns the array itself when it already is C-contiguous float64.
///
/// # Errors
/// `ShapeError` for a wrong shape or no frames.
pub(crate) fn borrow_with<'py>(
    array: &Bound<'py, PyUntypedArray>,
    name: &'static str,
    shape: FrameShape,
    layout: Layout,
) -> PyResult<Borrowed<'py>> {
    let py = array.py();
    let dims = array.shape().to_vec();
    let frame_dims = shape.dims();
    let (count, batched) = if dims == frame_dims {
        (1, false)
    } else if layout == Layout::Frames
        && dims.len() == frame_dims.len() + 1
        && dims[1..] == *frame_dims
    {
        (dims[0], true)
    } else {
        return Err(ShapeError::new_err(format!(
            "{name} must have shape {}, got {}",
            shape.expected(layout),
            shape_text(&dims)
        )));
    };
    if count == 0 {
        return Err(ShapeError::new_err(format!(
            "{name} must have at least one frame, got shape {}",
            shape_text(&dims)
        )));
    }
    let numpy = py.import("numpy")?;
    let float = numpy
        .getattr("ascontiguousarray")?
        .call1((array, numpy.getattr("float64")?))?;
    let array = float.cast_into::<PyArrayDyn<f64>>()?.readonly();
    Ok(Borrowed {
        axis: FrameAxis {
            name,
            count,
            batched,
        },
        array,
    })
}

/// [`borrow_with`] of an array-like with a frame axis allowed.
///
/// # Errors
/// As [`real_array`] and [`borrow_with`].
pub(crate) fn borrow<'py>(
    obj: &Bound<'py, PyAny>,
    name: &'static str,
    shape: FrameShape,
) -> PyResult<Borrowed<'py>> {
    borrow_with(&real_array(obj, name)?, name, shape, Layout::Frames)
}

/// [`frames`] for an array from [`real_array`], with the frame-axis and NaN rules given: an
/// owned, finiteness-checked copy of [`borrow_with`].
///
/// # Errors
/// As [`frames`]; with [`Nan::Missing`] only infinities are `NonFiniteError`.
pub(crate) fn frames_with(
    array: &Bound<'_, PyUntypedArray>,
    name: &'static str,
    shape: FrameShape,
    layout: Layout,
    nan: Nan,
) -> PyResult<Frames> {
    let borrowed = borrow_with(array, name, shape, layout)?;
    let data = borrowed.values()?.to_vec();
    check_values(&data, &borrowed.axis, shape, nan)?;
    Ok(Frames {
        axis: borrowed.axis,
        data,
        shape,
    })
}

/// Checks the values of frames of `shape` under the NaN rule `nan`.
///
/// # Errors
/// `NonFiniteError` naming the argument and the first bad frame.
pub(crate) fn check_values(
    data: &[f64],
    axis: &FrameAxis,
    shape: FrameShape,
    nan: Nan,
) -> PyResult<()> {
    let bad = |x: &f64| match nan {
        Nan::Rejected => !x.is_finite(),
        Nan::Missing => x.is_infinite(),
    };
    let Some(index) = data.iter().position(bad) else {
        return Ok(());
    };
    let at = if axis.batched {
        format!(" (frame {})", index / shape.len().max(1))
    } else {
        String::new()
    };
    let what = match nan {
        Nan::Rejected => "NaN or infinity",
        Nan::Missing => "infinity (NaN marks a missing marker)",
    };
    Err(NonFiniteError::new_err(format!(
        "{} contains {what}{at}",
        axis.name
    )))
}

/// A new zero-filled numpy array of `count` frames of `frame_dims`, with the frame axis only
/// when `batched`: the kernels write their results straight into it.
pub(crate) fn output<'py, T: Element>(
    py: Python<'py>,
    count: usize,
    batched: bool,
    frame_dims: &[usize],
) -> Bound<'py, PyArrayDyn<T>> {
    PyArrayDyn::zeros(py, IxDyn(&output_dims(count, batched, frame_dims)), false)
}

/// The dimensions of an output of `count` frames of `frame_dims`, with the frame axis only
/// when `batched`.
fn output_dims(count: usize, batched: bool, frame_dims: &[usize]) -> Vec<usize> {
    let mut dims = Vec::with_capacity(frame_dims.len() + 1);
    if batched {
        dims.push(count);
    }
    dims.extend_from_slice(frame_dims);
    dims
}

/// A new numpy array like [`output`] but from `numpy.empty`: its values are unspecified, for
/// outputs that the kernels write completely (no zero-filling pass over memory that is about to
/// be overwritten).
///
/// # Errors
/// Only if numpy fails to allocate.
pub(crate) fn output_to_fill<'py, T: Element>(
    py: Python<'py>,
    count: usize,
    batched: bool,
    frame_dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let shape = pyo3::types::PyTuple::new(py, output_dims(count, batched, frame_dims))?;
    Ok(py
        .import("numpy")?
        .getattr("empty")?
        .call1((shape, T::get_dtype(py)))?
        .cast_into::<PyArrayDyn<T>>()?)
}

/// Checks that an output is finite, so that an overflow (inputs near `f64::MAX`) surfaces as an
/// error instead of a silent NaN or infinity (conventions §6).
///
/// # Errors
/// `NonFiniteError` naming the output and the first frame that overflowed.
fn ensure_finite(data: &[f64], name: &str, frame_len: usize, batched: bool) -> PyResult<()> {
    match data.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(bad) => {
            let at = if batched {
                format!(" at frame {}", bad / frame_len.max(1))
            } else {
                String::new()
            };
            Err(NonFiniteError::new_err(format!(
                "the result {name} is not finite{at}: the inputs are too large (overflow)"
            )))
        }
    }
}

/// The common frame count of two inputs and whether the output has a frame axis: equal counts,
/// or one side a single frame broadcast against the other (numpy's rule on the frame axis).
///
/// # Errors
/// `ShapeError` when both have several frames and the counts differ.
pub(crate) fn broadcast(a: &FrameAxis, b: &FrameAxis) -> PyResult<(usize, bool)> {
    let batched = a.batched || b.batched;
    match (a.count, b.count) {
        (n, m) if n == m => Ok((n, batched)),
        (1, m) => Ok((m, batched)),
        (n, 1) => Ok((n, batched)),
        (n, m) => Err(ShapeError::new_err(format!(
            "{} and {} must have the same number of frames (or one of them a single frame), got {n} and {m}",
            a.name, b.name
        ))),
    }
}

/// A rigid-motion argument pair, `R` `(N, 3, 3)` or `(3, 3)` and `t` `(N, 3)` or `(3,)`,
/// converted by `convert` ([`frames`] or [`borrow`]).
#[derive(Debug)]
pub(crate) struct MotionArgs<F> {
    /// The rotations.
    pub rotations: F,
    /// The translations.
    pub translations: F,
    /// The common frame count ([`broadcast`]).
    pub count: usize,
    /// Whether the results have a frame axis.
    pub batched: bool,
}

/// Converts and broadcasts the arguments `R` and `t` of a rigid motion.
///
/// # Errors
/// Those of `convert`, and of [`broadcast`].
pub(crate) fn motion_args<'py, F: AsRef<FrameAxis>>(
    r: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    convert: impl Fn(&Bound<'py, PyAny>, &'static str, FrameShape) -> PyResult<F>,
) -> PyResult<MotionArgs<F>> {
    let rotations = convert(r, "R", FrameShape::Matrix)?;
    let translations = convert(t, "t", FrameShape::Vector)?;
    let (count, batched) = broadcast(rotations.as_ref(), translations.as_ref())?;
    Ok(MotionArgs {
        rotations,
        translations,
        count,
        batched,
    })
}

/// Parses a scipy-style sequence string.
///
/// # Errors
/// `SequenceError` naming the string and what is wrong with it.
pub(crate) fn sequence(seq: &str) -> PyResult<Sequence> {
    seq.parse::<Sequence>()
        .map_err(|e| e.to_py_err(&format!("{seq:?}")))
}

/// Checks a non-negative finite keyword argument such as a tolerance.
///
/// # Errors
/// `ValueError` naming the argument.
pub(crate) fn non_negative(value: f64, name: &str) -> PyResult<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be a finite number >= 0, got {value}"
        )))
    }
}

/// The unit of angles at the Python boundary.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum AngleUnit {
    /// Radians, the internal unit.
    Radians,
    /// Degrees (`degrees=True`).
    Degrees,
}

impl AngleUnit {
    /// The unit selected by a `degrees=` flag.
    pub(crate) const fn from_flag(degrees: bool) -> Self {
        if degrees {
            Self::Degrees
        } else {
            Self::Radians
        }
    }

    /// An angle in this unit, in radians.
    pub(crate) fn to_radians(self, angle: f64) -> f64 {
        match self {
            Self::Radians => angle,
            Self::Degrees => angle.to_radians(),
        }
    }

    /// An angle in radians, in this unit.
    pub(crate) fn in_unit(self, angle: f64) -> f64 {
        match self {
            Self::Radians => angle,
            Self::Degrees => angle.to_degrees(),
        }
    }
}

/// A new numpy array of `data` with `count` frames of `frame_dims` each, with the frame axis
/// only when `batched`.
///
/// # Errors
/// Only if `data` does not hold `count` frames (an internal error).
pub(crate) fn to_array<'py, T: Element>(
    py: Python<'py>,
    data: Vec<T>,
    count: usize,
    batched: bool,
    frame_dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let dims = output_dims(count, batched, frame_dims);
    let expected: usize = dims.iter().product();
    if data.len() != expected {
        return Err(internal(&format!(
            "{} values for shape {}",
            data.len(),
            shape_text(&dims)
        )));
    }
    numpy::PyArray1::from_vec(py, data).reshape(dims)
}

/// [`to_array`] for a float output named `name`, after [`ensure_finite`].
///
/// # Errors
/// `NonFiniteError` when the output overflowed.
pub(crate) fn finite_array<'py>(
    py: Python<'py>,
    name: &str,
    data: Vec<f64>,
    count: usize,
    batched: bool,
    frame_dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    ensure_finite(&data, name, frame_dims.iter().product(), batched)?;
    to_array(py, data, count, batched, frame_dims)
}
