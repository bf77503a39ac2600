//! The SQP descent on the constraint manifold (module docs of [`crate::sqp`]; `docs/fit.md`):
//! at each iterate the least-squares multipliers, the Lagrangian Hessian (exact: the
//! constraints (A.8) are quadratic), a positive-definite model of it, the QP step in a box
//! trust region, the projected trial point, and the trust-region update shared with the escape
//! search's screening.

use dualeuler_core::DualMatrix3;
use nalgebra::{Matrix6, SMatrix};

use super::SqpOptions;
use super::problem::{
    Constraints, Jac, Mat18, NC, NX, Problem, Vec18, as_vector, constraint_curvature, constraints,
    from_vector, is, tangent_basis, violation,
};
use super::qp::Subproblem;
use super::report::{QpFailure, SqpError, SqpStatus};
use super::solver::Run;

/// Everything the SQP needs at one iterate.
pub(super) struct Iterate {
    pub(super) x: DualMatrix3<f64>,
    pub(super) j: f64,
    c: Constraints,
    a: Jac,
    lambda: Constraints,
    /// `∇J + Aᵀλ`, the gradient of the Lagrangian.
    gl: Vec18,
    pub(super) kkt: f64,
    pub(super) violation: f64,
    /// Orthonormal basis of the tangent space at `x`.
    z: SMatrix<f64, NX, 6>,
}

impl Iterate {
    /// The iterate at `x = (R, S)`.
    pub(super) fn new(problem: &Problem, x: DualMatrix3<f64>) -> Self {
        let (r, s) = (x.real, x.dual);
        let (j, g) = problem.objective(&r, &s);
        let (c, a) = constraints(&r, &s);
        // least-squares multipliers: min ‖g + Aᵀλ‖
        let aat = a * a.transpose();
        let lambda = aat
            .cholesky()
            .map_or_else(Constraints::zeros, |ch| -ch.solve(&(a * g)));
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

/// Where a descent ended: the last iterate, the size of its remaining Newton step (scaled
/// units of [`SqpOptions::step_tolerance`]) and the status.
pub(super) struct Descent {
    pub(super) it: Iterate,
    pub(super) newton_step: f64,
    pub(super) status: SqpStatus,
}

/// Runs the SQP from a feasible point until convergence or a limit. `run.iterations` counts
/// the QP subproblems.
pub(super) fn descend(run: &mut Run<'_>, start: DualMatrix3<f64>) -> Result<Descent, SqpError> {
    let (problem, options) = (run.problem, run.options);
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
        let newton_step = newton.component_div(&scale).amax();
        let ended = |it, status| {
            Ok(Descent {
                it,
                newton_step,
                status,
            })
        };
        if it.violation <= options.constraint_tolerance
            && it.kkt <= options.kkt_tolerance
            && newton_step <= options.step_tolerance
        {
            return ended(it, SqpStatus::Converged);
        }
        if run.iterations >= options.max_iterations {
            return ended(it, SqpStatus::IterationLimit);
        }
        run.iterations += 1;
        let p = z * hr_pd * z.transpose() + (Mat18::identity() - z * z.transpose()) * top;
        let y = match sqp_step(run, &it, &p, &scale, newton_step.min(radius), radius)? {
            Ok(y) => y,
            Err(failure) => return ended(it, SqpStatus::Subproblem(failure)),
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
            return ended(it, SqpStatus::Stalled);
        }
    }
}

/// The trust-region test of a step of size `step_size` (scaled units) from a point where `J = j`:
/// the ratio of the actual to the predicted decrease and the new radius. Near convergence `J`
/// differences drown in rounding: then any step that does not increase `J` beyond it counts as
/// a full match.
pub(super) fn trust_update(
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

/// One SQP step in scaled units `y = D⁻¹ d`: the QP `min ½ dᵀ P d + (∇L)ᵀ d` s.t.
/// `A d = −c`, `|y| ≤ radius`, solved by clarabel. `y_scale` is the expected size of `y`
/// (the Newton step's, capped by the radius).
fn sqp_step(
    run: &mut Run<'_>,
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
    // the rows of A d = −c normalised (the same constraints), so clarabel's data are O(1)
    // whatever y_scale and the equilibration of the first set-up stays apt
    let mut a_eq = Jac::from_fn(|k, j| it.a[(k, j)] * ds[j]);
    let mut b_eq = -it.c;
    for k in 0..NC {
        let m = a_eq.row(k).amax().max(1e-300);
        a_eq.row_mut(k).unscale_mut(m);
        b_eq[k] /= m;
    }
    let data = Subproblem {
        p: (py + py.transpose()) * (0.5 / size),
        q: qy / size,
        a_eq,
        b_eq,
        // the box only matters where the radius caps the Newton step (u = O(1) there); a loose
        // bound elsewhere keeps clarabel's data well scaled
        radius: (radius / y_scale).min(10.0),
    };
    let mut solved = run.qp.solve(&data, run.profile.as_deref_mut())?;
    if solved.is_err() {
        // a fresh set-up (new equilibration) once before giving up
        run.qp.reset();
        solved = run.qp.solve(&data, run.profile.as_deref_mut())?;
    }
    Ok(solved.map(|u| u * y_scale))
}
