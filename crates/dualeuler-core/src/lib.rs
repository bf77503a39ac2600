//! # dualeuler-core
//!
//! Dual-number kinematics after Ying & Kim, *Use of dual Euler angles to quantify the
//! three-dimensional joint motion and its application to the ankle joint complex*,
//! J. Biomechanics 35 (2002) 1647–1657. A joint's motion is three successive screw motions —
//! a rotation about and a translation along each axis of the moving segment — described by
//! three dual angles `θ + ε d`.
//!
//! `no_std`, no allocation. The contract (units, signs, sequences, singularities) is the
//! project's `conventions.md`; the README's *Conventions* section summarises it.
//!
//! ```
//! use dualeuler_core::{Sequence, compose, extract, ExtractOptions};
//! use nalgebra::Vector3;
//! let seq: Sequence = "ZYX".parse().unwrap(); // the paper's z, y′, x″
//! let angles = [0.3, -0.2, 0.1f64]; // radians, in the order the screws are applied
//! let displacements = [1.0, 2.0, 3.0]; // millimetres along those axes
//! let m = compose(seq, angles, displacements);
//! let e = extract(seq, &m, &ExtractOptions::default());
//! assert!(!e.locked && e.conditioning > 0.9);
//! for k in 0..3 {
//!     assert!((e.angles.angles()[k] - angles[k]).abs() < 1e-12);
//!     assert!((e.angles.displacements()[k] - displacements[k]).abs() < 1e-12);
//! }
//! ```
//!
//! ## Features
//! - `std` (default): floating-point functions from the standard library.
//! - `libm`: floating-point functions from `libm`, for targets without `std`.
//! - `simd` (default): the batch functions ([`extract_batch`], [`extract_each`],
//!   [`FitReference::fit_batch`]) run groups of eight frames through vectorised kernels compiled
//!   for the processor's widest instructions (AVX2 + FMA or AVX-512 on x86-64), detected at run
//!   time with `pulp`. For hosted targets; without it the same kernels are compiled for the
//!   target's baseline. The results are the same with and without it.
//!
//! One of `std` and `libm` must be enabled.
#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!(
    "dualeuler-core needs a floating-point backend: enable the `std` or the `libm` feature"
);

/// Whether the batch kernels ([`extract_each`], [`FitReference::fit_batch`]) are compiled for
/// the processor's widest vector instructions, chosen at run time (the `simd` feature).
pub const SIMD: bool = cfg!(feature = "simd");

mod approx_parts;
mod atan2;
mod dual;
mod dual_matrix;
mod dual_vector;
mod euler;
mod fit;
mod lanes;
mod qcp;
mod scalar;
mod screw;
mod sequence;

pub use dual::{Dual, Dual32, Dual64};
pub use dual_matrix::{
    DualMatrix3, ORTHOGONALITY_TOLERANCE, RotationError, nearest_rotation, skew, validate_rotation,
    vee,
};
pub use dual_vector::DualVector3;
pub use euler::{
    BatchError, Continuity, DEFAULT_LOCK_THRESHOLD, DualEulerAngles, DualEulerExtraction,
    EulerAngles, ExtractOptions, alternative, compose, compose_matrix, elementary_rotation,
    extract, extract_angles, extract_batch, extract_each, extract_each_continuing, nearest_to,
    screw_axes,
};
pub use fit::{
    BatchOutput, BatchSummary, DEFAULT_COLLINEARITY_TOLERANCE, FitError, FitInput, FitOptions,
    FitReference, FitReport, FrameStatus, MIN_MARKERS, fit_batch, fit_frame,
};
pub use scalar::DualNum;
pub use screw::{ScrewKind, ScrewMotion};
pub use sequence::{Axis, Frame, Sequence, SequenceError};
