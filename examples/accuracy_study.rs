//! Accuracy of the two marker fitters (conventions §7) against known truth.
//!
//! `cargo run --release --example accuracy_study [trials]` (default 300 trials per condition).
//!
//! Four markers about 30 mm apart are moved by random motions (any rotation, translations of
//! ±100 mm) and measured with Gaussian noise of 0, 0.5 and 2 mm per coordinate. The same draws
//! are used for every condition: the cluster near the origin or shifted, with the whole
//! laboratory frame, 1 m away; coordinates in millimetres or in metres. Errors are always
//! reported in degrees and millimetres:
//! - rotation error: the angle of `R_est Rᵀ`;
//! - translation error: `‖t_est − t‖` (the translation of the motion, which the dual Euler
//!   angles decompose; it depends on the origin through the rotation error);
//! - centroid error: the error of the predicted position of the cluster's centroid,
//!   `‖(R_est c0 + t_est) − (R c0 + t)‖`, a location-independent figure;
//! - blunders: the share of frames with a rotation error above 10°.
//!
//! Prints a Markdown table (the one in `docs/accuracy.md`).

use dualeuler::sqp::{SqpOptions, SqpSolver};
use dualeuler_core::{FitOptions, fit_frame};
use nalgebra::{Matrix3, Rotation3, Vector3};

#[path = "../tests/support/mod.rs"]
mod support;
use support::Rng;
use support::cluster::marker_cluster;

/// One trial in millimetres, near the origin: reference, motion, unit-noise draws.
struct Trial {
    reference: Vec<Vector3<f64>>,
    rotation: Rotation3<f64>,
    translation: Vector3<f64>,
    noise: Vec<Vector3<f64>>,
}

fn trials(n: usize) -> Vec<Trial> {
    let mut rng = Rng::new(20021647);
    let base = marker_cluster();
    (0..n)
        .map(|_| Trial {
            reference: base
                .iter()
                .map(|p| p + rng.vector(2.0) + Vector3::new(5.0, 5.0, 5.0))
                .collect(),
            rotation: rng.rotation(),
            translation: rng.vector(50.0),
            noise: (0..base.len()).map(|_| rng.vector(1.0)).collect(),
        })
        .collect()
}

#[derive(Default)]
struct Stats {
    rotation_deg: Vec<f64>,
    translation_mm: Vec<f64>,
    centroid_mm: Vec<f64>,
}

impl Stats {
    fn push(
        &mut self,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        truth: &Rotation3<f64>,
        tt: &Vector3<f64>,
        c0: &Vector3<f64>,
    ) {
        let d = Rotation3::from_matrix(&(r * truth.matrix().transpose()));
        self.rotation_deg.push(d.angle().to_degrees());
        self.translation_mm.push((t - tt).norm());
        self.centroid_mm
            .push(((r * c0 + t) - (truth * c0 + tt)).norm());
    }
    fn mean(v: &[f64]) -> f64 {
        v.iter().sum::<f64>() / v.len() as f64
    }
    fn row(&self) -> String {
        let blunders = self.rotation_deg.iter().filter(|&&e| e > 10.0).count() as f64
            / self.rotation_deg.len() as f64;
        format!(
            "{:.3} | {:.3} | {:.3} | {:.1} %",
            Self::mean(&self.rotation_deg),
            Self::mean(&self.translation_mm),
            Self::mean(&self.centroid_mm),
            100.0 * blunders
        )
    }
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let trials = trials(n);
    println!("{n} trials per condition; errors in degrees and millimetres (means)\n");
    println!(
        "| noise (mm) | cluster | unit | method | rotation error (°) | translation error (mm) | centroid error (mm) | blunders (> 10°) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut paper_solver = SqpSolver::new(SqpOptions::default());
    let mut not_converged = std::collections::BTreeMap::new();
    for noise in [0.0, 0.5, 2.0] {
        for (place, offset) in [
            ("near origin", Vector3::zeros()),
            ("1 m away", Vector3::new(1000.0, 0.0, 0.0)),
        ] {
            for (unit, scale) in [("mm", 1.0), ("m", 1e-3)] {
                let (mut closed, mut paper) = (Stats::default(), Stats::default());
                for trial in &trials {
                    // shift the laboratory origin: r0 → r0 + o and r → r + o, so the motion
                    // becomes (R, t + o − R o)
                    let r0: Vec<_> = trial.reference.iter().map(|p| p + offset).collect();
                    let truth_t = trial.translation + offset - trial.rotation * offset;
                    let r: Vec<_> = r0
                        .iter()
                        .zip(&trial.noise)
                        .map(|(p, e)| trial.rotation * p + truth_t + e * noise)
                        .collect();
                    let c0 = r0.iter().sum::<Vector3<f64>>() / r0.len() as f64;
                    let r0s: Vec<_> = r0.iter().map(|p| p * scale).collect();
                    let rs: Vec<_> = r.iter().map(|p| p * scale).collect();
                    let cf = fit_frame(&r0s, &rs, None, None, &FitOptions::default())
                        .expect("closed form");
                    closed.push(
                        cf.rotation.matrix(),
                        &(cf.translation / scale),
                        &trial.rotation,
                        &truth_t,
                        &c0,
                    );
                    let p = paper_solver.fit(&r0s, &rs).expect("paper");
                    if !p.status.is_converged() {
                        *not_converged
                            .entry(format!("{noise} mm, {place}, {unit}: {:?}", p.status))
                            .or_insert(0) += 1;
                    }
                    paper.push(
                        &p.rotation(),
                        &(p.translation() / scale),
                        &trial.rotation,
                        &truth_t,
                        &c0,
                    );
                }
                println!(
                    "| {noise} | {place} | {unit} | closed form | {} |",
                    closed.row()
                );
                println!(
                    "| {noise} | {place} | {unit} | paper (SQP) | {} |",
                    paper.row()
                );
            }
        }
    }
    println!("\nSQP fits that did not report convergence: {not_converged:?}");
}
