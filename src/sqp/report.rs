//! What a fit returns: the result with its diagnostics (the status, the iteration counts and
//! the optimality measures of the paper's problem (A.8)), and the typed input errors.

use std::fmt;

use dualeuler_core::{DualMatrix3, FitError};
use nalgebra::{Matrix3, Vector3};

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
    /// [`SqpOptions::max_iterations`](super::SqpOptions::max_iterations) reached first; the
    /// report holds the last iterate.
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
    /// Descents from an escape candidate that found a lower minimum
    /// ([`SqpOptions::escape`](super::SqpOptions::escape)).
    pub restarts: usize,
    /// Violation of the 12 constraints (A.8) at the returned (projected) point, measured as
    /// [`SqpOptions::constraint_tolerance`](super::SqpOptions::constraint_tolerance).
    pub constraint_violation: f64,
    /// The relative KKT residual `‖∇J + Aᵀλ‖∞ / h` at the returned point.
    pub kkt_residual: f64,
    /// Size of the remaining (tangent) Newton step at the last iterate, in the scaled units of
    /// [`SqpOptions::step_tolerance`](super::SqpOptions::step_tolerance).
    pub newton_step: f64,
    /// The paper's objective `J` at the returned point (units of the coordinates squared).
    pub objective: f64,
    /// The fitted dual transformation matrix, exactly a proper dual rotation `R + ε [t]× R`.
    pub dual_matrix: DualMatrix3<f64>,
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
