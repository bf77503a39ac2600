//! The dual transformation matrix `R̂ = R + ε S`, `S = [t]× R` (paper (2.1), (A.6)–(A.8);
//! conventions §3).

use core::fmt;
use core::ops::Mul;

use nalgebra::{
    Isometry3, Matrix3, Matrix4, RealField, Rotation3, Translation3, UnitDualQuaternion,
    UnitQuaternion, Vector3,
};

use crate::{Dual, DualVector3};

/// A 3×3 dual matrix stored as two real matrices, `real + ε dual`.
///
/// For a rigid motion `x_F = R x_M + t` the dual transformation matrix is `R + ε [t]× R`: it maps
/// line vectors by `V′ = R V`, `W′ = R W + t × (R V)`. Keeping the real part a plain
/// `Matrix3<T>` gives it every nalgebra method and matches the Python `(R, S)` pairs (see
/// ARCHITECTURE.md).
///
/// # Examples
/// ```
/// use dualeuler_core::{DualMatrix3, DualVector3};
/// use nalgebra::{Matrix3, Point3, Vector3};
/// let t = Vector3::new(1.0, 2.0, 3.0);
/// let m = DualMatrix3::from_rotation_translation(&Matrix3::identity(), &t);
/// assert_eq!(m.translation(), t);
/// // A pure translation moves the x axis through the origin onto the parallel line through t.
/// let moved = m * DualVector3::from_line(Vector3::x(), Point3::origin());
/// assert_eq!(moved, DualVector3::from_line(Vector3::x(), Point3::from(t)));
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct DualMatrix3<T: RealField + Copy> {
    /// The real part `R`.
    pub real: Matrix3<T>,
    /// The dual part `S`.
    pub dual: Matrix3<T>,
}

/// Why a matrix is not accepted as the rotation of a rigid motion.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum RotationError {
    /// An entry of the rotation or translation is NaN or infinite.
    NotFinite,
    /// `‖RᵀR − I‖_F` exceeds the tolerance.
    NotOrthogonal {
        /// The measured `‖RᵀR − I‖_F`.
        error: f64,
        /// The tolerance it exceeded.
        tolerance: f64,
    },
    /// `det R < 0`: a reflection, not a rotation.
    Reflection,
}

impl fmt::Display for RotationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => f.write_str("rotation or translation contains NaN or infinity"),
            Self::NotOrthogonal { error, tolerance } => write!(
                f,
                "matrix is not a rotation: ||R^T R - I|| = {error:e} exceeds the tolerance {tolerance:e}"
            ),
            Self::Reflection => {
                f.write_str("matrix has determinant < 0: a reflection, not a rotation")
            }
        }
    }
}

impl core::error::Error for RotationError {}

/// Default tolerance on `‖RᵀR − I‖_F` for measured rotations.
///
/// Rotations stored in float32 (C3D segment frames, tracker output) are orthogonal only to about
/// 1e-6; they are accepted below this tolerance and re-orthonormalised (nearest rotation by SVD).
pub const ORTHOGONALITY_TOLERANCE: f64 = 1e-4;

/// The skew-symmetric cross-product matrix: `[v]× w = v × w`.
#[inline]
#[must_use]
pub fn skew<T: RealField + Copy>(v: &Vector3<T>) -> Matrix3<T> {
    v.cross_matrix()
}

/// The vector of the skew part of `a`: `vee((a − aᵀ)/2)`, so `vee([v]×) = v`.
#[inline]
#[must_use]
pub fn vee<T: RealField + Copy>(a: &Matrix3<T>) -> Vector3<T> {
    // halve before subtracting, so entries near the largest float cannot overflow
    let half = nalgebra::convert::<f64, T>(0.5);
    let h = |x: T| x * half;
    Vector3::new(
        h(a[(2, 1)]) - h(a[(1, 2)]),
        h(a[(0, 2)]) - h(a[(2, 0)]),
        h(a[(1, 0)]) - h(a[(0, 1)]),
    )
}

/// The proper rotation nearest to `m` in the Frobenius norm (SVD with a reflection guard).
#[must_use]
pub fn nearest_rotation<T: RealField + Copy>(m: &Matrix3<T>) -> Matrix3<T> {
    // the polar factor is scale-invariant: scale first, so huge entries cannot overflow the SVD
    let scale = m.amax();
    let m = if scale > T::zero() && scale.is_finite() {
        m / scale
    } else {
        *m
    };
    let svd = m.svd(true, true);
    let (u, v_t) = (
        svd.u.unwrap_or_else(Matrix3::identity),
        svd.v_t.unwrap_or_else(Matrix3::identity),
    );
    // reflection guard: flip the axis of the smallest singular value if det(U Vᵀ) < 0
    let mut d = Matrix3::identity();
    if (u * v_t).determinant() < T::zero() {
        let smallest = svd.singular_values.imin();
        d[(smallest, smallest)] = -T::one();
    }
    u * d * v_t
}

/// Checks that `r` is a proper rotation within `tolerance` on `‖RᵀR − I‖_F` and returns the
/// nearest exact rotation: `r` itself when it is orthogonal to rounding (`‖RᵀR − I‖_F ≤ 64 ε`),
/// otherwise its re-orthonormalisation by SVD ([`nearest_rotation`]).
///
/// # Errors
/// [`RotationError`] for non-finite entries, a non-orthogonal matrix or a reflection.
pub fn validate_rotation<T: RealField + Copy>(
    r: &Matrix3<T>,
    tolerance: T,
) -> Result<Matrix3<T>, RotationError> {
    let [a, b, c] = [0, 1, 2].map(|j| [r[(0, j)], r[(1, j)], r[(2, j)]]);
    let error2 = orthogonality_error2(a, b, c);
    // a NaN or infinite entry makes error2 NaN or infinite, so one test guards both
    let within = error2 <= tolerance * tolerance;
    if !within {
        if r.iter().any(|x| !x.is_finite()) {
            return Err(RotationError::NotFinite);
        }
        return Err(RotationError::NotOrthogonal {
            error: to_f64(error2.sqrt()),
            tolerance: to_f64(tolerance),
        });
    }
    if r.determinant() < T::zero() {
        return Err(RotationError::Reflection);
    }
    Ok(if error2 <= exact_tolerance2() {
        *r
    } else {
        nearest_rotation(r)
    })
}

/// `‖RᵀR − I‖²_F` of the matrix with columns `a`, `b`, `c`, from the six distinct column
/// products (`RᵀR` is symmetric).
#[inline(always)]
pub(crate) fn orthogonality_error2<T: RealField + Copy>(a: [T; 3], b: [T; 3], c: [T; 3]) -> T {
    let dot = |u: [T; 3], v: [T; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let one = T::one();
    let diagonal = [dot(a, a) - one, dot(b, b) - one, dot(c, c) - one];
    let off = [dot(a, b), dot(a, c), dot(b, c)];
    diagonal.iter().fold(T::zero(), |s, &d| s + d * d)
        + off.iter().fold(T::zero(), |s, &d| s + d * d) * (one + one)
}

/// Below this `‖RᵀR − I‖²_F` a rotation is exact to rounding and used as it is (64 ulp).
#[inline(always)]
pub(crate) fn exact_tolerance2<T: RealField + Copy>() -> T {
    let rounding = T::default_epsilon() * nalgebra::convert(64.0);
    rounding * rounding
}

#[inline]
fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    // `to_subset` is lossless for f32/f64; NaN is unreachable after the finiteness check.
    x.to_subset().unwrap_or(f64::NAN)
}

impl<T: RealField + Copy> DualMatrix3<T> {
    /// The dual matrix `real + ε dual`.
    #[inline]
    #[must_use]
    pub fn from_real_and_dual(real: Matrix3<T>, dual: Matrix3<T>) -> Self {
        Self { real, dual }
    }

    /// The identity `I + ε 0` (no motion).
    #[inline]
    #[must_use]
    pub fn identity() -> Self {
        Self::from_real_and_dual(Matrix3::identity(), Matrix3::zeros())
    }

    /// The dual transformation matrix of `x ↦ R x + t`: `R + ε [t]× R` (A.7).
    ///
    /// `rotation` is taken as it is; use [`DualMatrix3::try_from_rigid_motion`] for measured data.
    #[inline]
    #[must_use]
    pub fn from_rotation_translation(rotation: &Matrix3<T>, translation: &Vector3<T>) -> Self {
        Self::from_real_and_dual(*rotation, skew(translation) * rotation)
    }

    /// [`DualMatrix3::from_rotation_translation`] for measured input: checks finiteness and that
    /// `rotation` is proper orthogonal within `tolerance` on `‖RᵀR − I‖_F` (see
    /// [`ORTHOGONALITY_TOLERANCE`]), then uses the nearest exact rotation.
    ///
    /// # Errors
    /// [`RotationError`] when the input is not a rigid motion.
    pub fn try_from_rigid_motion(
        rotation: &Matrix3<T>,
        translation: &Vector3<T>,
        tolerance: T,
    ) -> Result<Self, RotationError> {
        if translation.iter().any(|x| !x.is_finite()) {
            return Err(RotationError::NotFinite);
        }
        let r = validate_rotation(rotation, tolerance)?;
        Ok(Self::from_rotation_translation(&r, translation))
    }

    /// The real part `R`.
    #[inline]
    #[must_use]
    pub fn real(&self) -> Matrix3<T> {
        self.real
    }

    /// The dual part `S`.
    #[inline]
    #[must_use]
    pub fn dual(&self) -> Matrix3<T> {
        self.dual
    }

    /// The translation `t = vee(S Rᵀ)` (exact for a proper dual rotation, the least-squares `t`
    /// otherwise).
    #[inline]
    #[must_use]
    pub fn translation(&self) -> Vector3<T> {
        vee(&(self.dual * self.real.transpose()))
    }

    /// The transpose `Rᵀ + ε Sᵀ`; for a proper dual rotation, its inverse.
    #[inline]
    #[must_use]
    pub fn transpose(&self) -> Self {
        Self::from_real_and_dual(self.real.transpose(), self.dual.transpose())
    }

    /// The two residuals of the orthogonality conditions (A.8):
    /// `(‖R Rᵀ − I‖_F, ‖R Sᵀ + S Rᵀ‖_F)`.
    #[must_use]
    pub fn orthogonality_residuals(&self) -> (T, T) {
        let rs = self.real * self.dual.transpose();
        (
            (self.real * self.real.transpose() - Matrix3::identity()).norm(),
            (rs + rs.transpose()).norm(),
        )
    }

    /// Whether `R̂ R̂ᵀ = I` (A.8) holds within `tolerance` and `det R > 0`.
    #[must_use]
    pub fn is_proper_dual_rotation(&self, tolerance: T) -> bool {
        let (a, b) = self.orthogonality_residuals();
        a <= tolerance && b <= tolerance && self.real.determinant() > T::zero()
    }

    /// The proper dual rotation nearest to an arbitrary `(R, S)`: `R` goes to its nearest proper
    /// rotation `Rₚ` (SVD, reflection guard), then `S` to the nearest `[t]× Rₚ`, which is
    /// `t = vee(S Rₚᵀ)` because the Frobenius norm is invariant under `Rₚ`.
    #[must_use]
    pub fn project(&self) -> Self {
        let r = nearest_rotation(&self.real);
        let t = vee(&(self.dual * r.transpose()));
        Self::from_rotation_translation(&r, &t)
    }

    /// The 4×4 homogeneous matrix `[R t; 0 1]`.
    #[must_use]
    pub fn to_homogeneous(&self) -> Matrix4<T> {
        let mut h = Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.real);
        h.fixed_view_mut::<3, 1>(0, 3)
            .copy_from(&self.translation());
        h
    }

    /// The dual matrix of a 4×4 homogeneous matrix `[R t; 0 1]`, checked as
    /// [`DualMatrix3::try_from_rigid_motion`] (the bottom row must be `0 0 0 1` within the same
    /// tolerance).
    ///
    /// # Errors
    /// [`RotationError`] when the input is not a rigid motion.
    pub fn try_from_homogeneous(h: &Matrix4<T>, tolerance: T) -> Result<Self, RotationError> {
        let bottom = h.fixed_view::<1, 4>(3, 0);
        let expected = nalgebra::RowVector4::new(T::zero(), T::zero(), T::zero(), T::one());
        if bottom.iter().any(|x| !x.is_finite()) {
            return Err(RotationError::NotFinite);
        }
        let off = (bottom - expected).norm();
        if off > tolerance {
            return Err(RotationError::NotOrthogonal {
                error: to_f64(off),
                tolerance: to_f64(tolerance),
            });
        }
        let r: Matrix3<T> = h.fixed_view::<3, 3>(0, 0).into_owned();
        let t: Vector3<T> = h.fixed_view::<3, 1>(0, 3).into_owned();
        Self::try_from_rigid_motion(&r, &t, tolerance)
    }

    /// The pose as an nalgebra isometry. The real part is taken as an exact rotation.
    ///
    /// # Panics
    /// In debug builds, if the real part is not orthogonal to 1e-6 (call
    /// [`DualMatrix3::project`] first for arbitrary matrices).
    #[must_use]
    pub fn to_isometry(&self) -> Isometry3<T> {
        debug_assert!(
            self.orthogonality_residuals().0 <= nalgebra::convert(1e-6),
            "real part is not a rotation"
        );
        let rotation =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.real));
        Isometry3::from_parts(Translation3::from(self.translation()), rotation)
    }

    /// The pose as a unit dual quaternion (through [`DualMatrix3::to_isometry`]).
    #[must_use]
    pub fn to_unit_dual_quaternion(&self) -> UnitDualQuaternion<T> {
        UnitDualQuaternion::from_isometry(&self.to_isometry())
    }

    /// The entries as one matrix of dual numbers `R_ij + ε S_ij`.
    #[must_use]
    pub fn to_dual_entries(&self) -> Matrix3<Dual<T>> {
        Matrix3::from_fn(|i, j| Dual::new(self.real[(i, j)], self.dual[(i, j)]))
    }

    /// The dual matrix of a matrix of dual numbers.
    #[must_use]
    pub fn from_dual_entries(m: &Matrix3<Dual<T>>) -> Self {
        Self::from_real_and_dual(m.map(|x| x.real), m.map(|x| x.dual))
    }
}

impl<T: RealField + Copy> From<Isometry3<T>> for DualMatrix3<T> {
    fn from(iso: Isometry3<T>) -> Self {
        Self::from_rotation_translation(
            iso.rotation.to_rotation_matrix().matrix(),
            &iso.translation.vector,
        )
    }
}

impl<T: RealField + Copy> From<UnitDualQuaternion<T>> for DualMatrix3<T> {
    fn from(q: UnitDualQuaternion<T>) -> Self {
        Self::from(q.to_isometry())
    }
}

impl<T: RealField + Copy> From<Rotation3<T>> for DualMatrix3<T> {
    fn from(r: Rotation3<T>) -> Self {
        Self::from_rotation_translation(r.matrix(), &Vector3::zeros())
    }
}

// product rule: (A + εB)(C + εD) = AC + ε(AD + BC)
impl<T: RealField + Copy> Mul for DualMatrix3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self::from_real_and_dual(
            self.real * rhs.real,
            self.real * rhs.dual + self.dual * rhs.real,
        )
    }
}

// action on a line vector: (R + εS)(V + εW) = RV + ε(RW + SV), i.e. W′ = RW + t × RV
impl<T: RealField + Copy> Mul<DualVector3<T>> for DualMatrix3<T> {
    type Output = DualVector3<T>;
    #[inline]
    fn mul(self, v: DualVector3<T>) -> DualVector3<T> {
        DualVector3::from_real_and_dual(self.real * v.real, self.real * v.dual + self.dual * v.real)
    }
}

crate::approx_parts::approx_by_parts!(DualMatrix3);
