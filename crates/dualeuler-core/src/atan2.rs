//! The four-quadrant arctangent of the extraction kernels.
//!
//! Three `atan2` per frame are most of the cost of a dual Euler extraction, and the platform's
//! (glibc's is about 150 instructions, with a rounding-mode save and restore) is the bottleneck.
//! This one folds the argument to |u| ≤ tan(π/8) with one division and evaluates a degree-10
//! polynomial in u², about 40 instructions. Its kernel error is below 1e-17 relative
//! (`tools/atan_coefficients.py` computes the coefficients and that bound); the result is within
//! a few ulp of the correctly rounded value (`tests/atan2.rs` compares it with the platform's
//! over the whole range). Zeros, infinities, NaN and huge arguments go to the platform's
//! `atan2`, so the IEEE special cases are the platform's.

use nalgebra::RealField;

/// tan(π/8) = √2 − 1.
const TAN_PI_8: f64 = 0.414_213_562_373_095;

/// Above this magnitude `num + den` could overflow: such arguments go to the platform.
const HUGE: f64 = 1e300;

/// `g(z)` with `atan u = u + u z g(z)`, `z = u²`, in powers of z (tools/atan_coefficients.py).
const G: [f64; 11] = [
    -0.3333333333333333,
    0.1999999999999552,
    -0.14285714284666542,
    0.11111111015256361,
    -0.09090904578123903,
    0.07692183190826087,
    -0.06664511447381948,
    0.0585814891280221,
    -0.0508544973794026,
    0.03923165829558719,
    -0.01917688711906226,
];

/// `atan2(y, x)` in (−π, π], with the platform's results for zeros, infinities and NaN.
#[inline]
pub(crate) fn atan2<T: RealField + Copy>(y: T, x: T) -> T {
    match atan2_kernel(y, x) {
        (r, true) => r,
        (_, false) => y.atan2(x),
    }
}

/// `(atan2(y, x), true)` where the polynomial applies, `(_, false)` for zeros, infinities, NaN
/// and huge arguments, which [`atan2`] hands to the platform. Selects only, no branch and no
/// call, so a loop of it over frames vectorises (`lanes.rs`).
#[inline(always)]
pub(crate) fn atan2_kernel<T: RealField + Copy>(y: T, x: T) -> (T, bool) {
    let c = |v: f64| nalgebra::convert::<f64, T>(v);
    let (ax, ay) = (x.abs(), y.abs());
    // Selects rather than branches below: on frames in random order the quadrant tests are
    // unpredictable, and a mispredicted branch costs more than the whole polynomial.
    let swapped = ay > ax;
    let num = if swapped { ax } else { ay };
    let den = if swapped { ay } else { ax };
    // also catches NaN, for which every comparison is false
    let regular = den > T::zero() && den < c(HUGE);
    // atan t = π/4 + atan((t − 1)/(t + 1)) folds t = num/den ∈ (tan π/8, 1] into |u| ≤ tan π/8
    let fold = num > den * c(TAN_PI_8);
    let numerator = if fold { num - den } else { num };
    let denominator = if fold { num + den } else { den };
    let base = if fold { T::frac_pi_4() } else { T::zero() };
    let u = numerator / denominator;
    let z = u * u;
    let g = G.iter().rev().fold(T::zero(), |acc, &k| acc * z + c(k));
    let r = base + (u + u * z * g);
    // atan(ay/ax) = π/2 − atan(ax/ay); then the quadrant of (x, y); the sign is y's
    let r = if swapped { T::frac_pi_2() - r } else { r };
    let r = if x < T::zero() { T::pi() - r } else { r };
    (r.copysign(y), regular)
}
