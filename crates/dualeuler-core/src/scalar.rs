//! One scalar trait for reals and duals, so the kinematics is written once.
//!
//! Elementary rotations, Euler composition and extraction are generic over [`DualNum`]. Run on
//! `f64` they are the ordinary formulas; run on [`Dual<f64>`] the same code is the
//! elementary screw (conventions §3) and the dual extraction (conventions §5).

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

use nalgebra::{
    ClosedAddAssign, ClosedMulAssign, ClosedSubAssign, ComplexField, RealField, Scalar,
};
use num_traits::{One, Zero};

use crate::Dual;

/// A real field element or a dual number over one, with the functions of conventions §2.
///
/// `F` is the underlying real type. For `F` itself the methods are nalgebra's (std or libm,
/// chosen by the crate features); for [`Dual<F>`] they apply `f(a + εb) = f(a) + ε b f′(a)`,
/// with the singular points documented on [`Dual`]'s methods.
pub trait DualNum<F: RealField + Copy>:
    Scalar
    + Copy
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + Debug
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<F, Output = Self>
{
    /// The value `x` (with a zero dual part).
    fn from_real(x: F) -> Self;
    /// The real part.
    fn re(self) -> F;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Tangent.
    fn tan(self) -> Self;
    /// Arcsine.
    fn asin(self) -> Self;
    /// Arccosine.
    fn acos(self) -> Self;
    /// Arctangent.
    fn atan(self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `√(self² + other²)` without undue overflow.
    fn hypot(self, other: Self) -> Self;
    /// Reciprocal.
    fn recip(self) -> Self;
}

/// The trait's functions as the `$backend`'s functions of the same names (`ComplexField`'s for
/// reals, `Dual`'s inherent ones for duals), each `#[inline]`.
macro_rules! delegate_to {
    ($backend:ident: $($name:ident($($arg:ident: $ty:ty),*) -> $ret:ty),* $(,)?) => {
        $(
            #[inline]
            fn $name(self $(, $arg: $ty)*) -> $ret {
                $backend::$name(self $(, $arg)*)
            }
        )*
    };
}

/// Reals: nalgebra's functions (std or libm per the crate features); `atan2` is the crate's own
/// fast kernel (within a few ulp of the platform's, see `atan2.rs`).
impl<F: RealField + Copy> DualNum<F> for F {
    #[inline]
    fn from_real(x: F) -> Self {
        x
    }
    #[inline]
    fn re(self) -> F {
        self
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        crate::atan2::atan2(self, x)
    }
    delegate_to!(ComplexField:
        sin() -> Self, cos() -> Self, sin_cos() -> (Self, Self), tan() -> Self,
        asin() -> Self, acos() -> Self, atan() -> Self, sqrt() -> Self, exp() -> Self,
        ln() -> Self, powi(n: i32) -> Self, abs() -> Self, hypot(other: Self) -> Self,
        recip() -> Self,
    );
}

impl<F: RealField + Copy> DualNum<F> for Dual<F> {
    #[inline]
    fn from_real(x: F) -> Self {
        Dual::from_real(x)
    }
    #[inline]
    fn re(self) -> F {
        self.real
    }
    delegate_to!(Dual:
        sin() -> Self, cos() -> Self, sin_cos() -> (Self, Self), tan() -> Self,
        asin() -> Self, acos() -> Self, atan() -> Self, atan2(x: Self) -> Self,
        sqrt() -> Self, exp() -> Self, ln() -> Self, powi(n: i32) -> Self, abs() -> Self,
        hypot(other: Self) -> Self, recip() -> Self,
    );
}
