//! Line (dual) vectors `V + ε W`, `W = r × V` (paper Section 2.1, conventions §3).

use nalgebra::{Point3, RealField, Vector3};

use crate::Dual;

/// A line vector `V̂ = V + ε W`: `V` is the vector, `W = r × V` its moment about the origin for
/// any point `r` on its line.
///
/// # Examples
/// ```
/// use dualeuler_core::DualVector3;
/// use nalgebra::{Point3, Vector3};
/// let line = DualVector3::from_line(Vector3::x(), Point3::new(0.0, 2.0, 0.0));
/// assert_eq!(line.dual, Vector3::new(0.0, 0.0, -2.0)); // r × V
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct DualVector3<T: RealField + Copy> {
    /// The vector `V` (direction and magnitude).
    pub real: Vector3<T>,
    /// The moment `W = r × V`.
    pub dual: Vector3<T>,
}

impl<T: RealField + Copy> DualVector3<T> {
    /// The line vector with the given real and dual parts.
    #[inline]
    #[must_use]
    pub fn from_real_and_dual(real: Vector3<T>, dual: Vector3<T>) -> Self {
        Self { real, dual }
    }

    /// The line vector of `vector` lying on the line through `point`: `W = point × vector`.
    #[inline]
    #[must_use]
    pub fn from_line(vector: Vector3<T>, point: Point3<T>) -> Self {
        Self::from_real_and_dual(vector, point.coords.cross(&vector))
    }

    /// The real part `V`.
    #[inline]
    #[must_use]
    pub fn real(&self) -> Vector3<T> {
        self.real
    }

    /// The dual part `W`.
    #[inline]
    #[must_use]
    pub fn dual(&self) -> Vector3<T> {
        self.dual
    }

    /// The dual inner product `V₁·V₂ + ε (V₁·W₂ + W₁·V₂)`; for unit lines it is
    /// `cos θ̂`, `θ̂` the dual angle between them.
    #[inline]
    #[must_use]
    pub fn dot(&self, other: &Self) -> Dual<T> {
        Dual::new(
            self.real.dot(&other.real),
            self.real.dot(&other.dual) + self.dual.dot(&other.real),
        )
    }

    /// The dual cross product `V₁×V₂ + ε (V₁×W₂ + W₁×V₂)`: the common normal of two lines.
    #[inline]
    #[must_use]
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_real_and_dual(
            self.real.cross(&other.real),
            self.real.cross(&other.dual) + self.dual.cross(&other.real),
        )
    }

    /// The point of the line closest to the origin, `V × W / |V|²`, or `None` for `V = 0`.
    #[inline]
    #[must_use]
    pub fn try_point_on_line(&self) -> Option<Point3<T>> {
        let n2 = self.real.norm_squared();
        (n2 > T::zero()).then(|| Point3::from(self.real.cross(&self.dual) / n2))
    }
}

crate::approx_parts::approx_by_parts!(DualVector3);
