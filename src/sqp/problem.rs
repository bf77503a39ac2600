//! One frame's problem (the paper's Section 2.2): the centred vectors and their moments, `J`
//! and its gradient over the 18 entries of `(R, S)`, and the 12 constraints (A.8) with their
//! Jacobian and curvature. Conventions §7 `paper`.

use dualeuler_core::DualMatrix3;
use nalgebra::{Matrix3, Matrix4, Matrix6, Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};

/// Number of variables: the entries of R and S.
pub(super) const NX: usize = 18;
/// Number of equality constraints (A.8).
pub(super) const NC: usize = 12;
/// The six index pairs `(p, q)`, `p ≤ q`, of the independent entries of a symmetric 3×3 matrix.
pub(super) const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// A vector of the 18 variables.
pub(super) type Vec18 = SVector<f64, NX>;
/// An 18×18 matrix over the variables.
pub(super) type Mat18 = SMatrix<f64, NX, NX>;
/// The constraint values (A.8).
pub(super) type Constraints = SVector<f64, NC>;
/// The constraint Jacobian `∂c/∂x`.
pub(super) type Jac = SMatrix<f64, NC, NX>;

/// Index of `R[k][j]` in the variable vector (rows of R and S interleaved: `R₀ S₀ R₁ S₁ R₂ S₂`,
/// which makes `∇²J` block diagonal).
#[inline]
pub(super) fn ir(k: usize, j: usize) -> usize {
    6 * k + j
}

/// Index of `S[k][j]` in the variable vector.
#[inline]
pub(super) fn is(k: usize, j: usize) -> usize {
    6 * k + 3 + j
}

/// The paper's data of one frame: centred vectors and their moments (Section 2.2).
#[derive(Debug)]
pub(super) struct Problem {
    pub(super) v0: Vec<Vector3<f64>>,
    pub(super) w0: Vec<Vector3<f64>>,
    pub(super) v: Vec<Vector3<f64>>,
    pub(super) w: Vec<Vector3<f64>>,
    /// `∇²J` (constant, block diagonal).
    pub(super) hessian: Mat18,
    /// Largest diagonal entry of `∇²J`.
    pub(super) h: f64,
    /// Length scale of the entries of S.
    pub(super) length: f64,
    /// Principal axes of the reference cloud (columns).
    pub(super) axes: Matrix3<f64>,
    /// The four rotations of the eigenvectors of Horn's key matrix of `Σ V0 Vᵀ + W0 Wᵀ`
    /// (the critical points of `J` without its `S V0` coupling; mutually half a turn apart).
    pub(super) critical: [Matrix3<f64>; 4],
}

impl Problem {
    /// The problem of the markers present (finite) in both clouds.
    pub(super) fn new(reference: &[Vector3<f64>], current: &[Vector3<f64>]) -> Self {
        let present = |i: usize| {
            reference[i].iter().all(|x| x.is_finite()) && current[i].iter().all(|x| x.is_finite())
        };
        let idx: Vec<usize> = (0..reference.len()).filter(|&i| present(i)).collect();
        let n = idx.len() as f64;
        let c0 = idx.iter().map(|&i| reference[i]).sum::<Vector3<f64>>() / n;
        let c = idx.iter().map(|&i| current[i]).sum::<Vector3<f64>>() / n;
        let v0: Vec<_> = idx.iter().map(|&i| reference[i] - c0).collect();
        let v: Vec<_> = idx.iter().map(|&i| current[i] - c).collect();
        let w0: Vec<_> = v0.iter().map(|x| c0.cross(x)).collect();
        let w: Vec<_> = v.iter().map(|x| c.cross(x)).collect();
        // per row k of (R, S): ∂²J = 2/n Σ [[V0V0ᵀ + W0W0ᵀ, W0V0ᵀ], [V0W0ᵀ, V0V0ᵀ]]
        let mut block = Matrix6::zeros();
        let mut scatter = Matrix3::zeros();
        for (a, b) in v0.iter().zip(&w0) {
            let aa = a * a.transpose();
            scatter += aa;
            let mut top = block.fixed_view_mut::<3, 3>(0, 0);
            top += aa + b * b.transpose();
            let mut off = block.fixed_view_mut::<3, 3>(0, 3);
            off += b * a.transpose();
            let mut low = block.fixed_view_mut::<3, 3>(3, 0);
            low += a * b.transpose();
            let mut bottom = block.fixed_view_mut::<3, 3>(3, 3);
            bottom += aa;
        }
        block *= 2.0 / n;
        let mut hessian = Mat18::zeros();
        for k in 0..3 {
            hessian
                .fixed_view_mut::<6, 6>(6 * k, 6 * k)
                .copy_from(&block);
        }
        let h = (0..NX).map(|j| hessian[(j, j)]).fold(0.0, f64::max);
        let spread = (scatter.trace() / n).sqrt();
        let length = spread.max(c.norm()).max(c0.norm()).max(1e-300);
        let axes = scatter.symmetric_eigen().eigenvectors;
        let mut cross = Matrix3::zeros();
        for i in 0..v0.len() {
            cross += v0[i] * v[i].transpose() + w0[i] * w[i].transpose();
        }
        let quats = key_matrix(&cross).symmetric_eigen().eigenvectors;
        let critical = core::array::from_fn(|k| {
            let q = quats.column(k);
            UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
                .to_rotation_matrix()
                .into_inner()
        });
        Self {
            v0,
            w0,
            v,
            w,
            hessian,
            h,
            length,
            axes,
            critical,
        }
    }

    /// `J` and `∇J` from the residuals (accurate also where `J` is small against its terms).
    pub(super) fn objective(&self, r: &Matrix3<f64>, s: &Matrix3<f64>) -> (f64, Vec18) {
        let n = self.v0.len() as f64;
        let mut j = 0.0;
        let mut gr = Matrix3::zeros();
        let mut gs = Matrix3::zeros();
        for i in 0..self.v0.len() {
            let e1 = self.v[i] - r * self.v0[i];
            let e2 = self.w[i] - r * self.w0[i] - s * self.v0[i];
            j += e1.norm_squared() + e2.norm_squared();
            gr += e1 * self.v0[i].transpose() + e2 * self.w0[i].transpose();
            gs += e2 * self.v0[i].transpose();
        }
        let mut g = Vec18::zeros();
        for k in 0..3 {
            for l in 0..3 {
                g[ir(k, l)] = -2.0 / n * gr[(k, l)];
                g[is(k, l)] = -2.0 / n * gs[(k, l)];
            }
        }
        (j / n, g)
    }

    /// The best translation for a fixed rotation: `J` is quadratic in `t` through
    /// `Wᵢ − R W0ᵢ − [t]× R V0ᵢ = (Wᵢ − R W0ᵢ) + [uᵢ]× t`, `uᵢ = R V0ᵢ`.
    pub(super) fn best_translation(&self, r: &Matrix3<f64>) -> Vector3<f64> {
        let mut normal = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for i in 0..self.v0.len() {
            let u = r * self.v0[i];
            let a = self.w[i] - r * self.w0[i];
            let ux = u.cross_matrix();
            normal += ux.transpose() * ux;
            rhs -= ux.transpose() * a;
        }
        normal
            .cholesky()
            .map_or_else(Vector3::zeros, |ch| ch.solve(&rhs))
    }
}

/// Horn's key matrix of `S_ab = Σ x_a y_b` (Horn 1987): `qᵀ N q = tr(R(q) S)` for unit `q`.
fn key_matrix(s: &Matrix3<f64>) -> Matrix4<f64> {
    let m = |a: usize, b: usize| s[(a, b)];
    Matrix4::new(
        m(0, 0) + m(1, 1) + m(2, 2),
        m(1, 2) - m(2, 1),
        m(2, 0) - m(0, 2),
        m(0, 1) - m(1, 0),
        m(1, 2) - m(2, 1),
        m(0, 0) - m(1, 1) - m(2, 2),
        m(0, 1) + m(1, 0),
        m(2, 0) + m(0, 2),
        m(2, 0) - m(0, 2),
        m(0, 1) + m(1, 0),
        -m(0, 0) + m(1, 1) - m(2, 2),
        m(1, 2) + m(2, 1),
        m(0, 1) - m(1, 0),
        m(2, 0) + m(0, 2),
        m(1, 2) + m(2, 1),
        -m(0, 0) - m(1, 1) + m(2, 2),
    )
}

/// The 12 constraints (A.8) and their Jacobian at `(R, S)`.
pub(super) fn constraints(r: &Matrix3<f64>, s: &Matrix3<f64>) -> (Constraints, Jac) {
    let mut c = Constraints::zeros();
    let mut a = Jac::zeros();
    for (k, &(p, q)) in PAIRS.iter().enumerate() {
        let (rp, rq, sp, sq) = (r.row(p), r.row(q), s.row(p), s.row(q));
        c[k] = rp.dot(&rq) - if p == q { 1.0 } else { 0.0 };
        c[6 + k] = rp.dot(&sq) + sp.dot(&rq);
        for j in 0..3 {
            // ∂(R_p·R_q): R_q at R_p, R_p at R_q
            a[(k, ir(p, j))] += rq[j];
            a[(k, ir(q, j))] += rp[j];
            // ∂(R_p·S_q + S_p·R_q)
            a[(6 + k, ir(p, j))] += sq[j];
            a[(6 + k, is(q, j))] += rp[j];
            a[(6 + k, is(p, j))] += rq[j];
            a[(6 + k, ir(q, j))] += sp[j];
        }
    }
    (c, a)
}

/// `Σ λₖ ∇²cₖ`: each constraint is a sum of dot products of rows, whose Hessian couples the
/// same entry of the two rows with 1 (2 on the diagonal when a row is dotted with itself).
pub(super) fn constraint_curvature(lambda: &Constraints) -> Mat18 {
    let mut h = Mat18::zeros();
    for (k, &(p, q)) in PAIRS.iter().enumerate() {
        for j in 0..3 {
            // λ R_p·R_q
            h[(ir(p, j), ir(q, j))] += lambda[k];
            h[(ir(q, j), ir(p, j))] += lambda[k];
            // λ (R_p·S_q + S_p·R_q)
            let l = lambda[6 + k];
            h[(ir(p, j), is(q, j))] += l;
            h[(is(q, j), ir(p, j))] += l;
            h[(is(p, j), ir(q, j))] += l;
            h[(ir(q, j), is(p, j))] += l;
        }
    }
    h
}

/// `max(‖c₁‖∞, ‖c₂‖∞ / max(1, ‖t‖))` for the constraints `c₁` of `R Rᵀ = I` and `c₂` of
/// `R Sᵀ + S Rᵀ = 0`: the entries of S are lengths of the size of `t`, so `c₂` is measured
/// relative to it (rounding alone leaves `c₂ ≈ ε ‖t‖`).
pub(super) fn violation(c: &Constraints, x: &DualMatrix3<f64>) -> f64 {
    let scale = x.translation().norm().max(1.0);
    let (mut v1, mut v2) = (0.0f64, 0.0f64);
    for k in 0..6 {
        v1 = v1.max(c[k].abs());
        v2 = v2.max(c[6 + k].abs());
    }
    v1.max(v2 / scale)
}

/// Orthonormal basis (columns) of the tangent space of the proper dual rotations at
/// `(R, S = [t]× R)`: `(δR, δS) = ([ω]× R, [ω]× S)` and `(0, [v]× R)`.
pub(super) fn tangent_basis(r: &Matrix3<f64>, s: &Matrix3<f64>) -> SMatrix<f64, NX, 6> {
    let mut z = SMatrix::<f64, NX, 6>::zeros();
    for e in 0..3 {
        let ex = Vector3::ith(e, 1.0).cross_matrix();
        let (dr, ds, dt) = (ex * r, ex * s, ex * r);
        for k in 0..3 {
            for l in 0..3 {
                z[(ir(k, l), e)] = dr[(k, l)];
                z[(is(k, l), e)] = ds[(k, l)];
                z[(is(k, l), 3 + e)] = dt[(k, l)];
            }
        }
    }
    z.qr().q()
}

/// The variable vector of `(R, S)`.
pub(super) fn as_vector(x: &DualMatrix3<f64>) -> Vec18 {
    let mut v = Vec18::zeros();
    for k in 0..3 {
        for l in 0..3 {
            v[ir(k, l)] = x.real[(k, l)];
            v[is(k, l)] = x.dual[(k, l)];
        }
    }
    v
}

/// `(R, S)` of a variable vector.
pub(super) fn from_vector(v: &Vec18) -> DualMatrix3<f64> {
    DualMatrix3::from_real_and_dual(
        Matrix3::from_fn(|k, l| v[ir(k, l)]),
        Matrix3::from_fn(|k, l| v[is(k, l)]),
    )
}
