//! Dual numbers `a + ε b` with `ε² = 0` (paper Appendix A, conventions §2).

use core::fmt;
use core::iter::{Product, Sum};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use approx::{AbsDiffEq, RelativeEq, UlpsEq};
use nalgebra::RealField;
use num_traits::{One, Zero};

/// A dual number `real + ε·dual` with `ε² = 0`.
///
/// A dual angle `θ + ε s` is a screw displacement: a rotation `θ` about and a translation `s`
/// along one line (conventions §2). Every smooth function lifts by
/// `f(a + ε b) = f(a) + ε b f′(a)`; the functions are methods here and in
/// [`DualNum`](crate::DualNum), each documenting what it returns at its singular points.
///
/// # Examples
/// ```
/// use dualeuler_core::Dual64;
/// let theta = Dual64::new(0.5, 2.0); // 0.5 rad about, 2 mm along the axis
/// let s = theta.sin();
/// assert_eq!(s.real, 0.5f64.sin());
/// assert_eq!(s.dual, 2.0 * 0.5f64.cos()); // the factor s that printed (A.4) drops
/// assert_eq!(format!("{theta}"), "0.5 + 2ε");
/// ```
#[derive(Clone, Copy, PartialEq, Debug, Default, Hash)]
pub struct Dual<T> {
    /// The real (primal) part: an angle or a direction.
    pub real: T,
    /// The dual part: a translation or a moment.
    pub dual: T,
}

/// A dual number over `f32`.
pub type Dual32 = Dual<f32>;
/// A dual number over `f64`.
pub type Dual64 = Dual<f64>;

impl<T> Dual<T> {
    /// The dual number `real + ε dual`.
    #[inline]
    #[must_use]
    pub const fn new(real: T, dual: T) -> Self {
        Self { real, dual }
    }
}

impl<T: RealField + Copy> Dual<T> {
    /// The dual number `x + ε 0`.
    #[inline]
    #[must_use]
    pub fn from_real(x: T) -> Self {
        Self::new(x, T::zero())
    }

    /// The pure dual number `0 + ε 1`.
    #[inline]
    #[must_use]
    pub fn epsilon() -> Self {
        Self::new(T::zero(), T::one())
    }

    /// Whether both parts are finite.
    #[inline]
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.real.is_finite() && self.dual.is_finite()
    }

    /// The chain rule: `f(a + εb) = f(a) + ε b f′(a)`, given `f(a)` and `f′(a)`.
    #[inline]
    fn chain(self, value: T, derivative: T) -> Self {
        Self::new(value, self.dual * derivative)
    }

    /// `1 / (a + εb) = 1/a − ε b/a²`.
    ///
    /// Singular at `a = 0`: both parts follow IEEE division (±∞ or NaN). Use
    /// [`Dual::try_recip`] where the real part may vanish.
    #[inline]
    #[must_use]
    pub fn recip(self) -> Self {
        let inv = self.real.recip();
        Self::new(inv, -self.dual * inv * inv)
    }

    /// [`Dual::recip`], or `None` when the real part is zero (the reciprocal does not exist).
    #[inline]
    #[must_use]
    pub fn try_recip(self) -> Option<Self> {
        (self.real != T::zero()).then(|| self.recip())
    }

    /// `sin(θ + εs) = sin θ + ε s cos θ` (corrected (A.4), conventions §2).
    #[inline]
    #[must_use]
    pub fn sin(self) -> Self {
        let (s, c) = self.real.sin_cos();
        self.chain(s, c)
    }

    /// `cos(θ + εs) = cos θ − ε s sin θ` (corrected (A.4)).
    #[inline]
    #[must_use]
    pub fn cos(self) -> Self {
        let (s, c) = self.real.sin_cos();
        self.chain(c, -s)
    }

    /// `(sin, cos)` of a dual angle, sharing one real `sin_cos`.
    #[inline]
    #[must_use]
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.real.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }

    /// `tan(θ + εs) = tan θ + ε s sec² θ` (corrected (A.4)).
    ///
    /// Singular where `cos θ = 0`: the parts follow IEEE arithmetic there.
    #[inline]
    #[must_use]
    pub fn tan(self) -> Self {
        let t = self.real.tan();
        self.chain(t, T::one() + t * t)
    }

    /// `asin(a + εb) = asin a + ε b / √(1 − a²)`.
    ///
    /// At `a = ±1` the derivative is infinite: the dual part is `±∞` when `b ≠ 0` and `0` when
    /// `b = 0`. Outside `[−1, 1]` the real part is NaN. Use [`Dual::try_asin`] to be told.
    #[inline]
    #[must_use]
    pub fn asin(self) -> Self {
        Self::new(self.real.asin(), self.dual_over(self.cos_of_asin()).dual)
    }

    /// [`Dual::asin`], or `None` when `|a| ≥ 1` (no finite derivative or no real value).
    #[inline]
    #[must_use]
    pub fn try_asin(self) -> Option<Self> {
        (self.real.abs() < T::one()).then(|| self.asin())
    }

    /// `acos(a + εb) = acos a − ε b / √(1 − a²)`; singular points as [`Dual::asin`].
    #[inline]
    #[must_use]
    pub fn acos(self) -> Self {
        Self::new(self.real.acos(), -self.dual_over(self.cos_of_asin()).dual)
    }

    /// [`Dual::acos`], or `None` when `|a| ≥ 1`.
    #[inline]
    #[must_use]
    pub fn try_acos(self) -> Option<Self> {
        (self.real.abs() < T::one()).then(|| self.acos())
    }

    /// `atan(a + εb) = atan a + ε b / (1 + a²)`; no singular point.
    #[inline]
    #[must_use]
    pub fn atan(self) -> Self {
        self.chain(self.real.atan(), (T::one() + self.real * self.real).recip())
    }

    /// `atan2(y + εy′, x + εx′) = atan2(y, x) + ε (x y′ − y x′) / (x² + y²)`.
    ///
    /// The real part is the crate's fast `atan2` (within a few ulp of the platform's).
    /// At `x = y = 0` the real part is `atan2(0, 0)` (IEEE: 0 or ±π) and the dual part is `0`:
    /// the angle of the origin has no derivative, and callers that reach it (gimbal lock)
    /// handle it explicitly.
    #[inline]
    #[must_use]
    pub fn atan2(self, x: Self) -> Self {
        let y = self;
        let r2 = x.real * x.real + y.real * y.real;
        let dual = if r2 == T::zero() {
            T::zero()
        } else {
            (x.real * y.dual - y.real * x.dual) / r2
        };
        Self::new(crate::atan2::atan2(y.real, x.real), dual)
    }

    /// `√(a + εb) = √a + ε b / (2√a)`.
    ///
    /// At `a = 0`: `0 + ε0` when `b = 0`; otherwise the dual part is `±∞` (IEEE). Negative `a`
    /// gives a NaN real part. Use [`Dual::try_sqrt`] to be told.
    #[inline]
    #[must_use]
    pub fn sqrt(self) -> Self {
        let r = self.real.sqrt();
        let two = T::one() + T::one();
        Self::new(r, self.dual_over(two * r).dual)
    }

    /// [`Dual::sqrt`], or `None` when `a ≤ 0` (no finite derivative or no real value).
    #[inline]
    #[must_use]
    pub fn try_sqrt(self) -> Option<Self> {
        (self.real > T::zero()).then(|| self.sqrt())
    }

    /// `exp(a + εb) = exp a + ε b exp a`.
    #[inline]
    #[must_use]
    pub fn exp(self) -> Self {
        let e = self.real.exp();
        self.chain(e, e)
    }

    /// `ln(a + εb) = ln a + ε b / a`.
    ///
    /// At `a = 0` the real part is `−∞` and the dual part IEEE `b/0`; negative `a` gives NaN.
    #[inline]
    #[must_use]
    pub fn ln(self) -> Self {
        Self::new(self.real.ln(), self.dual / self.real)
    }

    /// `(a + εb)ⁿ = aⁿ + ε n aⁿ⁻¹ b`. `powi(0)` is `1 + ε0`, also at `a = 0`.
    ///
    /// The real part is `aⁿ` itself, so it follows IEEE at `a = 0` (`0⁻¹ = ∞`) and does not
    /// overflow or underflow on the way (`aⁿ⁻¹ · a` would for `1e±200`). For `n < 0` the dual
    /// part is `n aⁿ (b / a)`: each factor stays in range whenever the result does.
    #[inline]
    #[must_use]
    pub fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Self::one();
        }
        let an = self.real.powi(n);
        let dual = if n > 0 {
            self.dual * self.real.powi(n - 1)
        } else {
            an * (self.dual / self.real)
        };
        Self::new(an, from_i32::<T>(n) * dual)
    }

    /// `|a + εb| = |a| + ε b sign(a)`.
    ///
    /// At `a = 0` the result is `0 + ε|b|`, the one-sided derivative that keeps the value
    /// non-negative for small `ε`.
    #[inline]
    #[must_use]
    pub fn abs(self) -> Self {
        if self.real > T::zero() {
            self
        } else if self.real < T::zero() {
            -self
        } else {
            Self::new(T::zero(), self.dual.abs())
        }
    }

    /// `hypot(x, y) = √(x² + y²)` with dual part `(x x′ + y y′) / hypot`.
    ///
    /// At `x = y = 0` the result is `0 + ε hypot(x′, y′)`: hypot is positively homogeneous, so
    /// that value is exact.
    #[inline]
    #[must_use]
    pub fn hypot(self, other: Self) -> Self {
        let h = self.real.hypot(other.real);
        if h == T::zero() {
            return Self::new(h, self.dual.hypot(other.dual));
        }
        Self::new(h, (self.real * self.dual + other.real * other.dual) / h)
    }

    /// `√(1 − a²)` as `√((1 − a)(1 + a))`: both factors are exact near `|a| = 1`, where
    /// `1 − a²` would cancel to a few digits (the derivative of asin and acos).
    #[inline]
    fn cos_of_asin(self) -> T {
        ((T::one() - self.real) * (T::one() + self.real)).sqrt()
    }

    /// `0 + ε (b / d)` with `b = 0` giving `0` even when `d = 0` (a zero directional derivative).
    #[inline]
    fn dual_over(self, d: T) -> Self {
        let dual = if self.dual == T::zero() {
            T::zero()
        } else {
            self.dual / d
        };
        Self::new(T::zero(), dual)
    }
}

#[inline]
fn from_i32<T: RealField + Copy>(n: i32) -> T {
    nalgebra::convert::<f64, T>(f64::from(n))
}

impl<T: fmt::Display + PartialOrd + Zero + Neg<Output = T> + Copy> fmt::Display for Dual<T> {
    /// Formats as `a + bε` (or `a - bε`), passing precision and width to both parts.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (sign, mag) = if self.dual < T::zero() {
            ('-', -self.dual)
        } else {
            ('+', self.dual)
        };
        if let Some(p) = f.precision() {
            write!(f, "{:.*} {sign} {:.*}ε", p, self.real, p, mag)
        } else {
            write!(f, "{} {sign} {}ε", self.real, mag)
        }
    }
}

// sum rule: (a + εb) + (c + εd) = (a + c) + ε(b + d)
impl<T: RealField + Copy> Add for Dual<T> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(self.real + rhs.real, self.dual + rhs.dual)
    }
}

impl<T: RealField + Copy> Sub for Dual<T> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::new(self.real - rhs.real, self.dual - rhs.dual)
    }
}

// product rule: (a + εb)(c + εd) = ac + ε(ad + bc)
impl<T: RealField + Copy> Mul for Dual<T> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self::new(
            self.real * rhs.real,
            self.real * rhs.dual + self.dual * rhs.real,
        )
    }
}

// quotient rule: (a + εb)/(c + εd) = a/c + ε(bc − ad)/c²; singular at c = 0 (IEEE parts)
impl<T: RealField + Copy> Div for Dual<T> {
    type Output = Self;
    #[inline]
    fn div(self, rhs: Self) -> Self {
        let inv = rhs.real.recip();
        let q = self.real * inv;
        Self::new(q, (self.dual - q * rhs.dual) * inv)
    }
}

impl<T: RealField + Copy> Neg for Dual<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.real, -self.dual)
    }
}

/// Scaling by a real: `(a + εb) k = ak + ε bk`.
impl<T: RealField + Copy> Mul<T> for Dual<T> {
    type Output = Self;
    #[inline]
    fn mul(self, k: T) -> Self {
        Self::new(self.real * k, self.dual * k)
    }
}

macro_rules! assign_ops {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl<T: RealField + Copy> $trait for Dual<T> {
            #[inline]
            fn $method(&mut self, rhs: Self) {
                *self = *self $op rhs;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<T: RealField + Copy> Zero for Dual<T> {
    #[inline]
    fn zero() -> Self {
        Self::from_real(T::zero())
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.real.is_zero() && self.dual.is_zero()
    }
}

impl<T: RealField + Copy> One for Dual<T> {
    #[inline]
    fn one() -> Self {
        Self::from_real(T::one())
    }
}

impl<T: RealField + Copy> Sum for Dual<T> {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |a, b| a + b)
    }
}

impl<T: RealField + Copy> Product for Dual<T> {
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |a, b| a * b)
    }
}

impl<T: RealField + Copy> From<T> for Dual<T> {
    #[inline]
    fn from(x: T) -> Self {
        Self::from_real(x)
    }
}

impl Dual<f64> {
    /// `0 + ε0`.
    pub const ZERO: Self = Self::new(0.0, 0.0);
    /// `1 + ε0`.
    pub const ONE: Self = Self::new(1.0, 0.0);
    /// `0 + ε1`.
    pub const EPSILON: Self = Self::new(0.0, 1.0);
}

impl Dual<f32> {
    /// `0 + ε0`.
    pub const ZERO: Self = Self::new(0.0, 0.0);
    /// `1 + ε0`.
    pub const ONE: Self = Self::new(1.0, 0.0);
    /// `0 + ε1`.
    pub const EPSILON: Self = Self::new(0.0, 1.0);
}

impl<T: AbsDiffEq> AbsDiffEq for Dual<T>
where
    T::Epsilon: Copy,
{
    type Epsilon = T::Epsilon;
    fn default_epsilon() -> Self::Epsilon {
        T::default_epsilon()
    }
    fn abs_diff_eq(&self, other: &Self, epsilon: Self::Epsilon) -> bool {
        self.real.abs_diff_eq(&other.real, epsilon) && self.dual.abs_diff_eq(&other.dual, epsilon)
    }
}

impl<T: RelativeEq> RelativeEq for Dual<T>
where
    T::Epsilon: Copy,
{
    fn default_max_relative() -> Self::Epsilon {
        T::default_max_relative()
    }
    fn relative_eq(
        &self,
        other: &Self,
        epsilon: Self::Epsilon,
        max_relative: Self::Epsilon,
    ) -> bool {
        self.real.relative_eq(&other.real, epsilon, max_relative)
            && self.dual.relative_eq(&other.dual, epsilon, max_relative)
    }
}

impl<T: UlpsEq> UlpsEq for Dual<T>
where
    T::Epsilon: Copy,
{
    fn default_max_ulps() -> u32 {
        T::default_max_ulps()
    }
    fn ulps_eq(&self, other: &Self, epsilon: Self::Epsilon, max_ulps: u32) -> bool {
        self.real.ulps_eq(&other.real, epsilon, max_ulps)
            && self.dual.ulps_eq(&other.dual, epsilon, max_ulps)
    }
}
