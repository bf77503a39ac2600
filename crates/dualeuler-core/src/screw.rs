//! The screw (helical) axis of a rigid motion: Chasles' theorem in dual form.

use nalgebra::{Isometry3, Matrix3, Point3, RealField, Unit, UnitQuaternion, Vector3};

use crate::{Dual, DualMatrix3, skew};

/// Which case of Chasles' theorem a motion is.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ScrewKind {
    /// A rotation about a line, with a translation along it (possibly zero).
    Screw,
    /// A translation without rotation: the direction is defined, the line is not (any parallel
    /// line serves; the one through the origin is reported) and the pitch is infinite.
    PureTranslation,
    /// No motion: direction and line are arbitrary (`e_z` through the origin is reported).
    Identity,
}

/// A screw motion: rotation `θ` about and translation `d` along the line with unit `direction`
/// and `moment` (= point × direction), i.e. the line vector `u + ε m` and the dual angle
/// `θ + ε d`.
///
/// # Examples
/// ```
/// use dualeuler_core::ScrewMotion;
/// use nalgebra::{Point3, Vector3, Unit};
/// let s = ScrewMotion::from_axis_point(Unit::new_normalize(Vector3::z()), Point3::new(1.0, 0.0, 0.0), 0.5, 3.0f64);
/// let back = ScrewMotion::from_dual_matrix(&s.to_dual_matrix());
/// assert!((back.point_on_axis() - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
/// assert!((back.pitch().unwrap() - 6.0).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct ScrewMotion<T: RealField + Copy> {
    /// Unit direction of the axis.
    pub direction: Unit<Vector3<T>>,
    /// Moment of the axis about the origin: `p × direction` for any point `p` on it.
    pub moment: Vector3<T>,
    /// `θ + ε d`: rotation (radians, in [0, π] when obtained from a motion) and translation.
    pub angle: Dual<T>,
}

impl<T: RealField + Copy> ScrewMotion<T> {
    /// The screw about the line through `point` with `direction`.
    #[must_use]
    pub fn from_axis_point(
        direction: Unit<Vector3<T>>,
        point: Point3<T>,
        angle: T,
        displacement: T,
    ) -> Self {
        Self {
            direction,
            moment: point.coords.cross(&direction),
            angle: Dual::new(angle, displacement),
        }
    }

    /// No motion.
    #[must_use]
    pub fn identity() -> Self {
        Self {
            direction: Vector3::z_axis(),
            moment: Vector3::zeros(),
            angle: Dual::new(T::zero(), T::zero()),
        }
    }

    /// The screw of `x ↦ R x + t` (Chasles): `θ` and `u` from `R`, `d = t·u`, and the point of
    /// the axis nearest the origin `p = ½ (t⊥ + cot(θ/2) u × t)`, `t⊥ = t − (t·u) u`.
    ///
    /// Rotations below `√ε` (about 1.5e-8 rad in f64) count as pure translations: the axis of
    /// such a motion lies beyond `|t|/θ` and is not determined by the data.
    ///
    /// # Panics
    /// In debug builds, if `rotation` is not orthogonal to 1e-6.
    #[must_use]
    pub fn from_rigid_motion(rotation: &Matrix3<T>, translation: &Vector3<T>) -> Self {
        let m = DualMatrix3::from_rotation_translation(rotation, translation);
        let q = m.to_isometry().rotation;
        let min_angle = T::default_epsilon().sqrt();
        match q.axis_angle() {
            Some((u, theta)) if theta > min_angle => {
                let t = translation;
                let d = t.dot(&u);
                let t_perp = t - u.into_inner() * d;
                let half = nalgebra::convert::<f64, T>(0.5);
                let cot = (theta * half).cos() / (theta * half).sin();
                let p = (t_perp + u.cross(t) * cot) * half;
                Self::from_axis_point(u, Point3::from(p), theta, d)
            }
            _ => match Unit::try_new_and_get(*translation, T::zero()) {
                Some((u, d)) => Self {
                    direction: u,
                    moment: Vector3::zeros(),
                    angle: Dual::new(T::zero(), d),
                },
                None => Self::identity(),
            },
        }
    }

    /// [`ScrewMotion::from_rigid_motion`] for measured input: the rotation is checked and
    /// re-orthonormalised as by [`validate_rotation`](crate::validate_rotation).
    ///
    /// # Errors
    /// [`RotationError`](crate::RotationError) when the input is not a rigid motion.
    pub fn try_from_rigid_motion(
        rotation: &Matrix3<T>,
        translation: &Vector3<T>,
        tolerance: T,
    ) -> Result<Self, crate::RotationError> {
        let m = DualMatrix3::try_from_rigid_motion(rotation, translation, tolerance)?;
        Ok(Self::from_rigid_motion(&m.real, translation))
    }

    /// The screw of a dual transformation matrix (see [`ScrewMotion::from_rigid_motion`]).
    #[must_use]
    pub fn from_dual_matrix(m: &DualMatrix3<T>) -> Self {
        Self::from_rigid_motion(&m.real, &m.translation())
    }

    /// Which case of Chasles' theorem this is.
    #[must_use]
    pub fn kind(&self) -> ScrewKind {
        if self.angle.real != T::zero() {
            ScrewKind::Screw
        } else if self.angle.dual != T::zero() {
            ScrewKind::PureTranslation
        } else {
            ScrewKind::Identity
        }
    }

    /// The pitch `d/θ` (length per radian), or `None` without rotation (infinite pitch).
    #[must_use]
    pub fn pitch(&self) -> Option<T> {
        (self.angle.real != T::zero()).then(|| self.angle.dual / self.angle.real)
    }

    /// The point of the axis nearest to the origin, `u × m`.
    #[must_use]
    pub fn point_on_axis(&self) -> Point3<T> {
        Point3::from(self.direction.cross(&self.moment))
    }

    /// The inverse motion: the same line reversed, with the same dual angle.
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            direction: -self.direction,
            moment: -self.moment,
            angle: self.angle,
        }
    }

    /// The dual transformation matrix by the dual Rodrigues formula
    /// `R̂ = I + sin θ̂ [û]× + (1 − cos θ̂) [û]×²`, `û = u + ε m`.
    #[must_use]
    pub fn to_dual_matrix(&self) -> DualMatrix3<T> {
        let k = DualMatrix3::from_real_and_dual(skew(&self.direction), skew(&self.moment));
        let k2 = k * k;
        let (s, c) = self.angle.sin_cos();
        let one_minus_c = Dual::from_real(T::one()) - c;
        // (a + εb)(A + εB) = aA + ε(aB + bA)
        let scaled = |x: Dual<T>, m: DualMatrix3<T>| {
            DualMatrix3::from_real_and_dual(m.real * x.real, m.dual * x.real + m.real * x.dual)
        };
        let i = DualMatrix3::identity();
        let sk = scaled(s, k);
        let ck = scaled(one_minus_c, k2);
        DualMatrix3::from_real_and_dual(i.real + sk.real + ck.real, sk.dual + ck.dual)
    }

    /// The motion as an nalgebra isometry.
    #[must_use]
    pub fn to_isometry(&self) -> Isometry3<T> {
        let rotation = UnitQuaternion::from_axis_angle(&self.direction, self.angle.real);
        let m = self.to_dual_matrix();
        Isometry3::from_parts(m.translation().into(), rotation)
    }
}
