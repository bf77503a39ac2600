//! The paper's estimator of the dual transformation matrix (Section 2.2; conventions §7
//! `paper`): minimise
//!
//! `J = 1/n Σᵢ ‖Vᵢ − R V0ᵢ‖² + ‖Wᵢ − R W0ᵢ − S V0ᵢ‖²`,
//! `V0ᵢ = r0ᵢ − c0`, `W0ᵢ = c0 × V0ᵢ`, `Vᵢ = rᵢ − c`, `Wᵢ = c × Vᵢ`,
//!
//! over the 18 entries of `(R, S)` subject to the 12 constraints of (A.8),
//! `R Rᵀ − I = 0` and `R Sᵀ + S Rᵀ = 0` (6 independent entries each, both symmetric), by
//! sequential quadratic programming with the QP subproblems solved by clarabel.
//!
//! # Algorithm
//! A trust-region SQP whose iterates stay on the constraint manifold:
//! 1. at `x = (R, S)` (a proper dual rotation): the gradient `g = ∇J` (J is a convex quadratic
//!    in x), the constraint Jacobian `A = ∂c/∂x`, least-squares multipliers
//!    `λ = −(A Aᵀ)⁻¹ A g`, and the Hessian of the Lagrangian `H = ∇²J + Σ λₖ ∇²cₖ` (exact: the
//!    constraints are quadratic, so `∇²cₖ` are constant 0/1 matrices);
//! 2. stop when the violation of (A.8) is `≤ constraint_tolerance` (the dual part relative
//!    to `max(1, ‖t‖)`), the KKT residual
//!    `‖g + Aᵀλ‖∞ / h ≤ kkt_tolerance` (`h` = largest diagonal entry of `∇²J`) and the
//!    remaining tangent Newton step `≤ step_tolerance`;
//! 3. the QP `min ½ dᵀ P d + (g + Aᵀλ)ᵀ d` s.t. `A d = −c(x)`, `|dⱼ| ≤ Δ Dⱼ` (box trust region,
//!    `Dⱼ` = 1 for entries of R and a length scale for entries of S), solved by clarabel with the
//!    equalities as a zero cone and the box as a non-negative cone — first without the box
//!    (zero cone only: clarabel's initial KKT solve is then already the answer, usually after
//!    0–1 interior-point iterations), and with it only when that solution leaves the box (a
//!    convex QP's solution that satisfies the box is the boxed solution). `P` is `H` with its
//!    reduced (tangent-space) eigenvalues replaced by their absolute values (floored), plus a
//!    positive multiple of the normal-space projector: positive definite, as clarabel needs,
//!    and equal to `H` on the tangent space wherever `H` is already positive there — so the
//!    steps are exact Newton steps near a minimum (quadratic convergence);
//! 4. the trial point `project(x + d)` (nearest proper dual rotation, a second-order
//!    correction that keeps iterates feasible, so the merit function is `J` itself); accepted
//!    if `J` decreases by a fair share of the model decrease, and `Δ` adapted as usual.
//!
//! `J` has genuine spurious local minima about half a turn away from the global one (scipy's
//! SLSQP stops in them from the identity on about a third of the frames; the Hessian there is
//! positive definite). After convergence from a given start the fitter therefore tries the
//! three half-turns `R F_k` about the principal axes of the reference cloud, each with its best
//! translation, and the four critical points of `J` without its `S V0` coupling (eigenvectors
//! of Horn's key matrix of `Σ V0 Vᵀ + W0 Wᵀ`), descends from each and keeps the lowest
//! ([`SqpOptions::escape`]). This is a heuristic, not a certificate: it reached the global
//! minimum from the identity on every frame of the test sets. It matters from the closed-form
//! start too: with the cluster 1 m from the origin the global minimum of `J` can lie far from
//! the closed form (and from the true motion) — the moment terms make `J` origin-dependent
//! (one of the 150 random frames of `tests/sqp.rs`, 4 markers with 0.5 mm noise, has its
//! global minimum 42° from the minimum reached from the closed form).
//!
//! The escape search screens each candidate before it spends a QP on it: a descent of the same
//! trust-region form in the six local coordinates `(ω, v)` of the point `(exp([ω]×) R, t + v)`,
//! where `J`'s gradient and exact Hessian are sums over the markers (no 18×18 algebra) and the
//! retraction is Rodrigues' formula (no projection). Its steps are Newton steps with the
//! translation eliminated — the Schur complement of the translation block is the Hessian of `J`
//! minimised over the translation, and where it is indefinite its eigenvalues are replaced by
//! their absolute values — cut back to the trust region. It stops as soon as `J` falls below the
//! best minimum, at a local minimum, where the local model shows the minimum ahead is not lower
//! (trusted only within about 1° of that minimum), or near a point the search has already
//! visited. Only a candidate that gets below the best is then descended by the SQP (clarabel)
//! from its projection, which gives the returned point.
//!
//! # Cost
//! The clarabel solvers (one for each QP form; the sparsity is the same for every frame) are
//! set up on a thread's first fit and kept per thread, their data updated in place
//! (`update_P/A/q/b`; presolve and zero-dropping off, the constraint rows normalised so the
//! first set-up's equilibration suits later data). A fit from the closed form takes about 2.8
//! QP subproblems; see `docs/fit.md` for the measured profile.

use std::fmt;
use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use dualeuler_core::{DualMatrix3, FitError, FitOptions, fit_frame};
use nalgebra::{Matrix3, Matrix6, Rotation3, SMatrix, SVector, Vector3, Vector6};

/// Number of variables: the entries of R and S.
const NX: usize = 18;
/// Number of equality constraints (A.8).
const NC: usize = 12;
/// Rows of the QP constraint matrix: equalities, then the box `d ≤ ΔD`, `−d ≤ ΔD`.
const NA: usize = NC + 2 * NX;
/// The six index pairs `(p, q)`, `p ≤ q`, of the independent entries of a symmetric 3×3 matrix.
const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

type Vec18 = SVector<f64, NX>;
type Mat18 = SMatrix<f64, NX, NX>;
type Jac = SMatrix<f64, NC, NX>;

/// Index of `R[k][j]` in the variable vector (rows of R and S interleaved: `R₀ S₀ R₁ S₁ R₂ S₂`,
/// which makes `∇²J` block diagonal).
#[inline]
fn ir(k: usize, j: usize) -> usize {
    6 * k + j
}

/// Index of `S[k][j]` in the variable vector.
#[inline]
fn is(k: usize, j: usize) -> usize {
    6 * k + 3 + j
}

/// Settings of the SQP fitter.
///
/// # Examples
/// ```
/// use dualeuler::sqp::SqpOptions;
/// let quick = SqpOptions { max_iterations: 20, ..SqpOptions::default() };
/// assert_eq!(quick.escape, dualeuler::sqp::Escape::Always);
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct SqpOptions {
    /// Most QP subproblems per fit (escape descents included); also the most screening steps
    /// per escape candidate. Default 200.
    pub max_iterations: usize,
    /// Bound on the violation of the 12 constraints (A.8) at convergence:
    /// `max(‖R Rᵀ − I‖_max, ‖R Sᵀ + S Rᵀ‖_max / max(1, ‖t‖))` (the dual part relative to the
    /// translation, whose size the entries of S have). Default 1e-12.
    pub constraint_tolerance: f64,
    /// Bound on the relative KKT residual `‖∇J + Aᵀλ‖∞ / h` at convergence (`h` = largest
    /// diagonal entry of `∇²J`, so the figure is about the distance to stationarity in the
    /// variables' units). Default 1e-10.
    pub kkt_tolerance: f64,
    /// Bound on the size of the remaining Newton step at convergence, `‖D⁻¹ d‖∞` (entries of R
    /// unscaled, entries of S divided by the cluster's length scale). Default 1e-8.
    pub step_tolerance: f64,
    /// Initial half-width `Δ` of the box trust region, on the entries of R (entries of S are
    /// scaled by the cluster's length scale). Default 0.5.
    pub initial_trust_radius: f64,
    /// Largest `Δ`. Default 2 (the entries of a rotation lie in [−1, 1]).
    pub max_trust_radius: f64,
    /// When to search for a lower minimum after convergence (see the module docs). Default
    /// [`Escape::Always`]: even from the closed form the descent can end in a local minimum of
    /// `J` when the cluster is far from the origin (the moment terms dominate `J` there).
    /// [`Escape::Never`] is about 1.4 times faster.
    pub escape: Escape,
    /// Iteration limit of each clarabel solve. Default 50.
    pub qp_max_iterations: u32,
    /// Settings of the closed-form fit used to validate input and to start.
    pub fit: FitOptions,
}

impl Default for SqpOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            constraint_tolerance: 1e-12,
            kkt_tolerance: 1e-10,
            step_tolerance: 1e-8,
            initial_trust_radius: 0.5,
            max_trust_radius: 2.0,
            escape: Escape::Always,
            qp_max_iterations: 50,
            fit: FitOptions::default(),
        }
    }
}

/// When the SQP looks for a lower minimum after converging: it descends again from the three
/// half-turns about the principal axes of the reference cloud and from the four critical points
/// of `J` without its `S V0` coupling, and keeps the lowest converged `J`. Seven candidates,
/// each screened without a QP first and descended by the SQP only if it gets below the best
/// (module docs).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Escape {
    /// Never: the result is the local minimum reached from the start.
    Never,
    /// Only in [`fit_paper_from`] (a start that may be far from the answer).
    FromGivenStart,
    /// Also in [`fit_paper`].
    Always,
}

/// How a QP subproblem failed (clarabel's status, mapped).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum QpFailure {
    /// The subproblem was reported primal infeasible.
    Infeasible,
    /// The subproblem was reported dual infeasible (unbounded).
    Unbounded,
    /// The subproblem hit its iteration or time limit.
    IterationLimit,
    /// Numerical trouble or lack of progress in the subproblem.
    Numerical,
}

/// Outcome of the SQP.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SqpStatus {
    /// Both tolerances met.
    Converged,
    /// [`SqpOptions::max_iterations`] reached first; the report holds the last iterate.
    IterationLimit,
    /// The trust region shrank to nothing without meeting the KKT tolerance (the data limit the
    /// reachable accuracy); the report holds the best iterate.
    Stalled,
    /// A QP subproblem failed.
    Subproblem(QpFailure),
}

impl SqpStatus {
    /// Whether the fit converged.
    #[must_use]
    pub fn is_converged(self) -> bool {
        self == Self::Converged
    }
}

/// Time spent in the parts of one fit (for profiling; wall clock).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct SqpTimings {
    /// clarabel set-ups (sparsity analysis, equilibration, allocation): zero unless this was
    /// the thread's first fit, or a subproblem failed and was retried with a fresh set-up.
    pub qp_setup: Duration,
    /// Updating clarabel's data for later subproblems.
    pub qp_update: Duration,
    /// clarabel's interior-point iterations.
    pub qp_solve: Duration,
    /// The whole fit.
    pub total: Duration,
}

/// The result of the paper's estimator.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct SqpReport {
    /// Outcome.
    pub status: SqpStatus,
    /// QP subproblems solved (SQP iterations; the escape search's screening steps solve
    /// none and are not counted).
    pub iterations: usize,
    /// clarabel iterations over all subproblems.
    pub qp_iterations: u32,
    /// Descents from an escape candidate that found a lower minimum ([`SqpOptions::escape`]).
    pub restarts: usize,
    /// Violation of the 12 constraints (A.8) at the returned (projected) point, measured as
    /// [`SqpOptions::constraint_tolerance`].
    pub constraint_violation: f64,
    /// The relative KKT residual `‖∇J + Aᵀλ‖∞ / h` at the returned point.
    pub kkt_residual: f64,
    /// Size of the remaining (tangent) Newton step at the last iterate, in the scaled units of
    /// [`SqpOptions::step_tolerance`].
    pub newton_step: f64,
    /// The paper's objective `J` at the returned point (units of the coordinates squared).
    pub objective: f64,
    /// The fitted dual transformation matrix, exactly a proper dual rotation `R + ε [t]× R`.
    pub dual_matrix: DualMatrix3<f64>,
    /// Wall-clock profile.
    pub timings: SqpTimings,
}

impl SqpReport {
    /// The rotation `R`.
    #[must_use]
    pub fn rotation(&self) -> Matrix3<f64> {
        self.dual_matrix.real
    }

    /// The translation `t = vee(S Rᵀ)`.
    #[must_use]
    pub fn translation(&self) -> Vector3<f64> {
        self.dual_matrix.translation()
    }
}

/// Invalid input to the SQP fitter.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum SqpError {
    /// The markers were rejected by the closed-form fit's checks (lengths, infinities, too few
    /// or collinear markers, a degenerate frame).
    Fit(FitError),
    /// The start matrix has a NaN or infinite entry.
    StartNotFinite,
    /// clarabel refused the subproblem data (should not happen with finite input).
    Setup,
}

impl fmt::Display for SqpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fit(e) => write!(f, "invalid markers: {e}"),
            Self::StartNotFinite => f.write_str("start matrix is not finite"),
            Self::Setup => f.write_str("the QP solver rejected the subproblem"),
        }
    }
}

impl std::error::Error for SqpError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Fit(e) => Some(e),
            _ => None,
        }
    }
}

impl From<FitError> for SqpError {
    fn from(e: FitError) -> Self {
        Self::Fit(e)
    }
}

/// The paper's data of one frame: centred vectors and their moments (Section 2.2).
#[derive(Debug)]
struct Problem {
    v0: Vec<Vector3<f64>>,
    w0: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    w: Vec<Vector3<f64>>,
    /// `∇²J` (constant, block diagonal).
    hessian: Mat18,
    /// Largest diagonal entry of `∇²J`.
    h: f64,
    /// Length scale of the entries of S.
    length: f64,
    /// Principal axes of the reference cloud (columns).
    axes: Matrix3<f64>,
    /// The four rotations of the eigenvectors of Horn's key matrix of `Σ V0 Vᵀ + W0 Wᵀ`
    /// (the critical points of `J` without its `S V0` coupling; mutually half a turn apart).
    critical: [Matrix3<f64>; 4],
}

impl Problem {
    fn new(reference: &[Vector3<f64>], current: &[Vector3<f64>]) -> Self {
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
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q[0], q[1], q[2], q[3],
            ))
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
    fn objective(&self, r: &Matrix3<f64>, s: &Matrix3<f64>) -> (f64, Vec18) {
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
    fn best_translation(&self, r: &Matrix3<f64>) -> Vector3<f64> {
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

    /// `J` at `(R, t)` with its gradient and Hessian in the scaled coordinates `y = (ω, v / L)`
    /// of the point `(exp([ω]×) R, t + v)` (`L` = `Problem::length`). With `uᵢ = R V0ᵢ`,
    /// `zᵢ = R W0ᵢ` the residuals are `e1ᵢ = Vᵢ − uᵢ`, `e2ᵢ = Wᵢ − zᵢ − t × uᵢ`, and to second
    /// order `e1ᵢ + [uᵢ]× ω − ½ ω×(ω×uᵢ)` and
    /// `e2ᵢ + ([zᵢ]× + [t]×[uᵢ]×) ω + [uᵢ]× v − ½ ω×(ω×zᵢ) − ½ t×(ω×(ω×uᵢ)) − v×(ω×uᵢ)`: the
    /// Hessian is `2/n Σ JᵢᵀJᵢ + Qᵢ`, `Jᵢ` the residuals' Jacobian and `dᵀQᵢd` twice their
    /// second-order terms dotted with the residuals.
    fn chart(&self, r: &Matrix3<f64>, t: &Vector3<f64>) -> Chart {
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

/// Horn's key matrix of `S_ab = Σ x_a y_b` (Horn 1987): `qᵀ N q = tr(R(q) S)` for unit `q`.
fn key_matrix(s: &Matrix3<f64>) -> nalgebra::Matrix4<f64> {
    let m = |a: usize, b: usize| s[(a, b)];
    nalgebra::Matrix4::new(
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
fn constraints(r: &Matrix3<f64>, s: &Matrix3<f64>) -> (SVector<f64, NC>, Jac) {
    let mut c = SVector::<f64, NC>::zeros();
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
fn constraint_curvature(lambda: &SVector<f64, NC>) -> Mat18 {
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

fn split(x: &DualMatrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    (x.real, x.dual)
}

/// Orthonormal basis (columns) of the tangent space of the proper dual rotations at
/// `(R, S = [t]× R)`: `(δR, δS) = ([ω]× R, [ω]× S)` and `(0, [v]× R)`.
fn tangent_basis(r: &Matrix3<f64>, s: &Matrix3<f64>) -> SMatrix<f64, NX, 6> {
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

/// One clarabel solver with a fixed sparsity pattern, set up on first use and then updated in
/// place (`update_P/A/q/b` keep the symbolic factorisation and the first equilibration).
struct Slot {
    solver: Option<DefaultSolver<f64>>,
    /// `(row, col)` of the structural entries of the QP constraint matrix, column-major.
    a_pattern: Vec<(usize, usize)>,
    /// Rows of the constraint matrix.
    rows: usize,
}

/// The two QP forms of a step and their clarabel solvers, reused across iterations: the
/// equality-constrained step (zero cone only), and the same with the box trust region
/// (`NonnegativeConeT`), solved only when the first leaves the box.
struct Qp {
    equality: Slot,
    boxed: Slot,
    settings: DefaultSettings<f64>,
    timings: SqpTimings,
    qp_iterations: u32,
}

impl Qp {
    fn new(max_iter: u32) -> Self {
        // structural pattern of A = [∂c/∂x; I; −I]: R_k enters the rows of pairs containing k
        let mut a_pattern = Vec::new();
        for col in 0..NX {
            let (k, is_s) = (col / 6, col % 6 >= 3);
            for (row, &(p, q)) in PAIRS.iter().enumerate() {
                if (p == k || q == k) && !is_s {
                    a_pattern.push((row, col));
                }
            }
            for (row, &(p, q)) in PAIRS.iter().enumerate() {
                if p == k || q == k {
                    a_pattern.push((6 + row, col));
                }
            }
            a_pattern.push((NC + col, col));
            a_pattern.push((NC + NX + col, col));
        }
        let settings = DefaultSettings {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_iter,
            ..DefaultSettings::default()
        };
        Self {
            equality: Slot {
                solver: None,
                a_pattern: a_pattern.iter().copied().filter(|e| e.0 < NC).collect(),
                rows: NC,
            },
            boxed: Slot {
                solver: None,
                a_pattern,
                rows: NA,
            },
            settings,
            timings: SqpTimings::default(),
            qp_iterations: 0,
        }
    }

    /// Forgets both solvers, so the next solves set up afresh (new equilibration).
    fn reset(&mut self) {
        self.equality.solver = None;
        self.boxed.solver = None;
    }

    /// Solves `min ½ yᵀ P y + qᵀ y` s.t. `A_eq y = b_eq`, `|y| ≤ radius`: first without the box
    /// (the solution is the boxed one when it lies inside), then with it if needed.
    fn solve(
        &mut self,
        p: &Mat18,
        q: &Vec18,
        a_eq: &Jac,
        b_eq: &SVector<f64, NC>,
        radius: f64,
    ) -> Result<Result<Vec18, QpFailure>, SqpError> {
        match self.solve_in(false, p, q, a_eq, b_eq, radius)? {
            Ok(y) if y.amax() > radius => self.solve_in(true, p, q, a_eq, b_eq, radius),
            solved => Ok(solved),
        }
    }

    fn solve_in(
        &mut self,
        boxed: bool,
        p: &Mat18,
        q: &Vec18,
        a_eq: &Jac,
        b_eq: &SVector<f64, NC>,
        radius: f64,
    ) -> Result<Result<Vec18, QpFailure>, SqpError> {
        let slot = if boxed {
            &mut self.boxed
        } else {
            &mut self.equality
        };
        let p_values: Vec<f64> = (0..NX)
            .flat_map(|j| (0..=j).map(move |i| (i, j)))
            .map(|(i, j)| p[(i, j)])
            .collect();
        let a_value = |row: usize, col: usize| {
            if row < NC {
                a_eq[(row, col)]
            } else if row < NC + NX {
                1.0
            } else {
                -1.0
            }
        };
        let a_values: Vec<f64> = slot.a_pattern.iter().map(|&(r, c)| a_value(r, c)).collect();
        let mut b = vec![radius; slot.rows];
        b[..NC].copy_from_slice(b_eq.as_slice());
        let q = q.as_slice().to_vec();
        let start = Instant::now();
        match &mut slot.solver {
            Some(solver) => {
                solver.update_P(&p_values).map_err(|_| SqpError::Setup)?;
                solver.update_A(&a_values).map_err(|_| SqpError::Setup)?;
                solver.update_q(&q).map_err(|_| SqpError::Setup)?;
                solver.update_b(&b).map_err(|_| SqpError::Setup)?;
                self.timings.qp_update += start.elapsed();
            }
            None => {
                let mut colptr = vec![0];
                let mut rowval = Vec::with_capacity(p_values.len());
                for j in 0..NX {
                    rowval.extend(0..=j);
                    colptr.push(rowval.len());
                }
                let pm = CscMatrix::new(NX, NX, colptr, rowval, p_values);
                let mut colptr = vec![0];
                let mut rowval = Vec::with_capacity(slot.a_pattern.len());
                for col in 0..NX {
                    rowval.extend(slot.a_pattern.iter().filter(|e| e.1 == col).map(|e| e.0));
                    colptr.push(rowval.len());
                }
                let am = CscMatrix::new(slot.rows, NX, colptr, rowval, a_values);
                let cones = if boxed {
                    vec![ZeroConeT(NC), NonnegativeConeT(2 * NX)]
                } else {
                    vec![ZeroConeT(NC)]
                };
                let solver = DefaultSolver::new(&pm, &q, &am, &b, &cones, self.settings.clone())
                    .map_err(|_| SqpError::Setup)?;
                slot.solver = Some(solver);
                self.timings.qp_setup += start.elapsed();
            }
        }
        let solver = slot.solver.as_mut().ok_or(SqpError::Setup)?;
        let start = Instant::now();
        solver.solve();
        self.timings.qp_solve += start.elapsed();
        let sol = &solver.solution;
        self.qp_iterations += sol.iterations;
        Ok(match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                Ok(Vec18::from_column_slice(&sol.x))
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                Err(QpFailure::Infeasible)
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                Err(QpFailure::Unbounded)
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => Err(QpFailure::IterationLimit),
            _ => Err(QpFailure::Numerical),
        })
    }
}

/// Everything the SQP needs at one iterate.
struct Iterate {
    x: DualMatrix3<f64>,
    j: f64,
    c: SVector<f64, NC>,
    a: Jac,
    lambda: SVector<f64, NC>,
    /// `∇J + Aᵀλ`, the gradient of the Lagrangian.
    gl: Vec18,
    kkt: f64,
    violation: f64,
    /// Orthonormal basis of the tangent space at `x`.
    z: SMatrix<f64, NX, 6>,
}

impl Iterate {
    fn new(problem: &Problem, x: DualMatrix3<f64>) -> Self {
        let (r, s) = split(&x);
        let (j, g) = problem.objective(&r, &s);
        let (c, a) = constraints(&r, &s);
        // least-squares multipliers: min ‖g + Aᵀλ‖
        let aat = a * a.transpose();
        let lambda = aat
            .cholesky()
            .map_or_else(SVector::zeros, |ch| -ch.solve(&(a * g)));
        // g + Aᵀλ is the tangential part of g: computed as Z Zᵀ g with an orthonormal tangent
        // basis, which is accurate where A Aᵀ is badly scaled (S entries are lengths)
        let z = tangent_basis(&r, &s);
        let gl = z * (z.transpose() * g);
        let kkt = gl.amax() / problem.h;
        Self {
            x,
            j,
            c,
            a,
            lambda,
            gl,
            kkt,
            violation: violation(&c, &x),
            z,
        }
    }
}

/// A point `(R, t)` of the escape search's screening descent with its local model
/// ([`Problem::chart`]): `J`, and its gradient and Hessian in the scaled coordinates
/// `y = (ω, v / L)` of `(exp([ω]×) R, t + v)`.
struct Chart {
    r: Matrix3<f64>,
    t: Vector3<f64>,
    j: f64,
    g: Vector6<f64>,
    h: Matrix6<f64>,
}

impl Chart {
    /// The model's Newton step `−P⁻¹ g`, the translation eliminated: with
    /// `H = [[A, B], [Bᵀ, C]]` (rotation, translation) and `C` positive definite (markers not
    /// collinear), `H` is positive definite iff the Schur complement `A − B C⁻¹ Bᵀ` (the Hessian
    /// of `J` minimised over the translation) is. `P` is `H` with that complement's eigenvalues
    /// replaced by their absolute values (floored at 1e-10 of the largest, itself at least
    /// `floor`): `H` itself where `H` is positive definite. Returns the step, `P` and whether `H`
    /// is positive definite.
    fn newton(&self, floor: f64) -> (Vector6<f64>, Matrix6<f64>, bool) {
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
    fn scaled_size(&self, y: &Vector6<f64>, length: f64) -> f64 {
        let dr = y.fixed_rows::<3>(0).cross_matrix() * self.r;
        let ds = self.t.cross_matrix() * dr / length + y.fixed_rows::<3>(3).cross_matrix() * self.r;
        dr.amax().max(ds.amax())
    }
}

/// `max(‖c₁‖∞, ‖c₂‖∞ / max(1, ‖t‖))` for the constraints `c₁` of `R Rᵀ = I` and `c₂` of
/// `R Sᵀ + S Rᵀ = 0`: the entries of S are lengths of the size of `t`, so `c₂` is measured
/// relative to it (rounding alone leaves `c₂ ≈ ε ‖t‖`).
fn violation(c: &SVector<f64, NC>, x: &DualMatrix3<f64>) -> f64 {
    let scale = x.translation().norm().max(1.0);
    let (mut v1, mut v2) = (0.0f64, 0.0f64);
    for k in 0..6 {
        v1 = v1.max(c[k].abs());
        v2 = v2.max(c[6 + k].abs());
    }
    v1.max(v2 / scale)
}

fn as_vector(x: &DualMatrix3<f64>) -> Vec18 {
    let mut v = Vec18::zeros();
    for k in 0..3 {
        for l in 0..3 {
            v[ir(k, l)] = x.real[(k, l)];
            v[is(k, l)] = x.dual[(k, l)];
        }
    }
    v
}

fn from_vector(v: &Vec18) -> DualMatrix3<f64> {
    DualMatrix3::from_real_and_dual(
        Matrix3::from_fn(|k, l| v[ir(k, l)]),
        Matrix3::from_fn(|k, l| v[is(k, l)]),
    )
}

/// Runs the SQP from a feasible point until convergence or a limit; returns the last iterate,
/// the size of its remaining Newton step and the status. `iterations` counts the QP
/// subproblems.
fn descend(
    problem: &Problem,
    qp: &mut Qp,
    start: DualMatrix3<f64>,
    options: &SqpOptions,
    iterations: &mut usize,
) -> Result<(Iterate, f64, SqpStatus), SqpError> {
    let mut it = Iterate::new(problem, start);
    let mut radius = options.initial_trust_radius;
    // variable scaling d = D y: entries of S are lengths
    let mut scale = Vec18::repeat(1.0);
    for k in 0..3 {
        for l in 0..3 {
            scale[is(k, l)] = problem.length;
        }
    }
    loop {
        let hl = problem.hessian + constraint_curvature(&it.lambda);
        // positive-definite model: |eigenvalues| on the tangent space, ρ on the normal space
        let z = &it.z;
        let hr = z.transpose() * hl * z;
        let eig = hr.symmetric_eigen();
        let top = eig.eigenvalues.amax().max(problem.h * 1e-12);
        let mu = eig.eigenvalues.map(|m| m.abs().max(top * 1e-10));
        let hr_pd = eig.eigenvectors * Matrix6::from_diagonal(&mu) * eig.eigenvectors.transpose();
        // the tangent Newton step, also the convergence measure: the gradient alone is
        // not enough where the Hessian is anisotropic (clusters far from the origin)
        let newton = -(z
            * (eig.eigenvectors
                * Matrix6::from_diagonal(&mu.map(|m| 1.0 / m))
                * eig.eigenvectors.transpose())
            * (z.transpose() * it.gl));
        let newton_size = newton.component_div(&scale).amax();
        if it.violation <= options.constraint_tolerance
            && it.kkt <= options.kkt_tolerance
            && newton_size <= options.step_tolerance
        {
            return Ok((it, newton_size, SqpStatus::Converged));
        }
        if *iterations >= options.max_iterations {
            return Ok((it, newton_size, SqpStatus::IterationLimit));
        }
        *iterations += 1;
        let p = z * hr_pd * z.transpose() + (Mat18::identity() - z * z.transpose()) * top;
        let y = match sqp_step(qp, &it, &p, &scale, newton_size.min(radius), radius)? {
            Ok(y) => y,
            Err(failure) => return Ok((it, newton_size, SqpStatus::Subproblem(failure))),
        };
        let step = y.component_mul(&scale);
        // the model's decrease, dᵀ P d split into its tangent and normal parts
        let tangent = z.transpose() * step;
        let normal = step - z * tangent;
        let predicted = -(it.gl.dot(&step)
            + 0.5 * (tangent.dot(&(hr_pd * tangent)) + top * normal.norm_squared()));
        let trial_x = from_vector(&(as_vector(&it.x) + step)).project();
        let trial = Iterate::new(problem, trial_x);
        // merit: the Lagrangian with the current multipliers, J + λᵀc — J alone would see the
        // rounding-level distance of the projected point from the manifold times the (non-zero)
        // constrained gradient, which swamps the last Newton steps
        let actual = (it.j + it.lambda.dot(&it.c)) - (trial.j + it.lambda.dot(&trial.c));
        let ratio;
        (ratio, radius) = trust_update(problem, it.j, actual, predicted, y.amax(), radius, options);
        if ratio > 1e-4 {
            it = trial;
        }
        if radius < 1e-14 {
            return Ok((it, newton_size, SqpStatus::Stalled));
        }
    }
}

/// The trust-region test of a step of size `step_size` (scaled units) from a point where `J = j`:
/// the ratio of the actual to the predicted decrease and the new radius. Near convergence `J`
/// differences drown in rounding: then any step that does not increase `J` beyond it counts as
/// a full match.
fn trust_update(
    problem: &Problem,
    j: f64,
    actual: f64,
    predicted: f64,
    step_size: f64,
    radius: f64,
    options: &SqpOptions,
) -> (f64, f64) {
    let noise = 64.0 * f64::EPSILON * j.abs().max(problem.h * 1e-300);
    let ratio = if predicted <= noise {
        if actual >= -noise { 1.0 } else { -1.0 }
    } else {
        actual / predicted
    };
    let radius = if ratio < 0.25 {
        0.25 * step_size.min(radius)
    } else if ratio > 0.75 && step_size >= 0.99 * radius {
        (2.0 * radius).min(options.max_trust_radius)
    } else {
        radius
    };
    (ratio, radius)
}

/// The escape search's screening of a candidate start: a trust-region descent of the same form
/// as [`descend`] whose steps are the model's Newton step ([`Chart::newton`]) cut back to the
/// trust region, retracted as `(exp([ω]×) R, t + v)` (Rodrigues; the points stay proper dual
/// rotations, so the merit function is `J`). Stops as soon as `J < below`; or within 5e-2
/// (entries of R, about 3°) of a rotation in `known`, where the search has already been; or
/// after `max_iterations` steps; or at a local minimum (step ≤ 1e-6); or where the local model
/// says the minimum ahead is not below: the Hessian is positive definite, the remaining step is
/// inside the trust region and ≤ 2e-2 (entries of R, about 1°: the quadratic model is trusted
/// only that near its minimum), the last step's decrease matched the model's, and `J` less 1.5
/// times the model's remaining decrease is still `≥ below`. Returns the last point.
fn screen(
    problem: &Problem,
    start: Chart,
    below: f64,
    known: &[Matrix3<f64>],
    options: &SqpOptions,
) -> Chart {
    let mut at = start;
    let mut radius = options.initial_trust_radius;
    // whether the last step's decrease matched the model's
    let mut modelled = false;
    let mut steps = 0;
    loop {
        if at.j < below
            || known.iter().any(|k| (at.r - k).amax() <= 5e-2)
            || steps >= options.max_iterations
        {
            return at;
        }
        let (newton, p, convex) = at.newton(problem.h * 1e-12);
        let size = at.scaled_size(&newton, problem.length);
        // J less 1.5 times the model's decrease −½ gᵀ(−P⁻¹g)
        let settled = convex
            && size <= radius
            && size <= 2e-2
            && modelled
            && at.j + 0.75 * newton.dot(&at.g) >= below;
        if size <= 1e-6 || settled {
            return at;
        }
        steps += 1;
        let y = newton * (radius / size).min(1.0);
        let predicted = -(at.g.dot(&y) + 0.5 * y.dot(&(p * y)));
        let turn = Rotation3::new(y.fixed_rows::<3>(0).into_owned());
        let trial = problem.chart(
            &(turn.matrix() * at.r),
            &(at.t + y.fixed_rows::<3>(3) * problem.length),
        );
        let ratio;
        (ratio, radius) = trust_update(
            problem,
            at.j,
            at.j - trial.j,
            predicted,
            size.min(radius),
            radius,
            options,
        );
        if ratio > 1e-4 {
            at = trial;
        }
        modelled = (0.75..=1.33).contains(&ratio);
        if radius < 1e-14 {
            return at;
        }
    }
}

/// One SQP step in scaled units `y = D⁻¹ d`: the QP `min ½ dᵀ P d + (∇L)ᵀ d` s.t.
/// `A d = −c`, `|y| ≤ radius`, solved by clarabel. `y_scale` is the expected size of `y`
/// (the Newton step's, capped by the radius).
fn sqp_step(
    qp: &mut Qp,
    it: &Iterate,
    p: &Mat18,
    scale: &Vec18,
    y_scale: f64,
    radius: f64,
) -> Result<Result<Vec18, QpFailure>, SqpError> {
    // scaled and normalised QP: d = D y_s u, and the objective divided by its size, so the
    // subproblem's solution is O(1) and clarabel's absolute tolerances stay meaningful as
    // the gradient vanishes
    let y_scale = y_scale.max(1e-300);
    let ds = scale * y_scale;
    let py = Mat18::from_fn(|i, j| p[(i, j)] * ds[i] * ds[j]);
    // the Lagrangian's gradient: the same QP solution (Aᵀλ·d is constant where A d = −c)
    // without the large normal component of ∇J
    let qy = it.gl.component_mul(&ds);
    let size = (0..NX)
        .map(|j| py[(j, j)])
        .fold(qy.amax(), f64::max)
        .max(1e-300);
    let p_n = (py + py.transpose()) * (0.5 / size);
    let q_n = qy / size;
    // the rows of A d = −c normalised (the same constraints), so clarabel's data are O(1)
    // whatever y_scale and the equilibration of the first set-up stays apt
    let mut a_eq = Jac::from_fn(|k, j| it.a[(k, j)] * ds[j]);
    let mut b_eq = -it.c;
    for k in 0..NC {
        let m = a_eq.row(k).amax().max(1e-300);
        a_eq.row_mut(k).unscale_mut(m);
        b_eq[k] /= m;
    }
    // the box only matters where the radius caps the Newton step (u = O(1) there); a loose
    // bound elsewhere keeps clarabel's data well scaled
    let box_n = (radius / y_scale).min(10.0);
    let mut solved = qp.solve(&p_n, &q_n, &a_eq, &b_eq, box_n)?;
    if solved.is_err() {
        // a fresh set-up (new equilibration) once before giving up
        qp.reset();
        solved = qp.solve(&p_n, &q_n, &a_eq, &b_eq, box_n)?;
    }
    Ok(solved.map(|u| u * y_scale))
}

/// The paper's estimator started from the closed-form fit ([`dualeuler_core::fit_frame`] with
/// unit weights). NaN markers are left out (in both clouds).
///
/// # Errors
/// [`SqpError::Fit`] when the closed form rejects the markers.
///
/// # Examples
/// ```
/// use dualeuler::sqp::{fit_paper, SqpOptions};
/// use nalgebra::{Rotation3, Vector3};
/// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
///                  Vector3::new(0.0, 30.0, 0.0), Vector3::new(10.0, 10.0, 25.0)];
/// let r = Rotation3::from_euler_angles(0.3, -0.2, 0.8);
/// let t = Vector3::new(5.0, 1.0, -2.0);
/// let current = reference.map(|p| r * p + t);
/// let fit = fit_paper(&reference, &current, &SqpOptions::default()).unwrap();
/// assert!(fit.status.is_converged());
/// assert!((fit.rotation() - r.matrix()).norm() < 1e-9);
/// assert!((fit.translation() - t).norm() < 1e-9);
/// ```
pub fn fit_paper(
    reference: &[Vector3<f64>],
    current: &[Vector3<f64>],
    options: &SqpOptions,
) -> Result<SqpReport, SqpError> {
    let start = fit_frame(reference, current, None, None, &options.fit)?;
    run(
        reference,
        current,
        &start.dual_matrix(),
        options,
        options.escape == Escape::Always,
    )
}

/// The paper's estimator from a given start (projected onto the nearest proper dual rotation
/// first), e.g. the identity for a cold start. The markers are checked as by [`fit_paper`].
///
/// # Errors
/// [`SqpError::Fit`] when the closed form rejects the markers, [`SqpError::StartNotFinite`].
pub fn fit_paper_from(
    reference: &[Vector3<f64>],
    current: &[Vector3<f64>],
    start: &DualMatrix3<f64>,
    options: &SqpOptions,
) -> Result<SqpReport, SqpError> {
    fit_frame(reference, current, None, None, &options.fit)?;
    if start
        .real
        .iter()
        .chain(start.dual.iter())
        .any(|x| !x.is_finite())
    {
        return Err(SqpError::StartNotFinite);
    }
    run(
        reference,
        current,
        start,
        options,
        options.escape != Escape::Never,
    )
}

/// The paper's objective `J` of `(R, S)` for the markers (NaN markers left out).
///
/// # Errors
/// [`SqpError::Fit`] when the closed form rejects the markers.
pub fn paper_objective(
    reference: &[Vector3<f64>],
    current: &[Vector3<f64>],
    m: &DualMatrix3<f64>,
    options: &FitOptions,
) -> Result<f64, SqpError> {
    fit_frame(reference, current, None, None, options)?;
    Ok(Problem::new(reference, current)
        .objective(&m.real, &m.dual)
        .0)
}

fn run(
    reference: &[Vector3<f64>],
    current: &[Vector3<f64>],
    start: &DualMatrix3<f64>,
    options: &SqpOptions,
    escape: bool,
) -> Result<SqpReport, SqpError> {
    let t0 = Instant::now();
    let problem = Problem::new(reference, current);
    // the solvers of this thread's last fit, if their settings match (set-up skipped)
    let mut qp = QP_CACHE
        .take()
        .filter(|qp| qp.settings.max_iter == options.qp_max_iterations)
        .unwrap_or_else(|| Qp::new(options.qp_max_iterations));
    qp.timings = SqpTimings::default();
    qp.qp_iterations = 0;
    let result = run_with(&problem, &mut qp, start, options, escape, t0);
    QP_CACHE.set(Some(qp));
    result
}

thread_local! {
    /// The clarabel solvers, kept per thread between fits: the QP's sparsity is the same for
    /// every frame, so each thread sets up once ([`SqpTimings::qp_setup`]).
    static QP_CACHE: std::cell::Cell<Option<Qp>> = const { std::cell::Cell::new(None) };
}

fn run_with(
    problem: &Problem,
    qp: &mut Qp,
    start: &DualMatrix3<f64>,
    options: &SqpOptions,
    escape: bool,
    t0: Instant,
) -> Result<SqpReport, SqpError> {
    let mut iterations = 0;
    let mut restarts = 0;
    let (mut best, mut newton_step, mut status) =
        descend(problem, qp, start.project(), options, &mut iterations)?;
    if escape && status.is_converged() {
        // half-turns about the principal axes of the reference cloud, R' = R F, F = 2aaᵀ − I
        // (a rotation up to rounding; the SQP's start is projected), and the critical points of
        // J without its S coupling, each descended from
        let r = best.x.real;
        let flips: Vec<Matrix3<f64>> = (0..3)
            .map(|k| {
                let axis = problem.axes.column(k);
                r * (axis * axis.transpose() * 2.0 - Matrix3::identity())
            })
            .chain(problem.critical.iter().copied())
            .collect();
        // rotations where the search has been: minima and screened end points
        let mut known = vec![r];
        for rf in flips {
            if iterations >= options.max_iterations {
                break;
            }
            // screened first (no QP); the SQP only from a point below the best minimum
            let below = best.j * (1.0 - 1e-12);
            let start = problem.chart(&rf, &problem.best_translation(&rf));
            let found = screen(problem, start, below, &known, options);
            if found.j >= below {
                known.push(found.r);
                continue;
            }
            let x = DualMatrix3::from_rotation_translation(&found.r, &found.t).project();
            let (it, step, st) = descend(problem, qp, x, options, &mut iterations)?;
            if st.is_converged() && it.j < below {
                restarts += 1;
                known.push(it.x.real);
                (best, newton_step, status) = (it, step, st);
            }
        }
    }
    // exact projection of the returned point (iterates are already projected)
    let x = best.x.project();
    let fin = Iterate::new(problem, x);
    qp.timings.total = t0.elapsed();
    Ok(SqpReport {
        status,
        iterations,
        qp_iterations: qp.qp_iterations,
        restarts,
        constraint_violation: fin.violation,
        kkt_residual: fin.kkt,
        newton_step,
        objective: fin.j,
        dual_matrix: x,
        timings: qp.timings,
    })
}
