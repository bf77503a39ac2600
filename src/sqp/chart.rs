//! `J` in the six local coordinates `(ω, v)` of a proper dual rotation, the point
//! `(exp([ω]×) R, t + v)` (conventions §7 `paper`): its gradient and exact Hessian are sums over
//! the markers (no 18×18 algebra on (A.8)) and the retraction is Rodrigues' formula, so the
//! escape search can screen its candidates without a QP.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::problem::Problem;

/// A point `(R, t)` with its local model ([`Problem::chart`]): `J`, and its gradient and
/// Hessian in the scaled coordinates `y = (ω, v / L)` of `(exp([ω]×) R, t + v)`.
pub(super) struct Chart {
    pub(super) r: Matrix3<f64>,
    pub(super) t: Vector3<f64>,
    pub(super) j: f64,
    pub(super) g: Vector6<f64>,
    pub(super) h: Matrix6<f64>,
}

impl Problem {
    /// `J` at `(R, t)` with its gradient and Hessian in the scaled coordinates `y = (ω, v / L)`
    /// of the point `(exp([ω]×) R, t + v)` (`L` = `Problem::length`). With `uᵢ = R V0ᵢ`,
    /// `zᵢ = R W0ᵢ` the residuals are `e1ᵢ = Vᵢ − uᵢ`, `e2ᵢ = Wᵢ − zᵢ − t × uᵢ`, and to second
    /// order `e1ᵢ + [uᵢ]× ω − ½ ω×(ω×uᵢ)` and
    /// `e2ᵢ + ([zᵢ]× + [t]×[uᵢ]×) ω + [uᵢ]× v − ½ ω×(ω×zᵢ) − ½ t×(ω×(ω×uᵢ)) − v×(ω×uᵢ)`: the
    /// Hessian is `2/n Σ JᵢᵀJᵢ + Qᵢ`, `Jᵢ` the residuals' Jacobian and `dᵀQᵢd` twice their
    /// second-order terms dotted with the residuals.
    pub(super) fn chart(&self, r: &Matrix3<f64>, t: &Vector3<f64>) -> Chart {
        let n = self.v0.len() as f64;
        let sym = |m: Matrix3<f64>| (m + m.transpose()) * 0.5;
        let (mut j, mut gw, mut gv) = (0.0, Vector3::zeros(), Vector3::zeros());
        let (mut hww, mut hwv, mut hvv) = (Matrix3::zeros(), Matrix3::zeros(), Matrix3::zeros());
        for i in 0..self.v0.len() {
            let (u, z) = (r * self.v0[i], r * self.w0[i]);
            let (e1, e2) = (self.v[i] - u, self.w[i] - z - t.cross(&u));
            j += e1.norm_squared() + e2.norm_squared();
            // ∂e1/∂ω = [u]×, ∂e2/∂ω = a, ∂e2/∂v = [u]×
            let ux = u.cross_matrix();
            let a = z.cross_matrix() + t.cross_matrix() * ux;
            gw += ux.tr_mul(&e1) + a.tr_mul(&e2);
            gv += ux.tr_mul(&e2);
            // e·(ω×(ω×x)) = (e·ω)(x·ω) − (e·x)‖ω‖², and e2·(t×X) = (e2×t)·X
            let p = e2.cross(t);
            let curvature = Matrix3::from_diagonal_element(e1.dot(&u) + e2.dot(&z) + p.dot(&u))
                - sym(e1 * u.transpose() + e2 * z.transpose() + p * u.transpose());
            hww += ux.tr_mul(&ux) + a.tr_mul(&a) + curvature;
            hwv += a.tr_mul(&ux) + Matrix3::from_diagonal_element(e2.dot(&u)) - e2 * u.transpose();
            hvv += ux.tr_mul(&ux);
        }
        let (f, l) = (2.0 / n, self.length);
        let mut g = Vector6::zeros();
        g.fixed_rows_mut::<3>(0).copy_from(&(gw * f));
        g.fixed_rows_mut::<3>(3).copy_from(&(gv * (f * l)));
        let mut h = Matrix6::zeros();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&(hww * f));
        h.fixed_view_mut::<3, 3>(0, 3).copy_from(&(hwv * (f * l)));
        h.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(hwv.transpose() * (f * l)));
        h.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(hvv * (f * l * l)));
        Chart {
            r: *r,
            t: *t,
            j: j / n,
            g,
            h,
        }
    }
}

impl Chart {
    /// The model's Newton step `−P⁻¹ g`, the translation eliminated: with
    /// `H = [[A, B], [Bᵀ, C]]` (rotation, translation) and `C` positive definite (markers not
    /// collinear), `H` is positive definite iff the Schur complement `A − B C⁻¹ Bᵀ` (the Hessian
    /// of `J` minimised over the translation) is. `P` is `H` with that complement's eigenvalues
    /// replaced by their absolute values (floored at 1e-10 of the largest, itself at least
    /// `floor`): `H` itself where `H` is positive definite. Returns the step, `P` and whether `H`
    /// is positive definite.
    pub(super) fn newton(&self, floor: f64) -> (Vector6<f64>, Matrix6<f64>, bool) {
        let a = self.h.fixed_view::<3, 3>(0, 0).into_owned();
        let b = self.h.fixed_view::<3, 3>(0, 3).into_owned();
        let Some(c) = self.h.fixed_view::<3, 3>(3, 3).into_owned().cholesky() else {
            return (-self.g, Matrix6::identity(), false);
        };
        let (cb, cg) = (c.solve(&b.transpose()), c.solve(&self.g.fixed_rows::<3>(3)));
        let schur = a - b * cb;
        let rhs = self.g.fixed_rows::<3>(0) - b * cg;
        let (w, modified, convex) = match schur.cholesky() {
            Some(ch) => (-ch.solve(&rhs), schur, true),
            None => {
                let eig = schur.symmetric_eigen();
                let top = eig.eigenvalues.amax().max(floor);
                let mu = eig.eigenvalues.map(|m| m.abs().max(top * 1e-10));
                let v = &eig.eigenvectors;
                let inverse = v * Matrix3::from_diagonal(&mu.map(|m| 1.0 / m)) * v.transpose();
                let modified = v * Matrix3::from_diagonal(&mu) * v.transpose();
                (-(inverse * rhs), modified, false)
            }
        };
        let mut p = self.h;
        let mut pa = p.fixed_view_mut::<3, 3>(0, 0);
        pa += modified - schur;
        // the best translation step for the rotation step w
        let v = -(cg + cb * w);
        (Vector6::new(w[0], w[1], w[2], v[0], v[1], v[2]), p, convex)
    }

    /// Size of the step `y` in the SQP's units, `‖D⁻¹ d‖∞` of the entries of
    /// `(δR, δS) = ([ω]× R, [t]× [ω]× R + [v]× R)`, `v = L y_v`.
    pub(super) fn scaled_size(&self, y: &Vector6<f64>, length: f64) -> f64 {
        let dr = y.fixed_rows::<3>(0).cross_matrix() * self.r;
        let ds = self.t.cross_matrix() * dr / length + y.fixed_rows::<3>(3).cross_matrix() * self.r;
        dr.amax().max(ds.amax())
    }
}
