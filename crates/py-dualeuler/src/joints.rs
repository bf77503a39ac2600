//! Joints from Python: `segment_frame`, `track` and their result class `Frames`;
//! `joint_angles` (`JointAngles`) and `jcs` (`Jcs`). Thin wrappers of the root library's
//! `frames`, `track`, `convention`, `joint` and `jcs` modules: arguments are converted with
//! [`crate::convert`], the Rust functions run detached, and the results go back as numpy
//! arrays. A segment is a `Frames` or any `(R, o)` pair, `(N, 3, 3)`/`(N, 3)` or one frame
//! `(3, 3)`/`(3,)`; NaN marks an invalid frame.

use std::ffi::CString;

use dualeuler::anatomy::Side;
use dualeuler::convention::Convention;
use dualeuler::estimator::Estimator;
use dualeuler::frames::{self, FrameSeries, NEARLY_PARALLEL_SINE};
use dualeuler::jcs::JcsError;
use dualeuler::joint::{
    AMPLIFICATION_LIMIT, JointError, JointOptions, broadcast_len, is_amplified, joint_angles_each,
};
use dualeuler_core::{Axis, ExtractOptions};
use nalgebra::{Matrix3, Vector3};
use numpy::PyArrayDyn;
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use pyo3::{create_exception, intern};

use crate::convert::{
    AngleUnit, Borrowed, FrameShape, Layout, Nan, borrow_with, broadcast, check_values,
    frames_with, matrix_from_rows, non_negative, real_array, to_array, write_rows,
};
use crate::error::{DualEulerError, FitError, ShapeError, ToPyErr, guarded};
use crate::extraction::{ExtractSettings, ExtractionArrays, default_lock_threshold};
use crate::protocols::unpacks_as;

create_exception!(
    dualeuler._core,
    ConventionError,
    DualEulerError,
    "A convention is neither one of the 24 sequences nor a named preset, or a side is not 'left' or 'right'."
);
create_exception!(
    dualeuler._core,
    FrameError,
    DualEulerError,
    "Segment frames cannot be defined: not exactly one axis and one plane containing it, or bad JCS axes."
);
create_exception!(
    dualeuler._core,
    NearlyParallelWarning,
    PyUserWarning,
    "Issued once per segment_frame call when frames were built from nearly parallel vectors (they are flagged)."
);
create_exception!(
    dualeuler._core,
    TranslationAmplifiedWarning,
    PyUserWarning,
    "Issued once per joint_angles call when translations are amplified beyond AMPLIFICATION_LIMIT (1/conditioning) near the dual gimbal lock."
);

type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// Segment frames: ``rotation`` (N, 3, 3) (the axes as columns), ``origin`` (N, 3), ``valid``
/// (N,), ``nearly_parallel`` (N,) and, for ``track``, the fit's ``rms`` (N,) (else None);
/// unpacks as ``R, o``.
#[pyclass(frozen, get_all, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct Frames {
    rotation: Py<PyArrayDyn<f64>>,
    origin: Py<PyArrayDyn<f64>>,
    valid: Py<PyArrayDyn<bool>>,
    nearly_parallel: Py<PyArrayDyn<bool>>,
    rms: Option<Py<PyArrayDyn<f64>>>,
}

unpacks_as!(Frames: rotation, origin);

#[pymethods]
impl Frames {
    fn __len__(&self, py: Python<'_>) -> usize {
        self.valid.bind(py).len().unwrap_or(1)
    }

    /// Frame ``k`` (negative counts from the end) as a one-frame ``Frames``: ``rotation``
    /// (3, 3), ``origin`` (3,), 0-d ``valid``, ``nearly_parallel`` and ``rms``; e.g. a static
    /// frame to pass as ``track``'s ``anatomical``.
    fn __getitem__(&self, py: Python<'_>, k: isize) -> PyResult<Self> {
        Ok(Self {
            rotation: row(self.rotation.bind(py), k)?,
            origin: row(self.origin.bind(py), k)?,
            valid: row(self.valid.bind(py), k)?,
            nearly_parallel: row(self.nearly_parallel.bind(py), k)?,
            rms: self.rms.as_ref().map(|r| row(r.bind(py), k)).transpose()?,
        })
    }
}

/// `a[k, ...]`: frame `k` of a per-frame array, without the frame axis.
fn row<T: numpy::Element>(a: &Bound<'_, PyArrayDyn<T>>, k: isize) -> PyResult<Py<PyArrayDyn<T>>> {
    let item = a.get_item((k, a.py().Ellipsis()))?;
    Ok(item.cast_into::<PyArrayDyn<T>>()?.unbind())
}

impl Frames {
    /// The Python result of Rust frames, with the frame axis when `batched`.
    pub(crate) fn of(
        py: Python<'_>,
        f: &frames::Frames,
        batched: bool,
        rms: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let n = f.len();
        let mut rows = Vec::with_capacity(9 * n);
        f.rotation.iter().for_each(|r| write_rows(r, &mut rows));
        let origin = f.origin.iter().flat_map(|o| o.iter().copied()).collect();
        Ok(Self {
            rotation: to_array(py, rows, n, batched, &[3, 3])?.unbind(),
            origin: to_array(py, origin, n, batched, &[3])?.unbind(),
            valid: to_array(py, f.valid.clone(), n, batched, &[])?.unbind(),
            nearly_parallel: to_array(py, f.nearly_parallel.clone(), n, batched, &[])?.unbind(),
            rms: rms
                .map(|r| to_array(py, r, n, batched, &[]).map(Bound::unbind))
                .transpose()?,
        })
    }
}

/// An `(N, 3)` or `(3,)` argument with NaN allowed, as vectors, and whether it had a frame axis.
fn vectors(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<(Vec<Vector3<f64>>, bool)> {
    let f = frames_with(
        &real_array(obj, name)?,
        name,
        FrameShape::Vector,
        Layout::Frames,
        Nan::Missing,
    )?;
    let v = (0..f.axis.count).map(|k| f.vector(k)).collect();
    Ok((v, f.axis.batched))
}

/// A segment argument (`Frames` or an `(R, o)` pair) borrowed from numpy: the rotations and
/// origins in place, one of them broadcast against the other.
struct SegmentArrays<'py> {
    rotation: Borrowed<'py>,
    origin: Borrowed<'py>,
    /// The frame count after broadcasting R against o.
    count: usize,
    /// Whether the argument had a frame axis.
    batched: bool,
}

impl<'py> SegmentArrays<'py> {
    /// # Errors
    /// `ShapeError` for something else than a `Frames` or an `(R, o)` pair of the documented
    /// shapes, or R and o of different frame counts.
    fn new(obj: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Self> {
        let (r, o) = if let Ok(f) = obj.cast::<Frames>() {
            let f = f.get();
            (
                f.rotation.bind(obj.py()).clone().into_any(),
                f.origin.bind(obj.py()).clone().into_any(),
            )
        } else {
            obj.extract().map_err(|_| {
                ShapeError::new_err(format!("{name} must be a Frames or an (R, o) pair"))
            })?
        };
        let borrow = |a: &Bound<'py, PyAny>, shape| {
            borrow_with(&real_array(a, name)?, name, shape, Layout::Frames)
        };
        let (rotation, origin) = (
            borrow(&r, FrameShape::Matrix)?,
            borrow(&o, FrameShape::Vector)?,
        );
        // numpy's rule on the frame axis, with the message naming R and o of this segment
        let (count, batched) = broadcast(&rotation.axis, &origin.axis).map_err(|_| {
            ShapeError::new_err(format!(
                "{name}: R has {} frames and o {}; expected equal (or one of them a single frame)",
                rotation.axis.count, origin.axis.count
            ))
        })?;
        Ok(Self {
            rotation,
            origin,
            count,
            batched,
        })
    }

    /// The frames as the library reads them.
    ///
    /// # Errors
    /// Only for arrays that are not contiguous (an internal error).
    fn series(&self) -> PyResult<ArraySegment<'_>> {
        Ok(ArraySegment {
            rows: self.rotation.values()?.as_chunks::<9>().0,
            origins: self.origin.vectors()?,
            count: self.count,
        })
    }

    /// Infinities are errors (NaN marks a missing frame): checked only after a call that
    /// found invalid frames, so valid data is read once.
    ///
    /// # Errors
    /// `NonFiniteError` naming the segment and the frame.
    fn check_infinities(&self) -> PyResult<()> {
        for (array, shape) in [
            (&self.rotation, FrameShape::Matrix),
            (&self.origin, FrameShape::Vector),
        ] {
            check_values(array.values()?, &array.axis, shape, Nan::Missing)?;
        }
        Ok(())
    }
}

/// A segment's numpy buffers as a [`FrameSeries`]: each rotation in C (row) order, and the
/// origins; a single rotation or origin broadcasts. A frame with a non-finite value is
/// invalid.
struct ArraySegment<'a> {
    rows: &'a [[f64; 9]],
    origins: &'a [Vector3<f64>],
    count: usize,
}

impl FrameSeries for ArraySegment<'_> {
    fn len(&self) -> usize {
        self.count
    }

    #[inline(always)]
    fn frame(&self, k: usize) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        let at = |len: usize| if len == 1 { 0 } else { k };
        let (rows, o) = (
            &self.rows[at(self.rows.len())],
            self.origins[at(self.origins.len())],
        );
        // one test for twelve: a NaN or infinity makes the sum non-finite (and so, rarely,
        // does overflow of finite values, which the exact test then clears)
        let sum = rows.iter().sum::<f64>() + o.sum();
        let finite = sum.is_finite() || rows.iter().chain(o.iter()).all(|x| x.is_finite());
        finite.then(|| (matrix_from_rows(rows), o))
    }
}

/// Builds segment frames from an origin, one axis given exactly and one vector in a plane
/// with it (kineticstoolkit's ``create_frames`` convention): exactly one of ``x``, ``y``,
/// ``z`` and one of ``xy``, ``xz``, ``yz`` containing it. Each input is (N, 3) or (3,); NaN
/// gives an invalid frame; nearly parallel inputs (sine below ``NEARLY_PARALLEL_SINE``) are
/// flagged in ``nearly_parallel`` with a ``NearlyParallelWarning``.
///
/// >>> import numpy as np, dualeuler
/// >>> R, o = dualeuler.segment_frame([0.0, 0, 0], x=[0.0, 2, 0], xy=[-1.0, 1, 0])
/// >>> np.allclose(R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
/// True
#[pyfunction(name = "segment_frame")]
#[pyo3(signature = (origin, *, x = None, y = None, z = None, xy = None, xz = None, yz = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn segment_frame_py(
    py: Python<'_>,
    origin: &Bound<'_, PyAny>,
    x: Option<&Bound<'_, PyAny>>,
    y: Option<&Bound<'_, PyAny>>,
    z: Option<&Bound<'_, PyAny>>,
    xy: Option<&Bound<'_, PyAny>>,
    xz: Option<&Bound<'_, PyAny>>,
    yz: Option<&Bound<'_, PyAny>>,
) -> PyResult<Frames> {
    let axes: Vec<(Axis, &'static str, &Bound<'_, PyAny>)> =
        [(Axis::X, "x", x), (Axis::Y, "y", y), (Axis::Z, "z", z)]
            .into_iter()
            .filter_map(|(a, n, v)| v.map(|v| (a, n, v)))
            .collect();
    let planes: Vec<([Axis; 2], &'static str, &Bound<'_, PyAny>)> = [
        ([Axis::X, Axis::Y], "xy", xy),
        ([Axis::X, Axis::Z], "xz", xz),
        ([Axis::Y, Axis::Z], "yz", yz),
    ]
    .into_iter()
    .filter_map(|(a, n, v)| v.map(|v| (a, n, v)))
    .collect();
    let ([(axis, axis_name, exact)], [(plane, plane_name, in_plane)]) =
        (axes.as_slice(), planes.as_slice())
    else {
        return Err(FrameError::new_err(format!(
            "give exactly one exact axis (x, y or z) and one plane (xy, xz or yz), got {} axes and {} planes",
            axes.len(),
            planes.len()
        )));
    };
    if !plane.contains(axis) {
        return Err(FrameError::new_err(format!(
            "the plane {plane_name} does not contain the axis {axis_name}"
        )));
    }
    let partner = if plane[0] == *axis {
        plane[1]
    } else {
        plane[0]
    };
    let (o, ob) = vectors(origin, "origin")?;
    let (a, ab) = vectors(exact, axis_name)?;
    let (v, vb) = vectors(in_plane, plane_name)?;
    let f = py
        .detach(|| guarded(|| frames::segment_frame(&o, (*axis, &a), (partner, &v))))?
        .map_err(|e| ShapeError::new_err(e.to_string()))?;
    let flagged = f.nearly_parallel.iter().filter(|&&p| p).count();
    if flagged > 0 {
        let message = format!(
            "{flagged} of {} frames built from nearly parallel {axis_name} and {plane_name} \
             (sine of their angle below {NEARLY_PARALLEL_SINE}); see .nearly_parallel",
            f.len()
        );
        warn::<NearlyParallelWarning>(py, message)?;
    }
    Frames::of(py, &f, ob || ab || vb, None)
}

/// Issues a warning of class `W` with `message`.
fn warn<W: pyo3::type_object::PyTypeInfo>(py: Python<'_>, message: String) -> PyResult<()> {
    let message = CString::new(message).map_err(|e| ShapeError::new_err(e.to_string()))?;
    PyErr::warn(py, &py.get_type::<W>(), &message, 1)
}

/// Tracks a marker cluster over a trial: ``static_cluster`` (M, 3) from the static trial,
/// ``markers`` (N, M, 3) (NaN for missing markers), fitted with ``method`` ("closed-form" or
/// "paper"), carrying the ``anatomical`` frame (a one-frame ``Frames`` or ``(R, o)`` in the
/// static trial's lab coordinates; default: the lab axes at the static cluster's centroid).
/// Returns ``Frames`` with the fit's ``rms``.
#[pyfunction(name = "track")]
#[pyo3(signature = (static_cluster, markers, *, anatomical = None, method = "closed-form"))]
pub(crate) fn track_py(
    py: Python<'_>,
    static_cluster: &Bound<'_, PyAny>,
    markers: &Bound<'_, PyAny>,
    anatomical: Option<&Bound<'_, PyAny>>,
    method: &str,
) -> PyResult<Frames> {
    let estimator: Estimator = method
        .parse()
        .map_err(|e: dualeuler::estimator::UnknownEstimator| FitError::new_err(e.to_string()))?;
    let reference = frames_with(
        &real_array(static_cluster, "static_cluster")?,
        "static_cluster",
        FrameShape::Vector,
        Layout::Frames,
        Nan::Rejected,
    )?;
    let m = reference.axis.count;
    let cluster: Vec<Vector3<f64>> = (0..m).map(|k| reference.vector(k)).collect();
    let trial = frames_with(
        &real_array(markers, "markers")?,
        "markers",
        FrameShape::Markers(m),
        Layout::Frames,
        Nan::Missing,
    )?;
    let points: Vec<Vector3<f64>> = trial
        .data
        .chunks_exact(3)
        .map(Vector3::from_column_slice)
        .collect();
    let anatomical = anatomical
        .map(|a| {
            let f = SegmentArrays::new(a, "anatomical")?;
            f.check_infinities()?;
            let s = f.series()?;
            match s.count {
                1 => Ok((matrix_from_rows(&s.rows[0]), s.origins[0])),
                n => Err(ShapeError::new_err(format!(
                    "anatomical must be one frame ((3, 3), (3,)), got {n}"
                ))),
            }
        })
        .transpose()?;
    let tracked = py
        .detach(|| guarded(|| dualeuler::track::track(&cluster, &points, anatomical, &estimator)))?
        .map_err(|e| FitError::new_err(e.to_string()))?;
    Frames::of(py, &tracked.frames, trial.axis.batched, Some(tracked.rms))
}

/// The side argument.
fn side(side: &str) -> PyResult<Side> {
    match side {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        other => Err(ConventionError::new_err(format!(
            "side must be 'right' or 'left', got {other:?}"
        ))),
    }
}

/// The relative-length error of two segments, or a rotation error naming the rotation.
fn joint_error(error: &JointError) -> PyErr {
    match error {
        JointError::Length { .. } => ShapeError::new_err(error.to_string()),
        JointError::NotRotation {
            sample,
            culprit,
            error,
        } => error.to_py_err(&format!("{culprit} at frame {sample}")),
    }
}

/// Vectors of three as a numpy array, angles converted to `unit`.
fn triples<'py>(
    py: Python<'py>,
    v: &[[f64; 3]],
    batched: bool,
    unit: Option<AngleUnit>,
) -> PyResult<Array<'py>> {
    let data = v
        .iter()
        .flatten()
        .map(|&x| unit.map_or(x, |u| u.in_unit(x)))
        .collect();
    to_array(py, data, v.len(), batched, &[3])
}

/// A joint's angles and translations: ``angles`` (N, 3) in the convention's components,
/// ``translations`` (N, 3) along the screw axes, ``names`` and ``translation_names`` (what a
/// positive value means), ``conditioning`` (N,), ``locked`` (N,), ``unrepresented`` (N, 3),
/// ``valid`` (N,); unpacks as ``angles, translations``.
#[pyclass(frozen, get_all, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct JointAngles {
    angles: Py<PyArrayDyn<f64>>,
    translations: Py<PyArrayDyn<f64>>,
    names: (String, String, String),
    translation_names: (String, String, String),
    conditioning: Py<PyArrayDyn<f64>>,
    locked: Py<PyArrayDyn<bool>>,
    unrepresented: Py<PyArrayDyn<f64>>,
    valid: Py<PyArrayDyn<bool>>,
}

unpacks_as!(JointAngles: angles, translations);

fn names([a, b, c]: [&str; 3]) -> (String, String, String) {
    (a.to_owned(), b.to_owned(), c.to_owned())
}

/// The motion of ``distal`` in ``proximal`` (each a ``Frames`` or ``(R, o)``),
/// ``R = R_p.T R_d``, ``t = R_p.T (o_d - o_p)``, as dual Euler angles in ``convention``: one
/// of the 24 sequences or a preset (``PRESETS``). Issues a ``TranslationAmplifiedWarning``
/// naming the frames whose translations are amplified beyond ``AMPLIFICATION_LIMIT``.
///
/// >>> import numpy as np, dualeuler
/// >>> c, s = np.cos(0.5), np.sin(0.5)  # a right hip on ISB axes flexed 0.5 rad about z
/// >>> femur = (np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), [0.0, -90, 80])
/// >>> hip = dualeuler.joint_angles((np.eye(3), [0.0, 0, 0]), femur, "isb-hip")
/// >>> hip.names[0], bool(np.isclose(hip.angles[0], 0.5)), hip.translation_names[0]
/// ('flexion', True, 'lateral')
#[pyfunction(name = "joint_angles")]
#[pyo3(signature = (proximal, distal, convention, *, side = "right", degrees = false, continuous = true, lock_threshold = default_lock_threshold()))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn joint_angles_py(
    py: Python<'_>,
    proximal: &Bound<'_, PyAny>,
    distal: &Bound<'_, PyAny>,
    convention: &str,
    side: &str,
    degrees: bool,
    continuous: bool,
    lock_threshold: f64,
) -> PyResult<JointAngles> {
    let conv: Convention =
        convention
            .parse()
            .map_err(|e: dualeuler::convention::UnknownConvention| {
                ConventionError::new_err(e.to_string())
            })?;
    let side = self::side(side)?;
    let options = JointOptions {
        continuous,
        lock_threshold: non_negative(lock_threshold, "lock_threshold")?,
    };
    let (p, d) = (
        SegmentArrays::new(proximal, "proximal")?,
        SegmentArrays::new(distal, "distal")?,
    );
    let (ps, ds) = (p.series()?, d.series()?);
    let count = broadcast_len(&ps, &ds).map_err(|e| joint_error(&e))?;
    let arrays = ExtractionArrays::new(py, count, p.batched || d.batched)?;
    let settings = ExtractSettings {
        seq: conv.sequence,
        unit: AngleUnit::from_flag(degrees),
        options: ExtractOptions {
            lock_threshold: options.lock_threshold,
            continuous,
            ..ExtractOptions::default()
        },
    };
    let (result, written) = arrays.fill(&settings, |out| {
        let (mut amplified, mut invalid) = (0, 0);
        let result = joint_angles_each(&ps, &ds, &conv, side, &options, |s, sample| {
            if let Some(j) = sample {
                amplified += usize::from(is_amplified(j.conditioning, AMPLIFICATION_LIMIT));
                let unrepresented = j.locked.then_some(&j.unrepresented);
                out.put_parts(s, j.angles, j.translations, j.conditioning, unrepresented);
            } else {
                invalid += 1;
                out.put_invalid(s);
            }
        });
        result.map(|()| (amplified, invalid))
    })?;
    let (amplified, invalid) = result.map_err(|e| joint_error(&e))?;
    if invalid > 0 {
        p.check_infinities()?;
        d.check_infinities()?;
    }
    written.check_overflow()?;
    if amplified > 0 {
        let message = format!(
            "{amplified} of {count} frames have translations amplified more than \
             {AMPLIFICATION_LIMIT}x (conditioning below {}) near the dual gimbal lock of {}; \
             see .conditioning",
            1.0 / AMPLIFICATION_LIMIT,
            conv.sequence
        );
        warn::<TranslationAmplifiedWarning>(py, message)?;
    }
    Ok(JointAngles {
        angles: arrays.angles.unbind(),
        translations: arrays.translations.unbind(),
        names: names(conv.angle_names),
        translation_names: names(conv.translation_names),
        conditioning: arrays.conditioning.unbind(),
        locked: arrays.locked.unbind(),
        unrepresented: arrays.unrepresented.unbind(),
        valid: arrays.valid.unbind(),
    })
}

/// Grood & Suntay's joint coordinate system: ``angles`` (N, 3) about e1, e2, e3,
/// ``translations`` (N, 3) along them, ``conditioning`` (N,) ``|e3 x e1|``, ``valid`` (N,);
/// unpacks as ``angles, translations``.
#[pyclass(frozen, get_all, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct Jcs {
    angles: Py<PyArrayDyn<f64>>,
    translations: Py<PyArrayDyn<f64>>,
    conditioning: Py<PyArrayDyn<f64>>,
    valid: Py<PyArrayDyn<bool>>,
}

unpacks_as!(Jcs: angles, translations);

/// Grood & Suntay's JCS of ``distal`` relative to ``proximal``: ``e1`` (3,) fixed in the
/// proximal segment, ``e3`` (3,) fixed in the distal one (not necessarily orthogonal at
/// neutral), the floating axis ``e2 = e3 x e1``; ``side="left"`` mirrors through the
/// sagittal plane (negates the angles about e2, e3 and the translation along e1).
#[pyfunction(name = "jcs")]
#[pyo3(signature = (proximal, distal, *, e1, e3, side = "right", degrees = false))]
pub(crate) fn jcs_py(
    py: Python<'_>,
    proximal: &Bound<'_, PyAny>,
    distal: &Bound<'_, PyAny>,
    e1: &Bound<'_, PyAny>,
    e3: &Bound<'_, PyAny>,
    side: &str,
    degrees: bool,
) -> PyResult<Jcs> {
    let axis = |obj: &Bound<'_, PyAny>, name: &'static str| -> PyResult<Vector3<f64>> {
        let f = frames_with(
            &real_array(obj, name)?,
            name,
            FrameShape::Vector,
            Layout::Single,
            Nan::Rejected,
        )?;
        Ok(f.vector(0))
    };
    let (u1, u3) = (axis(e1, "e1")?, axis(e3, "e3")?);
    let side = self::side(side)?;
    let (p, d) = (
        SegmentArrays::new(proximal, "proximal")?,
        SegmentArrays::new(distal, "distal")?,
    );
    let (ps, ds) = (p.series()?, d.series()?);
    let j = py
        .detach(|| guarded(|| dualeuler::jcs::jcs(&ps, &ds, u1, u3, side)))?
        .map_err(|e| match e {
            JcsError::Length(e) => joint_error(&e),
            JcsError::Axes { .. } => FrameError::new_err(e.to_string()),
        })?;
    if j.valid.contains(&false) {
        p.check_infinities()?;
        d.check_infinities()?;
    }
    let (batched, n) = (p.batched || d.batched, j.valid.len());
    Ok(Jcs {
        angles: triples(py, &j.angles, batched, Some(AngleUnit::from_flag(degrees)))?.unbind(),
        translations: triples(py, &j.translations, batched, None)?.unbind(),
        conditioning: to_array(py, j.conditioning, n, batched, &[])?.unbind(),
        valid: to_array(py, j.valid, n, batched, &[])?.unbind(),
    })
}

/// The module's joint constants and classes.
pub(crate) fn add_to(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add(intern!(py, "AMPLIFICATION_LIMIT"), AMPLIFICATION_LIMIT)?;
    m.add(intern!(py, "NEARLY_PARALLEL_SINE"), NEARLY_PARALLEL_SINE)?;
    m.add(
        intern!(py, "PRESETS"),
        PyTuple::new(py, dualeuler::convention::PRESETS)?,
    )?;
    m.add("ConventionError", py.get_type::<ConventionError>())?;
    m.add("FrameError", py.get_type::<FrameError>())?;
    m.add(
        "NearlyParallelWarning",
        py.get_type::<NearlyParallelWarning>(),
    )?;
    m.add(
        "TranslationAmplifiedWarning",
        py.get_type::<TranslationAmplifiedWarning>(),
    )?;
    Ok(())
}
