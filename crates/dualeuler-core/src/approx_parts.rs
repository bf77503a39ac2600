//! `approx` comparisons of a type made of a real and a dual part of nalgebra values
//! ([`DualVector3`](crate::DualVector3), [`DualMatrix3`](crate::DualMatrix3)): equal when both
//! parts are, with the same tolerances.

/// `AbsDiffEq` and `RelativeEq` for `$pair<T> { real, dual }`, part by part.
macro_rules! approx_by_parts {
    ($pair:ident) => {
        impl<T: nalgebra::RealField + Copy> approx::AbsDiffEq for $pair<T> {
            type Epsilon = T;
            fn default_epsilon() -> T {
                T::default_epsilon()
            }
            fn abs_diff_eq(&self, other: &Self, epsilon: T) -> bool {
                self.real.abs_diff_eq(&other.real, epsilon)
                    && self.dual.abs_diff_eq(&other.dual, epsilon)
            }
        }

        impl<T: nalgebra::RealField + Copy> approx::RelativeEq for $pair<T> {
            fn default_max_relative() -> T {
                T::default_max_relative()
            }
            fn relative_eq(&self, other: &Self, epsilon: T, max_relative: T) -> bool {
                self.real.relative_eq(&other.real, epsilon, max_relative)
                    && self.dual.relative_eq(&other.dual, epsilon, max_relative)
            }
        }
    };
}

pub(crate) use approx_by_parts;
