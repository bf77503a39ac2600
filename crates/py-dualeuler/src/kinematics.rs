//! `compose`, `extract` (with its result class `Extraction`), `dual_matrix`, `rigid_motion` and
//! `screw_axis`.
//!
//! Each `*_py` function converts its arguments ([`crate::convert`]), releases the interpreter
//! and calls a pure Rust function on owned frames defined beside it, which in turn only loops
//! over frames calling `dualeuler-core`. No maths here beyond unit conversion.

use std::ffi::CString;

use dualeuler_core::{
    BatchError, DualEulerExtraction, DualMatrix3, ExtractOptions, ORTHOGONALITY_TOLERANCE,
    RotationError as CoreRotationError, ScrewMotion, Sequence, compose, extract, extract_batch,
    validate_rotation,
};
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyIterator, PyTuple};

use crate::convert::{
    AngleUnit, FrameShape, Frames, broadcast, finite_array, frames, non_negative, sequence,
    to_array, write_rows,
};
use crate::error::{GimbalLockWarning, ShapeError, batch_error, frame_error, guarded};

/// A float64 numpy array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The default `lock_threshold` of `extract`: the core's default.
fn default_lock_threshold() -> f64 {
    ExtractOptions::<f64>::default().lock_threshold
}

// ---------------------------------------------------------------------------------------------
// compose

/// Rotations and translations of `count` frames, each in numpy C order.
#[derive(Clone, PartialEq, Debug)]
pub(crate) struct Motions {
    /// `count × 9` rotation entries, row after row.
    pub rotations: Vec<f64>,
    /// `count × 3` translation components.
    pub translations: Vec<f64>,
}

impl Motions {
    fn with_capacity(count: usize) -> Self {
        Self {
            rotations: Vec::with_capacity(9 * count),
            translations: Vec::with_capacity(3 * count),
        }
    }

    fn push(&mut self, rotation: &Matrix3<f64>, translation: &Vector3<f64>) {
        write_rows(rotation, &mut self.rotations);
        self.translations.extend(translation.iter());
    }

    /// The two arrays, after checking that nothing overflowed.
    fn into_py<'py>(
        self,
        py: Python<'py>,
        count: usize,
        batched: bool,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        Ok((
            finite_array(
                py,
                "R",
                self.rotations,
                count,
                batched,
                &FrameShape::Matrix.dims(),
            )?,
            finite_array(
                py,
                "t",
                self.translations,
                count,
                batched,
                &FrameShape::Vector.dims(),
            )?,
        ))
    }
}

/// The motions of `count` frames of three screws: `angles` (in `unit`) about and `displacements`
/// along the axes of `seq` ([`dualeuler_core::compose`]).
pub(crate) fn compose_frames(
    seq: Sequence,
    angles: &Frames,
    displacements: &Frames,
    count: usize,
    unit: AngleUnit,
) -> Motions {
    let mut out = Motions::with_capacity(count);
    for n in 0..count {
        let a = angles.frame(n);
        let d = displacements.frame(n);
        let m = compose(
            seq,
            [
                unit.to_radians(a[0]),
                unit.to_radians(a[1]),
                unit.to_radians(a[2]),
            ],
            [d[0], d[1], d[2]],
        );
        out.push(&m.real, &m.translation());
    }
    out
}

/// Rigid motions from dual Euler angles: three screw motions about the axes of a sequence.
///
/// Parameters
/// ----------
/// seq : str
///     The sequence, scipy style: ``"ZYX"`` intrinsic (moving axes z, y', x'', the paper's),
///     ``"zyx"`` extrinsic (fixed axes); any of the 24 conventions.
/// angles : array_like, shape (N, 3) or (3,)
///     Rotations about the three axes, in the order the screws are applied; radians unless
///     ``degrees=True``.
/// translations : array_like, shape (N, 3) or (3,)
///     Translations along the same axes (the dual parts of the dual angles), in the caller's
///     length unit. A single frame broadcasts against ``N`` frames of the other argument.
/// degrees : bool, optional
///     Whether ``angles`` are in degrees.
///
/// Returns
/// -------
/// R : ndarray, shape (N, 3, 3) or (3, 3)
///     Rotation matrices, ``R[n, row, col]``, mapping moving-segment coordinates to fixed ones.
/// t : ndarray, shape (N, 3) or (3,)
///     Translations: ``x_F = R x_M + t``. Without a frame axis only if neither input had one.
///
/// Raises
/// ------
/// SequenceError
///     If ``seq`` is not one of the 24 conventions.
/// ShapeError
///     If an array has the wrong shape or no frames, or the frame counts differ.
/// NonFiniteError
///     If an input contains NaN or infinity.
/// TypeError
///     If an input is not an array of real numbers.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> R, t = dualeuler.compose("ZYX", [90.0, 0.0, 0.0], [2.0, 0.0, 0.0], degrees=True)
/// >>> np.round(t, 12).tolist()  # a screw of 2 along z moves the origin along z
/// [0.0, 0.0, 2.0]
/// >>> R, t = dualeuler.compose("ZYX", [[0.0, 0.0, 0.0]] * 4, [1.0, 2.0, 3.0])
/// >>> R.shape, t.shape
/// ((4, 3, 3), (4, 3))
#[pyfunction(name = "compose")]
#[pyo3(signature = (seq, angles, translations, *, degrees = false))]
pub(crate) fn compose_py<'py>(
    py: Python<'py>,
    seq: &str,
    angles: &Bound<'py, PyAny>,
    translations: &Bound<'py, PyAny>,
    degrees: bool,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let seq = sequence(seq)?;
    let angles = frames(angles, "angles", FrameShape::Vector)?;
    let translations = frames(translations, "translations", FrameShape::Vector)?;
    let (count, batched) = broadcast(&angles, &translations)?;
    let unit = AngleUnit::from_flag(degrees);
    let motions =
        py.detach(|| guarded(|| compose_frames(seq, &angles, &translations, count, unit)))?;
    motions.into_py(py, count, batched)
}

// ---------------------------------------------------------------------------------------------
// extract

/// The settings of one `extract` call.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) struct ExtractSettings {
    /// The unit of the returned angles.
    pub unit: AngleUnit,
    /// Keep angles continuous from frame to frame.
    pub continuous: bool,
    /// The core's options (the lock threshold).
    pub options: ExtractOptions<f64>,
    /// Tolerance on `‖RᵀR − I‖_F`.
    pub tolerance: f64,
}

/// The extraction of `count` frames as flat arrays.
#[derive(Clone, PartialEq, Debug)]
pub(crate) struct Extracted {
    /// `count × 3` rotation angles in the settings' unit.
    pub angles: Vec<f64>,
    /// `count × 3` translations along the screw axes.
    pub translations: Vec<f64>,
    /// `count` conditioning figures.
    pub conditioning: Vec<f64>,
    /// `count` lock flags.
    pub locked: Vec<bool>,
    /// `count × 3` unrepresentable parts of the translation.
    pub unrepresented: Vec<f64>,
}

/// The dual Euler angles of `count` frames `x ↦ R x + t` ([`dualeuler_core::extract_batch`]).
///
/// # Errors
/// [`BatchError`] for a frame that is not a rigid motion.
pub(crate) fn extract_frames(
    seq: Sequence,
    rotations: &Frames,
    translations: &Frames,
    count: usize,
    settings: &ExtractSettings,
) -> Result<Extracted, BatchError> {
    let rs: Vec<Matrix3<f64>> = (0..count).map(|n| rotations.matrix(n)).collect();
    let ts: Vec<Vector3<f64>> = (0..count).map(|n| translations.vector(n)).collect();
    let blank = extract(seq, &DualMatrix3::identity(), &settings.options);
    let mut out: Vec<DualEulerExtraction<f64>> = vec![blank; count];
    extract_batch(
        seq,
        &rs,
        &ts,
        &settings.options,
        settings.tolerance,
        settings.continuous,
        &mut out,
    )?;
    let unit = settings.unit;
    let mut e = Extracted {
        angles: Vec::with_capacity(3 * count),
        translations: Vec::with_capacity(3 * count),
        conditioning: Vec::with_capacity(count),
        locked: Vec::with_capacity(count),
        unrepresented: Vec::with_capacity(3 * count),
    };
    for x in &out {
        e.angles.extend(x.angles.angles().map(|a| unit.in_unit(a)));
        e.translations.extend(x.angles.displacements());
        e.conditioning.push(x.conditioning);
        e.locked.push(x.locked);
        e.unrepresented.extend(x.unrepresented.iter());
    }
    Ok(e)
}

/// The dual Euler angles of rigid motions, with conditioning and gimbal-lock flags.
///
/// Unpacks as ``angles, translations = extract(...)``. Pickles.
///
/// Attributes
/// ----------
/// sequence : str
///     The sequence the angles belong to.
/// angles : ndarray, shape (N, 3) or (3,)
///     Rotation angles in the order the screws are applied (radians unless the call had
///     ``degrees=True``).
/// translations : ndarray, shape (N, 3) or (3,)
///     Translations along the three screw axes (the dual parts).
/// conditioning : ndarray, shape (N,) or ()
///     ``|cos(beta)|`` (Tait-Bryan) or ``|sin(beta)|`` (proper Euler): 1 far from and 0 at
///     the gimbal lock; translations are amplified like ``1 / conditioning``.
/// locked : ndarray of bool, shape (N,) or ()
///     Frames whose conditioning fell below the lock threshold. There the third angle and
///     translation are 0, the first angle carries the combined rotation, the other two
///     translations are least squares, and ``unrepresented`` holds the rest.
/// unrepresented : ndarray, shape (N, 3) or (3,)
///     The part of ``t`` that the three screws cannot produce: zero unless locked.
///
/// Examples
/// --------
/// >>> import dualeuler
/// >>> R, t = dualeuler.compose("zxz", [[0.1, 0.5, 0.2]] * 2, [1.0, 2.0, 3.0])
/// >>> result = dualeuler.extract("zxz", R, t)
/// >>> result
/// Extraction(sequence='zxz', frames=2, locked=0)
/// >>> result.conditioning.round(6).tolist()  # |sin 0.5|
/// [0.479426, 0.479426]
/// >>> angles, translations = result
/// >>> translations.round(9).tolist()
/// [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]
#[pyclass(frozen, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct Extraction {
    sequence: String,
    angles: Py<PyArrayDyn<f64>>,
    translations: Py<PyArrayDyn<f64>>,
    conditioning: Py<PyArrayDyn<f64>>,
    locked: Py<PyArrayDyn<bool>>,
    unrepresented: Py<PyArrayDyn<f64>>,
}

#[pymethods]
impl Extraction {
    /// Builds a result from its arrays (used by pickle); the shapes must agree.
    #[new]
    #[pyo3(signature = (sequence, angles, translations, conditioning, locked, unrepresented))]
    fn new(
        sequence: &str,
        angles: Bound<'_, PyArrayDyn<f64>>,
        translations: Bound<'_, PyArrayDyn<f64>>,
        conditioning: Bound<'_, PyArrayDyn<f64>>,
        locked: Bound<'_, PyArrayDyn<bool>>,
        unrepresented: Bound<'_, PyArrayDyn<f64>>,
    ) -> PyResult<Self> {
        let seq = crate::convert::sequence(sequence)?;
        let lead = conditioning.shape().to_vec();
        let mut vector_shape = lead.clone();
        vector_shape.push(3);
        let consistent = lead.len() <= 1
            && locked.shape() == lead.as_slice()
            && [&angles, &translations, &unrepresented]
                .iter()
                .all(|a| a.shape() == vector_shape.as_slice());
        if !consistent {
            return Err(ShapeError::new_err(
                "Extraction arrays must have shapes (N, 3), (N, 3), (N,), (N,), (N, 3) \
                 or (3,), (3,), (), (), (3,)",
            ));
        }
        Ok(Self {
            sequence: seq.to_string(),
            angles: angles.unbind(),
            translations: translations.unbind(),
            conditioning: conditioning.unbind(),
            locked: locked.unbind(),
            unrepresented: unrepresented.unbind(),
        })
    }

    /// The sequence the angles belong to.
    #[getter]
    fn sequence(&self) -> &str {
        &self.sequence
    }

    /// Rotation angles, shape (N, 3) or (3,).
    #[getter]
    fn angles<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.angles.bind(py).clone()
    }

    /// Translations along the screw axes, shape (N, 3) or (3,).
    #[getter]
    fn translations<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.translations.bind(py).clone()
    }

    /// Conditioning figures, shape (N,) or ().
    #[getter]
    fn conditioning<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.conditioning.bind(py).clone()
    }

    /// Gimbal-lock flags, shape (N,) or ().
    #[getter]
    fn locked<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<bool>> {
        self.locked.bind(py).clone()
    }

    /// Unrepresentable parts of the translation, shape (N, 3) or (3,).
    #[getter]
    fn unrepresented<'py>(&self, py: Python<'py>) -> Array<'py> {
        self.unrepresented.bind(py).clone()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyTuple::new(py, [self.angles(py), self.translations(py)])?.try_iter()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let args = (
            this.sequence.clone(),
            this.angles(py),
            this.translations(py),
            this.conditioning(py),
            this.locked(py),
            this.unrepresented(py),
        );
        (slf.get_type(), args).into_pyobject(py)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let locked = self.locked.bind(py);
        let frames = locked.len();
        let count = locked.readonly().as_array().iter().filter(|&&l| l).count();
        if locked.ndim() == 0 {
            let flag = if count == 1 { "True" } else { "False" };
            format!(
                "Extraction(sequence='{}', single frame, locked={flag})",
                self.sequence
            )
        } else {
            format!(
                "Extraction(sequence='{}', frames={frames}, locked={count})",
                self.sequence
            )
        }
    }
}

/// Dual Euler angles of rigid motions ``x_F = R x_M + t``: the rotations about and translations
/// along the three screw axes of a sequence.
///
/// Parameters
/// ----------
/// seq : str
///     The sequence, scipy style (``"ZYX"`` intrinsic, ``"zyx"`` extrinsic).
/// R : array_like, shape (N, 3, 3) or (3, 3)
///     Rotation matrices ``R[n, row, col]``. Each must be orthogonal within ``tolerance`` on
///     ``||R^T R - I||_F`` with determinant +1; it is re-orthonormalised when not exact.
/// t : array_like, shape (N, 3) or (3,)
///     Translations, in the caller's length unit. A single frame broadcasts.
/// degrees : bool, optional
///     Return angles in degrees.
/// continuous : bool, optional
///     Keep angles continuous from frame to frame: of the two equivalent solutions and their
///     2 pi shifts, take the one nearest the previous frame's (the translations follow it).
/// lock_threshold : float, optional
///     Frames whose conditioning is below this are flagged as locked.
/// tolerance : float, optional
///     Tolerance on ``||R^T R - I||_F`` (default ``ORTHOGONALITY_TOLERANCE``).
///
/// Returns
/// -------
/// Extraction
///     ``.angles``, ``.translations``, ``.conditioning``, ``.locked``, ``.unrepresented``;
///     unpacks as ``angles, translations``. First and third angle in (-pi, pi], the middle in
///     [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper Euler), unless ``continuous``.
///
/// Raises
/// ------
/// SequenceError
///     If ``seq`` is not one of the 24 conventions.
/// RotationError
///     If a matrix is not a proper rotation within ``tolerance``.
/// ShapeError, NonFiniteError, TypeError
///     For wrong shapes, NaN or infinity, or a dtype that is not real.
///
/// Warns
/// -----
/// GimbalLockWarning
///     Once per call when any frame is locked; locked frames raise no exception.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> R, t = dualeuler.compose("ZYX", [0.3, -0.2, 0.1], [1.0, 2.0, 3.0])
/// >>> angles, translations = dualeuler.extract("ZYX", R, t)
/// >>> np.allclose(angles, [0.3, -0.2, 0.1]), np.allclose(translations, [1.0, 2.0, 3.0])
/// (True, True)
#[pyfunction(name = "extract")]
#[pyo3(signature = (
    seq, R, t, *, degrees = false, continuous = false,
    lock_threshold = default_lock_threshold(), tolerance = ORTHOGONALITY_TOLERANCE
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub(crate) fn extract_py<'py>(
    py: Python<'py>,
    seq: &str,
    R: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    degrees: bool,
    continuous: bool,
    lock_threshold: f64,
    tolerance: f64,
) -> PyResult<Extraction> {
    let seq = sequence(seq)?;
    let rotations = frames(R, "R", FrameShape::Matrix)?;
    let translations = frames(t, "t", FrameShape::Vector)?;
    let (count, batched) = broadcast(&rotations, &translations)?;
    let settings = ExtractSettings {
        unit: AngleUnit::from_flag(degrees),
        continuous,
        options: ExtractOptions {
            lock_threshold: non_negative(lock_threshold, "lock_threshold")?,
        },
        tolerance: non_negative(tolerance, "tolerance")?,
    };
    let e = py
        .detach(|| guarded(|| extract_frames(seq, &rotations, &translations, count, &settings)))?
        .map_err(|err| batch_error(&err, "R", rotations.batched))?;
    let locked_count = e.locked.iter().filter(|&&l| l).count();
    if locked_count > 0 {
        warn_locked(py, seq, &e, locked_count, settings.options.lock_threshold)?;
    }
    let vector = &FrameShape::Vector.dims();
    Extraction::new(
        &seq.to_string(),
        finite_array(py, "angles", e.angles, count, batched, vector)?,
        finite_array(py, "translations", e.translations, count, batched, vector)?,
        finite_array(py, "conditioning", e.conditioning, count, batched, &[])?,
        to_array(py, e.locked, count, batched, &[])?,
        finite_array(py, "unrepresented", e.unrepresented, count, batched, vector)?,
    )
}

/// Issues the one `GimbalLockWarning` of an `extract` call.
fn warn_locked(
    py: Python<'_>,
    seq: Sequence,
    e: &Extracted,
    locked_count: usize,
    threshold: f64,
) -> PyResult<()> {
    let first = e.locked.iter().position(|&l| l).unwrap_or(0);
    let message = format!(
        "{locked_count} of {} frames at the gimbal lock of {seq} (conditioning below {threshold:e}; \
         first at frame {first}): the third angle and translation are set to 0 there; \
         see .locked and .unrepresented",
        e.locked.len()
    );
    let message = CString::new(message).map_err(|err| PyValueError::new_err(err.to_string()))?;
    PyErr::warn(py, &py.get_type::<GimbalLockWarning>(), &message, 1)
}

// ---------------------------------------------------------------------------------------------
// dual_matrix, rigid_motion

/// The dual transformation matrices `R + ε [t]× R` of `count` frames (rotations checked and
/// re-orthonormalised within `tolerance`).
///
/// # Errors
/// The index and error of the first frame that is not a rigid motion.
pub(crate) fn dual_matrix_frames(
    rotations: &Frames,
    translations: &Frames,
    count: usize,
    tolerance: f64,
) -> Result<(Vec<f64>, Vec<f64>), (usize, CoreRotationError)> {
    let mut real = Vec::with_capacity(9 * count);
    let mut dual = Vec::with_capacity(9 * count);
    for n in 0..count {
        let m = DualMatrix3::try_from_rigid_motion(
            &rotations.matrix(n),
            &translations.vector(n),
            tolerance,
        )
        .map_err(|e| (n, e))?;
        write_rows(&m.real, &mut real);
        write_rows(&m.dual, &mut dual);
    }
    Ok((real, dual))
}

/// The dual transformation matrix ``R + eps S`` of rigid motions, ``S = [t]x R``.
///
/// Parameters
/// ----------
/// R : array_like, shape (N, 3, 3) or (3, 3)
///     Rotation matrices, orthogonal within ``tolerance``; re-orthonormalised when not exact.
/// t : array_like, shape (N, 3) or (3,)
///     Translations. A single frame broadcasts.
/// tolerance : float, optional
///     Tolerance on ``||R^T R - I||_F``.
///
/// Returns
/// -------
/// R : ndarray, shape (N, 3, 3) or (3, 3)
///     The real parts (the checked rotations).
/// S : ndarray, shape (N, 3, 3) or (3, 3)
///     The dual parts ``[t]x R``.
///
/// Raises
/// ------
/// RotationError, ShapeError, NonFiniteError, TypeError
///     As for ``extract``.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> R, S = dualeuler.dual_matrix(np.eye(3), [1.0, 2.0, 3.0])
/// >>> S.tolist()
/// [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]]
#[pyfunction(name = "dual_matrix")]
#[pyo3(signature = (R, t, *, tolerance = ORTHOGONALITY_TOLERANCE))]
#[allow(non_snake_case)]
pub(crate) fn dual_matrix_py<'py>(
    py: Python<'py>,
    R: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    tolerance: f64,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let rotations = frames(R, "R", FrameShape::Matrix)?;
    let translations = frames(t, "t", FrameShape::Vector)?;
    let (count, batched) = broadcast(&rotations, &translations)?;
    let tolerance = non_negative(tolerance, "tolerance")?;
    let (real, dual) = py
        .detach(|| guarded(|| dual_matrix_frames(&rotations, &translations, count, tolerance)))?
        .map_err(|(n, e)| frame_error(&e, "R", n, rotations.batched))?;
    let matrix = &FrameShape::Matrix.dims();
    Ok((
        finite_array(py, "R", real, count, batched, matrix)?,
        finite_array(py, "S", dual, count, batched, matrix)?,
    ))
}

/// The rigid motions of `count` arbitrary dual matrices `(R, S)`, projected onto the nearest
/// proper dual rotations ([`DualMatrix3::project`]).
pub(crate) fn rigid_motion_frames(real: &Frames, dual: &Frames, count: usize) -> Motions {
    let mut out = Motions::with_capacity(count);
    for n in 0..count {
        let m = DualMatrix3::from_real_and_dual(real.matrix(n), dual.matrix(n)).project();
        out.push(&m.real, &m.translation());
    }
    out
}

/// The rigid motion of a dual matrix ``R + eps S``, projected onto the nearest proper dual
/// rotation.
///
/// ``R`` goes to the nearest proper rotation ``Rp`` (SVD with a reflection guard), then ``S``
/// to the nearest ``[t]x Rp``, which is ``t = vee(S Rp^T)``. Any finite input is accepted, so
/// this also cleans up measured or averaged dual matrices.
///
/// Parameters
/// ----------
/// R : array_like, shape (N, 3, 3) or (3, 3)
///     Real parts.
/// S : array_like, shape (N, 3, 3) or (3, 3)
///     Dual parts. A single frame broadcasts.
///
/// Returns
/// -------
/// R : ndarray, shape (N, 3, 3) or (3, 3)
///     Proper rotations.
/// t : ndarray, shape (N, 3) or (3,)
///     Translations.
///
/// Raises
/// ------
/// ShapeError, NonFiniteError, TypeError
///     For wrong shapes, NaN or infinity, or a dtype that is not real.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> R, S = dualeuler.dual_matrix(np.eye(3), [1.0, 2.0, 3.0])
/// >>> R2, t = dualeuler.rigid_motion(R, S)
/// >>> t.tolist()
/// [1.0, 2.0, 3.0]
#[pyfunction(name = "rigid_motion")]
#[pyo3(signature = (R, S))]
#[allow(non_snake_case)]
pub(crate) fn rigid_motion_py<'py>(
    py: Python<'py>,
    R: &Bound<'py, PyAny>,
    S: &Bound<'py, PyAny>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let real = frames(R, "R", FrameShape::Matrix)?;
    let dual = frames(S, "S", FrameShape::Matrix)?;
    let (count, batched) = broadcast(&real, &dual)?;
    let motions = py.detach(|| guarded(|| rigid_motion_frames(&real, &dual, count)))?;
    motions.into_py(py, count, batched)
}

// ---------------------------------------------------------------------------------------------
// screw_axis

/// The screw axes of `count` frames as flat arrays.
#[derive(Clone, PartialEq, Debug)]
pub(crate) struct Screws {
    /// `count × 3` unit directions.
    pub direction: Vec<f64>,
    /// `count × 3` points of the axes nearest the origin.
    pub point: Vec<f64>,
    /// `count` rotation angles in [0, π] (in the unit asked for).
    pub angle: Vec<f64>,
    /// `count` translations along the axes.
    pub translation: Vec<f64>,
    /// `count` pitches (translation per unit angle), `inf` without rotation.
    pub pitch: Vec<f64>,
}

/// The screw axes (Chasles) of `count` frames ([`ScrewMotion::from_rigid_motion`]).
///
/// # Errors
/// The index and error of the first frame that is not a rigid motion.
pub(crate) fn screw_frames(
    rotations: &Frames,
    translations: &Frames,
    count: usize,
    tolerance: f64,
    unit: AngleUnit,
) -> Result<Screws, (usize, CoreRotationError)> {
    let mut s = Screws {
        direction: Vec::with_capacity(3 * count),
        point: Vec::with_capacity(3 * count),
        angle: Vec::with_capacity(count),
        translation: Vec::with_capacity(count),
        pitch: Vec::with_capacity(count),
    };
    for n in 0..count {
        let r = validate_rotation(&rotations.matrix(n), tolerance).map_err(|e| (n, e))?;
        let screw = ScrewMotion::from_rigid_motion(&r, &translations.vector(n));
        s.direction.extend(screw.direction.iter());
        s.point.extend(screw.point_on_axis().coords.iter());
        s.angle.push(unit.in_unit(screw.angle.real));
        s.translation.push(screw.angle.dual);
        // pitch d/θ per radian becomes d/θ per degree by the inverse unit factor
        s.pitch.push(
            screw
                .pitch()
                .map_or(f64::INFINITY, |p| p / unit.in_unit(1.0)),
        );
    }
    Ok(s)
}

/// The screw (helical) axis of rigid motions (Chasles' theorem).
///
/// Parameters
/// ----------
/// R : array_like, shape (N, 3, 3) or (3, 3)
///     Rotation matrices, orthogonal within ``tolerance``.
/// t : array_like, shape (N, 3) or (3,)
///     Translations. A single frame broadcasts.
/// degrees : bool, optional
///     Return angles in degrees (and pitches per degree).
/// tolerance : float, optional
///     Tolerance on ``||R^T R - I||_F``.
///
/// Returns
/// -------
/// direction : ndarray, shape (N, 3) or (3,)
///     Unit direction of the axis; the rotation is right-handed about it.
/// point : ndarray, shape (N, 3) or (3,)
///     The point of the axis nearest the origin.
/// angle : ndarray, shape (N,) or ()
///     Rotation about the axis, in [0, pi] (radians unless ``degrees=True``).
/// translation : ndarray, shape (N,) or ()
///     Translation along the axis.
/// pitch : ndarray, shape (N,) or ()
///     ``translation / angle``. For a pure translation (rotation below about 1.5e-8 rad) and
///     for no motion it is ``inf``: then ``direction`` is the translation's direction (``e_z``
///     for no motion) and ``point`` the origin.
///
/// Raises
/// ------
/// RotationError, ShapeError, NonFiniteError, TypeError
///     As for ``extract``.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import dualeuler
/// >>> R, t = dualeuler.compose("ZYX", [np.pi / 2, 0.0, 0.0], [3.0, 0.0, 0.0])
/// >>> direction, point, angle, translation, pitch = dualeuler.screw_axis(R, t)
/// >>> np.round(direction, 12).tolist(), round(float(angle), 12), round(float(translation), 12)
/// ([0.0, 0.0, 1.0], 1.570796326795, 3.0)
#[pyfunction(name = "screw_axis")]
#[pyo3(signature = (R, t, *, degrees = false, tolerance = ORTHOGONALITY_TOLERANCE))]
#[allow(non_snake_case, clippy::type_complexity)]
pub(crate) fn screw_axis_py<'py>(
    py: Python<'py>,
    R: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    degrees: bool,
    tolerance: f64,
) -> PyResult<(Array<'py>, Array<'py>, Array<'py>, Array<'py>, Array<'py>)> {
    let rotations = frames(R, "R", FrameShape::Matrix)?;
    let translations = frames(t, "t", FrameShape::Vector)?;
    let (count, batched) = broadcast(&rotations, &translations)?;
    let tolerance = non_negative(tolerance, "tolerance")?;
    let unit = AngleUnit::from_flag(degrees);
    let s = py
        .detach(|| guarded(|| screw_frames(&rotations, &translations, count, tolerance, unit)))?
        .map_err(|(n, e)| frame_error(&e, "R", n, rotations.batched))?;
    let vector = &FrameShape::Vector.dims();
    Ok((
        finite_array(py, "direction", s.direction, count, batched, vector)?,
        finite_array(py, "point", s.point, count, batched, vector)?,
        finite_array(py, "angle", s.angle, count, batched, &[])?,
        finite_array(py, "translation", s.translation, count, batched, &[])?,
        to_array(py, s.pitch, count, batched, &[])?,
    ))
}
