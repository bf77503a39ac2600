//! `extract` and its result class `Extraction`, and the machinery that `dual_euler_angles`
//! shares with it: results are written frame by frame straight into preallocated numpy arrays
//! ([`ExtractionOut`]), with no intermediate buffers.
//!
//! Each frame goes through `dualeuler_core::extract_each` (validation, re-orthonormalisation,
//! the extraction with dual entries made on demand); the continuity option is the core's
//! `Continuity`, one state across the chunks of a call.

use std::ffi::CString;

use dualeuler_core::{
    BatchError, Continuity, DualEulerExtraction, ExtractOptions, ORTHOGONALITY_TOLERANCE,
    RotationError as CoreRotationError, Sequence, extract_each_continuing,
};
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{
    AngleUnit, Borrowed, MotionArgs, borrow, flag_field, lead_field, matrix_from_rows, motion_args,
    non_negative, not_contiguous, output, output_to_fill, real_field, sequence,
};
use crate::error::{GimbalLockWarning, NonFiniteError, batch_error, guarded};
use crate::protocols::{pickles_as, unpacks_as};

/// A float64 numpy array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The default `lock_threshold`: the core's default.
pub(crate) fn default_lock_threshold() -> f64 {
    ExtractOptions::<f64>::default().lock_threshold
}

/// The settings of one extraction call.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) struct ExtractSettings {
    /// The sequence.
    pub seq: Sequence,
    /// The unit of the returned angles.
    pub unit: AngleUnit,
    /// The core's options: the lock threshold, the tolerance on `‖RᵀR − I‖_F`, continuity.
    pub options: ExtractOptions<f64>,
}

impl ExtractSettings {
    /// The checked settings of the keyword arguments.
    ///
    /// # Errors
    /// `SequenceError` for a bad `seq`, `ValueError` for a negative or non-finite threshold or
    /// tolerance.
    pub(crate) fn new(
        seq: &str,
        degrees: bool,
        continuous: bool,
        lock_threshold: f64,
        tolerance: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            seq: sequence(seq)?,
            unit: AngleUnit::from_flag(degrees),
            options: ExtractOptions {
                lock_threshold: non_negative(lock_threshold, "lock_threshold")?,
                tolerance: non_negative(tolerance, "tolerance")?,
                continuous,
            },
        })
    }
}

/// The number of frames the batch loops hand to the core at a time (stack buffers of this
/// many rotations: the core's `extract_each` then runs its sequence-specialised loop over them).
pub(crate) const CHUNK: usize = 256;

/// The numpy arrays of an `Extraction` under construction.
#[derive(Debug)]
pub(crate) struct ExtractionArrays<'py> {
    pub(crate) angles: Array<'py>,
    pub(crate) translations: Array<'py>,
    pub(crate) conditioning: Array<'py>,
    pub(crate) locked: Bound<'py, PyArrayDyn<bool>>,
    pub(crate) unrepresented: Array<'py>,
    pub(crate) valid: Bound<'py, PyArrayDyn<bool>>,
}

/// What a call wrote, beyond the arrays: for the overflow error and the lock warning.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Written {
    /// The first valid frame with a non-finite result (an overflow), if any.
    overflow: Option<usize>,
    /// How many frames are locked.
    locked: usize,
    /// The first locked frame (0 when none is).
    first_locked: usize,
}

impl Written {
    /// # Errors
    /// `NonFiniteError` naming the first frame whose results overflowed.
    pub(crate) fn check_overflow(&self) -> PyResult<()> {
        match self.overflow {
            None => Ok(()),
            Some(n) => Err(NonFiniteError::new_err(format!(
                "the result is not finite at frame {n}: the inputs are too large (overflow)"
            ))),
        }
    }
}

/// Mutable views of [`ExtractionArrays`], written frame by frame while detached, with the
/// call's continuity state and counts (so no second pass over the outputs).
#[derive(Debug)]
pub(crate) struct ExtractionOut<'a> {
    angles: &'a mut [f64],
    translations: &'a mut [f64],
    conditioning: &'a mut [f64],
    locked: &'a mut [bool],
    unrepresented: &'a mut [f64],
    valid: &'a mut [bool],
    settings: ExtractSettings,
    continuity: Continuity<f64>,
    /// The sum of every value [`Self::put`] wrote: finite unless one of them is not (an
    /// overflow) or, rarely, the sum alone overflowed; [`Self::written`] then looks frame by
    /// frame. One addition per frame instead of a test per value.
    total: f64,
    locked_count: usize,
    first_locked: usize,
}

impl ExtractionOut<'_> {
    /// The extractions of frames `first + i`, the motions `x ↦ rotations[i] x +
    /// translations[i]` (one `extract_each` call), after the continuity step, written into
    /// the arrays.
    ///
    /// # Errors
    /// [`BatchError::Frame`] with the frame's index (`first + i`) when it is not a rigid motion.
    pub(crate) fn extract(
        &mut self,
        first: usize,
        rotations: &[Matrix3<f64>],
        translations: &[Vector3<f64>],
    ) -> Result<(), BatchError> {
        let settings = self.settings;
        // continuity across the chunks of a call: the call's state (a copy while `put` holds
        // the views), not the core's per call
        let mut continuity = self.continuity;
        let result = extract_each_continuing(
            settings.seq,
            rotations,
            translations,
            &settings.options,
            &mut continuity,
            |i, e| self.put(first + i, &e),
        );
        self.continuity = continuity;
        result.map_err(|err| match err {
            BatchError::Frame { index, error } => BatchError::Frame {
                index: first + index,
                error,
            },
            other @ BatchError::LengthMismatch { .. } => other,
        })
    }

    /// Writes the result of frame `n` (after the continuity step).
    #[inline(always)]
    pub(crate) fn put(&mut self, n: usize, e: &DualEulerExtraction<f64>) {
        let unrepresented = e.locked.then_some(&e.unrepresented);
        let (angles, displacements) = (e.angles.angles(), e.angles.displacements());
        self.put_parts(n, angles, displacements, e.conditioning, unrepresented);
    }

    /// Writes frame `n`'s angles (radians, converted to the unit), translations, conditioning
    /// and, for a locked frame, its unrepresented translation. The arrays start zero-filled
    /// (`numpy.zeros`, whose pages the kernel maps lazily), so the zeros of `unrepresented`
    /// and the False of `locked` are not written: untouched pages cost no page fault.
    #[inline(always)]
    pub(crate) fn put_parts(
        &mut self,
        n: usize,
        angles: [f64; 3],
        translations: [f64; 3],
        conditioning: f64,
        locked: Option<&Vector3<f64>>,
    ) {
        let unit = self.settings.unit;
        let a = angles.map(|x| unit.in_unit(x));
        let d = translations;
        self.angles[3 * n..3 * n + 3].copy_from_slice(&a);
        self.translations[3 * n..3 * n + 3].copy_from_slice(&d);
        self.conditioning[n] = conditioning;
        self.valid[n] = true;
        self.total += (a[0] + a[1] + a[2]) + (d[0] + d[1] + d[2]) + conditioning;
        if let Some(unrepresented) = locked {
            self.put_locked(n, unrepresented);
        }
    }

    /// The lock flag and the unrepresented translation of a locked frame `n`.
    fn put_locked(&mut self, n: usize, unrepresented: &Vector3<f64>) {
        self.locked[n] = true;
        self.unrepresented[3 * n..3 * n + 3].copy_from_slice(unrepresented.as_slice());
        self.total += unrepresented.sum();
        if self.locked_count == 0 {
            self.first_locked = n;
        }
        self.locked_count += 1;
    }

    /// Marks frame `n` as without a result: NaN outputs, not locked, not valid.
    pub(crate) fn put_invalid(&mut self, n: usize) {
        self.angles[3 * n..3 * n + 3].fill(f64::NAN);
        self.translations[3 * n..3 * n + 3].fill(f64::NAN);
        self.unrepresented[3 * n..3 * n + 3].fill(f64::NAN);
        self.conditioning[n] = f64::NAN;
        self.locked[n] = false;
        self.valid[n] = false;
    }

    /// The counts of the call, with the first valid frame whose results are not all finite
    /// (searched only when the running total says there may be one).
    fn written(&self) -> Written {
        let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
        let overflow = if self.total.is_finite() {
            None
        } else {
            (0..self.valid.len()).find(|&n| {
                let v = 3 * n..3 * n + 3;
                self.valid[n]
                    && !(self.conditioning[n].is_finite()
                        && finite(&self.angles[v.clone()])
                        && finite(&self.translations[v.clone()])
                        && finite(&self.unrepresented[v]))
            })
        };
        Written {
            overflow,
            locked: self.locked_count,
            first_locked: self.first_locked,
        }
    }
}

impl<'py> ExtractionArrays<'py> {
    /// Arrays for `count` frames (frame axis only when `batched`): `locked` and
    /// `unrepresented` zero-filled (only locked frames write them), the others written for
    /// every frame by [`ExtractionOut::put`] or [`ExtractionOut::put_invalid`].
    ///
    /// # Errors
    /// Only if numpy fails to allocate.
    pub(crate) fn new(py: Python<'py>, count: usize, batched: bool) -> PyResult<Self> {
        Ok(Self {
            angles: output_to_fill(py, count, batched, &[3])?,
            translations: output_to_fill(py, count, batched, &[3])?,
            conditioning: output_to_fill(py, count, batched, &[])?,
            locked: output(py, count, batched, &[]),
            unrepresented: output(py, count, batched, &[3]),
            valid: output_to_fill(py, count, batched, &[])?,
        })
    }

    /// Runs `f` on mutable views of the arrays while detached from the interpreter (the
    /// views are plain slices; the numpy borrow flags are held meanwhile).
    ///
    /// # Errors
    /// A `RuntimeError` for a panic inside `f` (see [`guarded`]); `f`'s own result otherwise.
    pub(crate) fn fill<R: Send>(
        &self,
        settings: &ExtractSettings,
        f: impl FnOnce(&mut ExtractionOut<'_>) -> R + Send,
    ) -> PyResult<(R, Written)> {
        let py = self.angles.py();
        let mut angles = self.angles.readwrite();
        let mut translations = self.translations.readwrite();
        let mut conditioning = self.conditioning.readwrite();
        let mut locked = self.locked.readwrite();
        let mut unrepresented = self.unrepresented.readwrite();
        let mut valid = self.valid.readwrite();
        let mut out = ExtractionOut {
            angles: angles.as_slice_mut().map_err(not_contiguous)?,
            translations: translations.as_slice_mut().map_err(not_contiguous)?,
            conditioning: conditioning.as_slice_mut().map_err(not_contiguous)?,
            locked: locked.as_slice_mut().map_err(not_contiguous)?,
            unrepresented: unrepresented.as_slice_mut().map_err(not_contiguous)?,
            valid: valid.as_slice_mut().map_err(not_contiguous)?,
            settings: *settings,
            continuity: Continuity::new(settings.options.continuous),
            total: 0.0,
            locked_count: 0,
            first_locked: 0,
        };
        py.detach(|| guarded(|| (f(&mut out), out.written())))
    }

    /// The `Extraction` of `seq`, after the overflow check and the one `GimbalLockWarning`.
    ///
    /// # Errors
    /// `NonFiniteError` naming the first frame that overflowed; an exception raised by the
    /// warning filter.
    pub(crate) fn finish(
        self,
        settings: &ExtractSettings,
        written: Written,
    ) -> PyResult<Extraction> {
        let py = self.angles.py();
        written.check_overflow()?;
        if written.locked > 0 {
            warn_locked(py, settings, self.locked.len(), &written)?;
        }
        Ok(Extraction {
            sequence: settings.seq.to_string(),
            angles: self.angles.unbind(),
            translations: self.translations.unbind(),
            conditioning: self.conditioning.unbind(),
            locked: self.locked.unbind(),
            unrepresented: self.unrepresented.unbind(),
            valid: self.valid.unbind(),
        })
    }
}

/// Issues the one `GimbalLockWarning` of a call.
fn warn_locked(
    py: Python<'_>,
    settings: &ExtractSettings,
    frames: usize,
    written: &Written,
) -> PyResult<()> {
    let message = format!(
        "{} of {frames} frames at the gimbal lock of {} (conditioning below {:e}; \
         first at frame {}): the third angle and translation are set to 0 there; \
         see .locked and .unrepresented",
        written.locked, settings.seq, settings.options.lock_threshold, written.first_locked
    );
    let message = CString::new(message).map_err(|err| PyValueError::new_err(err.to_string()))?;
    PyErr::warn(py, &py.get_type::<GimbalLockWarning>(), &message, 1)
}

/// The dual Euler angles of `count` frames `x ↦ Rₙ x + tₙ`, written into `out`; a single
/// frame of either input broadcasts. The C-order rotations are read [`CHUNK`] frames at a time
/// into a stack buffer of nalgebra matrices (the storage-order crossing); the translations are
/// used in place unless one broadcasts.
///
/// # Errors
/// [`BatchError::Frame`] for the first frame that is not a rigid motion.
pub(crate) fn extract_frames(
    rotations: &[f64],
    translations: &[Vector3<f64>],
    count: usize,
    out: &mut ExtractionOut<'_>,
) -> Result<(), BatchError> {
    let (rows, _) = rotations.as_chunks::<9>();
    let single_t = (translations.len() == 1).then(|| [translations[0]; CHUNK]);
    let mut r_buffer = [Matrix3::zeros(); CHUNK];
    if let [single] = rows {
        r_buffer.fill(matrix_from_rows(single));
    }
    for first in (0..count).step_by(CHUNK) {
        let k = CHUNK.min(count - first);
        if rows.len() > 1 {
            for (r, frame) in r_buffer[..k].iter_mut().zip(&rows[first..first + k]) {
                *r = matrix_from_rows(frame);
            }
        }
        let t = match &single_t {
            Some(t) => &t[..k],
            None => &translations[first..first + k],
        };
        out.extract(first, &r_buffer[..k], t)?;
    }
    Ok(())
}

/// The Python exception of a failed extraction: a non-finite frame names the input (`R` or
/// `t`) that holds the NaN or infinity.
pub(crate) fn extraction_error(
    err: &BatchError,
    rotations: &Borrowed<'_>,
    translations: &Borrowed<'_>,
) -> PyErr {
    if let BatchError::Frame {
        index,
        error: CoreRotationError::NotFinite,
    } = *err
    {
        let t_finite = translations
            .vectors()
            .ok()
            .and_then(|t| {
                t.get(if translations.axis.count == 1 {
                    0
                } else {
                    index
                })
            })
            .is_some_and(|t| t.iter().all(|x| x.is_finite()));
        if !t_finite {
            let at = if translations.axis.batched {
                format!(" (frame {index})")
            } else {
                String::new()
            };
            return NonFiniteError::new_err(format!("t contains NaN or infinity{at}"));
        }
        let at = if rotations.axis.batched {
            format!(" (frame {index})")
        } else {
            String::new()
        };
        return NonFiniteError::new_err(format!("R contains NaN or infinity{at}"));
    }
    batch_error(err, "R", rotations.axis.batched)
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
/// valid : ndarray of bool, shape (N,) or ()
///     Whether the frame has a result: always True from ``extract``; from
///     ``dual_euler_angles`` False for frames whose markers could not be fitted (their other
///     outputs are NaN, ``locked`` False).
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
#[pyclass(frozen, get_all, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct Extraction {
    /// The sequence the angles belong to.
    sequence: String,
    /// Rotation angles, shape (N, 3) or (3,).
    angles: Py<PyArrayDyn<f64>>,
    /// Translations along the screw axes, shape (N, 3) or (3,).
    translations: Py<PyArrayDyn<f64>>,
    /// Conditioning figures, shape (N,) or ().
    conditioning: Py<PyArrayDyn<f64>>,
    /// Gimbal-lock flags, shape (N,) or ().
    locked: Py<PyArrayDyn<bool>>,
    /// Unrepresentable parts of the translation, shape (N, 3) or (3,).
    unrepresented: Py<PyArrayDyn<f64>>,
    /// Whether each frame has a result, shape (N,) or ().
    valid: Py<PyArrayDyn<bool>>,
}

unpacks_as!(Extraction: angles, translations);
pickles_as!(Extraction: sequence, angles, translations, conditioning, locked, unrepresented, valid);

#[pymethods]
impl Extraction {
    /// Builds a result from its arrays (used by pickle); the shapes must agree. Without
    /// ``valid`` every frame is valid.
    #[new]
    #[pyo3(signature = (sequence, angles, translations, conditioning, locked, unrepresented, valid = None))]
    fn new(
        sequence: &str,
        angles: &Bound<'_, PyAny>,
        translations: &Bound<'_, PyAny>,
        conditioning: &Bound<'_, PyAny>,
        locked: &Bound<'_, PyAny>,
        unrepresented: &Bound<'_, PyAny>,
        valid: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let py = angles.py();
        let seq = crate::convert::sequence(sequence)?;
        let conditioning = lead_field(conditioning, "conditioning")?;
        let lead = conditioning.shape().to_vec();
        let vectors = [lead.as_slice(), &[3]].concat();
        let angles = real_field(angles, "angles", Some(&vectors))?;
        let translations = real_field(translations, "translations", Some(&vectors))?;
        let unrepresented = real_field(unrepresented, "unrepresented", Some(&vectors))?;
        let locked = flag_field(locked, "locked", &lead)?;
        let valid = match valid {
            Some(v) => flag_field(v, "valid", &lead)?,
            None => {
                let v = output::<bool>(py, lead.iter().product(), !lead.is_empty(), &[]);
                v.call_method1("fill", (true,))?;
                v
            }
        };
        Ok(Self {
            sequence: seq.to_string(),
            angles: angles.unbind(),
            translations: translations.unbind(),
            conditioning: conditioning.unbind(),
            locked: locked.unbind(),
            unrepresented: unrepresented.unbind(),
            valid: valid.unbind(),
        })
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
///     Default False. Keep angles continuous from frame to frame: of the two equivalent solutions and their
///     2 pi shifts, take the one nearest the previous frame's (the translations follow it).
/// lock_threshold : float, optional
///     Frames whose conditioning is below this are flagged as locked.
/// tolerance : float, optional
///     Tolerance on ``||R^T R - I||_F`` (default ``ORTHOGONALITY_TOLERANCE``).
///
/// Returns
/// -------
/// Extraction
///     ``.angles``, ``.translations``, ``.conditioning``, ``.locked``, ``.unrepresented``,
///     ``.valid``;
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
    let settings = ExtractSettings::new(seq, degrees, continuous, lock_threshold, tolerance)?;
    let MotionArgs {
        rotations,
        translations,
        count,
        batched,
    } = motion_args(R, t, borrow)?;
    let arrays = ExtractionArrays::new(py, count, batched)?;
    let (r, v) = (rotations.values()?, translations.vectors()?);
    let (result, written) = arrays.fill(&settings, |out| extract_frames(r, v, count, out))?;
    result.map_err(|err| extraction_error(&err, &rotations, &translations))?;
    arrays.finish(&settings, written)
}
