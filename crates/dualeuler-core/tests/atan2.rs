//! The crate's atan2 kernel against the platform's, over the whole range (see src/atan2.rs).

use dualeuler_core::DualNum;
use rand_distr::{Distribution, StandardUniform};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

/// Distance in units in the last place between two finite f64 of the same sign convention.
fn ulps(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

fn ours(y: f64, x: f64) -> f64 {
    DualNum::<f64>::atan2(y, x)
}

/// `n` uniform draws from `[0, 1)` of a seeded xoshiro256++, the same on every run.
fn uniforms(n: usize, seed: u64) -> impl Iterator<Item = f64> {
    let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    StandardUniform.sample_iter(rng).take(n)
}

#[test]
fn within_two_ulp_on_the_unit_circle_and_across_magnitudes() {
    let mut worst = 0;
    let u: Vec<f64> = uniforms(600_000, 7).collect();
    for pair in u.chunks_exact(3) {
        let phi = (pair[0] * 2.0 - 1.0) * std::f64::consts::PI;
        let scale = 10f64.powf((pair[1] - 0.5) * 40.0);
        let ratio = 10f64.powf((pair[2] - 0.5) * 30.0);
        for (y, x) in [
            (phi.sin(), phi.cos()),
            (phi.sin() * scale, phi.cos() * scale * ratio),
        ] {
            let (a, b) = (ours(y, x), y.atan2(x));
            worst = worst.max(ulps(a, b));
        }
    }
    assert!(worst <= 2, "worst error {worst} ulp");
}

#[test]
fn special_values_are_the_platforms() {
    let values = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        5e-324,
        1e308,
        -1e308,
        f64::MAX,
        0.41421356237309503,
        0.41421356237309515,
    ];
    for &y in &values {
        for &x in &values {
            let (a, b) = (ours(y, x), y.atan2(x));
            assert!(ulps(a, b) <= 2, "atan2({y:e}, {x:e}): {a} vs {b}");
            assert_eq!(
                a.is_sign_negative(),
                b.is_sign_negative(),
                "sign of atan2({y:e}, {x:e})"
            );
        }
    }
    assert!(ours(f64::NAN, 1.0).is_nan() && ours(1.0, f64::NAN).is_nan());
    assert_eq!(ours(0.0, -1.0), std::f64::consts::PI);
    assert_eq!(ours(-0.0, -1.0), -std::f64::consts::PI);
}
