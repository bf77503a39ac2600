//! The search for a lower minimum after the first descent ([`Escape`](super::Escape);
//! `docs/fit.md`): `J` has genuine local minima about half a turn from the global one, so the
//! SQP descends again from seven candidates — the half-turns `R F_k` about the principal axes of
//! the reference cloud, each with its best translation, and the four critical points of `J`
//! without its `S V0` coupling — after screening each without a QP, in the local coordinates
//! of [`Chart`].

use dualeuler_core::DualMatrix3;
use nalgebra::{Matrix3, Rotation3};

use super::SqpOptions;
use super::chart::Chart;
use super::problem::Problem;
use super::profile::Stopwatch;
use super::report::SqpError;
use super::solver::Run;
use super::trust_region::{Descent, descend, trust_update};

/// Descends from each candidate that its screening takes below the best minimum so far (starting
/// from `local`, a converged descent) and keeps the lowest converged one. Returns it with the
/// number of candidates that found a lower minimum.
pub(super) fn search(run: &mut Run<'_>, local: Descent) -> Result<(Descent, usize), SqpError> {
    let problem = run.problem;
    let mut best = local;
    let mut restarts = 0;
    // half-turns about the principal axes of the reference cloud, R' = R F, F = 2aaᵀ − I
    // (a rotation up to rounding; the SQP's start is projected), and the critical points of
    // J without its S coupling
    let r = best.it.x.real;
    let candidates: Vec<Matrix3<f64>> = (0..3)
        .map(|k| {
            let axis = problem.axes.column(k);
            r * (axis * axis.transpose() * 2.0 - Matrix3::identity())
        })
        .chain(problem.critical.iter().copied())
        .collect();
    // rotations where the search has been: minima and screened end points
    let mut known = vec![r];
    for rf in candidates {
        if run.iterations >= run.options.max_iterations {
            break;
        }
        // screened first (no QP); the SQP only from a point below the best minimum
        let below = best.it.j * (1.0 - 1e-12);
        let clock = Stopwatch::start(run.profile.is_some());
        let start = problem.chart(&rf, &problem.best_translation(&rf));
        let found = screen(problem, start, below, &known, run.options);
        clock.add_to(run.profile.as_deref_mut().map(|p| &mut p.screening));
        if found.j >= below {
            known.push(found.r);
            continue;
        }
        let x = DualMatrix3::from_rotation_translation(&found.r, &found.t).project();
        let descent = descend(run, x)?;
        if descent.status.is_converged() && descent.it.j < below {
            restarts += 1;
            known.push(descent.it.x.real);
            best = descent;
        }
    }
    Ok((best, restarts))
}

/// The screening of a candidate start: a trust-region descent of the same form as
/// [`descend`] whose steps are the model's Newton step ([`Chart::newton`]) cut back to the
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
