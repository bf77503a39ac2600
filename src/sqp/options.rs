//! The SQP's settings (module docs of [`crate::sqp`]; tolerances in the units of (A.8)).

use dualeuler_core::FitOptions;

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
    /// When to search for a lower minimum after convergence (see [`Escape`]). Default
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
/// each screened without a QP first and descended by the SQP only if it gets below the best.
/// A heuristic, not a certificate: it reached the global minimum from the identity on every
/// frame of the test sets (`docs/fit.md`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Escape {
    /// Never: the result is the local minimum reached from the start.
    Never,
    /// Only in [`SqpSolver::fit_from`](super::SqpSolver::fit_from) (a start that may be far
    /// from the answer).
    FromGivenStart,
    /// Also in [`SqpSolver::fit`](super::SqpSolver::fit).
    Always,
}
