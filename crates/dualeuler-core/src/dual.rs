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

    /// `1 / (a + εb) = 1/a − ε b/a²`, the quotient `1 / (a + εb)` (so also exact at a subnormal
    /// `a`, where `a²` underflows: `1/5e-324` overflows to `∞ + ε0` when `b = 0`).
    ///
    /// Singular at `a = 0`: the real part is IEEE `1/a` (±∞), the dual part `−b · ∞` (−∞ for
    /// `b > 0`, +∞ for `b < 0`, 0 for `b = 0`). Use [`Dual::try_recip`] where the real part
    /// may vanish.
    #[inline]
    #[must_use]
    pub fn recip(self) -> Self {
        Self::one() / self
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
        Self::new(self.real.asin(), over(self.dual, self.cos_of_asin()))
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
        Self::new(self.real.acos(), -over(self.dual, self.cos_of_asin()))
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
    /// The real part is the crate's fast `atan2` (within a few ulp of the platform's; IEEE at
    /// zeros and infinities). Where `x² + y²` would overflow or underflow, the dual part is
    /// `(u y′ − v x′) / (m (u² + v²))` with `(x, y) = m (u, v)`, `m = max(|x|, |y|)`, so it
    /// stays accurate over the whole range. At an infinite `x` or `y` it is the limit `0` (for
    /// finite `x′`, `y′`). At `x = y = 0` the real part is `atan2(0, 0)` (IEEE: 0 or ±π) and
    /// the dual part is `0`: the angle of the origin has no derivative, and callers that reach
    /// it (gimbal lock) handle it explicitly.
    #[inline]
    #[must_use]
    pub fn atan2(self, x: Self) -> Self {
        let y = self;
        let r2 = x.real * x.real + y.real * y.real;
        let dual = if r2.is_finite() && r2 >= smallest_normal() {
            (x.real * y.dual - y.real * x.dual) / r2
        } else if x.real == T::zero() && y.real == T::zero() {
            T::zero()
        } else {
            let (m, u, v) = scaled(x.real, y.real);
            (u * y.dual - v * x.dual) / (m * (u * u + v * v))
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
        Self::new(r, over(self.dual, two * r))
    }

    /// [`Dual::sqrt`], or `None` when `a ≤ 0` (no finite derivative or no real value).
    #[inline]
    #[must_use]
    pub fn try_sqrt(self) -> Option<Self> {
        (self.real > T::zero()).then(|| self.sqrt())
    }

    /// `exp(a + εb) = exp a + ε b exp a`; where `exp a` overflows, a zero `b` keeps the dual
    /// part 0 (no perturbation: IEEE's `0 · ∞` would be NaN).
    #[inline]
    #[must_use]
    pub fn exp(self) -> Self {
        let e = self.real.exp();
        Self::new(e, product(self.dual, e))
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
    /// part is `n aⁿ (b / a)`: each factor stays in range whenever the result does. A zero `b`
    /// gives a zero dual part, also where `aⁿ` overflows (`5e-324⁻¹ = ∞ + ε0`).
    #[inline]
    #[must_use]
    pub fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Self::one();
        }
        let an = self.real.powi(n);
        let dual = if n > 0 {
            product(self.dual, self.real.powi(n - 1))
        } else {
            product(an, over(self.dual, self.real))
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
    /// The dual part is `(u x′ + v y′) / hypot(u, v)` with `(x, y) = m (u, v)`,
    /// `m = max(|x|, |y|)`: the unit vector towards `(x, y)` times the derivatives, with no
    /// product that could overflow or underflow. At an infinite `x` or `y` the result is
    /// `∞ + ε` the limit: `±x′` (`±y′`) along the infinite coordinate, `(±x′ ± y′)/√2` when
    /// both are infinite (the diagonal IEEE's `atan2(±∞, ±∞)` takes). At `x = y = 0` the result
    /// is `0 + ε hypot(x′, y′)`: hypot is positively homogeneous, so that value is exact.
    #[inline]
    #[must_use]
    pub fn hypot(self, other: Self) -> Self {
        let h = self.real.hypot(other.real);
        if h == T::zero() {
            return Self::new(h, self.dual.hypot(other.dual));
        }
        let (_, u, v) = scaled(self.real, other.real);
        Self::new(h, (u * self.dual + v * other.dual) / u.hypot(v))
    }

    /// `√(1 − a²)` as `√((1 − a)(1 + a))`: both factors are exact near `|a| = 1`, where
    /// `1 − a²` would cancel to a few digits (the derivative of asin and acos).
    #[inline]
    fn cos_of_asin(self) -> T {
        ((T::one() - self.real) * (T::one() + self.real)).sqrt()
    }
}

/// `b / d` for a dual part `b`: `0` when `b = 0`, even where `d` is 0 (a zero directional
/// derivative has no singular point).
#[inline]
fn over<T: RealField + Copy>(b: T, d: T) -> T {
    if b == T::zero() { T::zero() } else { b / d }
}

/// `p q` in a dual part: `0` when either factor is exactly 0, even against an infinite other
/// (the overflowed quotient `1e300 / 1e-10` at a zero perturbation: the exact term is
/// `0 · finite`, and IEEE's `0 · ∞ = NaN` is not its value).
#[inline]
fn product<T: RealField + Copy>(p: T, q: T) -> T {
    if p == T::zero() || q == T::zero() {
        T::zero()
    } else {
        p * q
    }
}

/// `(m, u, v)` with `(x, y) = m (u, v)`, `m = max(|x|, |y|)`, so `1 ≤ u² + v² ≤ 2` neither
/// overflows nor underflows. At an infinite `m`, `(u, v)` is where `(x, y)` points: `±1` for
/// an infinite coordinate, `0` for a finite one (NaN stays NaN).
#[inline]
fn scaled<T: RealField + Copy>(x: T, y: T) -> (T, T, T) {
    let m = x.abs().max(y.abs());
    if m.is_finite() {
        (m, x / m, y / m)
    } else {
        let unit = |c: T| if c.is_finite() { T::zero() } else { c.signum() };
        (m, unit(x), unit(y))
    }
}

/// The smallest positive normal number of `T` (to rounding): `4 / MAX`, since IEEE binary
/// formats have `MAX ≈ 2^(emax + 1)` and smallest normal `2^(1 − emax)`; 0 for a type without a
/// largest value. Below it `x² + y²` has lost digits to underflow.
#[inline]
fn smallest_normal<T: RealField + Copy>() -> T {
    T::max_value().map_or(T::zero(), |max| nalgebra::convert::<f64, T>(4.0) / max)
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

// quotient rule: (a + εb)/(c + εd) = a/c + ε(bc − ad)/c², computed as q = a/c and
// b/c − q (d/c): no c² to underflow at a subnormal c or q d to overflow at a huge one, and an
// exactly zero term (b = 0, d = 0 or a = 0) stays zero against an overflowed factor
// (0.5 / 5e-324 = ∞ + ε0, not NaN). Singular at c = 0: IEEE parts.
impl<T: RealField + Copy> Div for Dual<T> {
    type Output = Self;
    #[inline]
    fn div(self, rhs: Self) -> Self {
        let q = self.real / rhs.real;
        let dual = over(self.dual, rhs.real) - product(q, over(rhs.dual, rhs.real));
        Self::new(q, dual)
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
