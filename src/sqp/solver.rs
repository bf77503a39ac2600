//! [`SqpSolver`], the paper's estimator as an object the caller owns and reuses, as clarabel's
//! own solver is: it holds the clarabel solvers of the QP subproblems (set up on its first fit,
//! updated in place for later ones) and, on request, a profile of where the time goes.

use std::fmt;

use dualeuler_core::{DualMatrix3, fit_frame};
use nalgebra::Vector3;

use super::escape::search;
use super::problem::Problem;
use super::profile::{SqpProfile, Stopwatch};
use super::qp::Qp;
use super::report::{SqpError, SqpReport};
use super::trust_region::{Iterate, descend};
use super::{Escape, SqpOptions};

/// The paper's estimator (Section 2.2, (A.8); module docs of [`crate::sqp`]) with the
/// clarabel solvers it reuses from fit to fit: make one per thread (or per chunk of frames) and
/// fit every frame with it. The first fit sets the solvers up; a later fit only updates their
/// data, so the results of a fit can differ from a fresh solver's at the level of the
/// tolerances (clarabel keeps the first set-up's equilibration).
///
/// # Examples
/// ```
/// use dualeuler::sqp::{SqpOptions, SqpSolver};
/// use nalgebra::{Rotation3, Vector3};
/// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
///                  Vector3::new(0.0, 30.0, 0.0), Vector3::new(10.0, 10.0, 25.0)];
/// let r = Rotation3::from_euler_angles(0.3, -0.2, 0.8);
/// let t = Vector3::new(5.0, 1.0, -2.0);
/// let current = reference.map(|p| r * p + t);
/// let mut solver = SqpSolver::new(SqpOptions::default());
/// let fit = solver.fit(&reference, &current).unwrap();
/// assert!(fit.status.is_converged());
/// assert!((fit.rotation() - r.matrix()).norm() < 1e-9);
/// assert!((fit.translation() - t).norm() < 1e-9);
/// ```
pub struct SqpSolver {
    options: SqpOptions,
    qp: Qp,
    profiling: bool,
    profile: SqpProfile,
}

/// The state of one fit: its problem and settings, the solver's QP adapter and profile (when
/// profiling), and the QP subproblems solved so far.
pub(super) struct Run<'a> {
    pub(super) problem: &'a Problem,
    pub(super) options: &'a SqpOptions,
    pub(super) qp: &'a mut Qp,
    pub(super) profile: Option<&'a mut SqpProfile>,
    pub(super) iterations: usize,
}

impl SqpSolver {
    /// A solver with these settings; nothing is set up until the first fit.
    #[must_use]
    pub fn new(options: SqpOptions) -> Self {
        Self {
            qp: Qp::new(options.qp_max_iterations),
            options,
            profiling: false,
            profile: SqpProfile::default(),
        }
    }

    /// The settings.
    #[must_use]
    pub fn options(&self) -> &SqpOptions {
        &self.options
    }

    /// Turns profiling on or off for the following fits ([`profile`](Self::profile)); off by
    /// default (the clock is then never read).
    pub fn set_profiling(&mut self, on: bool) {
        self.profiling = on;
    }

    /// Time and iterations summed over the fits made with profiling on.
    #[must_use]
    pub fn profile(&self) -> &SqpProfile {
        &self.profile
    }

    /// The paper's estimator started from the closed-form fit ([`dualeuler_core::fit_frame`]
    /// with unit weights and [`SqpOptions::fit`]). NaN markers are left out (in both clouds).
    ///
    /// # Errors
    /// [`SqpError::Fit`] when the closed form rejects the markers.
    pub fn fit(
        &mut self,
        reference: &[Vector3<f64>],
        current: &[Vector3<f64>],
    ) -> Result<SqpReport, SqpError> {
        let clock = Stopwatch::start(self.profiling);
        let escape = self.options.escape == Escape::Always;
        let result = fit_frame(reference, current, None, None, &self.options.fit)
            .map_err(SqpError::from)
            .and_then(|start| self.run(reference, current, &start.dual_matrix(), escape));
        self.record(clock, &result);
        result
    }

    /// The paper's estimator from a given start (projected onto the nearest proper dual
    /// rotation first), e.g. the identity for a cold start. The markers are checked as by
    /// [`fit`](Self::fit).
    ///
    /// # Errors
    /// [`SqpError::Fit`] when the closed form rejects the markers, [`SqpError::StartNotFinite`].
    pub fn fit_from(
        &mut self,
        reference: &[Vector3<f64>],
        current: &[Vector3<f64>],
        start: &DualMatrix3<f64>,
    ) -> Result<SqpReport, SqpError> {
        let clock = Stopwatch::start(self.profiling);
        let escape = self.options.escape != Escape::Never;
        let finite = start
            .real
            .iter()
            .chain(start.dual.iter())
            .all(|x| x.is_finite());
        let result = fit_frame(reference, current, None, None, &self.options.fit)
            .map_err(SqpError::from)
            .and_then(|_| {
                if finite {
                    self.run(reference, current, start, escape)
                } else {
                    Err(SqpError::StartNotFinite)
                }
            });
        self.record(clock, &result);
        result
    }

    /// The SQP from `start` (projected), then the escape search if `escape` and the first
    /// descent converged.
    fn run(
        &mut self,
        reference: &[Vector3<f64>],
        current: &[Vector3<f64>],
        start: &DualMatrix3<f64>,
        escape: bool,
    ) -> Result<SqpReport, SqpError> {
        let problem = Problem::new(reference, current);
        self.qp.iterations = 0;
        let mut run = Run {
            problem: &problem,
            options: &self.options,
            qp: &mut self.qp,
            profile: self.profiling.then_some(&mut self.profile),
            iterations: 0,
        };
        let local = descend(&mut run, start.project())?;
        let (best, restarts) = if escape && local.status.is_converged() {
            search(&mut run, local)?
        } else {
            (local, 0)
        };
        // exact projection of the returned point (iterates are already projected)
        let x = best.it.x.project();
        let fin = Iterate::new(&problem, x);
        Ok(SqpReport {
            status: best.status,
            iterations: run.iterations,
            qp_iterations: run.qp.iterations,
            restarts,
            constraint_violation: fin.violation,
            kkt_residual: fin.kkt,
            newton_step: best.newton_step,
            objective: fin.j,
            dual_matrix: x,
        })
    }

    /// Adds a fit to the profile when profiling.
    fn record(&mut self, clock: Stopwatch, result: &Result<SqpReport, SqpError>) {
        if !self.profiling {
            return;
        }
        clock.add_to(Some(&mut self.profile.total));
        self.profile.fits += 1;
        if let Ok(report) = result {
            self.profile.iterations += report.iterations;
            self.profile.qp_iterations += u64::from(report.qp_iterations);
        }
    }
}

impl fmt::Debug for SqpSolver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SqpSolver")
            .field("options", &self.options)
            .field("set_up", &self.qp.is_set_up())
            .field("profiling", &self.profiling)
            .field("profile", &self.profile)
            .finish()
    }
}
