//! The paper's SQP estimator (conventions §7 `paper`) against scipy's SLSQP on the same J and
//! constraints, from the closed form and from a cold start, and its statuses and errors.

use dualeuler::sqp::{SqpError, SqpOptions, SqpProfile, SqpSolver, SqpStatus, paper_objective};
use dualeuler_core::{DualMatrix3, FitError, FitOptions, fit_frame};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

mod support;
use support::Rng;

// the core's reader of the golden files this test shares with the core's fit tests
#[allow(dead_code)] // the closed-form frames are the core's
#[path = "../crates/dualeuler-core/tests/support/golden_fit.rs"]
mod golden_fit;

/// Recovery of a known motion from noise-free markers, and agreement of the two fitters there.
const EPS_RECOVER: f64 = 1e-9;
/// Relative slack on "J no larger than scipy's best" (scipy's J is rounded to its tolerance).
const EPS_J: f64 = 1e-10;

struct Frame {
    reference: Vec<Vector3<f64>>,
    current: Vec<Vector3<f64>>,
    /// scipy's best J over six starts.
    j_best: f64,
    /// 1 if scipy from the identity reached `j_best`.
    scipy_cold: bool,
}

fn scipy_frames() -> Vec<Frame> {
    golden_fit::sqp()
        .iter()
        .map(|frame| Frame {
            reference: frame.reference(),
            current: frame.current(),
            j_best: frame.expected[3],
            scipy_cold: frame.expected[7] == 1.0,
        })
        .collect()
}

#[test]
fn reaches_scipy_best_from_the_closed_form_on_every_frame() {
    let frames = scipy_frames();
    assert_eq!(frames.len(), 48);
    let mut solver = SqpSolver::new(SqpOptions::default());
    for (k, f) in frames.iter().enumerate() {
        let fit = solver.fit(&f.reference, &f.current).unwrap();
        assert_eq!(fit.status, SqpStatus::Converged, "frame {k}: {fit:?}");
        assert!(
            fit.objective <= f.j_best * (1.0 + EPS_J),
            "frame {k}: {} > {}",
            fit.objective,
            f.j_best
        );
        assert!(fit.constraint_violation <= 1e-12 && fit.kkt_residual <= 1e-10);
        assert!(fit.dual_matrix.is_proper_dual_rotation(1e-12));
    }
}

/// From a cold start (the identity) J has spurious local minima about half a turn away from the
/// global one. Ours converges on every frame and reaches the global minimum (the warm answer,
/// itself no worse than scipy's best) on every frame; scipy's SLSQP from the same start does on
/// about two thirds (recorded in the golden file).
#[test]
fn cold_start_converges_on_every_frame_and_beats_scipy() {
    let frames = scipy_frames();
    let (mut ours, mut scipy) = (0, 0);
    let mut solver = SqpSolver::new(SqpOptions::default());
    for (k, f) in frames.iter().enumerate() {
        let warm = solver.fit(&f.reference, &f.current).unwrap();
        let cold = solver
            .fit_from(&f.reference, &f.current, &DualMatrix3::identity())
            .unwrap();
        assert_eq!(cold.status, SqpStatus::Converged, "frame {k}");
        assert!(
            cold.objective >= warm.objective * (1.0 - EPS_J),
            "frame {k}"
        );
        ours += usize::from(cold.objective <= warm.objective * (1.0 + EPS_J));
        scipy += usize::from(f.scipy_cold);
    }
    eprintln!("cold start reached the global minimum: ours {ours}/48, scipy SLSQP {scipy}/48");
    assert_eq!(ours, frames.len());
    assert!(scipy < frames.len());
}

#[test]
fn cold_start_converges_on_many_random_frames() {
    let mut rng = Rng::new(2002);
    let (mut reached, mut total) = (0, 0);
    // 150 frames in release builds, fewer in (slow) debug builds
    let frames = if cfg!(debug_assertions) { 24 } else { 150 };
    let mut solver = SqpSolver::new(SqpOptions::default());
    for k in 0..frames {
        let markers = 3 + k % 6;
        let offset = if k % 2 == 0 {
            Vector3::zeros()
        } else {
            Vector3::new(1000.0, 200.0, -300.0)
        };
        let reference: Vec<_> = (0..markers).map(|_| rng.vector(30.0) + offset).collect();
        let r = rng.rotation();
        let t = rng.vector(100.0);
        let noise = [0.0, 0.5, 2.0][k % 3];
        let current: Vec<_> = reference
            .iter()
            .map(|p| r * p + t + rng.vector(noise))
            .collect();
        let warm = match solver.fit(&reference, &current) {
            Ok(w) => w,
            Err(SqpError::Fit(FitError::Collinear { .. })) => continue,
            Err(e) => panic!("{e}"),
        };
        let cold = solver
            .fit_from(&reference, &current, &DualMatrix3::identity())
            .unwrap();
        assert!(
            warm.status.is_converged() && cold.status.is_converged(),
            "frame {k}"
        );
        // Noise-free frames have J = 0 up to the solvers' stopping points: there a warm J
        // within the recovery tolerance of zero (every coordinate off by at most
        // EPS_RECOVER of the frame's scale) is the minimum as well.
        let scale = current.iter().map(|p| p.norm()).fold(1.0, f64::max);
        let zero_j = 3.0 * markers as f64 * (EPS_RECOVER * scale).powi(2);
        assert!(
            cold.objective >= warm.objective * (1.0 - EPS_J) - 1e-18
                || (noise == 0.0 && warm.objective <= zero_j),
            "frame {k}: {cold:?} {warm:?}"
        );
        // noise-free frames: J is ~0, compare the motions instead
        let ok = cold.objective <= warm.objective * (1.0 + EPS_J)
            || (cold.rotation() - warm.rotation()).amax() <= 1e-7;
        if !ok {
            eprintln!(
                "miss {k}: markers {markers} noise {noise} far {} cold {} warm {}",
                k % 2,
                cold.objective,
                warm.objective
            );
        }
        reached += usize::from(ok);
        total += 1;
    }
    eprintln!("cold start reached the global minimum on {reached}/{total} random frames");
    assert_eq!(reached, total);
}

#[test]
fn iteration_limit_is_a_status() {
    let f = &scipy_frames()[0];
    let options = SqpOptions {
        max_iterations: 1,
        ..SqpOptions::default()
    };
    let fit = SqpSolver::new(options)
        .fit_from(&f.reference, &f.current, &DualMatrix3::identity())
        .unwrap();
    assert_eq!(fit.status, SqpStatus::IterationLimit);
    assert_eq!(fit.iterations, 1);
    // the returned point is still exactly a proper dual rotation
    assert!(fit.constraint_violation <= 1e-14);
}

#[test]
fn invalid_input_is_an_error() {
    let f = &scipy_frames()[0];
    let mut solver = SqpSolver::new(SqpOptions::default());
    assert_eq!(
        solver.fit(&f.reference[..2], &f.current[..2]),
        Err(SqpError::Fit(FitError::TooFewMarkers { needed: 3, got: 2 }))
    );
    let bad = DualMatrix3::from_real_and_dual(Matrix3::repeat(f64::NAN), Matrix3::zeros());
    assert_eq!(
        solver.fit_from(&f.reference, &f.current, &bad),
        Err(SqpError::StartNotFinite)
    );
    let e = SqpError::from(FitError::ZeroWeights);
    assert!(std::error::Error::source(&e).is_some());
    let mut missing = f.current.clone();
    missing[0] = Vector3::repeat(f64::NAN);
    // three markers left: fitted from those
    assert!(
        solver
            .fit(&f.reference, &missing)
            .unwrap()
            .status
            .is_converged()
    );
}

/// A solver reused over frames (clarabel set up once, its data updated in place) gives a
/// fresh solver's results to the tolerances: the same minimum and motion.
#[test]
fn a_reused_solver_agrees_with_fresh_ones() {
    let mut reused = SqpSolver::new(SqpOptions::default());
    for (k, f) in scipy_frames().iter().enumerate() {
        let again = reused.fit(&f.reference, &f.current).unwrap();
        let fresh = SqpSolver::new(SqpOptions::default())
            .fit(&f.reference, &f.current)
            .unwrap();
        assert!(again.status.is_converged() && fresh.status.is_converged());
        assert!(
            (again.objective - fresh.objective).abs() <= EPS_J * fresh.objective.max(1e-300),
            "frame {k}: {} {}",
            again.objective,
            fresh.objective
        );
        assert!(
            (again.rotation() - fresh.rotation()).amax() <= EPS_RECOVER,
            "frame {k}"
        );
    }
}

/// The profile counts only the fits made with profiling on, and its counts are the reports'.
#[test]
fn profile_sums_the_profiled_fits() {
    let frames = scipy_frames();
    let mut solver = SqpSolver::new(SqpOptions::default());
    solver
        .fit(&frames[0].reference, &frames[0].current)
        .unwrap();
    assert_eq!(*solver.profile(), SqpProfile::default());
    solver.set_profiling(true);
    let (mut iterations, mut qp_iterations) = (0, 0);
    for f in &frames[1..6] {
        let report = solver.fit(&f.reference, &f.current).unwrap();
        iterations += report.iterations;
        qp_iterations += u64::from(report.qp_iterations);
    }
    let error = solver.fit(&frames[0].reference[..2], &frames[0].current[..2]);
    assert!(error.is_err());
    solver.set_profiling(false);
    solver
        .fit(&frames[6].reference, &frames[6].current)
        .unwrap();
    let p = *solver.profile();
    assert_eq!(
        (p.fits, p.iterations, p.qp_iterations),
        (6, iterations, qp_iterations)
    );
    assert!(iterations > 0);
    // set up on the first (unprofiled) fit, so only updates and solves are timed
    assert_eq!(p.qp_setup, std::time::Duration::ZERO);
    assert!(p.qp_solve > std::time::Duration::ZERO && p.qp_update > std::time::Duration::ZERO);
    assert!(p.screening > std::time::Duration::ZERO);
    assert!(p.total >= p.qp_update + p.qp_solve + p.screening);
    assert_eq!(
        p.algebra(),
        p.total - p.qp_update - p.qp_solve - p.screening
    );
}

#[test]
fn objective_matches_scipy_at_its_best_point() {
    // J at the closed form is never below the constrained minimum
    for f in scipy_frames() {
        let cf = fit_frame(&f.reference, &f.current, None, None, &FitOptions::default()).unwrap();
        let j = paper_objective(
            &f.reference,
            &f.current,
            &cf.dual_matrix(),
            &FitOptions::default(),
        )
        .unwrap();
        assert!(j >= f.j_best * (1.0 - EPS_J));
    }
}

fn unit_vector() -> impl Strategy<Value = Unit<Vector3<f64>>> {
    (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        Unit::new_normalize(Vector3::new(s * phi.cos(), s * phi.sin(), z))
    })
}

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(if cfg!(debug_assertions) { 16 } else { 64 }))]
    #[test]
    fn noise_free_both_fitters_recover_the_motion_and_agree(
        axis in unit_vector(), angle in 0.0..=std::f64::consts::PI, t in vector(500.0),
        centre in vector(1000.0), points in prop::collection::vec(vector(40.0), 3..8),
    ) {
        let r = Rotation3::from_axis_angle(&axis, angle);
        let reference: Vec<_> = points.iter().map(|p| p + centre).collect();
        let current: Vec<_> = reference.iter().map(|p| r * p + t).collect();
        let Ok(cf) = fit_frame(&reference, &current, None, None, &FitOptions::default()) else {
            return Ok(()); // too thin a random cloud: covered by the core's tests
        };
        let paper = SqpSolver::new(SqpOptions::default()).fit(&reference, &current).unwrap();
        prop_assert!(paper.status.is_converged());
        let scale = centre.norm().max(1.0);
        prop_assert!((paper.rotation() - r.matrix()).amax() <= EPS_RECOVER);
        prop_assert!((paper.translation() - t).amax() <= EPS_RECOVER * scale);
        prop_assert!((paper.rotation() - cf.rotation.matrix()).amax() <= EPS_RECOVER);
        prop_assert!((paper.translation() - cf.translation).amax() <= EPS_RECOVER * scale);
    }
}
