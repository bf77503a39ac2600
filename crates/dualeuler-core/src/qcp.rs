//! The rotation maximising `tr(R S)` for a cross-covariance `S`, by QCP (Theobald 2005, Acta
//! Cryst. A 61, 478; Liu, Agrafiotis & Theobald 2010, J. Comput. Chem. 31, 1561): the unit
//! quaternion of the largest eigenvalue of Horn's 4×4 key matrix (Horn 1987, J. Opt. Soc.
//! Am. A 4, 629), the eigenvalue by Newton's method on the characteristic polynomial from an
//! upper bound, the eigenvector from the adjugate of `N − λI`.
//!
//! The three phases ([`characteristic`], [`newton_step`], [`eigen_rotation`]) are free of
//! branches, so the batch fit runs each across [`LANES`](crate::lanes::LANES) frames at once;
//! [`rotation_from_covariance`] runs them on one frame.

use nalgebra::{Matrix3, Matrix4, RealField, Vector4};

#[inline(always)]
fn lit<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Newton's iterations at most (from the upper bound it converges in a handful).
pub(crate) const NEWTON_ITERATIONS: usize = 50;

/// Horn's key matrix (Horn 1987, Eq. 4.8 ff.) of the cross-covariance `S = Σ wᵢ xᵢ yᵢᵀ`
/// (`S_ab = Σ wᵢ x_a y_b`): its largest eigenvalue is `max_R tr(R S)` and its eigenvector the
/// unit quaternion `(w, x, y, z)` of that `R`.
#[inline(always)]
pub(crate) fn key_matrix<T: RealField + Copy>(s: &Matrix3<T>) -> Matrix4<T> {
    let (sxx, sxy, sxz) = (s[(0, 0)], s[(0, 1)], s[(0, 2)]);
    let (syx, syy, syz) = (s[(1, 0)], s[(1, 1)], s[(1, 2)]);
    let (szx, szy, szz) = (s[(2, 0)], s[(2, 1)], s[(2, 2)]);
    let (a, b, cc, d) = (syz - szy, szx - sxz, sxy - syx, sxx + syy + szz);
    Matrix4::new(
        d,
        a,
        b,
        cc,
        a,
        sxx - syy - szz,
        sxy + syx,
        szx + sxz,
        b,
        sxy + syx,
        -sxx + syy - szz,
        syz + szy,
        cc,
        szx + sxz,
        syz + szy,
        -sxx - syy + szz,
    )
}

/// The 2×2 minors of rows 0–1 (`s`) and rows 2–3 (`c`) of a 4×4 matrix, the Laplace expansion
/// shared by the determinant and the adjugate.
#[inline(always)]
fn minors4<T: RealField + Copy>(a: &Matrix4<T>) -> ([T; 6], [T; 6]) {
    let m = |i, j| a[(i, j)];
    let s0 = m(0, 0) * m(1, 1) - m(1, 0) * m(0, 1);
    let s1 = m(0, 0) * m(1, 2) - m(1, 0) * m(0, 2);
    let s2 = m(0, 0) * m(1, 3) - m(1, 0) * m(0, 3);
    let s3 = m(0, 1) * m(1, 2) - m(1, 1) * m(0, 2);
    let s4 = m(0, 1) * m(1, 3) - m(1, 1) * m(0, 3);
    let s5 = m(0, 2) * m(1, 3) - m(1, 2) * m(0, 3);
    let c5 = m(2, 2) * m(3, 3) - m(3, 2) * m(2, 3);
    let c4 = m(2, 1) * m(3, 3) - m(3, 1) * m(2, 3);
    let c3 = m(2, 1) * m(3, 2) - m(3, 1) * m(2, 2);
    let c2 = m(2, 0) * m(3, 3) - m(3, 0) * m(2, 3);
    let c1 = m(2, 0) * m(3, 2) - m(3, 0) * m(2, 2);
    let c0 = m(2, 0) * m(3, 1) - m(3, 0) * m(2, 1);
    ([s0, s1, s2, s3, s4, s5], [c0, c1, c2, c3, c4, c5])
}

/// Determinant of a 4×4 matrix by Laplace expansion in 2×2 minors of rows 0–1 and 2–3.
#[inline(always)]
fn determinant4<T: RealField + Copy>(a: &Matrix4<T>) -> T {
    let ([s0, s1, s2, s3, s4, s5], [c0, c1, c2, c3, c4, c5]) = minors4(a);
    s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
}

/// Adjugate of a 4×4 matrix by Laplace expansion in 2×2 minors of rows 0–1 and 2–3
/// (`A · adj(A) = det(A) I`), as its four rows.
#[inline(always)]
fn adjugate4<T: RealField + Copy>(a: &Matrix4<T>) -> [Vector4<T>; 4] {
    let m = |i, j| a[(i, j)];
    let ([s0, s1, s2, s3, s4, s5], [c0, c1, c2, c3, c4, c5]) = minors4(a);
    [
        Vector4::new(
            m(1, 1) * c5 - m(1, 2) * c4 + m(1, 3) * c3,
            -m(0, 1) * c5 + m(0, 2) * c4 - m(0, 3) * c3,
            m(3, 1) * s5 - m(3, 2) * s4 + m(3, 3) * s3,
            -m(2, 1) * s5 + m(2, 2) * s4 - m(2, 3) * s3,
        ),
        Vector4::new(
            -m(1, 0) * c5 + m(1, 2) * c2 - m(1, 3) * c1,
            m(0, 0) * c5 - m(0, 2) * c2 + m(0, 3) * c1,
            -m(3, 0) * s5 + m(3, 2) * s2 - m(3, 3) * s1,
            m(2, 0) * s5 - m(2, 2) * s2 + m(2, 3) * s1,
        ),
        Vector4::new(
            m(1, 0) * c4 - m(1, 1) * c2 + m(1, 3) * c0,
            -m(0, 0) * c4 + m(0, 1) * c2 - m(0, 3) * c0,
            m(3, 0) * s4 - m(3, 1) * s2 + m(3, 3) * s0,
            -m(2, 0) * s4 + m(2, 1) * s2 - m(2, 3) * s0,
        ),
        Vector4::new(
            -m(1, 0) * c3 + m(1, 1) * c1 - m(1, 2) * c0,
            m(0, 0) * c3 - m(0, 1) * c1 + m(0, 2) * c0,
            -m(3, 0) * s3 + m(3, 1) * s1 - m(3, 2) * s0,
            m(2, 0) * s3 - m(2, 1) * s1 + m(2, 2) * s0,
        ),
    ]
}

/// The characteristic polynomial `P(λ) = λ⁴ + c₂ λ² + c₁ λ + c₀` of a key matrix (trace 0).
#[derive(Clone, Copy)]
pub(crate) struct Polynomial<T> {
    pub(crate) c2: T,
    pub(crate) c1: T,
    pub(crate) c0: T,
}

/// The characteristic polynomial of the key matrix `n` of `s` (Theobald 2005, Eq. 5–8:
/// `c₂ = −2 ‖S‖²_F`, `c₁ = −8 det S`, `c₀ = det N`) and Newton's start, an upper bound of the
/// largest eigenvalue: `bound` (`(Σ w‖x‖² + Σ w‖y‖²)/2` by Cauchy–Schwarz, exact on noise-free
/// data) or `√3 ‖S‖_F` (as `λ_max = σ₁ + σ₂ ± σ₃`), the smaller. A start that is not positive
/// means no rotation is determined.
#[inline(always)]
pub(crate) fn characteristic<T: RealField + Copy>(
    s: &Matrix3<T>,
    n: &Matrix4<T>,
    bound: T,
) -> (Polynomial<T>, T) {
    let fro2 = s.norm_squared();
    let det = s[(0, 0)] * (s[(1, 1)] * s[(2, 2)] - s[(2, 1)] * s[(1, 2)])
        - s[(0, 1)] * (s[(1, 0)] * s[(2, 2)] - s[(2, 0)] * s[(1, 2)])
        + s[(0, 2)] * (s[(1, 0)] * s[(2, 1)] - s[(2, 0)] * s[(1, 1)]);
    let polynomial = Polynomial {
        c2: -lit::<T>(2.0) * fro2,
        c1: -lit::<T>(8.0) * det,
        c0: determinant4(n),
    };
    (polynomial, bound.min((lit::<T>(3.0) * fro2).sqrt()))
}

/// One Newton step on `P` from `lambda`, and whether to go on. From above the iteration
/// converges monotonically (P is convex and increasing right of its largest root); it stops
/// when `P′ ≤ 0` (no step) or the step is below 4 ulp of λ.
#[inline(always)]
pub(crate) fn newton_step<T: RealField + Copy>(p: &Polynomial<T>, lambda: T) -> (T, bool) {
    let l2 = lambda * lambda;
    let value = (l2 + p.c2) * l2 + p.c1 * lambda + p.c0;
    let slope = (lit::<T>(4.0) * l2 + lit::<T>(2.0) * p.c2) * lambda + p.c1;
    let step = value / slope;
    // NaN (from non-finite input) stops too; the eigenvector test then fails
    let advance = slope > T::zero();
    let next = if advance { lambda - step } else { lambda };
    let tolerance = T::default_epsilon() * lit(4.0);
    (next, advance && step.abs() > tolerance * next.abs())
}

/// The rotation of the eigenvector of `n` for its largest eigenvalue `lambda`, and whether that
/// eigenvalue is separated enough from the next one for the eigenvector to be accurate (else
/// the caller falls back to the SVD).
///
/// `adj(N − λI) = Π_{j≠1}(λⱼ − λ) q qᵀ` is symmetric and of rank one; its column (= row) with the
/// largest diagonal entry `|Π| qₖ²` is the best-conditioned multiple of `q`, and its norm is at
/// least `|Π(λⱼ − λ)|/2`: only `‖column‖ > 10⁻² λ³` is accepted.
#[inline(always)]
pub(crate) fn eigen_rotation<T: RealField + Copy>(n: &Matrix4<T>, lambda: T) -> (Matrix3<T>, bool) {
    let mut a = *n;
    for k in 0..4 {
        a[(k, k)] -= lambda;
    }
    let rows = adjugate4(&a);
    let (mut q, mut big) = (rows[0], rows[0][0].abs());
    for (k, row) in rows.iter().enumerate().skip(1) {
        let larger = row[k].abs() > big;
        q = if larger { *row } else { q };
        big = if larger { row[k].abs() } else { big };
    }
    let norm2 = q.norm_squared();
    let threshold = lambda * lambda * lambda * lit(1e-2);
    // written so that NaN is not separated
    let separated = norm2 > threshold * threshold;
    (quaternion_to_matrix(&q, norm2), separated)
}

/// The rotation matrix of the (not necessarily normalised) quaternion `(w, x, y, z)` of squared
/// norm `norm2`: `R = (w² − ‖v‖²) I + 2 v vᵀ + 2 w [v]×` divided by `norm2`, from the ten
/// products of the components.
#[inline(always)]
fn quaternion_to_matrix<T: RealField + Copy>(q: &Vector4<T>, norm2: T) -> Matrix3<T> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let inv = T::one() / norm2;
    let two = lit::<T>(2.0) * inv;
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Matrix3::new(
        (ww + xx - yy - zz) * inv,
        (xy - wz) * two,
        (xz + wy) * two,
        (xy + wz) * two,
        (ww - xx + yy - zz) * inv,
        (yz - wx) * two,
        (xz - wy) * two,
        (yz + wx) * two,
        (ww - xx - yy + zz) * inv,
    )
}

/// Whether the cross-covariance's bound `b = (Σ wᵢ‖xᵢ‖² + Σ wᵢ‖yᵢ‖²) / 2` lies outside
/// `[ε, 1/ε]`, where [`normalised`] divides by it. Inside, the characteristic polynomial's terms
/// (products of four key-matrix entries, each at most `3b`) stay far inside the range of f64 and
/// f32; outside, at marker scales such as 1e±100, they would overflow or underflow.
#[inline(always)]
pub(crate) fn needs_normalising<T: RealField + Copy>(bound: T) -> bool {
    let epsilon = T::default_epsilon();
    !(bound >= epsilon && bound <= T::one() / epsilon)
}

/// The cross-covariance and its bound, `(S / b, 1)` (by Cauchy–Schwarz no entry exceeds 1) where
/// [`needs_normalising`], else `(S, b)`: the rotation is the same, and ordinary data is spared
/// nine divisions.
#[inline(always)]
pub(crate) fn normalised<T: RealField + Copy>(s: &Matrix3<T>, bound: T) -> (Matrix3<T>, T) {
    if needs_normalising(bound) {
        (s / bound, T::one())
    } else {
        (*s, bound)
    }
}

/// The rotation maximising `tr(R S)`, or `None` when no positive start exists or the largest
/// eigenvalue is too close to the next one (the caller then uses the SVD). `bound` is an upper
/// bound of the largest eigenvalue (see [`characteristic`]).
#[inline]
pub(crate) fn rotation_from_covariance<T: RealField + Copy>(
    s: &Matrix3<T>,
    bound: T,
) -> Option<Matrix3<T>> {
    let n = key_matrix(s);
    let (p, mut lambda) = characteristic(s, &n, bound);
    if lambda <= T::zero() {
        return None;
    }
    for _ in 0..NEWTON_ITERATIONS {
        let (next, more) = newton_step(&p, lambda);
        lambda = next;
        if !more {
            break;
        }
    }
    match eigen_rotation(&n, lambda) {
        (r, true) => Some(r),
        (_, false) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjugate_is_determinant_times_inverse() {
        let a = Matrix4::new(
            4.0, 1.0, -2.0, 0.5, 1.0, 3.0, 0.2, -1.0, -2.0, 0.2, 5.0, 0.3, 0.5, -1.0, 0.3, 2.0,
        );
        let det = determinant4(&a);
        let rows = adjugate4(&a);
        let adj = Matrix4::from_rows(&rows.map(|r| r.transpose()));
        approx::assert_relative_eq!(det, a.determinant(), epsilon = 1e-12);
        approx::assert_relative_eq!(a * adj, Matrix4::identity() * det, epsilon = 1e-11);
        approx::assert_relative_eq!(adj, a.try_inverse().unwrap() * det, epsilon = 1e-11);
    }

    #[test]
    fn characteristic_polynomial_coefficients() {
        let s = Matrix3::new(3.0, 0.4, -0.2, 0.1, 2.0, 0.7, -0.5, 0.3, 1.0);
        let n = key_matrix(&s);
        let (p, _) = characteristic(&s, &n, 10.0);
        // P(λ) = det(N − λI) at a few λ against nalgebra's determinant
        for &l in &[-2.0, 0.5, 3.0] {
            let direct = (n - Matrix4::identity() * l).determinant();
            let value = l * l * l * l + p.c2 * l * l + p.c1 * l + p.c0;
            approx::assert_relative_eq!(direct, value, epsilon = 1e-10);
        }
    }

    #[test]
    fn qcp_equals_the_largest_eigenvector_of_the_key_matrix() {
        let s = Matrix3::new(3.0, 0.4, -0.2, 0.1, 2.0, 0.7, -0.5, 0.3, 1.0);
        let r = rotation_from_covariance(&s, 10.0).unwrap();
        // nalgebra's symmetric eigen-decomposition of N, independently
        let eigen = key_matrix(&s).symmetric_eigen();
        let k = eigen.eigenvalues.imax();
        let q = eigen.eigenvectors.column(k).into_owned();
        let (w, v) = (q[0], nalgebra::Vector3::new(q[1], q[2], q[3]));
        let expected = Matrix3::identity() * (w * w - v.norm_squared())
            + v * v.transpose() * 2.0
            + crate::skew(&v) * (2.0 * w);
        approx::assert_relative_eq!(r, expected, epsilon = 1e-13);
    }
}
