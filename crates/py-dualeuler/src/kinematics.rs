//! `compose`, `dual_matrix`, `rigid_motion` and `screw_axis` (`extract` is in
//! [`crate::extraction`]).
//!
//! Each `*_py` function converts its arguments ([`crate::convert`]), releases the interpreter
//! and calls a pure Rust function on owned frames defined beside it, which in turn only loops
//! over frames calling `dualeuler-core`. No maths here beyond unit conversion.

use dualeuler_core::{
    DualMatrix3, ORTHOGONALITY_TOLERANCE, RotationError as CoreRotationError, ScrewMotion,
    Sequence, compose, validate_rotation,
};
use nalgebra::{Matrix3, Vector3};
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::convert::{
    AngleUnit, FrameShape, Frames, broadcast, finite_array, frames, motion_args, non_negative,
    sequence, to_array, write_rows,
};
use crate::error::{frame_error, guarded};

/// A float64 numpy array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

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
    let (count, batched) = broadcast(&angles.axis, &translations.axis)?;
    let unit = AngleUnit::from_flag(degrees);
    let motions =
        py.detach(|| guarded(|| compose_frames(seq, &angles, &translations, count, unit)))?;
    motions.into_py(py, count, batched)
}

// ---------------------------------------------------------------------------------------------
// dual_matrix, rigid_motion

/// `per_frame(rotations, translations, count, tolerance)` over the rigid motions of the
/// arguments `R` and `t`, detached, with the common frame count and whether the results have a
/// frame axis. A frame that is not a rigid motion raises its error naming `R[n]`.
///
/// # Errors
/// Those of the conversions, `ValueError` for a bad `tolerance`, the frame's error.
fn per_motion<T: Send>(
    py: Python<'_>,
    r: &Bound<'_, PyAny>,
    t: &Bound<'_, PyAny>,
    tolerance: f64,
    per_frame: impl FnOnce(&Frames, &Frames, usize, f64) -> Result<T, (usize, CoreRotationError)> + Send,
) -> PyResult<(T, usize, bool)> {
    let args = motion_args(r, t, frames)?;
    let tolerance = non_negative(tolerance, "tolerance")?;
    let result = py
        .detach(|| {
            guarded(|| per_frame(&args.rotations, &args.translations, args.count, tolerance))
        })?
        .map_err(|(n, e)| frame_error(&e, "R", n, args.rotations.axis.batched))?;
    Ok((result, args.count, args.batched))
}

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
    let ((real, dual), count, batched) = per_motion(py, R, t, tolerance, dual_matrix_frames)?;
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
    let (count, batched) = broadcast(&real.axis, &dual.axis)?;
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
    let unit = AngleUnit::from_flag(degrees);
    let (s, count, batched) = per_motion(py, R, t, tolerance, |r, t, count, tolerance| {
        screw_frames(r, t, count, tolerance, unit)
    })?;
    let vector = &FrameShape::Vector.dims();
    Ok((
        finite_array(py, "direction", s.direction, count, batched, vector)?,
        finite_array(py, "point", s.point, count, batched, vector)?,
        finite_array(py, "angle", s.angle, count, batched, &[])?,
        finite_array(py, "translation", s.translation, count, batched, &[])?,
        to_array(py, s.pitch, count, batched, &[])?,
    ))
}
