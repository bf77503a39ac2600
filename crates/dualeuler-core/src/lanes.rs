//! Frames in groups of [`LANES`], as structures of arrays: the form of the batch kernels.
//!
//! Every operation on a group is a fixed-length loop over its lanes without branches or calls,
//! which the compiler turns into vector instructions across frames. With the `simd` feature
//! (on by default with `std`), [`vectorized`] compiles the batch loops for the widest
//! instruction set the processor has (AVX2 + FMA or AVX-512 on x86-64, NEON on aarch64),
//! detected once per call by `pulp`; without it they are compiled for the target's baseline.
//! Lanes the fast formulas do not cover (a lock, a special `atan2` argument, a rotation that
//! needs re-orthonormalising, bad input) are flagged and redone by the scalar kernels, so a
//! batch's results are those of the frame-by-frame functions.
#![allow(clippy::needless_range_loop)] // lane loops index several arrays by one lane

use core::ops::{Mul, Neg, Sub};

use nalgebra::RealField;

use crate::atan2::atan2_kernel;

/// Frames per group: one AVX-512 register of `f64`, two of AVX2.
pub(crate) const LANES: usize = 8;

/// One value per lane.
pub(crate) type Lanes<T> = [T; LANES];

/// `[body(0), …, body(LANES − 1)]` for an expression `body` in the lane index `l` of a type with
/// a zero (reals, or `bool` with `false`), as a counted loop. A macro rather than a function
/// taking a closure: a closure the compiler declines to inline is compiled without the
/// dispatched instruction set, and then not vectorised.
macro_rules! lanes {
    (|$l:ident| $body:expr) => {{
        let mut out = [num_traits::Zero::zero(); $crate::lanes::LANES];
        for $l in 0..$crate::lanes::LANES {
            out[$l] = $body;
        }
        out
    }};
    (bool |$l:ident| $body:expr) => {{
        let mut out = [false; $crate::lanes::LANES];
        for $l in 0..$crate::lanes::LANES {
            out[$l] = $body;
        }
        out
    }};
}
pub(crate) use lanes;

/// Dual numbers `re[l] + ε du[l]`, one per lane.
#[derive(Clone, Copy)]
pub(crate) struct Duals<T> {
    pub(crate) re: Lanes<T>,
    pub(crate) du: Lanes<T>,
}

impl<T: RealField + Copy> Neg for Duals<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            re: lanes!(|l| -self.re[l]),
            du: lanes!(|l| -self.du[l]),
        }
    }
}

/// Scaling by a real, as [`Dual`](crate::Dual)`: Mul<T>`.
impl<T: RealField + Copy> Mul<T> for Duals<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: T) -> Self {
        Self {
            re: lanes!(|l| self.re[l] * k),
            du: lanes!(|l| self.du[l] * k),
        }
    }
}

/// `(a + εa′)(b + εb′) = ab + ε(a b′ + a′ b)` lane by lane.
impl<T: RealField + Copy> Mul for Duals<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Self {
            re: lanes!(|l| self.re[l] * b.re[l]),
            du: lanes!(|l| self.re[l] * b.du[l] + self.du[l] * b.re[l]),
        }
    }
}

impl<T: RealField + Copy> Sub for Duals<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Self {
            re: lanes!(|l| self.re[l] - b.re[l]),
            du: lanes!(|l| self.du[l] - b.du[l]),
        }
    }
}

impl<T: RealField + Copy> Duals<T> {
    /// [`Dual::atan2`](crate::Dual::atan2) lane by lane — `atan2(y, x) + ε (x y′ − y x′)/(x² + y²)`
    /// — with the lanes where it is regular (no zero, infinite, NaN or huge argument).
    #[inline(always)]
    pub(crate) fn atan2(self, x: Self) -> (Self, Lanes<bool>) {
        let y = self;
        let mut re = y.re;
        let mut regular = [false; LANES];
        for l in 0..LANES {
            (re[l], regular[l]) = atan2_kernel(y.re[l], x.re[l]);
        }
        let du = lanes!(|l| {
            let r2 = x.re[l] * x.re[l] + y.re[l] * y.re[l];
            (x.re[l] * y.du[l] - y.re[l] * x.du[l]) / r2
        });
        (Self { re, du }, regular)
    }
}

/// A batch loop to be compiled for the processor's vector instructions by [`vectorized`]. Its
/// `run` and everything it calls must be `#[inline(always)]`: only code inlined into the
/// dispatching function gets its instruction set.
pub(crate) trait Batch {
    /// What the loop returns.
    type Output;
    /// The loop.
    fn run(self) -> Self::Output;
}

/// Runs `batch` compiled for the processor's widest vector instructions (the `simd` feature),
/// or as it is.
#[inline(always)]
pub(crate) fn vectorized<B: Batch>(batch: B) -> B::Output {
    #[cfg(feature = "simd")]
    {
        struct Dispatch<B>(B);
        impl<B: Batch> pulp::WithSimd for Dispatch<B> {
            type Output = B::Output;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> B::Output {
                self.0.run()
            }
        }
        pulp::Arch::new().dispatch(Dispatch(batch))
    }
    #[cfg(not(feature = "simd"))]
    {
        batch.run()
    }
}
