//! # dualeuler
//!
//! Dual Euler angles (Ying & Kim, J. Biomechanics 35 (2002) 1647–1657) as a system: the
//! std-level parts on top of the no_std [`dualeuler_core`] — the paper's SQP fitter, smoothing,
//! the measurement pipeline and the `dualeuler` command.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod demo;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The `dualeuler` command's help text.
pub const USAGE: &str = "\
usage: dualeuler [demo]

  demo   print the dual Euler angles of a sample motion in all 24 conventions (default)

Conventions: x_F = R x_M + t; millimetres and radians inside (degrees in tables); sequences as
scipy strings, upper case intrinsic (moving axes, the paper's choice: ZYX = z, y', x''), lower
case extrinsic (fixed axes). Each dual angle θ + εd is a rotation θ about and a translation d
along one axis.";
pub use dualeuler_core as core;
pub mod anatomy;
pub mod ankle;
pub mod figures;
pub mod markers;
pub mod pivot;
pub mod smooth;
pub mod sqp;
