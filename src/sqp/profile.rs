//! Where a solver's time goes, on request ([`SqpSolver::set_profiling`](super::SqpSolver)):
//! wall-clock time in clarabel's set-ups, data updates and solves, in the escape search's
//! screening, and the rest (the SQP's own algebra), summed over the fits made with profiling on.

use std::time::{Duration, Instant};

/// Time and iterations summed over the fits a [`SqpSolver`](super::SqpSolver) made with
/// profiling on (wall clock).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct SqpProfile {
    /// Fits profiled (including those that returned an error).
    pub fits: usize,
    /// QP subproblems solved ([`SqpReport::iterations`](super::SqpReport::iterations)).
    pub iterations: usize,
    /// clarabel iterations ([`SqpReport::qp_iterations`](super::SqpReport::qp_iterations)).
    pub qp_iterations: u64,
    /// clarabel set-ups (sparsity analysis, equilibration, allocation): on the solver's first
    /// subproblem of each form, and again only after a subproblem failed.
    pub qp_setup: Duration,
    /// Updating clarabel's data in place for later subproblems.
    pub qp_update: Duration,
    /// clarabel's interior-point iterations.
    pub qp_solve: Duration,
    /// The escape search's screening of its candidates (no QPs).
    pub screening: Duration,
    /// The whole fits.
    pub total: Duration,
}

impl SqpProfile {
    /// The rest of [`total`](Self::total): the SQP's own algebra (the input checks and the
    /// closed-form start, Hessian assembly, eigen-decompositions, tangent bases, projections)
    /// and the escape search outside the screening.
    #[must_use]
    pub fn algebra(&self) -> Duration {
        self.total
            .saturating_sub(self.qp_setup + self.qp_update + self.qp_solve + self.screening)
    }
}

/// A wall-clock measurement that reads the clock only when profiling is on.
#[derive(Clone, Copy, Debug)]
pub(super) struct Stopwatch(Option<Instant>);

impl Stopwatch {
    /// Starts now if `on`.
    pub(super) fn start(on: bool) -> Self {
        Self(on.then(Instant::now))
    }

    /// Adds the time since the start to `total` (nothing when not started or not given).
    pub(super) fn add_to(self, total: Option<&mut Duration>) {
        if let (Some(start), Some(total)) = (self.0, total) {
            *total += start.elapsed();
        }
    }
}
