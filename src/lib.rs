//! # dualeuler
//!
//! Dual Euler angles (Ying & Kim, J. Biomechanics 35 (2002) 1647–1657) as a system: the
//! std-level parts on top of the no_std [`dualeuler_core`] — the paper's SQP fitter, smoothing,
//! the measurement pipeline and the `dualeuler` command.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
pub mod demo;
pub mod gimbal;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

pub use dualeuler_core as core;
pub mod anatomy;
pub mod ankle;
pub mod figures;
pub mod markers;
pub mod pivot;
pub mod smooth;
pub mod sqp;

#[cfg(test)]
mod tests {
    /// The root package's `simd` feature reaches the core: the workspace declares the core
    /// without default features, and results cannot tell the vector code from the baseline.
    #[test]
    fn simd_feature_reaches_the_core() {
        assert_eq!(crate::core::SIMD, cfg!(feature = "simd"));
    }
}
