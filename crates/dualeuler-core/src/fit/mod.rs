//! Closed-form fit of a rigid motion to marker coordinates (paper Section 2.2; conventions §7
//! `closed-form`).
//!
//! Given reference coordinates `r0ᵢ`, current coordinates `rᵢ` and weights `wᵢ ≥ 0`, the fit
//! minimises `Σ wᵢ ‖rᵢ − (R r0ᵢ + t)‖²` over proper rotations `R` and translations `t`. The
//! rotation is the unit quaternion of the largest eigenvalue of Horn's 4×4 key matrix
//! (Horn 1987, J. Opt. Soc. Am. A 4, 629), found as in QCP (Theobald 2005, Acta Cryst. A 61,
//! 478; Liu, Agrafiotis & Theobald 2010, J. Comput. Chem. 31, 1561): Newton's method on the
//! characteristic polynomial from an upper bound, then the eigenvector from the adjugate of
//! `N − λI`. Where that eigenvector is ill-conditioned (a nearly repeated largest eigenvalue) the
//! fit falls back to the SVD of the cross-covariance with a reflection guard (Kabsch), which is
//! the reference answer. No allocation: per-marker residuals go into caller-provided slices.

use core::fmt;

use nalgebra::{Matrix3, RealField, Rotation3, Vector3};

use crate::DualMatrix3;
use crate::qcp::{normalised, rotation_from_covariance};

mod batch;
pub use batch::fit_batch;

/// The fewest markers that determine a rigid motion.
pub const MIN_MARKERS: usize = 3;

/// Default for [`FitOptions::collinearity_tolerance`].
pub const DEFAULT_COLLINEARITY_TOLERANCE: f64 = 1e-2;

/// Settings of the closed-form fit.
///
/// # Examples
/// ```
/// use dualeuler_core::FitOptions;
/// let strict = FitOptions { collinearity_tolerance: 0.05, ..FitOptions::default() };
/// assert!(strict.collinearity_tolerance > FitOptions::default().collinearity_tolerance);
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct FitOptions {
    /// Markers are rejected as (nearly) collinear when `σ₂ / σ₁ <` this, where `σ₁ ≥ σ₂ ≥ σ₃`
    /// are the singular values of the centred, weighted reference cloud
    /// (`√wᵢ (r0ᵢ − c0)` stacked as rows), i.e. the square roots of the eigenvalues of the
    /// weighted scatter matrix. `σ₂` measures the spread off the cloud's long axis; with
    /// coordinate noise `s` the rotation about that axis is only determined to about `s / σ₂`
    /// radians. Coincident markers (`σ₁` at rounding level of the coordinates) give ratio 0.
    /// Default [`DEFAULT_COLLINEARITY_TOLERANCE`] = 0.01.
    ///
    /// The same figure, squared, bounds the conditioning of the cross-covariance of each frame
    /// (`(σ₂ + sign(det) σ₃) / σ₁` of the cross-covariance, which equals the square of the
    /// reference ratio on noise-free data): below it the rotation is not unique and the frame
    /// is reported [`FitError::Degenerate`] / [`FrameStatus::Degenerate`].
    pub collinearity_tolerance: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            collinearity_tolerance: DEFAULT_COLLINEARITY_TOLERANCE,
        }
    }
}

/// Which input or output slice an error refers to.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum FitInput {
    /// The reference marker coordinates.
    Reference,
    /// The current marker coordinates.
    Current,
    /// The marker weights.
    Weights,
    /// The per-marker residual output.
    Residuals,
    /// The rotation output of the batch form.
    Rotations,
    /// The translation output of the batch form.
    Translations,
    /// The RMS output of the batch form.
    Rms,
    /// The frame status output of the batch form.
    Status,
}

impl fmt::Display for FitInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Reference => "reference",
            Self::Current => "current",
            Self::Weights => "weights",
            Self::Residuals => "residuals",
            Self::Rotations => "rotations",
            Self::Translations => "translations",
            Self::Rms => "rms",
            Self::Status => "status",
        })
    }
}

/// Why markers could not be fitted.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum FitError {
    /// Fewer than `needed` markers are present (not NaN) in both clouds with a positive weight.
    TooFewMarkers {
        /// The minimum, [`MIN_MARKERS`].
        needed: usize,
        /// How many usable markers there were.
        got: usize,
    },
    /// The usable reference markers are (nearly) collinear or coincident:
    /// `σ₂ / σ₁ = ratio < tolerance` (see [`FitOptions::collinearity_tolerance`]).
    Collinear {
        /// `σ₂ / σ₁` of the centred, weighted reference cloud.
        ratio: f64,
        /// The tolerance it fell below.
        tolerance: f64,
    },
    /// The cross-covariance does not determine a unique rotation (the current markers are
    /// collinear or coincident although the reference markers are not):
    /// `(σ₂ + sign(det) σ₃) / σ₁ = ratio < tolerance` for its singular values.
    Degenerate {
        /// `(σ₂ + sign(det) σ₃) / σ₁` of the weighted cross-covariance.
        ratio: f64,
        /// The tolerance it fell below (the collinearity tolerance squared).
        tolerance: f64,
    },
    /// A slice has the wrong length.
    LengthMismatch {
        /// The slice.
        input: FitInput,
        /// The length it must have.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// `weights[index] < 0`.
    NegativeWeight {
        /// The marker.
        index: usize,
    },
    /// No weight is positive.
    ZeroWeights,
    /// The squared distances of the markers from their centroid overflow (spreads beyond about
    /// 1e154 length units): the fit's sums cannot be formed; rescale the coordinates.
    Overflow,
    /// An entry is infinite (or, for weights, NaN). NaN coordinates mark missing markers and are
    /// not an error.
    NotFinite {
        /// The slice.
        input: FitInput,
        /// The element of that slice (for the batch form, `frame · markers + marker`).
        index: usize,
    },
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewMarkers { needed, got } => {
                write!(f, "too few markers: {got} usable, at least {needed} needed")
            }
            Self::Collinear { ratio, tolerance } => write!(
                f,
                "reference markers are (nearly) collinear: sigma2/sigma1 = {ratio:e} is below {tolerance:e}"
            ),
            Self::Degenerate { ratio, tolerance } => write!(
                f,
                "current markers do not determine a unique rotation: cross-covariance ratio {ratio:e} is below {tolerance:e}"
            ),
            Self::LengthMismatch {
                input,
                expected,
                got,
            } => write!(f, "{input} has length {got}, expected {expected}"),
            Self::NegativeWeight { index } => write!(f, "weight {index} is negative"),
            Self::ZeroWeights => f.write_str("all weights are zero"),
            Self::Overflow => f.write_str(
                "the markers' squared distances from their centroid overflow: rescale the coordinates",
            ),
            Self::NotFinite { input, index } => {
                write!(f, "{input} entry {index} is not finite")
            }
        }
    }
}

impl core::error::Error for FitError {}

/// Outcome of one frame of the batch form [`FitReference::fit_batch`].
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum FrameStatus {
    /// Fitted.
    #[default]
    Valid,
    /// Fewer than [`MIN_MARKERS`] usable markers (missing markers are NaN).
    TooFewMarkers,
    /// The reference markers usable in this frame are (nearly) collinear.
    Collinear,
    /// The cross-covariance does not determine a unique rotation ([`FitError::Degenerate`]).
    Degenerate,
}

impl FrameStatus {
    /// Whether the frame was fitted.
    #[inline]
    #[must_use]
    pub fn is_valid(self) -> bool {
        self == Self::Valid
    }
}

/// The closed-form fit of one frame.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct FitReport<T: RealField + Copy> {
    /// The rotation `R`.
    pub rotation: Rotation3<T>,
    /// The translation `t`: `r ≈ R r0 + t`.
    pub translation: Vector3<T>,
    /// `√(Σ wᵢ ‖rᵢ − (R r0ᵢ + t)‖² / Σ wᵢ)` over the markers used.
    pub rms: T,
    /// How many markers were used (present in both clouds, positive weight).
    pub markers_used: usize,
    /// `σ₂ / σ₁` of the centred, weighted reference cloud of the markers used
    /// (see [`FitOptions::collinearity_tolerance`]).
    pub collinearity: T,
}

impl<T: RealField + Copy> FitReport<T> {
    /// The dual transformation matrix `R + ε [t]× R` (conventions §3).
    ///
    /// # Examples
    /// ```
    /// use dualeuler_core::{fit_frame, FitOptions};
    /// use nalgebra::Vector3;
    /// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::x(), Vector3::y(), Vector3::z()];
    /// let shift = Vector3::new(1.0, 2.0, 3.0);
    /// let current = reference.map(|r| r + shift);
    /// let report = fit_frame(&reference, &current, None, None, &FitOptions::default()).unwrap();
    /// assert!((report.dual_matrix().translation() - shift).norm() < 1e-12);
    /// ```
    #[must_use]
    pub fn dual_matrix(&self) -> DualMatrix3<T> {
        DualMatrix3::from_rotation_translation(self.rotation.matrix(), &self.translation)
    }
}

/// Output slices of the batch form, one entry per frame (`residuals`: one per marker per frame,
/// frame-major). Frames that are not [`FrameStatus::Valid`] get NaN rotation, translation and RMS.
#[derive(Debug)]
pub struct BatchOutput<'a, T> {
    /// Fitted rotations.
    pub rotations: &'a mut [Matrix3<T>],
    /// Fitted translations.
    pub translations: &'a mut [Vector3<T>],
    /// Weighted RMS residual of each frame.
    pub rms: &'a mut [T],
    /// Outcome of each frame.
    pub status: &'a mut [FrameStatus],
    /// Optional distances `‖rᵢ − (R r0ᵢ + t)‖`, NaN for missing markers and invalid frames.
    pub residuals: Option<&'a mut [T]>,
}

/// Counts of the frame outcomes of a batch.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct BatchSummary {
    /// Frames fitted.
    pub valid: usize,
    /// Frames with fewer than three usable markers.
    pub too_few_markers: usize,
    /// Frames whose usable reference markers are collinear.
    pub collinear: usize,
    /// Frames whose cross-covariance is degenerate.
    pub degenerate: usize,
}

/// The reference cloud with everything that does not depend on the frame precomputed
/// (weighted centroid, weight sum, collinearity check).
///
/// # Examples
/// ```
/// use dualeuler_core::{FitOptions, FitReference};
/// use nalgebra::{Rotation3, Vector3};
/// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
///                  Vector3::new(0.0, 30.0, 0.0), Vector3::new(0.0, 0.0, 30.0)];
/// let fitter = FitReference::new(&reference, None, &FitOptions::default()).unwrap();
/// let r = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
/// let current = reference.map(|p| r * p + Vector3::new(5.0, 0.0, 0.0));
/// let report = fitter.fit(&current, None).unwrap();
/// assert!((report.rotation.matrix() - r.matrix()).norm() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FitReference<'a, T: RealField + Copy> {
    reference: &'a [Vector3<T>],
    weights: Option<&'a [T]>,
    options: FitOptions,
    /// All reference markers present and all weights positive.
    dense: bool,
    centroid: Vector3<T>,
    /// `Σ wᵢ ‖r0ᵢ − c0‖²`.
    spread: T,
    used: usize,
    collinearity: T,
}

#[inline]
fn lit<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

#[inline]
fn nan<T: RealField + Copy>() -> T {
    lit(f64::NAN)
}

#[inline]
#[allow(clippy::eq_op)] // RealField has no is_nan: NaN is the only value unequal to itself
fn is_nan<T: RealField + Copy>(x: T) -> bool {
    x != x
}

#[inline]
fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}

#[inline]
fn weight<T: RealField + Copy>(weights: Option<&[T]>, i: usize) -> T {
    weights.map_or_else(T::one, |w| w[i])
}

fn has_nan<T: RealField + Copy>(v: &Vector3<T>) -> bool {
    v.iter().any(|&x| is_nan(x))
}

fn has_infinity<T: RealField + Copy>(v: &Vector3<T>) -> bool {
    v.iter().any(|&x| !x.is_finite() && !is_nan(x))
}

fn check_weights<T: RealField + Copy>(
    weights: Option<&[T]>,
    markers: usize,
) -> Result<(), FitError> {
    let Some(w) = weights else {
        return Ok(());
    };
    if w.len() != markers {
        return Err(FitError::LengthMismatch {
            input: FitInput::Weights,
            expected: markers,
            got: w.len(),
        });
    }
    let mut any_positive = false;
    for (index, &wi) in w.iter().enumerate() {
        if !wi.is_finite() {
            return Err(FitError::NotFinite {
                input: FitInput::Weights,
                index,
            });
        }
        if wi < T::zero() {
            return Err(FitError::NegativeWeight { index });
        }
        any_positive |= wi > T::zero();
    }
    if any_positive {
        Ok(())
    } else {
        Err(FitError::ZeroWeights)
    }
}

/// Weighted centroid, weight sum and count of the reference markers selected by `used`.
fn reference_centroid<T: RealField + Copy>(
    reference: &[Vector3<T>],
    weights: Option<&[T]>,
    used: impl Fn(usize) -> bool,
) -> (Vector3<T>, T, usize) {
    let mut sum = Vector3::zeros();
    let mut wsum = T::zero();
    let mut n = 0;
    for (i, r) in reference.iter().enumerate() {
        if used(i) {
            let w = weight(weights, i);
            sum += r * w;
            wsum += w;
            n += 1;
        }
    }
    (sum / wsum, wsum, n)
}

/// `σ₂ / σ₁` of the centred weighted cloud and `Σ wᵢ ‖r0ᵢ − c0‖²`: the eigenvalues of the
/// scatter `C = Σ wᵢ (r0ᵢ − c0)(r0ᵢ − c0)ᵀ` are `σₖ²`.
fn collinearity<T: RealField + Copy>(
    reference: &[Vector3<T>],
    weights: Option<&[T]>,
    centroid: &Vector3<T>,
    used: impl Fn(usize) -> bool,
) -> (T, T) {
    let mut scatter = Matrix3::zeros();
    let mut scale = T::zero();
    for (i, r) in reference.iter().enumerate() {
        if used(i) {
            let x = r - centroid;
            scatter += x * x.transpose() * weight(weights, i);
            scale = scale.max(r.amax());
        }
    }
    let spread = scatter.trace();
    let mut mu = scatter.symmetric_eigenvalues();
    mu.as_mut_slice()
        .sort_unstable_by(|a, b| b.partial_cmp(a).unwrap_or(core::cmp::Ordering::Equal));
    // coincident markers: the spread is at the rounding level of the coordinates
    let floor = scale * T::default_epsilon() * lit(64.0);
    if mu[0].sqrt() <= floor || mu[0] <= T::zero() {
        return (T::zero(), spread);
    }
    ((mu[1].max(T::zero()) / mu[0]).sqrt(), spread)
}

impl<'a, T: RealField + Copy> FitReference<'a, T> {
    /// Validates the reference cloud and the weights and precomputes the frame-independent part of
    /// the fit. Reference markers that are NaN are left out of every frame.
    ///
    /// # Errors
    /// [`FitError::LengthMismatch`], [`FitError::NotFinite`] (an infinite coordinate, a NaN or
    /// infinite weight), [`FitError::NegativeWeight`], [`FitError::ZeroWeights`],
    /// [`FitError::TooFewMarkers`], [`FitError::Collinear`], [`FitError::Overflow`].
    pub fn new(
        reference: &'a [Vector3<T>],
        weights: Option<&'a [T]>,
        options: &FitOptions,
    ) -> Result<Self, FitError> {
        check_weights(weights, reference.len())?;
        if let Some(index) = reference.iter().position(has_infinity) {
            return Err(FitError::NotFinite {
                input: FitInput::Reference,
                index,
            });
        }
        let used = |i: usize| weight(weights, i) > T::zero() && !has_nan(&reference[i]);
        let (centroid, _, n) = reference_centroid(reference, weights, used);
        if n < MIN_MARKERS {
            return Err(FitError::TooFewMarkers {
                needed: MIN_MARKERS,
                got: n,
            });
        }
        let (ratio, spread) = collinearity(reference, weights, &centroid, used);
        if !spread.is_finite() {
            return Err(FitError::Overflow);
        }
        if to_f64(ratio) < options.collinearity_tolerance {
            return Err(FitError::Collinear {
                ratio: to_f64(ratio),
                tolerance: options.collinearity_tolerance,
            });
        }
        Ok(Self {
            reference,
            weights,
            options: *options,
            dense: n == reference.len(),
            centroid,
            spread,
            used: n,
            collinearity: ratio,
        })
    }

    /// The number of markers per frame.
    #[inline]
    #[must_use]
    pub fn markers(&self) -> usize {
        self.reference.len()
    }

    /// How many reference markers are usable (present, positive weight).
    #[inline]
    #[must_use]
    pub fn markers_used(&self) -> usize {
        self.used
    }

    /// `σ₂ / σ₁` of the centred, weighted reference cloud (see
    /// [`FitOptions::collinearity_tolerance`]).
    #[inline]
    #[must_use]
    pub fn collinearity(&self) -> T {
        self.collinearity
    }

    /// Fits one frame. NaN coordinates mark missing markers; the frame is fitted from the others.
    ///
    /// `residuals_out`, if given, must have one entry per marker and receives
    /// `‖rᵢ − (R r0ᵢ + t)‖` (NaN for missing markers; markers of weight zero are included).
    ///
    /// # Errors
    /// [`FitError::LengthMismatch`], [`FitError::NotFinite`] (an infinite coordinate),
    /// [`FitError::TooFewMarkers`] and [`FitError::Collinear`] (for the markers present in this
    /// frame), [`FitError::Degenerate`].
    pub fn fit(
        &self,
        current: &[Vector3<T>],
        residuals_out: Option<&mut [T]>,
    ) -> Result<FitReport<T>, FitError> {
        let m = self.markers();
        if current.len() != m {
            return Err(FitError::LengthMismatch {
                input: FitInput::Current,
                expected: m,
                got: current.len(),
            });
        }
        if let Some(r) = &residuals_out
            && r.len() != m
        {
            return Err(FitError::LengthMismatch {
                input: FitInput::Residuals,
                expected: m,
                got: r.len(),
            });
        }
        if let Some(index) = current.iter().position(has_infinity) {
            return Err(FitError::NotFinite {
                input: FitInput::Current,
                index,
            });
        }
        self.fit_unchecked(current, residuals_out)
    }

    /// [`FitReference::fit`] after the length and infinity checks.
    fn fit_unchecked(
        &self,
        current: &[Vector3<T>],
        residuals_out: Option<&mut [T]>,
    ) -> Result<FitReport<T>, FitError> {
        let complete = self.dense && !current.iter().any(has_nan);
        if complete {
            let (c, _, _) = reference_centroid(current, self.weights, |_| true);
            self.solve(
                current,
                residuals_out,
                |_| true,
                self.centroid,
                c,
                self.spread,
            )
            .map(|mut report| {
                report.collinearity = self.collinearity;
                report
            })
        } else {
            let reference = self.reference;
            let weights = self.weights;
            let used = |i: usize| {
                weight(weights, i) > T::zero() && !has_nan(&reference[i]) && !has_nan(&current[i])
            };
            let (c0, _, n) = reference_centroid(reference, weights, used);
            if n < MIN_MARKERS {
                if let Some(r) = residuals_out {
                    r.fill(nan::<T>());
                }
                return Err(FitError::TooFewMarkers {
                    needed: MIN_MARKERS,
                    got: n,
                });
            }
            let (ratio, spread) = collinearity(reference, weights, &c0, used);
            let tolerance = self.options.collinearity_tolerance;
            if to_f64(ratio) < tolerance {
                if let Some(r) = residuals_out {
                    r.fill(nan::<T>());
                }
                return Err(FitError::Collinear {
                    ratio: to_f64(ratio),
                    tolerance,
                });
            }
            let (c, _, _) = reference_centroid(current, weights, used);
            self.solve(current, residuals_out, used, c0, c, spread)
                .map(|mut report| {
                    report.collinearity = ratio;
                    report
                })
        }
    }

    /// The rotation, translation and residuals of one frame for the markers selected by `used`,
    /// with reference centroid `c0`, current centroid `c` and reference spread `Σ wᵢ ‖r0ᵢ − c0‖²`.
    #[inline]
    fn solve(
        &self,
        current: &[Vector3<T>],
        residuals_out: Option<&mut [T]>,
        used: impl Fn(usize) -> bool,
        c0: Vector3<T>,
        c: Vector3<T>,
        spread: T,
    ) -> Result<FitReport<T>, FitError> {
        // unweighted fits multiply by no weight at all (w = 1 is exact, so the results agree)
        match self.weights {
            None => self.solve_weighted(current, residuals_out, used, |_| T::one(), c0, c, spread),
            Some(w) => self.solve_weighted(current, residuals_out, used, |i| w[i], c0, c, spread),
        }
    }

    /// [`FitReference::solve`] with the weight of marker `i` given by `weight(i)`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn solve_weighted(
        &self,
        current: &[Vector3<T>],
        residuals_out: Option<&mut [T]>,
        used: impl Fn(usize) -> bool,
        weight: impl Fn(usize) -> T,
        c0: Vector3<T>,
        c: Vector3<T>,
        spread: T,
    ) -> Result<FitReport<T>, FitError> {
        // cross-covariance S = Σ wᵢ xᵢ yᵢᵀ, x = r0 − c0 (reference), y = r − c (current), and
        // Σ wᵢ ‖yᵢ‖², in one pass over the markers
        let mut s = [[T::zero(); 3]; 3];
        let mut spread_current = T::zero();
        let mut wsum = T::zero();
        let mut n = 0;
        for (i, (r0, r)) in self.reference.iter().zip(current).enumerate() {
            if used(i) {
                let w = weight(i);
                let x = [r0.x - c0.x, r0.y - c0.y, r0.z - c0.z];
                let d = [r.x - c.x, r.y - c.y, r.z - c.z];
                let y = [d[0] * w, d[1] * w, d[2] * w];
                for (row, xa) in s.iter_mut().zip(x) {
                    for (sab, yb) in row.iter_mut().zip(y) {
                        *sab += xa * yb;
                    }
                }
                spread_current += y[0] * d[0] + y[1] * d[1] + y[2] * d[2];
                wsum += w;
                n += 1;
            }
        }
        let s = Matrix3::new(
            s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2],
        );
        let bound = (spread + spread_current) * lit(0.5);
        if !bound.is_finite() {
            if let Some(r) = residuals_out {
                r.fill(nan::<T>());
            }
            return Err(FitError::Overflow);
        }
        let (s, bound) = normalised(&s, bound);
        let tolerance = self.options.collinearity_tolerance;
        let rotation = match rotation_from_covariance(&s, bound) {
            Some(r) => r,
            None => match kabsch(&s, lit(tolerance * tolerance)) {
                Ok(r) => r,
                Err(ratio) => {
                    if let Some(r) = residuals_out {
                        r.fill(nan::<T>());
                    }
                    return Err(FitError::Degenerate {
                        ratio: to_f64(ratio),
                        tolerance: tolerance * tolerance,
                    });
                }
            },
        };
        // t = c − R c0
        let translation = c - rotation * c0;
        // residuals eᵢ = rᵢ − (R r0ᵢ + t) = (rᵢ − c) − R (r0ᵢ − c0)
        let mut sq = T::zero();
        let residual = |r0: &Vector3<T>, r: &Vector3<T>| (r - c) - rotation * (r0 - c0);
        if let Some(out) = residuals_out {
            for (i, ((r0, r), e_out)) in self.reference.iter().zip(current).zip(out).enumerate() {
                let e = residual(r0, r);
                let e2 = e.norm_squared();
                if used(i) {
                    sq += e2 * weight(i);
                }
                *e_out = e2.sqrt();
            }
        } else {
            for (i, (r0, r)) in self.reference.iter().zip(current).enumerate() {
                if used(i) {
                    sq += residual(r0, r).norm_squared() * weight(i);
                }
            }
        }
        let rms = (sq / wsum).sqrt();
        Ok(FitReport {
            rotation: Rotation3::from_matrix_unchecked(rotation),
            translation,
            rms,
            markers_used: n,
            collinearity: T::zero(),
        })
    }
}

/// Fits the rigid motion `r ≈ R r0 + t` to one frame of markers by weighted least squares over
/// proper rotations (conventions §7 `closed-form`).
///
/// `reference` and `current` have one entry per marker; NaN coordinates mark missing markers;
/// `weights` (default all 1) must be finite, non-negative and not all zero; `residuals_out`, if
/// given, receives `‖rᵢ − (R r0ᵢ + t)‖` per marker (NaN for missing ones). For many frames
/// against one reference use [`FitReference`], which does the reference work once.
///
/// # Errors
/// [`FitError`]: lengths, infinities, weights, too few or collinear markers, a degenerate frame.
///
/// # Examples
/// ```
/// use dualeuler_core::{fit_frame, FitOptions};
/// use nalgebra::{Rotation3, Vector3};
/// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
///                  Vector3::new(0.0, 30.0, 0.0)];
/// let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 3.0);
/// let t = Vector3::new(1.0, -2.0, 0.5);
/// let current = reference.map(|p| r * p + t);
/// let mut residuals = [0.0; 3];
/// let fit = fit_frame(&reference, &current, None, Some(&mut residuals), &FitOptions::default())
///     .unwrap();
/// assert!((fit.rotation.matrix() - r.matrix()).norm() < 1e-12);
/// assert!((fit.translation - t).norm() < 1e-12);
/// assert!(fit.rms < 1e-12 && residuals.iter().all(|&e| e < 1e-12));
/// ```
pub fn fit_frame<T: RealField + Copy>(
    reference: &[Vector3<T>],
    current: &[Vector3<T>],
    weights: Option<&[T]>,
    residuals_out: Option<&mut [T]>,
    options: &FitOptions,
) -> Result<FitReport<T>, FitError> {
    if current.len() != reference.len() {
        return Err(FitError::LengthMismatch {
            input: FitInput::Current,
            expected: reference.len(),
            got: current.len(),
        });
    }
    if let Some(index) = current.iter().position(has_infinity) {
        return Err(FitError::NotFinite {
            input: FitInput::Current,
            index,
        });
    }
    FitReference::new(reference, weights, options)?.fit(current, residuals_out)
}

/// The rotation maximising `tr(R S)` by the SVD `S = U Σ Vᵀ` (Kabsch): `R = V diag(1, 1, d) Uᵀ`,
/// `d = sign det(V Uᵀ)` (reflection guard). `Err(ratio)` when `(σ₂ + d σ₃)/σ₁ < tolerance`, where
/// the maximiser is not unique.
fn kabsch<T: RealField + Copy>(s: &Matrix3<T>, tolerance: T) -> Result<Matrix3<T>, T> {
    let svd = s.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(T::zero());
    };
    let sv = svd.singular_values;
    let mut order = [0, 1, 2];
    order.sort_unstable_by(|&a, &b| {
        sv[b]
            .partial_cmp(&sv[a])
            .unwrap_or(core::cmp::Ordering::Equal)
    });
    let vu = v_t.transpose() * u.transpose();
    let d = if vu.determinant() < T::zero() {
        -T::one()
    } else {
        T::one()
    };
    let (s1, s2, s3) = (sv[order[0]], sv[order[1]], sv[order[2]]);
    let ratio = if s1 > T::zero() {
        (s2 + d * s3) / s1
    } else {
        T::zero()
    };
    let unique = ratio >= tolerance; // NaN is not unique
    if !unique {
        return Err(ratio);
    }
    let mut dm = Matrix3::identity();
    dm[(order[2], order[2])] = d;
    Ok(v_t.transpose() * dm * u.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qcp_equals_kabsch() {
        let s = Matrix3::new(3.0, 0.4, -0.2, 0.1, 2.0, 0.7, -0.5, 0.3, 1.0);
        let q = rotation_from_covariance(&s, 10.0).unwrap();
        let k = kabsch(&s, 1e-4).unwrap();
        approx::assert_relative_eq!(q, k, epsilon = 1e-13);
    }
}
