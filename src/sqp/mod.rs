//! The paper's estimator of the dual transformation matrix (Section 2.2; conventions §7
//! `paper`): minimise
//!
//! `J = 1/n Σᵢ ‖Vᵢ − R V0ᵢ‖² + ‖Wᵢ − R W0ᵢ − S V0ᵢ‖²`,
//! `V0ᵢ = r0ᵢ − c0`, `W0ᵢ = c0 × V0ᵢ`, `Vᵢ = rᵢ − c`, `Wᵢ = c × Vᵢ`,
//!
//! over the 18 entries of `(R, S)` subject to the 12 constraints (A.8), `R Rᵀ − I = 0` and
//! `R Sᵀ + S Rᵀ = 0`, by a trust-region SQP whose QP subproblems clarabel solves, followed by a
//! search for a lower minimum (`J` has spurious local minima about half a turn from the global
//! one). The design — the model Hessian, the projection, the escape candidates and their
//! screening in local coordinates — is in `docs/fit.md`.
//!
//! [`SqpSolver`] is the estimator: it keeps the clarabel solvers it sets up on its first fit
//! (the subproblems' sparsity is the same for every frame) and updates their data in place for
//! later ones, so a caller fitting many frames makes one solver (one per thread) and reuses it.
//!
//! Its parts, one file each: `problem` (the frame's data, `J`, (A.8) and its Jacobian),
//! `chart` (`J` in the six local coordinates of a proper dual rotation), `qp` (the clarabel
//! adapter), `trust_region` (the SQP descent and the shared trust-region update), `escape` (the
//! candidates and their screening), `solver` (the object), `profile` (where the time goes).

mod chart;
mod escape;
mod options;
mod problem;
mod profile;
mod qp;
mod report;
mod solver;
mod trust_region;

use dualeuler_core::{DualMatrix3, FitOptions, fit_frame};
use nalgebra::Vector3;

pub use options::{Escape, SqpOptions};
pub use profile::SqpProfile;
pub use report::{QpFailure, SqpError, SqpReport, SqpStatus};
pub use solver::SqpSolver;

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
    Ok(problem::Problem::new(reference, current)
        .objective(&m.real, &m.dual)
        .0)
}
