//! Stylus pivot calibration (paper Appendix B.1, Eq. B.1; Meskers et al. 1999).
//!
//! To digitise a landmark, the tip of a stylus carrying a sensor is held on the landmark while
//! the stylus is pivoted about it. Each sample `k` gives the sensor's pose `(R_k, p_k)` in the
//! transmitter frame. With `t` the tip in sensor coordinates (the *tip offset*, from the
//! sensor origin to the tip) and `L` the landmark in transmitter coordinates, every pose
//! satisfies `R_k t + p_k = L`. Stacking the K poses gives the least-squares problem
//!
//! ```text
//! [ R_1  −I ]           [ −p_1 ]
//! [  ⋮    ⋮ ] [ t ]  =  [   ⋮  ]          (3K × 6)
//! [ R_K  −I ] [ L ]     [ −p_K ]
//! ```
//!
//! which minimises the paper's `J = 1/K Σ ‖e_k‖²`, `e_k = R_k t + p_k − L` (Eq. B.1). It is
//! solved by a Householder QR of the stacked matrix (faer).
//!
//! **Sign of the offset.** The paper's `ˢˢr_tip` is "the vector from the stylus tip to the
//! origin of the sensor's coordinate system", which with its Eq. (B.1) residual
//! `e = R r_tip + r_mk − r_ss` is the *negative* of [`PivotCalibration::tip_offset`] here
//! (sensor origin → tip, as in the brief's `[R_k −I][t; L] = −p_k`). Both describe the same
//! geometry.
//!
//! # Conditioning
//!
//! Eliminating `L` leaves the normal matrix `M = Σ_k (R_k − R̄)ᵀ(R_k − R̄)` for `t`, `R̄` the
//! mean rotation matrix. If the stylus only turns about one axis, `M` is singular along it and
//! that component of the offset is undetermined. The figure reported is the **excitation**
//! `e = √(λ_min(M) / K)`: the RMS distance, per millimetre of offset, by which the
//! least-excited direction of the tip moves over the poses (≈ the RMS pivot angle in radians
//! about the two best axes, for small angles). Position noise `σ` then gives an offset error
//! of about `σ / (e √K)`. Below [`PivotOptions::min_excitation`] the calibration is refused
//! with [`PivotError::InsufficientRotation`].
//!
//! # Examples
//!
//! ```
//! use dualeuler::pivot::{pivot_calibration, PivotOptions};
//! use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
//!
//! let tip = Vector3::new(0.0, 0.0, -120.0); // mm, in the stylus-sensor frame
//! let landmark = Point3::new(250.0, 40.0, -30.0); // mm, in the transmitter frame
//! let poses: Vec<Isometry3<f64>> = [(0.3, 0.0), (-0.3, 0.1), (0.0, 0.35), (0.1, -0.3)]
//!     .iter()
//!     .map(|&(a, b)| {
//!         let r = UnitQuaternion::from_euler_angles(a, b, 0.2 * a);
//!         // sensor origin p = L − R t keeps the tip on the landmark
//!         Isometry3::from_parts(Translation3::from(landmark.coords - r * tip), r)
//!     })
//!     .collect();
//! let cal = pivot_calibration(&poses, &PivotOptions::default())?;
//! assert!((cal.tip_offset - tip).norm() < 1e-9);
//! assert!((cal.landmark - landmark).norm() < 1e-9);
//! # Ok::<(), dualeuler::pivot::PivotError>(())
//! ```

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use nalgebra::{Isometry3, Matrix3, Point3, SymmetricEigen, Vector3};

/// Fewest poses accepted (two poses leave the offset undetermined along their relative
/// rotation axis).
pub const MIN_PIVOT_POSES: usize = 3;

/// Options of [`pivot_calibration`].
///
/// # Examples
///
/// ```
/// use dualeuler::pivot::PivotOptions;
///
/// let strict = PivotOptions { min_excitation: 0.2 };
/// assert!(strict.min_excitation > PivotOptions::default().min_excitation);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PivotOptions {
    /// Smallest accepted excitation (see the [module docs](self#conditioning)), dimensionless.
    /// Default 0.05, about 3° RMS of pivoting about two axes.
    pub min_excitation: f64,
}

impl Default for PivotOptions {
    fn default() -> Self {
        Self {
            min_excitation: 0.05,
        }
    }
}

/// Why a pivot calibration was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PivotError {
    /// Fewer than [`MIN_PIVOT_POSES`] poses.
    #[error("pivot calibration needs {needed} poses, got {got}")]
    TooFewPoses {
        /// Poses required.
        needed: usize,
        /// Poses given.
        got: usize,
    },
    /// A pose contains NaN or infinity.
    #[error("pose {index} is not finite")]
    NonFinitePose {
        /// Index of the offending pose.
        index: usize,
    },
    /// [`PivotOptions::min_excitation`] is negative or not finite.
    #[error("minimum excitation must be finite and >= 0, got {min_excitation}")]
    InvalidThreshold {
        /// The value given.
        min_excitation: f64,
    },
    /// The stylus did not rotate enough, about at least two axes, to determine the offset.
    #[error(
        "stylus rotation too small to locate the tip: excitation {excitation:.3e} below {required:.3e}; pivot further, about two axes"
    )]
    InsufficientRotation {
        /// The excitation of the poses.
        excitation: f64,
        /// The threshold it fell below.
        required: f64,
    },
}

/// Result of [`pivot_calibration`].
#[derive(Debug, Clone, PartialEq)]
pub struct PivotCalibration {
    /// Stylus tip in the stylus-sensor frame (from the sensor origin to the tip), mm.
    pub tip_offset: Vector3<f64>,
    /// The pivot point (landmark) in the transmitter frame, mm.
    pub landmark: Point3<f64>,
    /// RMS residual `√(1/K Σ ‖R_k t + p_k − L‖²)`, mm (`√J` of Eq. B.1).
    pub rms_residual: f64,
    /// Per-pose residual norms `‖R_k t + p_k − L‖`, mm, in input order.
    pub residuals: Vec<f64>,
    /// The excitation figure (see the [module docs](self#conditioning)).
    pub excitation: f64,
}

impl PivotCalibration {
    /// Where the calibrated tip is for a stylus-sensor pose: `R t + p`, transmitter frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::pivot::PivotCalibration;
    /// use nalgebra::{Isometry3, Point3, Vector3};
    ///
    /// let cal = PivotCalibration {
    ///     tip_offset: Vector3::new(0.0, 0.0, -100.0),
    ///     landmark: Point3::origin(),
    ///     rms_residual: 0.0,
    ///     residuals: vec![],
    ///     excitation: 0.2,
    /// };
    /// let pose = Isometry3::translation(10.0, 0.0, 100.0);
    /// assert_eq!(cal.tip_position(&pose), Point3::new(10.0, 0.0, 0.0));
    /// ```
    #[must_use]
    pub fn tip_position(&self, sensor_pose: &Isometry3<f64>) -> Point3<f64> {
        sensor_pose * Point3::from(self.tip_offset)
    }
}

fn is_finite_pose(p: &Isometry3<f64>) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.coords.iter().all(|v| v.is_finite())
}

/// Least-squares tip offset and landmark from stylus-sensor poses recorded while the tip stays
/// on one point (see the [module docs](self)).
///
/// # Errors
///
/// [`PivotError::TooFewPoses`], [`PivotError::NonFinitePose`],
/// [`PivotError::InvalidThreshold`], or [`PivotError::InsufficientRotation`] when the poses do
/// not turn the stylus about at least two axes by enough.
///
/// # Examples
///
/// ```
/// use dualeuler::pivot::{pivot_calibration, PivotError, PivotOptions};
/// use nalgebra::{Isometry3, UnitQuaternion, Vector3};
///
/// // rotation about a single axis only: the offset along that axis is unknown
/// let poses: Vec<Isometry3<f64>> = (0..5)
///     .map(|k| Isometry3::from_parts(
///         Vector3::zeros().into(),
///         UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2 * k as f64),
///     ))
///     .collect();
/// assert!(matches!(
///     pivot_calibration(&poses, &PivotOptions::default()),
///     Err(PivotError::InsufficientRotation { .. })
/// ));
/// ```
pub fn pivot_calibration(
    poses: &[Isometry3<f64>],
    options: &PivotOptions,
) -> Result<PivotCalibration, PivotError> {
    let k = poses.len();
    if k < MIN_PIVOT_POSES {
        return Err(PivotError::TooFewPoses {
            needed: MIN_PIVOT_POSES,
            got: k,
        });
    }
    if let Some(index) = poses.iter().position(|p| !is_finite_pose(p)) {
        return Err(PivotError::NonFinitePose { index });
    }
    let required = options.min_excitation;
    if !(required.is_finite() && required >= 0.0) {
        return Err(PivotError::InvalidThreshold {
            min_excitation: required,
        });
    }
    let rotations: Vec<Matrix3<f64>> = poses
        .iter()
        .map(|p| p.rotation.to_rotation_matrix().into_inner())
        .collect();
    // Conditioning: M = Σ (R_k − R̄)ᵀ(R_k − R̄), the Schur complement of the normal matrix
    // of the stacked system once L is eliminated.
    let mean = rotations.iter().sum::<Matrix3<f64>>() / k as f64;
    let m = rotations
        .iter()
        .map(|r| (r - mean).transpose() * (r - mean))
        .sum::<Matrix3<f64>>();
    let lambda_min = SymmetricEigen::new(m).eigenvalues.min().max(0.0);
    let excitation = (lambda_min / k as f64).sqrt();
    if excitation < required {
        return Err(PivotError::InsufficientRotation {
            excitation,
            required,
        });
    }
    // Eq. (B.1) as the stacked system [R_k −I] [t; L] = −p_k, solved by QR.
    let a = Mat::<f64>::from_fn(3 * k, 6, |row, col| {
        let (pose, i) = (row / 3, row % 3);
        if col < 3 {
            rotations[pose][(i, col)]
        } else if col - 3 == i {
            -1.0
        } else {
            0.0
        }
    });
    let b = Mat::<f64>::from_fn(3 * k, 1, |row, _| {
        -poses[row / 3].translation.vector[row % 3]
    });
    let x = a.qr().solve_lstsq(&b);
    let tip_offset = Vector3::new(x[(0, 0)], x[(1, 0)], x[(2, 0)]);
    let landmark = Point3::new(x[(3, 0)], x[(4, 0)], x[(5, 0)]);
    let residuals: Vec<f64> = poses
        .iter()
        .map(|p| (p * Point3::from(tip_offset) - landmark).norm())
        .collect();
    let rms_residual = (residuals.iter().map(|e| e * e).sum::<f64>() / k as f64).sqrt();
    Ok(PivotCalibration {
        tip_offset,
        landmark,
        rms_residual,
        residuals,
        excitation,
    })
}
