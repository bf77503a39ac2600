//! Composition and extraction of dual Euler angles for the 24 conventions (paper (2.2);
//! conventions §4–§6).
//!
//! The kernels are generic over [`DualNum`]: at real angles they are the ordinary Euler
//! formulas, at dual angles `θ + ε d` the same code composes elementary screws and extracts
//! the translations with the rotations, because `E(R(θ)) = θ` implies `DE · dR = dθ`
//! (conventions §5).

use core::fmt;
use core::hint::select_unpredictable;
use core::ops::{Mul, Neg, Sub};

use nalgebra::{Matrix3, RealField, Vector3};

use crate::dual_matrix::{exact_tolerance2, orthogonality_error2};
use crate::lanes::{Batch, Duals, LANES, Lanes, lanes, vectorized};
use crate::{Axis, Dual, DualMatrix3, DualNum, Frame, RotationError, Sequence, validate_rotation};

/// An angle triple (real or dual) for a [`Sequence`], in the order the screws are applied.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct EulerAngles<S> {
    /// The convention.
    pub sequence: Sequence,
    /// The three angles in the order the rotations (screws) are applied.
    pub angles: [S; 3],
}

/// Three dual angles `θₖ + ε dₖ`: rotations about and translations along the three axes.
pub type DualEulerAngles<T> = EulerAngles<Dual<T>>;

impl<T: RealField + Copy> DualEulerAngles<T> {
    /// The dual Euler angles from rotations (radians) and translations (length unit of `t`).
    #[must_use]
    pub fn from_parts(sequence: Sequence, angles: [T; 3], displacements: [T; 3]) -> Self {
        Self {
            sequence,
            angles: core::array::from_fn(|k| Dual::new(angles[k], displacements[k])),
        }
    }

    /// The rotation angles θₖ (radians).
    #[must_use]
    pub fn angles(&self) -> [T; 3] {
        self.angles.map(|a| a.real)
    }

    /// The translations dₖ along the three screw axes.
    #[must_use]
    pub fn displacements(&self) -> [T; 3] {
        self.angles.map(|a| a.dual)
    }

    /// The dual transformation matrix of the three screws (Eq. 2.2 for `ZYX`).
    #[must_use]
    pub fn to_dual_matrix(&self) -> DualMatrix3<T> {
        DualMatrix3::from_dual_entries(&compose_matrix(self.sequence, self.angles))
    }
}

impl<S: fmt::Display> fmt::Display for EulerAngles<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = &self.angles;
        write!(f, "{} [", self.sequence)?;
        fmt::Display::fmt(a, f)?;
        f.write_str(", ")?;
        fmt::Display::fmt(b, f)?;
        f.write_str(", ")?;
        fmt::Display::fmt(c, f)?;
        f.write_str("]")
    }
}

/// The rotation about coordinate axis `axis` by `angle`.
///
/// At a dual angle `θ + εd` this is the elementary screw `R̂ₖ(θ̂)` of paper Section 2.1, whose
/// dual part is `d [eₖ]× Rₖ(θ)` (conventions §3).
#[inline]
#[must_use]
pub fn elementary_rotation<F: RealField + Copy, S: DualNum<F>>(axis: Axis, angle: S) -> Matrix3<S> {
    let (s, c) = angle.sin_cos();
    let (o, l) = (S::zero(), S::one());
    match axis {
        Axis::X => Matrix3::new(l, o, o, o, c, -s, o, s, c),
        Axis::Y => Matrix3::new(c, o, s, o, l, o, -s, o, c),
        Axis::Z => Matrix3::new(c, -s, o, s, c, o, o, o, l),
    }
}

/// The product of the three elementary rotations (screws): successive right multiplication for
/// intrinsic sequences, successive left multiplication for extrinsic ones (Eq. 2.2).
#[inline]
#[must_use]
pub fn compose_matrix<F: RealField + Copy, S: DualNum<F>>(
    sequence: Sequence,
    angles: [S; 3],
) -> Matrix3<S> {
    let [a, b, c] = sequence.axes();
    let [r1, r2, r3] = [
        elementary_rotation(a, angles[0]),
        elementary_rotation(b, angles[1]),
        elementary_rotation(c, angles[2]),
    ];
    match sequence.frame() {
        Frame::Intrinsic => r1 * r2 * r3,
        Frame::Extrinsic => r3 * r2 * r1,
    }
}

/// The dual transformation matrix of three screws: rotations `angles` (radians) about and
/// translations `displacements` along the axes of `sequence`.
///
/// # Examples
/// ```
/// use dualeuler_core::{compose, Sequence};
/// use nalgebra::Vector3;
/// // A screw of 2 mm along z alone: the translation is 2 e_z.
/// let m = compose(Sequence::ZYX, [0.7, 0.0, 0.0], [2.0, 0.0, 0.0]);
/// assert!((m.translation() - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-15);
/// ```
#[must_use]
pub fn compose<T: RealField + Copy>(
    sequence: Sequence,
    angles: [T; 3],
    displacements: [T; 3],
) -> DualMatrix3<T> {
    DualEulerAngles::from_parts(sequence, angles, displacements).to_dual_matrix()
}

/// The three screw axes, as unit directions in the fixed frame, of `angles` in `sequence`, in the
/// order the screws are applied: the columns of `A(θ)` in `t = A(θ) d` (conventions §5).
///
/// All three pass through the origin of the fixed frame when the screws are applied in order.
#[must_use]
pub fn screw_axes<T: RealField + Copy>(sequence: Sequence, angles: [T; 3]) -> [Vector3<T>; 3] {
    let [a, b, c] = sequence.axes();
    let e = |axis: Axis| Vector3::ith(axis.index(), T::one());
    match sequence.frame() {
        Frame::Intrinsic => {
            let r1 = elementary_rotation(a, angles[0]);
            let r12 = r1 * elementary_rotation(b, angles[1]);
            [e(a), r1 * e(b), r12 * e(c)]
        }
        Frame::Extrinsic => {
            let r3 = elementary_rotation(c, angles[2]);
            let r32 = r3 * elementary_rotation(b, angles[1]);
            [r32 * e(a), r3 * e(b), e(c)]
        }
    }
}

/// Options of the extraction.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct ExtractOptions<T> {
    /// Below this conditioning figure (`|cos β|` for Tait–Bryan, `|sin β|` for proper Euler
    /// sequences, β the middle angle) the result is flagged as locked (conventions §6).
    ///
    /// Default `1e-7`, close to scipy's gimbal-lock test. Above it the translations are exact
    /// but amplified like `1/conditioning`.
    pub lock_threshold: T,
    /// The batch forms ([`extract_batch`], [`extract_each`]) check each rotation against this
    /// bound on `‖RᵀR − I‖_F` (default
    /// [`ORTHOGONALITY_TOLERANCE`](crate::ORTHOGONALITY_TOLERANCE)) and re-orthonormalise it
    /// when it is not exact to rounding.
    pub tolerance: T,
    /// The batch forms give each frame the solution nearest to the previous frame's
    /// ([`Continuity`]). Default `false`.
    pub continuous: bool,
}

/// The default [`ExtractOptions::lock_threshold`].
pub const DEFAULT_LOCK_THRESHOLD: f64 = 1e-7;

impl<T: RealField + Copy> Default for ExtractOptions<T> {
    fn default() -> Self {
        Self {
            lock_threshold: nalgebra::convert(DEFAULT_LOCK_THRESHOLD),
            tolerance: nalgebra::convert(crate::ORTHOGONALITY_TOLERANCE),
            continuous: false,
        }
    }
}

/// Dual Euler angles extracted from a motion, with the conditioning figure and gimbal-lock flag
/// of conventions §6.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct DualEulerExtraction<T: RealField + Copy> {
    /// The dual angles.
    pub angles: DualEulerAngles<T>,
    /// `|cos β|` (Tait–Bryan) or `|sin β|` (proper Euler): `|det A|` of `t = A d`, 1 far from and
    /// 0 at the gimbal lock.
    pub conditioning: T,
    /// Whether `conditioning` fell below [`ExtractOptions::lock_threshold`]. Then the third angle
    /// and translation (in the sequence's order, as scipy) are zero, the first angle carries the
    /// combined rotation, the other two translations are the least-squares solution, and
    /// [`Self::unrepresented`] holds the rest. The rotation is then reproduced exactly at the
    /// lock and to about twice the threshold (radians) just above it, since the third angle is
    /// forced to zero.
    pub locked: bool,
    /// The part of the translation that the three screws cannot produce: zero unless locked,
    /// then the component of `t` along `axis₁ × axis₂`.
    pub unrepresented: Vector3<T>,
}

/// Read access to the entries of a (dual) rotation matrix: the kernels read only the five
/// entries a convention needs, so a dual part that is computed on demand costs five entries,
/// not nine.
trait Entries<S> {
    fn at(&self, row: usize, col: usize) -> S;
}

impl<S: nalgebra::Scalar + Copy> Entries<S> for Matrix3<S> {
    #[inline(always)]
    fn at(&self, row: usize, col: usize) -> S {
        self[(row, col)]
    }
}

impl<T: RealField + Copy> Entries<Dual<T>> for DualMatrix3<T> {
    #[inline(always)]
    fn at(&self, row: usize, col: usize) -> Dual<T> {
        Dual::new(self.real[(row, col)], self.dual[(row, col)])
    }
}

/// The dual matrix `R + ε [t]× R` of a rigid motion with its dual entries made on demand.
struct RigidMotion<'a, T: RealField + Copy> {
    rotation: &'a Matrix3<T>,
    translation: &'a Vector3<T>,
}

impl<T: RealField + Copy> Entries<Dual<T>> for RigidMotion<'_, T> {
    #[inline(always)]
    fn at(&self, row: usize, col: usize) -> Dual<T> {
        // ([t]× R)[row][col] = (t × R e_col)[row] = t[row+1] R[row+2][col] − t[row+2] R[row+1][col]
        let (r, t) = (self.rotation, self.translation);
        let (p, q) = ((row + 1) % 3, (row + 2) % 3);
        Dual::new(r[(row, col)], t[p] * r[(q, col)] - t[q] * r[(p, col)])
    }
}

/// The parity of the axis pair `(i, j)`: +1 when `j` follows `i` cyclically (x→y→z→x).
#[inline]
fn parity<T: RealField + Copy>(i: usize, j: usize) -> T {
    if (i + 1) % 3 == j {
        T::one()
    } else {
        -T::one()
    }
}

/// The conditioning figure of an intrinsic sequence: `cos β` (Tait–Bryan) or `sin β` (proper
/// Euler), both ≥ 0 in the canonical range.
///
/// Tait–Bryan `R = Rᵢ(α) Rⱼ(β) Rₖ(γ)`: `R[i][k] = ±sin β`, `√(R[i][i]² + R[i][j]²) = cos β`.
/// Proper Euler `R = Rᵢ(α) Rⱼ(β) Rᵢ(γ)`: `R[i][i] = cos β`, `√(R[i][j]² + R[i][l]²) = sin β`.
/// Entries of a rotation are bounded by 1, so the plain square root cannot overflow (no hypot).
#[inline(always)]
fn conditioning<F: RealField + Copy, S: DualNum<F>>(m: &impl Entries<S>, axes: [usize; 3]) -> S {
    let (a, b) = conditioning_entries(m, axes);
    (a * a + b * b).sqrt()
}

/// The two entries whose norm is the conditioning figure.
#[inline(always)]
fn conditioning_entries<S>(m: &impl Entries<S>, axes: [usize; 3]) -> (S, S) {
    let (i, j, k) = (axes[0], axes[1], axes[2]);
    if i == k {
        (m.at(i, j), m.at(i, 3 - i - j))
    } else {
        (m.at(i, i), m.at(i, j))
    }
}

/// The dual conditioning figure from its real part `kappa > 0` without a second square root:
/// `d√(a² + b²) = (a a′ + b b′) / √(a² + b²)`.
#[inline(always)]
fn dual_conditioning<T: RealField + Copy>(
    m: &impl Entries<Dual<T>>,
    axes: [usize; 3],
    kappa: T,
) -> Dual<T> {
    let (a, b) = conditioning_entries(m, axes);
    Dual::new(kappa, (a.real * a.dual + b.real * b.dual) / kappa)
}

/// The `atan2` arguments `(y, x)` of the three angles of an intrinsic sequence away from the
/// lock, given its conditioning figure `κ` (Shuster & Markley, "General formula for extracting
/// the Euler angles", J. Guid. Control Dyn. 29 (2006), in matrix form); `e` is the parity of
/// `(i, j)`.
///
/// Tait–Bryan: `α = atan2(−e C[j][k], C[k][k])`, `β = atan2(e R[i][k], κ)`,
/// `γ = atan2(−e R[i][j], R[i][i])`.
/// Proper Euler (`l` the remaining axis): `α = atan2(C[j][i], −e C[l][i])`,
/// `β = atan2(κ, R[i][i])`, `γ = atan2(R[i][j], e R[i][l])`.
///
/// `C` are cofactors of `R` (`C[j][k] = R[i][j] R[k][i] − R[i][i] R[k][j]`, `C[k][k] =
/// R[i][i] R[j][j] − R[i][j] R[j][i]`; `C[j][i] = R[i][l] R[l][j] − R[i][j] R[l][l]`,
/// `C[l][i] = R[i][j] R[j][l] − R[i][l] R[j][j]`), which for a rotation equal the entries
/// (`C = R`, Shuster & Markley's formulas). They are the products `R Rₖ(γ)ᵀ` (resp.
/// `R Rᵢ(γ)ᵀ`) built from γ's own `atan2` arguments, scaled by `κ`, since
/// `Rᵢ(α) = R Rₖ(γ)ᵀ Rⱼ(β)ᵀ`. Near the lock the entries are O(κ) with absolute rounding
/// errors, so α from them is off by `eps / κ` and the rebuilt `R(α, β, γ)` by as much; α from
/// the cofactors is consistent with γ and rebuilds `R` to rounding (as scipy ≥ 1.11 does from
/// the quaternion through α ± γ, Bernardes & Viollet 2022).
/// The middle angle from both its sine and cosine keeps β accurate near the lock, where
/// asin/acos lose half the digits.
#[inline(always)]
fn angle_arguments<F, S>(m: &impl Entries<S>, axes: [usize; 3], conditioning: S) -> [(S, S); 3]
where
    F: RealField + Copy,
    S: Copy + Neg<Output = S> + Mul<F, Output = S> + Mul<Output = S> + Sub<Output = S>,
{
    let (i, j, k) = (axes[0], axes[1], axes[2]);
    let e = parity::<F>(i, j);
    if i == k {
        let l = 3 - i - j;
        let (rij, ril) = (m.at(i, j), m.at(i, l));
        let cji = ril * m.at(l, j) - rij * m.at(l, l);
        let cli = rij * m.at(j, l) - ril * m.at(j, j);
        [(cji, -cli * e), (conditioning, m.at(i, i)), (rij, ril * e)]
    } else {
        let (rii, rij) = (m.at(i, i), m.at(i, j));
        let cjk = rij * m.at(k, i) - rii * m.at(k, j);
        let ckk = rii * m.at(j, j) - rij * m.at(j, i);
        [
            (-cjk * e, ckk),
            (m.at(i, k) * e, conditioning),
            (-rij * e, rii),
        ]
    }
}

/// Maps an atan2 result of exactly −π to +π, so first and third angles lie in (−π, π].
#[inline(always)]
fn half_open<F: RealField + Copy, S: DualNum<F>>(angle: S) -> S {
    if angle.re() <= -F::pi() {
        angle + S::from_real(F::two_pi())
    } else {
        angle
    }
}

/// Index triple of a sequence's axes.
#[inline(always)]
fn indices(sequence: Sequence) -> [usize; 3] {
    sequence.axes().map(Axis::index)
}

/// The Euler angles of a rotation matrix (real or dual) for an intrinsic sequence away from
/// the lock, given its conditioning figure.
#[inline(always)]
fn intrinsic_angles<F: RealField + Copy, S: DualNum<F>>(
    m: &impl Entries<S>,
    axes: [usize; 3],
    conditioning: S,
) -> [S; 3] {
    let [(ya, xa), (yb, xb), (yc, xc)] = angle_arguments::<F, S>(m, axes, conditioning);
    [
        half_open(ya.atan2(xa)),
        yb.atan2(xb),
        half_open(yc.atan2(xc)),
    ]
}

/// The locked case for an intrinsic sequence `Rᵢ(α) Rⱼ(β) Rₖ(γ)` (conventions §6): the middle
/// angle as usual; the angle that is last in the user's order set to 0 (γ, or α when the user's
/// sequence is extrinsic, as scipy); the other outer angle the rotation about its axis nearest to
/// the remaining factor of `R`. Translations by least squares on the two distinct axes, which are
/// orthonormal, so `dₖ = t·uₖ`; the rest of `t` is returned as unrepresentable.
fn intrinsic_locked<T: RealField + Copy>(
    r: &Matrix3<T>,
    t: &Vector3<T>,
    sequence: Sequence,
    zero_first: bool,
) -> ([T; 3], [T; 3], Vector3<T>) {
    let axes = indices(sequence);
    let [first, second, third] = sequence.axes();
    let [_, (y, x), _] = angle_arguments::<T, T>(r, axes, conditioning(r, axes));
    let b = crate::atan2::atan2(y, x);
    let rb = elementary_rotation(second, b);
    let e = |axis: Axis| Vector3::ith(axis.index(), T::one());
    let (angles, u_a, u_b) = if zero_first {
        // R ≈ Rⱼ(β) Rₖ(γ): γ fits Rⱼ(β)ᵀ R; axes e_j and Rⱼ(β) e_k
        let c = nearest_angle_about(third, &(rb.transpose() * r));
        ([T::zero(), b, c], e(second), rb * e(third))
    } else {
        // R ≈ Rᵢ(α) Rⱼ(β): α fits R Rⱼ(β)ᵀ; axes e_i and Rᵢ(α) e_j
        let a = nearest_angle_about(first, &(r * rb.transpose()));
        (
            [a, b, T::zero()],
            e(first),
            elementary_rotation(first, a) * e(second),
        )
    };
    let (da, db) = (t.dot(&u_a), t.dot(&u_b));
    let rest = t - u_a * da - u_b * db;
    let displacements = if zero_first {
        [T::zero(), da, db]
    } else {
        [da, db, T::zero()]
    };
    (angles, displacements, rest)
}

/// The angle of the rotation about `axis` nearest to `m` (Frobenius): with `(axis, p, q)` cyclic,
/// `atan2(M_qp − M_pq, M_pp + M_qq)`, in (−π, π].
#[inline]
fn nearest_angle_about<T: RealField + Copy>(axis: Axis, m: &Matrix3<T>) -> T {
    let (p, q) = ((axis.index() + 1) % 3, (axis.index() + 2) % 3);
    half_open(T::atan2(m[(q, p)] - m[(p, q)], m[(p, p)] + m[(q, q)]))
}

/// Extracts the dual Euler angles of a dual transformation matrix (conventions §5, §6).
///
/// Angles in radians: first and third in (−π, π], the middle in [−π/2, π/2] (Tait–Bryan) or
/// [0, π] (proper Euler). Translations in the length unit of the matrix's dual part. The
/// matrix's real part is taken as a rotation; validate measured data first
/// ([`DualMatrix3::try_from_rigid_motion`]).
///
/// # Examples
/// ```
/// use dualeuler_core::{compose, extract, ExtractOptions, Sequence};
/// let seq: Sequence = "zxz".parse().unwrap();
/// let m = compose(seq, [0.1, 0.2, 0.3], [4.0, 5.0, 6.0f64]);
/// let e = extract(seq, &m, &ExtractOptions::default());
/// assert!((e.angles.displacements()[1] - 5.0).abs() < 1e-12);
/// ```
#[inline(always)]
#[must_use]
pub fn extract<T: RealField + Copy>(
    sequence: Sequence,
    m: &DualMatrix3<T>,
    options: &ExtractOptions<T>,
) -> DualEulerExtraction<T> {
    extract_entries(sequence, &m.real, m, || m.translation(), options)
}

/// [`extract`] of the motion `x ↦ R x + t`, with the dual entries `[t]× R` made on demand.
#[inline(always)]
fn extract_rigid<T: RealField + Copy>(
    sequence: Sequence,
    rotation: &Matrix3<T>,
    translation: &Vector3<T>,
    options: &ExtractOptions<T>,
) -> DualEulerExtraction<T> {
    let motion = RigidMotion {
        rotation,
        translation,
    };
    extract_entries(sequence, rotation, &motion, || *translation, options)
}

/// The extraction over any source of dual entries; `translation` is needed only when locked.
#[inline(always)]
fn extract_entries<T: RealField + Copy>(
    sequence: Sequence,
    rotation: &Matrix3<T>,
    entries: &impl Entries<Dual<T>>,
    translation: impl FnOnce() -> Vector3<T>,
    options: &ExtractOptions<T>,
) -> DualEulerExtraction<T> {
    let intrinsic = sequence.to_intrinsic();
    let axes = indices(intrinsic);
    let kappa = conditioning::<T, T>(rotation, axes);
    let (angles, locked, unrepresented) = if kappa < options.lock_threshold {
        let zero_first = sequence.frame() == Frame::Extrinsic;
        let (angles, displacements, rest) =
            intrinsic_locked(rotation, &translation(), intrinsic, zero_first);
        (
            core::array::from_fn(|k| Dual::new(angles[k], displacements[k])),
            true,
            rest,
        )
    } else {
        // the real formulas in dual arithmetic give the translations as the dual parts
        let c = dual_conditioning(entries, axes, kappa);
        (intrinsic_angles(entries, axes, c), false, Vector3::zeros())
    };
    DualEulerExtraction {
        angles: EulerAngles {
            sequence,
            angles: in_sequence_order(sequence, angles),
        },
        conditioning: kappa,
        locked,
        unrepresented,
    }
}

/// Reverses an intrinsic triple into the order of an extrinsic `sequence` (identity otherwise).
#[inline(always)]
fn in_sequence_order<S>(sequence: Sequence, [a, b, c]: [S; 3]) -> [S; 3] {
    match sequence.frame() {
        Frame::Intrinsic => [a, b, c],
        Frame::Extrinsic => [c, b, a],
    }
}

/// Extracts the (real) Euler angles of a rotation matrix, with the conditioning figure and the
/// lock flag of conventions §6 (third angle 0 when locked, as scipy): the real kernel alone.
#[must_use]
pub fn extract_angles<T: RealField + Copy>(
    sequence: Sequence,
    rotation: &Matrix3<T>,
    options: &ExtractOptions<T>,
) -> (EulerAngles<T>, T, bool) {
    let intrinsic = sequence.to_intrinsic();
    let axes = indices(intrinsic);
    let kappa = conditioning::<T, T>(rotation, axes);
    let locked = kappa < options.lock_threshold;
    let angles = if locked {
        let zero_first = sequence.frame() == Frame::Extrinsic;
        intrinsic_locked(rotation, &Vector3::zeros(), intrinsic, zero_first).0
    } else {
        intrinsic_angles(rotation, axes, kappa)
    };
    let angles = in_sequence_order(sequence, angles);
    (EulerAngles { sequence, angles }, kappa, locked)
}

/// The equivalent solution of the same motion: Tait–Bryan `(α + π, π − β, γ + π)`, proper Euler
/// `(α + π, −β, γ + π)`; the second screw axis reverses, so `d₂ → −d₂` (conventions §5).
#[must_use]
#[inline(always)]
pub fn alternative<T: RealField + Copy>(angles: &DualEulerAngles<T>) -> DualEulerAngles<T> {
    let pi = T::pi();
    let [a, b, c] = angles.angles;
    let beta = if angles.sequence.is_proper_euler() {
        -b.real
    } else {
        pi - b.real
    };
    EulerAngles {
        sequence: angles.sequence,
        angles: [
            Dual::new(a.real + pi, a.dual),
            Dual::new(beta, -b.dual),
            Dual::new(c.real + pi, c.dual),
        ],
    }
}

/// `x + 2πn` nearest to `reference` (`x` itself when within π of it).
#[inline(always)]
fn unwrap_near<T: RealField + Copy>(x: T, reference: T) -> T {
    // both sides computed, then selected without a branch (a random series would mispredict
    // it); `round` is one instruction in the batch loops' instruction sets (a library call on
    // baseline x86-64, which `nearest_to`'s first test keeps off a smooth series)
    let d = reference - x;
    let shifted = x + (d * T::two_pi().recip()).round() * T::two_pi();
    select_unpredictable(d.abs() <= T::pi(), x, shifted)
}

/// Among the two equivalent solutions of `angles` and their 2π shifts, the one nearest to
/// `previous` (the angles of the previous frame): the continuity option of conventions §5.
/// The translations follow the chosen solution, so the motion is unchanged. Inlined into the
/// batch loops, so that it gets their instruction set.
#[must_use]
#[inline(always)]
pub fn nearest_to<T: RealField + Copy>(
    angles: &DualEulerAngles<T>,
    previous: &[T; 3],
) -> DualEulerAngles<T> {
    let shifted = |e: DualEulerAngles<T>| {
        let mut e = e;
        for (angle, &p) in e.angles.iter_mut().zip(previous) {
            angle.real = unwrap_near(angle.real, p);
        }
        e
    };
    let distance = |e: &DualEulerAngles<T>| {
        e.angles
            .iter()
            .zip(previous)
            .fold(T::zero(), |s, (a, &p)| s + (a.real - p) * (a.real - p))
    };
    // within π/4 of the previous frame in every angle, the angles themselves are the nearest:
    // no 2π shift is nearer, and the alternative's outer angles differ by more than 3π/4, so
    // 2·(3π/4)² > 3·(π/4)². One test of all three, not three short-circuit branches: well
    // predicted on a smooth series, and nothing on its path waits for a rounding.
    let quarter = T::frac_pi_4();
    let near = angles
        .angles
        .iter()
        .zip(previous)
        .fold(true, |near, (a, &p)| near & ((a.real - p).abs() < quarter));
    if near {
        return *angles;
    }
    // otherwise both solutions are computed and one selected without a branch, which on a
    // random series would be a coin toss
    let first = shifted(*angles);
    let second = shifted(alternative(angles));
    select_unpredictable(distance(&second) < distance(&first), second, first)
}

/// Why a batch extraction failed.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum BatchError {
    /// The input and output slices have different lengths.
    LengthMismatch {
        /// Number of rotations.
        rotations: usize,
        /// Number of translations.
        translations: usize,
        /// Length of the output slice.
        output: usize,
    },
    /// Frame `index` is not a rigid motion.
    Frame {
        /// The frame's index.
        index: usize,
        /// What is wrong with it.
        error: RotationError,
    },
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LengthMismatch {
                rotations,
                translations,
                output,
            } => write!(
                f,
                "length mismatch: {rotations} rotations, {translations} translations, output for {output} frames"
            ),
            Self::Frame { index, error } => write!(f, "frame {index}: {error}"),
        }
    }
}

impl core::error::Error for BatchError {}

/// Evaluates `$body` with `$s` a compile-time constant equal to `$sequence`, so that in hot
/// loops the axis-index arithmetic of the kernels folds away (one specialised loop per
/// convention).
macro_rules! with_constant_sequence {
    ($sequence:expr, |$s:ident| $body:expr) => {
        with_constant_sequence!(@arms $sequence, $s, $body,
            [X Y Z, X Z Y, Y X Z, Y Z X, Z X Y, Z Y X, X Y X, X Z X, Y X Y, Y Z Y, Z X Z, Z Y Z])
    };
    (@arms $sequence:expr, $s:ident, $body:expr, [$($a:ident $b:ident $c:ident),*]) => {
        match ($sequence.axes(), $sequence.frame()) {
            $(
                ([Axis::$a, Axis::$b, Axis::$c], Frame::Intrinsic) => {
                    const $s: Sequence =
                        Sequence::from_parts([Axis::$a, Axis::$b, Axis::$c], Frame::Intrinsic);
                    $body
                }
                ([Axis::$a, Axis::$b, Axis::$c], Frame::Extrinsic) => {
                    const $s: Sequence =
                        Sequence::from_parts([Axis::$a, Axis::$b, Axis::$c], Frame::Extrinsic);
                    $body
                }
            )*
            _ => {
                #[allow(non_snake_case)]
                let $s = $sequence;
                $body
            }
        }
    };
}

/// Extracts the dual Euler angles of every frame `x ↦ Rₙ x + tₙ` into `out`.
///
/// Each rotation is checked (finite, orthogonal within [`ExtractOptions::tolerance`] on
/// `‖RᵀR − I‖_F`, proper) and re-orthonormalised when it is not exact to rounding. With
/// [`ExtractOptions::continuous`], each frame takes the solution nearest to the previous
/// frame's ([`Continuity`]).
///
/// # Errors
/// [`BatchError`] on mismatched lengths or a frame that is not a rigid motion; `out` then holds
/// the frames before it.
pub fn extract_batch<T: RealField + Copy>(
    sequence: Sequence,
    rotations: &[Matrix3<T>],
    translations: &[Vector3<T>],
    options: &ExtractOptions<T>,
    out: &mut [DualEulerExtraction<T>],
) -> Result<(), BatchError> {
    check_lengths(rotations.len(), translations.len(), out.len())?;
    extract_each(sequence, rotations, translations, options, |index, e| {
        out[index] = e;
    })
}

/// [`extract_batch`] handing each frame's result to `sink(index, extraction)` instead of a
/// slice, so callers can write straight into their own layout (e.g. numpy arrays).
///
/// # Errors
/// [`BatchError`] on mismatched lengths or a frame that is not a rigid motion; `sink` has then
/// seen the frames before it.
pub fn extract_each<T: RealField + Copy>(
    sequence: Sequence,
    rotations: &[Matrix3<T>],
    translations: &[Vector3<T>],
    options: &ExtractOptions<T>,
    sink: impl FnMut(usize, DualEulerExtraction<T>),
) -> Result<(), BatchError> {
    let mut continuity = Continuity::new(options.continuous);
    extract_each_continuing(
        sequence,
        rotations,
        translations,
        options,
        &mut continuity,
        sink,
    )
}

/// [`extract_each`] continuing a series extracted in pieces: `continuity` is the state after
/// the frames before these, and after these on return (`options.continuous` is then not
/// read). The continuity step runs inside the vectorised loop.
///
/// # Errors
/// As [`extract_each`].
pub fn extract_each_continuing<T: RealField + Copy>(
    sequence: Sequence,
    rotations: &[Matrix3<T>],
    translations: &[Vector3<T>],
    options: &ExtractOptions<T>,
    continuity: &mut Continuity<T>,
    mut sink: impl FnMut(usize, DualEulerExtraction<T>),
) -> Result<(), BatchError> {
    check_lengths(rotations.len(), translations.len(), rotations.len())?;
    vectorized(ExtractBatch {
        sequence,
        rotations,
        translations,
        options,
        continuity,
        sink: &mut sink,
    })
}

/// The arguments of [`extract_each`], as a [`Batch`] for [`vectorized`].
struct ExtractBatch<'a, T: RealField + Copy, K> {
    sequence: Sequence,
    rotations: &'a [Matrix3<T>],
    translations: &'a [Vector3<T>],
    options: &'a ExtractOptions<T>,
    continuity: &'a mut Continuity<T>,
    sink: &'a mut K,
}

impl<T: RealField + Copy, K: FnMut(usize, DualEulerExtraction<T>)> Batch
    for ExtractBatch<'_, T, K>
{
    type Output = Result<(), BatchError>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        with_constant_sequence!(self.sequence, |SEQUENCE| batch_loop(SEQUENCE, self))
    }
}

/// One length for rotations, translations and outputs.
fn check_lengths(rotations: usize, translations: usize, output: usize) -> Result<(), BatchError> {
    if rotations == translations && rotations == output {
        Ok(())
    } else {
        Err(BatchError::LengthMismatch {
            rotations,
            translations,
            output,
        })
    }
}

/// The loop of [`extract_batch`], inlined into each constant-sequence arm (`sequence` is the
/// arm's constant, not the batch's field): groups of [`LANES`] frames through
/// [`extract_lanes`], the lanes it does not cover and the last frames one by one, in frame
/// order.
#[inline(always)]
fn batch_loop<T: RealField + Copy>(
    sequence: Sequence,
    batch: ExtractBatch<'_, T, impl FnMut(usize, DualEulerExtraction<T>)>,
) -> Result<(), BatchError> {
    let ExtractBatch {
        rotations,
        translations,
        options,
        continuity,
        sink,
        ..
    } = batch;
    // one frame: checked (finite, a rotation within the tolerance), re-orthonormalised when
    // not exact to rounding, extracted
    let checked = |index: usize| {
        let (rotation, t) = (&rotations[index], &translations[index]);
        let error = |error| BatchError::Frame { index, error };
        // one test for three: a NaN or infinity makes the sum non-finite (and so, rarely, does
        // overflow of finite parts, which the exact test then clears)
        if !(t.x + t.y + t.z).is_finite() && t.iter().any(|x| !x.is_finite()) {
            return Err(error(RotationError::NotFinite));
        }
        let r = validate_rotation(rotation, options.tolerance).map_err(error)?;
        Ok(extract_rigid(sequence, &r, t, options))
    };
    {
        let groups = rotations
            .chunks_exact(LANES)
            .zip(translations.chunks_exact(LANES));
        for (g, (r, t)) in groups.enumerate() {
            let ([a, b, c], kappa, covered) = extract_lanes(sequence, r, t, options);
            for l in 0..LANES {
                let index = g * LANES + l;
                let e = if covered[l] {
                    DualEulerExtraction {
                        angles: EulerAngles {
                            sequence,
                            angles: in_sequence_order(
                                sequence,
                                [
                                    Dual::new(a.re[l], a.du[l]),
                                    Dual::new(b.re[l], b.du[l]),
                                    Dual::new(c.re[l], c.du[l]),
                                ],
                            ),
                        },
                        conditioning: kappa[l],
                        locked: false,
                        unrepresented: Vector3::zeros(),
                    }
                } else {
                    checked(index)?
                };
                sink(index, continuity.next(e));
            }
        }
        for index in rotations.len() / LANES * LANES..rotations.len() {
            sink(index, continuity.next(checked(index)?));
        }
        Ok(())
    }
}

/// The continuity option over a series of frames (conventions §5): each extraction handed to
/// [`next`](Self::next) takes the solution nearest to the previous one's ([`nearest_to`]),
/// which it then becomes. The state of the batch forms, public so that callers extracting a
/// series in pieces (or skipping frames without a motion) keep one continuous series.
///
/// # Examples
/// ```
/// use dualeuler_core::{Continuity, DualMatrix3, ExtractOptions, Sequence, extract};
/// use nalgebra::{Rotation3, Vector3};
/// let mut continuity = Continuity::new(true);
/// let mut last = 0.0;
/// for k in 0..8 {
///     // a turn about z in steps of 60°: the first angle goes on past π
///     let r = Rotation3::from_euler_angles(0.0, 0.0, 1.047 * f64::from(k));
///     let m = DualMatrix3::from_rotation_translation(r.matrix(), &Vector3::zeros());
///     let e = continuity.next(extract(Sequence::ZYX, &m, &ExtractOptions::default()));
///     last = e.angles.angles()[0];
/// }
/// assert!((last - 7.0 * 1.047).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, PartialEq, Debug, Default)]
pub struct Continuity<T> {
    enabled: bool,
    previous: Option<[T; 3]>,
}

impl<T: RealField + Copy> Continuity<T> {
    /// The state before the first frame; `enabled = false` passes every extraction through.
    #[must_use]
    pub fn new(enabled: bool) -> Self {
        Self {
            enabled,
            previous: None,
        }
    }

    /// The angles of the last frame handed to [`next`](Self::next) (`None` before the first,
    /// or when disabled).
    #[must_use]
    pub fn previous(&self) -> Option<[T; 3]> {
        self.previous
    }

    /// `e` with the solution nearest to the previous frame's when enabled (the translations
    /// follow it, so the motion is unchanged); it becomes the previous frame.
    #[inline(always)]
    pub fn next(&mut self, mut e: DualEulerExtraction<T>) -> DualEulerExtraction<T> {
        if self.enabled {
            if let Some(p) = &self.previous {
                e.angles = nearest_to(&e.angles, p);
            }
            self.previous = Some(e.angles.angles());
        }
        e
    }
}

/// The dual entries `R + ε [t]× R` of [`LANES`] rigid motions, from their rotations (columns
/// major, `r[3 col + row]`) and translations, made on demand as [`RigidMotion`]'s.
struct RigidMotions<'a, T> {
    r: &'a [Lanes<T>; 9],
    t: &'a [Lanes<T>; 3],
}

impl<T: RealField + Copy> Entries<Duals<T>> for RigidMotions<'_, T> {
    #[inline(always)]
    fn at(&self, row: usize, col: usize) -> Duals<T> {
        let (r, t) = (self.r, self.t);
        let (p, q) = ((row + 1) % 3, (row + 2) % 3);
        Duals {
            re: r[3 * col + row],
            du: lanes!(|l| t[p][l] * r[3 * col + q][l] - t[q][l] * r[3 * col + p][l]),
        }
    }
}

/// [`extract_rigid`] of [`LANES`] frames at once, the same formulas lane by lane (and so the
/// same results), as the dual angles in the intrinsic order, the conditioning figures and the
/// lanes they cover: rotations exact to rounding and proper, finite translations, not locked,
/// regular `atan2` arguments. The other lanes are garbage and must be redone frame by frame.
#[inline(always)]
fn extract_lanes<T: RealField + Copy>(
    sequence: Sequence,
    rotations: &[Matrix3<T>],
    translations: &[Vector3<T>],
    options: &ExtractOptions<T>,
) -> ([Duals<T>; 3], Lanes<T>, Lanes<bool>) {
    let mut r = [[T::zero(); LANES]; 9];
    let mut t = [[T::zero(); LANES]; 3];
    for l in 0..LANES {
        for e in 0..9 {
            r[e][l] = rotations[l][e];
        }
        for e in 0..3 {
            t[e][l] = translations[l][e];
        }
    }
    let usable = lanes!(
        bool | l | {
            let a = [r[0][l], r[1][l], r[2][l]];
            let b = [r[3][l], r[4][l], r[5][l]];
            let c = [r[6][l], r[7][l], r[8][l]];
            // det R = a · (b × c)
            let det = a[0] * (b[1] * c[2] - b[2] * c[1])
                + a[1] * (b[2] * c[0] - b[0] * c[2])
                + a[2] * (b[0] * c[1] - b[1] * c[0]);
            orthogonality_error2(a, b, c) <= exact_tolerance2()
                && det > T::zero()
                && (t[0][l] + t[1][l] + t[2][l]).is_finite()
        }
    );
    let axes = indices(sequence.to_intrinsic());
    let motion = RigidMotions { r: &r, t: &t };
    let (a, b) = conditioning_entries(&motion, axes);
    let kappa = lanes!(|l| (a.re[l] * a.re[l] + b.re[l] * b.re[l]).sqrt());
    // the dual conditioning figure as in `dual_conditioning`
    let conditioning = Duals {
        re: kappa,
        du: lanes!(|l| (a.re[l] * a.du[l] + b.re[l] * b.du[l]) / kappa[l]),
    };
    let [(ya, xa), (yb, xb), (yc, xc)] =
        angle_arguments::<T, Duals<T>>(&motion, axes, conditioning);
    let ((first, ra), (second, rb), (third, rc)) = (ya.atan2(xa), yb.atan2(xb), yc.atan2(xc));
    let (pi, two_pi) = (T::pi(), T::two_pi());
    let (mut first, mut third) = (first, third);
    for l in 0..LANES {
        // `half_open`
        first.re[l] = if first.re[l] <= -pi {
            first.re[l] + two_pi
        } else {
            first.re[l]
        };
        third.re[l] = if third.re[l] <= -pi {
            third.re[l] + two_pi
        } else {
            third.re[l]
        };
    }
    let covered = lanes!(
        bool | l | usable[l] && kappa[l] >= options.lock_threshold && ra[l] && rb[l] && rc[l]
    );
    ([first, second, third], kappa, covered)
}
