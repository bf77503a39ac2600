//! Shared strategies, tolerances and fixtures of the core's tests.
#![allow(dead_code)] // each test binary uses a different subset

pub mod golden_fit;

use dualeuler_core::{Dual64, Sequence};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

/// Relative tolerance of round trips in f64 (the 1e-12).
pub const EPS_F64: f64 = 1e-12;

/// Difference of two angles modulo 2π, in (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// Relative error of `b` against `a`, with 1 as the floor of the scale.
pub fn rel_err_vec(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / a.norm().max(1.0)
}

/// All 24 sequences.
pub fn sequences() -> [Sequence; 24] {
    Sequence::all()
}

pub fn sequence() -> impl Strategy<Value = Sequence> {
    (0..24usize).prop_map(|n| Sequence::all()[n])
}

pub fn unit_vector3() -> impl Strategy<Value = Unit<Vector3<f64>>> {
    (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Unit::new_normalize(Vector3::new(r * phi.cos(), r * phi.sin(), z))
    })
}

pub fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    (unit_vector3(), -std::f64::consts::PI..std::f64::consts::PI)
        .prop_map(|(axis, angle)| *Rotation3::from_axis_angle(&axis, angle).matrix())
}

pub fn translation() -> impl Strategy<Value = Vector3<f64>> {
    (-500.0..500.0f64, -500.0..500.0f64, -500.0..500.0f64)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

pub fn dual() -> impl Strategy<Value = Dual64> {
    (-10.0..10.0f64, -10.0..10.0f64).prop_map(|(a, b)| Dual64::new(a, b))
}

/// One row of the golden CSV: sequence, angles, translations, R, t.
pub type GoldenRow = (Sequence, [f64; 3], [f64; 3], Matrix3<f64>, Vector3<f64>);

/// Reads the golden CSV written by `tools/golden_euler.py`.
pub fn euler_golden() -> Vec<GoldenRow> {
    let text = include_str!("../data/euler_golden.csv");
    text.lines()
        .skip(1)
        .map(|line| {
            let mut f = line.split(',');
            let seq: Sequence = f.next().unwrap().parse().unwrap();
            let v: Vec<f64> = f.map(|x| x.parse().unwrap()).collect();
            (
                seq,
                [v[0], v[1], v[2]],
                [v[3], v[4], v[5]],
                Matrix3::from_row_slice(&v[6..15]),
                Vector3::new(v[15], v[16], v[17]),
            )
        })
        .collect()
}
