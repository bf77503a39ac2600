//! Segment frames over a trial: a rotation (the frame's axes as columns, in lab coordinates) and
//! an origin per sample, with a validity flag — the input of [`crate::joint`] and
//! [`crate::jcs`].
//!
//! [`segment_frame`] builds them from one axis given exactly and one vector in a plane with it,
//! the convention of kineticstoolkit's `create_frames`: for `x` exact and `xy` in the plane,
//! `x̂ = x/|x|`, `ẑ = x̂ × xy / |x̂ × xy|`, `ŷ = ẑ × x̂` (right-handed), and likewise for the
//! five other pairs. The plane vector lies on the positive side of its own axis (`xy` has a
//! positive `y` component in the frame). [`Frames::from_axis_points`] reads frames stored as
//! virtual points, as Vicon's Plug-in Gait writes them (`LTIO`, `LTIA`, `LTIL`, `LTIP`).
//!
//! # Examples
//! ```
//! use dualeuler::frames::segment_frame;
//! use dualeuler_core::Axis;
//! use nalgebra::Vector3;
//! // x along the lab's y axis, the xy plane through the lab's -x direction
//! let f = segment_frame(
//!     &[Vector3::new(1.0, 2.0, 3.0)],
//!     (Axis::X, &[Vector3::new(0.0, 5.0, 0.0)]),
//!     (Axis::Y, &[Vector3::new(-1.0, 1.0, 0.0)]),
//! )?;
//! assert!(f.valid[0] && !f.nearly_parallel[0]);
//! let r = f.rotation[0];
//! assert!((r.column(0) - Vector3::y()).norm() < 1e-12); // x̂
//! assert!((r.column(1) + Vector3::x()).norm() < 1e-12); // ŷ
//! assert!((r.column(2) - Vector3::z()).norm() < 1e-12); // ẑ
//! # Ok::<(), dualeuler::frames::FrameError>(())
//! ```

use dualeuler_core::{Axis, nearest_rotation};
use nalgebra::{Matrix3, Vector3};

/// Below this sine of the angle between the exact axis and the plane vector (about 2.9°) a
/// frame is flagged [`Frames::nearly_parallel`]: its third axis then turns by about
/// `1/sine` radians per radian of error in either input.
pub const NEARLY_PARALLEL_SINE: f64 = 0.05;

/// Frames of a segment over `N` samples (or one frame, broadcast against `N` by the joint
/// functions).
#[derive(Clone, Debug, PartialEq)]
pub struct Frames {
    /// The axes as columns, in lab coordinates (a proper rotation; NaN where invalid).
    pub rotation: Vec<Matrix3<f64>>,
    /// The origin, lab coordinates, mm (NaN where invalid).
    pub origin: Vec<Vector3<f64>>,
    /// Whether the frame could be built (finite inputs, not exactly parallel).
    pub valid: Vec<bool>,
    /// Whether the inputs were nearly parallel ([`NEARLY_PARALLEL_SINE`]); such frames are
    /// still valid.
    pub nearly_parallel: Vec<bool>,
}

/// A series of segment frames as the joint functions ([`crate::joint`], [`crate::jcs`]) read
/// it: [`Frames`], or a caller's own storage (the Python binding reads numpy arrays in place).
pub trait FrameSeries {
    /// The number of samples (1 broadcasts against any other length).
    fn len(&self) -> usize;

    /// Whether there are no samples.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sample `k`'s rotation (the axes as columns) and origin, `None` where the frame is
    /// invalid; `k < len()`.
    fn frame(&self, k: usize) -> Option<(Matrix3<f64>, Vector3<f64>)>;
}

impl FrameSeries for Frames {
    fn len(&self) -> usize {
        Frames::len(self)
    }

    #[inline]
    fn frame(&self, k: usize) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        self.valid[k].then(|| (self.rotation[k], self.origin[k]))
    }
}

/// Why frames could not be built.
#[derive(Clone, Copy, PartialEq, Eq, Debug, thiserror::Error)]
pub enum FrameError {
    /// An input has another length than the others (and is not one frame to broadcast).
    #[error("{input} has {got} samples, expected {expected} (or 1 to broadcast)")]
    Length {
        /// Which input.
        input: &'static str,
        /// The common length.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// The plane was named by the exact axis itself (e.g. `x` with `x`).
    #[error("the plane vector must name an axis other than the exact one ({0:?})")]
    SameAxis(Axis),
}

impl Frames {
    /// The number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotation.len()
    }

    /// Whether there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotation.is_empty()
    }

    /// Frames given as rotations and origins; a frame with a non-finite entry is invalid.
    ///
    /// # Errors
    /// [`FrameError::Length`] when the two have different lengths.
    pub fn new(rotation: Vec<Matrix3<f64>>, origin: Vec<Vector3<f64>>) -> Result<Self, FrameError> {
        if rotation.len() != origin.len() {
            return Err(FrameError::Length {
                input: "origin",
                expected: rotation.len(),
                got: origin.len(),
            });
        }
        let valid = rotation
            .iter()
            .zip(&origin)
            .map(|(r, o)| r.iter().chain(o.iter()).all(|v| v.is_finite()))
            .collect();
        let nearly_parallel = vec![false; rotation.len()];
        Ok(Self {
            rotation,
            origin,
            valid,
            nearly_parallel,
        })
    }

    /// Frames stored as four points per sample — the origin `o` and one point on each axis
    /// `a` (x), `l` (y), `p` (z), as Plug-in Gait's `…O`, `…A`, `…L`, `…P`:
    /// `R = [a − o, l − o, p − o]`, columns normalised, then the nearest rotation (the points
    /// are stored in single precision). NaN points give invalid frames.
    ///
    /// # Errors
    /// [`FrameError::Length`] when the four have different lengths.
    pub fn from_axis_points(
        o: &[Vector3<f64>],
        a: &[Vector3<f64>],
        l: &[Vector3<f64>],
        p: &[Vector3<f64>],
    ) -> Result<Self, FrameError> {
        for (input, v) in [("a", a), ("l", l), ("p", p)] {
            if v.len() != o.len() {
                return Err(FrameError::Length {
                    input,
                    expected: o.len(),
                    got: v.len(),
                });
            }
        }
        let rotation = (0..o.len())
            .map(|n| {
                let columns = [a[n] - o[n], l[n] - o[n], p[n] - o[n]].map(|c| c.normalize());
                nearest_rotation(&Matrix3::from_columns(&columns))
            })
            .collect();
        Self::new(rotation, o.to_vec())
    }
}

/// Builds frames from an origin, one axis given exactly (`exact.0`, along `exact.1`) and a
/// vector in the plane of that axis and `plane.0` (kineticstoolkit's `create_frames`
/// convention, module docs). Each input holds `N` samples or one, broadcast.
///
/// A sample with a non-finite input, a zero axis or a plane vector exactly along the axis is
/// invalid (NaN frame); one whose inputs are within [`NEARLY_PARALLEL_SINE`] of parallel is
/// flagged.
///
/// # Errors
/// [`FrameError::SameAxis`] when `plane.0 == exact.0`; [`FrameError::Length`] for inputs of
/// different lengths.
pub fn segment_frame(
    origin: &[Vector3<f64>],
    exact: (Axis, &[Vector3<f64>]),
    plane: (Axis, &[Vector3<f64>]),
) -> Result<Frames, FrameError> {
    let (i, j) = (exact.0.index(), plane.0.index());
    if i == j {
        return Err(FrameError::SameAxis(exact.0));
    }
    let n = [origin.len(), exact.1.len(), plane.1.len()]
        .into_iter()
        .max()
        .unwrap_or(0);
    for (input, len) in [
        ("origin", origin.len()),
        ("the exact axis", exact.1.len()),
        ("the plane vector", plane.1.len()),
    ] {
        if len != n && len != 1 {
            return Err(FrameError::Length {
                input,
                expected: n,
                got: len,
            });
        }
    }
    let at = |v: &[Vector3<f64>], k: usize| v[if v.len() == 1 { 0 } else { k }];
    // (i, j, k) cyclic (xyz, yzx, zxy) ⇔ êᵢ × êⱼ = +êₖ; otherwise −êₖ
    let k = 3 - i - j;
    let sign = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
    let mut frames = Frames {
        rotation: Vec::with_capacity(n),
        origin: Vec::with_capacity(n),
        valid: Vec::with_capacity(n),
        nearly_parallel: Vec::with_capacity(n),
    };
    for s in 0..n {
        let (o, a, v) = (at(origin, s), at(exact.1, s), at(plane.1, s));
        let ei = a.normalize();
        let normal = ei.cross(&v) * sign;
        let sine = normal.norm() / v.norm();
        let ek = normal / normal.norm();
        let ej = ek.cross(&ei) * sign;
        let mut columns = [ei; 3];
        columns[j] = ej;
        columns[k] = ek;
        let r = Matrix3::from_columns(&columns);
        let valid = sine > 0.0 && r.iter().chain(o.iter()).all(|x| x.is_finite());
        frames.valid.push(valid);
        frames
            .nearly_parallel
            .push(valid && sine < NEARLY_PARALLEL_SINE);
        frames
            .rotation
            .push(if valid { r } else { Matrix3::repeat(f64::NAN) });
        frames
            .origin
            .push(if valid { o } else { Vector3::repeat(f64::NAN) });
    }
    Ok(frames)
}
