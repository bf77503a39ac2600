//! The cubic smoothing spline with GCV, for marker trajectories before the fit (paper Section
//! 3.3, `conventions.md` §8).
//!
//! Ying & Kim filtered every coordinate "using dynamic programming and generalized
//! cross-validation" (Dohrmann et al. 1988) before fitting the dual transformation matrix.
//! Dohrmann's dynamic programme minimises a discrete roughness penalty; its continuous
//! counterpart, and the method of Woltring's GCVSPL package that biomechanics adopted, is the
//! cubic smoothing spline with the smoothing level chosen by generalised cross-validation
//! (GCV). This module provides that; [`crate::butterworth`] the zero-lag low-pass most
//! laboratories use instead.
//!
//! # Smoothing spline
//!
//! [`smoothing_spline`] minimises, over all twice-differentiable `f`,
//!
//! ```text
//! Σ_i (y_i − f(x_i))²  +  λ ∫ f''(x)² dx
//! ```
//!
//! on strictly increasing, equally or unequally spaced abscissae. The minimiser is a natural
//! cubic spline with knots at the samples. `λ` has units of `y²·x³/y²` = `x³`: it is exactly
//! the `lam` of `scipy.interpolate.make_smoothing_spline` with unit weights, so the same data
//! and the same `λ` give the same curve (checked against scipy in `tests/smooth.rs`). Rescaling
//! time by `c` rescales `λ` by `c³`.
//!
//! The level is chosen by [`Smoothing`]: a given `λ`, a target effective number of degrees of
//! freedom `tr H(λ)` (between 2, a straight line, and `n`, interpolation), or GCV, which
//! minimises `GCV(λ) = n · RSS(λ) / (n − tr H(λ))²` (Craven & Wahba 1979).
//!
//! The computation is the O(n) banded formulation of Reinsch (1967) in the notation of Green &
//! Silverman (1994, §2.3): with `Q` (n × (n−2), tridiagonal) and `R` ((n−2) × (n−2),
//! tridiagonal) built from the spacings, the second derivatives `γ` at the interior knots solve
//! the pentadiagonal system `(R + λ QᵀQ) γ = Qᵀy` and the fitted values are `g = y − λ Q γ`.
//! The trace of the hat matrix needs only the central five bands of `(R + λ QᵀQ)⁻¹`, which the
//! recursion of Hutchinson & de Hoog (1985) gets from the `L D Lᵀ` factors in O(n). The band
//! factorisation is written out here: faer offers dense and general sparse Cholesky, but
//! neither returns the band of the inverse that the trace needs, and a dense solve would cost
//! O(n³) per trial `λ`.
//!
//! ## Missing samples
//!
//! A NaN ordinate marks a missing sample (a marker out of view). Under
//! [`GapPolicy::Interpolate`] the spline is fitted on the present samples only and evaluated
//! at the missing abscissae, so interior gaps are filled by the smoothing spline itself (cubic
//! between the neighbouring knots); the filled indices are listed in [`SplineFit::filled`] so
//! nothing is filled silently. Gaps touching either end are refused (a natural spline would
//! extrapolate linearly, which is not data), as are gaps longer than the policy's limit. Under
//! [`GapPolicy::Reject`] any NaN is an error. Infinite ordinates are always an error.
//!
//! # Examples
//!
//! ```
//! use dualeuler::spline::{smoothing_spline, Smoothing, SplineOptions};
//!
//! let x: Vec<f64> = (0..60).map(|i| i as f64).collect();
//! // a smooth signal plus a deterministic "noise"
//! let y: Vec<f64> = x.iter().map(|&t| (t / 9.0).sin() + 0.05 * (t * 2.3).sin()).collect();
//! let fit = smoothing_spline(&x, &y, &SplineOptions::default())?;
//! assert!(fit.effective_dof > 2.0 && fit.effective_dof < 60.0);
//! assert_eq!(fit.values.len(), 60);
//! # Ok::<(), dualeuler::spline::SmoothError>(())
//! ```

use nalgebra::Vector3;

// ---------------------------------------------------------------------------------------------
// Smoothing spline
// ---------------------------------------------------------------------------------------------

/// Fewest present samples the smoothing spline accepts.
pub const MIN_SPLINE_SAMPLES: usize = 4;

/// Why a smoothing-spline fit was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SmoothError {
    /// Abscissae and ordinates differ in length.
    #[error("{x} abscissae but {y} ordinates")]
    LengthMismatch {
        /// Number of abscissae.
        x: usize,
        /// Number of ordinates.
        y: usize,
    },
    /// Fewer present (non-NaN) samples than [`MIN_SPLINE_SAMPLES`].
    #[error("smoothing spline needs {needed} present samples, got {got}")]
    TooFewSamples {
        /// Samples required.
        needed: usize,
        /// Present samples.
        got: usize,
    },
    /// An abscissa is NaN or infinite.
    #[error("abscissa {index} is not finite")]
    NonFiniteAbscissa {
        /// Index of the offending abscissa.
        index: usize,
    },
    /// Abscissae are not strictly increasing: `x[index] <= x[index - 1]`.
    #[error("abscissae must increase strictly, x[{index}] does not")]
    NotIncreasing {
        /// Index of the first abscissa not above its predecessor.
        index: usize,
    },
    /// An ordinate is infinite, or NaN under [`GapPolicy::Reject`].
    #[error("ordinate {index} is not finite")]
    NonFiniteValue {
        /// Index of the offending ordinate.
        index: usize,
    },
    /// Missing samples at the start or end of the record, which a spline cannot fill without
    /// extrapolating.
    #[error(
        "{len} missing samples from index {start} touch the end of the record (cannot be filled without extrapolation)"
    )]
    GapAtEdge {
        /// Index of the first missing sample of the gap.
        start: usize,
        /// Number of missing samples.
        len: usize,
    },
    /// An interior gap longer than [`GapPolicy::Interpolate`]'s `max_gap`.
    #[error("gap of {len} missing samples from index {start} exceeds the limit of {max}")]
    GapTooLong {
        /// Index of the first missing sample of the gap.
        start: usize,
        /// Number of missing samples.
        len: usize,
        /// Longest gap allowed.
        max: usize,
    },
    /// A user-given `λ` that is negative, NaN or infinite.
    #[error("smoothing parameter must be finite and >= 0, got {lambda}")]
    InvalidLambda {
        /// The value given.
        lambda: f64,
    },
    /// A target effective number of degrees of freedom outside `(2, n]`.
    #[error("effective degrees of freedom must lie in (2, {n}] for {n} samples, got {dof}")]
    InvalidDof {
        /// The value given.
        dof: f64,
        /// Number of present samples, the upper limit.
        n: usize,
    },
}

/// How the smoothing level of [`smoothing_spline`] is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// Minimise the generalised cross-validation score `n · RSS / (n − tr H)²` over `log λ`
    /// (a grid of 0.1 decade over the whole range from interpolation to a straight line, then
    /// golden-section refinement around the best grid point).
    Gcv,
    /// Use this `λ` (≥ 0, the weight of `∫ f''²`; 0 interpolates). Values beyond
    /// `10⁴⁰ · tr R / tr QᵀQ`, where the fit is the least-squares line to machine precision,
    /// are clamped to it (and [`SplineFit::lambda`] reports the clamped value).
    Lambda(f64),
    /// Choose `λ` so that the effective number of degrees of freedom `tr H(λ)` equals this
    /// value, which must lie in `(2, n]` (`n` present samples).
    EffectiveDof(f64),
}

/// What to do with NaN (missing) ordinates; see the [module docs](self#missing-samples).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GapPolicy {
    /// Any NaN is [`SmoothError::NonFiniteValue`].
    Reject,
    /// Fit on the present samples, fill interior gaps of at most `max_gap` samples from the
    /// spline, list them in [`SplineFit::filled`]; gaps at either end are an error.
    Interpolate {
        /// Longest run of consecutive missing samples that is filled.
        max_gap: usize,
    },
}

/// Options of [`smoothing_spline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplineOptions {
    /// How `λ` is chosen. Default: [`Smoothing::Gcv`].
    pub smoothing: Smoothing,
    /// Missing-sample policy. Default: `Interpolate { max_gap: usize::MAX }`.
    pub gaps: GapPolicy,
}

impl Default for SplineOptions {
    fn default() -> Self {
        Self {
            smoothing: Smoothing::Gcv,
            gaps: GapPolicy::Interpolate {
                max_gap: usize::MAX,
            },
        }
    }
}

/// A natural cubic spline given by its knots, values and second derivatives at the knots
/// (zero at both ends), as in Green & Silverman (1994) §2.1.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalCubicSpline {
    knots: Vec<f64>,
    values: Vec<f64>,
    second_derivatives: Vec<f64>,
}

impl NaturalCubicSpline {
    /// The knots (the abscissae of the present samples).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::spline::{smoothing_spline, SplineOptions};
    ///
    /// let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    /// let y = [0.0, 1.0, f64::NAN, 2.5, 2.0, 3.0];
    /// let fit = smoothing_spline(&x, &y, &SplineOptions::default())?;
    /// assert_eq!(fit.spline.knots(), &[0.0, 1.0, 3.0, 4.0, 5.0]); // the gap is no knot
    /// assert_eq!(fit.spline.values().len(), 5);
    /// let g2 = fit.spline.second_derivatives();
    /// assert_eq!((g2[0], g2[4]), (0.0, 0.0)); // natural ends
    /// # Ok::<(), dualeuler::spline::SmoothError>(())
    /// ```
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The spline's values at the knots (see [`knots`](Self::knots) for an example).
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The second derivatives at the knots; the first and last are zero (natural spline; see
    /// [`knots`](Self::knots) for an example).
    #[must_use]
    pub fn second_derivatives(&self) -> &[f64] {
        &self.second_derivatives
    }

    /// The spline at `t`: cubic between knots, linear beyond the end knots (the natural
    /// spline's extension).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::spline::{smoothing_spline, Smoothing, SplineOptions};
    ///
    /// let x = [0.0, 1.0, 2.0, 3.0, 4.0];
    /// let y = [0.0, 1.0, 4.0, 9.0, 16.0];
    /// let opts = SplineOptions { smoothing: Smoothing::Lambda(0.0), ..Default::default() };
    /// let fit = smoothing_spline(&x, &y, &opts)?;
    /// // lambda = 0 interpolates the data
    /// assert!((fit.spline.evaluate(2.0) - 4.0).abs() < 1e-12);
    /// # Ok::<(), dualeuler::spline::SmoothError>(())
    /// ```
    #[must_use]
    pub fn evaluate(&self, t: f64) -> f64 {
        let x = &self.knots;
        let g = &self.values;
        let gam = &self.second_derivatives;
        let n = x.len();
        if t <= x[0] {
            let h = x[1] - x[0];
            let slope = (g[1] - g[0]) / h - h * gam[1] / 6.0;
            return g[0] + (t - x[0]) * slope;
        }
        if t >= x[n - 1] {
            let h = x[n - 1] - x[n - 2];
            let slope = (g[n - 1] - g[n - 2]) / h + h * gam[n - 2] / 6.0;
            return g[n - 1] + (t - x[n - 1]) * slope;
        }
        // interval i with x[i] <= t < x[i+1]
        let i = x.partition_point(|&k| k <= t) - 1;
        let h = x[i + 1] - x[i];
        let a = t - x[i];
        let b = x[i + 1] - t;
        // Green & Silverman (1994) eq. (2.5): linear interpolation minus the cubic correction
        (a * g[i + 1] + b * g[i]) / h
            - a * b / 6.0 * ((1.0 + a / h) * gam[i + 1] + (1.0 + b / h) * gam[i])
    }
}

/// Result of [`smoothing_spline`].
#[derive(Debug, Clone, PartialEq)]
pub struct SplineFit {
    /// The fitted natural cubic spline (knots at the present samples).
    pub spline: NaturalCubicSpline,
    /// The spline at every input abscissa, missing samples filled.
    pub values: Vec<f64>,
    /// Indices of the input samples that were NaN and are filled in `values`.
    pub filled: Vec<usize>,
    /// The smoothing parameter used (weight of `∫ f''²`; scipy's `lam`).
    pub lambda: f64,
    /// Effective number of degrees of freedom `tr H(λ)`, in `[2, n]`.
    pub effective_dof: f64,
    /// GCV score `n · RSS / (n − tr H)²` at `λ` (infinite when `tr H = n`, i.e. `λ = 0`).
    pub gcv: f64,
    /// Residual sum of squares over the present samples.
    pub rss: f64,
    /// `true` when [`Smoothing::Gcv`] found its minimum at an end of the searched range
    /// (near interpolation or near a straight line): the data carry no clear noise level.
    pub gcv_at_bound: bool,
}

impl SplineFit {
    /// Noise variance estimate `RSS / (n − tr H)` (Wahba 1990, eq. 4.7.1); `None` when
    /// `tr H = n` (interpolation leaves no residual degrees of freedom).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::spline::{smoothing_spline, SplineOptions};
    ///
    /// let x: Vec<f64> = (0..80).map(f64::from).collect();
    /// let y: Vec<f64> = x.iter().map(|&t| (t / 10.0).sin() + 0.1 * (t * 1.7).sin()).collect();
    /// let fit = smoothing_spline(&x, &y, &SplineOptions::default())?;
    /// assert!(fit.noise_variance().unwrap() > 0.0);
    /// # Ok::<(), dualeuler::spline::SmoothError>(())
    /// ```
    #[must_use]
    pub fn noise_variance(&self) -> Option<f64> {
        let dof = self.spline.knots.len() as f64 - self.effective_dof;
        (dof > 0.0).then(|| self.rss / dof)
    }
}

/// Search and clamping range of the scale-free smoothing level `log10 ρ`,
/// `λ = ρ · tr R / tr QᵀQ`.
const MAX_LOG_RHO: f64 = 40.0;

/// The banded matrices of Reinsch's formulation for one set of knots and data
/// (Green & Silverman 1994, §2.1.2 and §2.3.3).
struct Reinsch<'a> {
    y: &'a [f64],
    /// Column j of Q has `q0[j], q1[j], q2[j]` in rows j, j+1, j+2.
    q0: Vec<f64>,
    q1: Vec<f64>,
    q2: Vec<f64>,
    /// R: diagonal and first super-diagonal.
    r0: Vec<f64>,
    r1: Vec<f64>,
    /// QᵀQ: diagonal, first and second super-diagonals.
    c0: Vec<f64>,
    c1: Vec<f64>,
    c2: Vec<f64>,
    /// Qᵀy.
    qty: Vec<f64>,
    /// tr R / tr QᵀQ: converts the scale-free `ρ` of the search into `λ = ρ · scale`.
    scale: f64,
}

/// One solve of `(R + λQᵀQ) γ = Qᵀy` with its GCV ingredients.
struct Solution {
    gamma: Vec<f64>,
    fitted: Vec<f64>,
    rss: f64,
    edf: f64,
}

impl Solution {
    fn gcv(&self) -> f64 {
        let n = self.fitted.len() as f64;
        let dof = n - self.edf;
        if dof > 0.0 {
            n * self.rss / (dof * dof)
        } else {
            f64::INFINITY
        }
    }
}

impl<'a> Reinsch<'a> {
    fn new(x: &[f64], y: &'a [f64]) -> Self {
        let n = x.len();
        let m = n - 2;
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let q0: Vec<f64> = (0..m).map(|j| 1.0 / h[j]).collect();
        let q1: Vec<f64> = (0..m).map(|j| -1.0 / h[j] - 1.0 / h[j + 1]).collect();
        let q2: Vec<f64> = (0..m).map(|j| 1.0 / h[j + 1]).collect();
        let r0: Vec<f64> = (0..m).map(|j| (h[j] + h[j + 1]) / 3.0).collect();
        let r1: Vec<f64> = (0..m.saturating_sub(1)).map(|j| h[j + 1] / 6.0).collect();
        let c0: Vec<f64> = (0..m)
            .map(|j| q0[j] * q0[j] + q1[j] * q1[j] + q2[j] * q2[j])
            .collect();
        let c1: Vec<f64> = (0..m.saturating_sub(1))
            .map(|j| q1[j] * q0[j + 1] + q2[j] * q1[j + 1])
            .collect();
        let c2: Vec<f64> = (0..m.saturating_sub(2))
            .map(|j| q2[j] * q0[j + 2])
            .collect();
        let qty: Vec<f64> = (0..m)
            .map(|j| q0[j] * y[j] + q1[j] * y[j + 1] + q2[j] * y[j + 2])
            .collect();
        let scale = r0.iter().sum::<f64>() / c0.iter().sum::<f64>();
        Self {
            y,
            q0,
            q1,
            q2,
            r0,
            r1,
            c0,
            c1,
            c2,
            qty,
            scale,
        }
    }

    fn n(&self) -> usize {
        self.y.len()
    }

    /// Solves for one `λ` and computes `tr H` by the Hutchinson–de Hoog recursion.
    fn solve(&self, lambda: f64) -> Solution {
        let m = self.q0.len();
        let n = self.n();
        // B = R + λ QᵀQ, pentadiagonal symmetric positive definite (R is, QᵀQ is PSD)
        let b0: Vec<f64> = (0..m).map(|i| self.r0[i] + lambda * self.c0[i]).collect();
        let b1: Vec<f64> = (0..m.saturating_sub(1))
            .map(|i| self.r1[i] + lambda * self.c1[i])
            .collect();
        // B = L D Lᵀ, L unit lower triangular with two sub-diagonals:
        // l1[i] = L[i][i-1], l2[i] = L[i][i-2]
        let mut d = vec![0.0; m];
        let mut l1 = vec![0.0; m];
        let mut l2 = vec![0.0; m];
        for i in 0..m {
            if i >= 2 {
                l2[i] = lambda * self.c2[i - 2] / d[i - 2];
            }
            if i >= 1 {
                let mut v = b1[i - 1];
                if i >= 2 {
                    v -= l2[i] * d[i - 2] * l1[i - 1];
                }
                l1[i] = v / d[i - 1];
            }
            let mut v = b0[i];
            if i >= 1 {
                v -= l1[i] * l1[i] * d[i - 1];
            }
            if i >= 2 {
                v -= l2[i] * l2[i] * d[i - 2];
            }
            d[i] = v;
        }
        // forward substitution L z = Qᵀy, then Lᵀ γ = D⁻¹ z
        let mut gamma = vec![0.0; m];
        for i in 0..m {
            let mut v = self.qty[i];
            if i >= 1 {
                v -= l1[i] * gamma[i - 1];
            }
            if i >= 2 {
                v -= l2[i] * gamma[i - 2];
            }
            gamma[i] = v;
        }
        for i in (0..m).rev() {
            let mut v = gamma[i] / d[i];
            if i + 1 < m {
                v -= l1[i + 1] * gamma[i + 1];
            }
            if i + 2 < m {
                v -= l2[i + 2] * gamma[i + 2];
            }
            gamma[i] = v;
        }
        // g = y − λ Q γ (Green & Silverman eq. 3.6)
        let mut fitted = self.y.to_vec();
        let mut rss = 0.0;
        for (r, g) in fitted.iter_mut().enumerate() {
            let mut qg = 0.0;
            if r < m {
                qg += self.q0[r] * gamma[r];
            }
            if r >= 1 && r - 1 < m {
                qg += self.q1[r - 1] * gamma[r - 1];
            }
            if r >= 2 && r - 2 < m {
                qg += self.q2[r - 2] * gamma[r - 2];
            }
            let resid = lambda * qg;
            *g -= resid;
            rss += resid * resid;
        }
        // Central bands of Σ = B⁻¹ from Σ = D⁻¹L⁻¹ + (I − Lᵀ)Σ (Hutchinson & de Hoog 1985),
        // from the last row up: s0[i] = Σ[i][i], s1[i] = Σ[i][i+1], s2[i] = Σ[i][i+2].
        let mut s0 = vec![0.0; m];
        let mut s1 = vec![0.0; m];
        let mut s2 = vec![0.0; m];
        for i in (0..m).rev() {
            let a1 = if i + 1 < m { l1[i + 1] } else { 0.0 };
            let a2 = if i + 2 < m { l2[i + 2] } else { 0.0 };
            if i + 2 < m {
                s2[i] = -a1 * s1[i + 1] - a2 * s0[i + 2];
            }
            if i + 1 < m {
                let s21 = if i + 2 < m { s1[i + 1] } else { 0.0 };
                s1[i] = -a1 * s0[i + 1] - a2 * s21;
            }
            s0[i] = 1.0 / d[i] - a1 * s1[i] - a2 * s2[i];
        }
        // tr(I − H) = λ tr(B⁻¹ QᵀQ); only the band of B⁻¹ meets the band of QᵀQ. Since
        // B⁻¹(R + λQᵀQ) = I, also λ tr(B⁻¹QᵀQ) = m − tr(B⁻¹R), i.e. tr H = 2 + tr(B⁻¹R).
        // Each form is free of cancellation on its own side, so take the smaller correction.
        let mut tr_c = 0.0;
        let mut tr_r = 0.0;
        for i in 0..m {
            tr_c += s0[i] * self.c0[i];
            tr_r += s0[i] * self.r0[i];
            if i + 1 < m {
                tr_c += 2.0 * s1[i] * self.c1[i];
                tr_r += 2.0 * s1[i] * self.r1[i];
            }
            if i + 2 < m {
                tr_c += 2.0 * s2[i] * self.c2[i];
            }
        }
        let edf = if tr_r < 0.5 * m as f64 {
            2.0 + tr_r
        } else {
            n as f64 - lambda * tr_c
        };
        let edf = edf.clamp(2.0, n as f64);
        Solution {
            gamma,
            fitted,
            rss,
            edf,
        }
    }

    /// `λ` for a search coordinate `u = log10 ρ`.
    fn lambda_at(&self, u: f64) -> f64 {
        10f64.powf(u) * self.scale
    }

    /// The largest `λ` used: `ρ = 10^MAX_LOG_RHO`, where the fit is the least-squares line to
    /// machine precision and larger values could only overflow.
    fn max_lambda(&self) -> f64 {
        self.lambda_at(MAX_LOG_RHO)
    }

    /// The search range in `u = log10 ρ`: from near interpolation to near a straight line.
    fn search_range(&self) -> (f64, f64) {
        const STEP: f64 = 0.5;
        const MAX_STEPS: usize = (MAX_LOG_RHO / STEP) as usize;
        let n = self.n() as f64;
        let margin = 1e-3 * (n - 2.0);
        let mut lo = 0.0;
        for _ in 0..MAX_STEPS {
            if n - self.solve(self.lambda_at(lo)).edf <= margin {
                break;
            }
            lo -= STEP;
        }
        let mut hi = 0.0;
        for _ in 0..MAX_STEPS {
            if self.solve(self.lambda_at(hi)).edf - 2.0 <= margin {
                break;
            }
            hi += STEP;
        }
        (lo, hi)
    }

    /// GCV minimisation over `u = log10 ρ`; returns `λ` and whether it sits at a range end.
    fn gcv_lambda(&self) -> (f64, bool) {
        const GRID_STEP: f64 = 0.1;
        const TOL: f64 = 1e-9;
        let (lo, hi) = self.search_range();
        let steps = (((hi - lo) / GRID_STEP).ceil() as usize).max(1);
        let grid: Vec<f64> = (0..=steps)
            .map(|k| lo + (hi - lo) * k as f64 / steps as f64)
            .collect();
        let scores: Vec<f64> = grid
            .iter()
            .map(|&u| self.solve(self.lambda_at(u)).gcv())
            .collect();
        // best grid point; on ties the smoother (larger λ) one
        let mut best = steps;
        for k in (0..steps).rev() {
            if scores[k] < scores[best] {
                best = k;
            }
        }
        let at_bound = best == 0 || best == steps;
        let mut a = grid[best.saturating_sub(1)];
        let mut b = grid[(best + 1).min(steps)];
        // golden-section refinement of the bracket
        let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
        let f = |u: f64| self.solve(self.lambda_at(u)).gcv();
        let mut c = b - inv_phi * (b - a);
        let mut e = a + inv_phi * (b - a);
        let mut fc = f(c);
        let mut fe = f(e);
        while b - a > TOL {
            if fc <= fe {
                b = e;
                e = c;
                fe = fc;
                c = b - inv_phi * (b - a);
                fc = f(c);
            } else {
                a = c;
                c = e;
                fc = fe;
                e = a + inv_phi * (b - a);
                fe = f(e);
            }
        }
        let u = if fc <= fe { c } else { e };
        // keep the grid point if refinement somehow lost to it (flat or noisy GCV)
        let u = if f(u) <= scores[best] { u } else { grid[best] };
        (self.lambda_at(u), at_bound)
    }

    /// `λ` with `tr H(λ) = dof`, by bisection in `log10 ρ` (`tr H` falls monotonically in λ).
    fn dof_lambda(&self, dof: f64) -> f64 {
        const TOL: f64 = 1e-12;
        let n = self.n() as f64;
        if dof >= n {
            return 0.0;
        }
        let edf = |u: f64| self.solve(self.lambda_at(u)).edf;
        // bracket within ±MAX_LOG_RHO decades; beyond, tr H is n or 2 to machine precision
        let mut lo = 0.0;
        while lo > -MAX_LOG_RHO && edf(lo) < dof {
            lo -= 1.0;
        }
        let mut hi = 0.0;
        while hi < MAX_LOG_RHO && edf(hi) > dof {
            hi += 1.0;
        }
        while hi - lo > TOL {
            let mid = 0.5 * (lo + hi);
            if edf(mid) > dof {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.lambda_at(0.5 * (lo + hi))
    }
}

/// Checks abscissae and ordinates, applies the gap policy; returns the present indices and the
/// filled ones.
fn present_samples(
    x: &[f64],
    y: &[f64],
    gaps: GapPolicy,
) -> Result<(Vec<usize>, Vec<usize>), SmoothError> {
    if x.len() != y.len() {
        return Err(SmoothError::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    for (i, &xi) in x.iter().enumerate() {
        if !xi.is_finite() {
            return Err(SmoothError::NonFiniteAbscissa { index: i });
        }
        if i > 0 && xi <= x[i - 1] {
            return Err(SmoothError::NotIncreasing { index: i });
        }
    }
    let mut present = Vec::with_capacity(y.len());
    let mut missing = Vec::new();
    for (i, &yi) in y.iter().enumerate() {
        if yi.is_finite() {
            present.push(i);
        } else if yi.is_nan() && matches!(gaps, GapPolicy::Interpolate { .. }) {
            missing.push(i);
        } else {
            return Err(SmoothError::NonFiniteValue { index: i });
        }
    }
    if present.len() < MIN_SPLINE_SAMPLES {
        return Err(SmoothError::TooFewSamples {
            needed: MIN_SPLINE_SAMPLES,
            got: present.len(),
        });
    }
    if let GapPolicy::Interpolate { max_gap } = gaps {
        // runs of consecutive missing indices
        let mut k = 0;
        while k < missing.len() {
            let start = missing[k];
            let mut len = 1;
            while k + len < missing.len() && missing[k + len] == start + len {
                len += 1;
            }
            if start == 0 || start + len == y.len() {
                return Err(SmoothError::GapAtEdge { start, len });
            }
            if len > max_gap {
                return Err(SmoothError::GapTooLong {
                    start,
                    len,
                    max: max_gap,
                });
            }
            k += len;
        }
    }
    Ok((present, missing))
}

/// Cubic smoothing spline of `y` over strictly increasing `x`, the level chosen by
/// `options.smoothing` (see the [module docs](self)).
///
/// # Errors
///
/// [`SmoothError`] for mismatched lengths, fewer than [`MIN_SPLINE_SAMPLES`] present samples,
/// non-finite or non-increasing abscissae, infinite ordinates, NaN ordinates the
/// [`GapPolicy`] does not accept, or an invalid `λ` / degrees-of-freedom target.
///
/// # Examples
///
/// ```
/// use dualeuler::spline::{smoothing_spline, GapPolicy, Smoothing, SplineOptions};
///
/// let x: Vec<f64> = (0..40).map(|i| 0.01 * i as f64).collect(); // 100 Hz
/// let mut y: Vec<f64> = x.iter().map(|&t| 25.0 * (3.0 * t).sin()).collect(); // mm
/// y[17] = f64::NAN; // marker out of view
/// let opts = SplineOptions {
///     smoothing: Smoothing::EffectiveDof(12.0),
///     gaps: GapPolicy::Interpolate { max_gap: 5 },
/// };
/// let fit = smoothing_spline(&x, &y, &opts)?;
/// assert!((fit.effective_dof - 12.0).abs() < 1e-6);
/// assert_eq!(fit.filled, vec![17]);
/// assert!((fit.values[17] - 25.0 * (3.0 * x[17]).sin()).abs() < 1e-2);
/// # Ok::<(), dualeuler::spline::SmoothError>(())
/// ```
pub fn smoothing_spline(
    x: &[f64],
    y: &[f64],
    options: &SplineOptions,
) -> Result<SplineFit, SmoothError> {
    let (present, filled) = present_samples(x, y, options.gaps)?;
    let xs: Vec<f64> = present.iter().map(|&i| x[i]).collect();
    let ys: Vec<f64> = present.iter().map(|&i| y[i]).collect();
    let n = xs.len();
    let problem = Reinsch::new(&xs, &ys);
    let (lambda, gcv_at_bound) = match options.smoothing {
        Smoothing::Lambda(lambda) => {
            if !(lambda.is_finite() && lambda >= 0.0) {
                return Err(SmoothError::InvalidLambda { lambda });
            }
            (lambda.min(problem.max_lambda()), false)
        }
        Smoothing::EffectiveDof(dof) => {
            if !(dof > 2.0 && dof <= n as f64) {
                return Err(SmoothError::InvalidDof { dof, n });
            }
            (problem.dof_lambda(dof), false)
        }
        Smoothing::Gcv => problem.gcv_lambda(),
    };
    let solution = problem.solve(lambda);
    let gcv = solution.gcv();
    let mut second_derivatives = Vec::with_capacity(n);
    second_derivatives.push(0.0);
    second_derivatives.extend_from_slice(&solution.gamma);
    second_derivatives.push(0.0);
    let spline = NaturalCubicSpline {
        knots: xs,
        values: solution.fitted,
        second_derivatives,
    };
    let mut values = vec![0.0; x.len()];
    for (k, &i) in present.iter().enumerate() {
        values[i] = spline.values[k];
    }
    for &i in &filled {
        values[i] = spline.evaluate(x[i]);
    }
    Ok(SplineFit {
        spline,
        values,
        filled,
        lambda,
        effective_dof: solution.edf,
        gcv,
        rss: solution.rss,
        gcv_at_bound,
    })
}

/// Result of [`smooth_trajectory`]: the smoothed points and the fit of each coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFit {
    /// The smoothed trajectory, one point per input sample, gaps filled.
    pub points: Vec<Vector3<f64>>,
    /// The fits of the x, y and z coordinates (each with its own `λ`).
    pub axes: [SplineFit; 3],
}

/// Smoothing spline of an (N, 3) marker trajectory, each coordinate on its own with its own
/// `λ` (so GCV adapts to a different noise level per axis). A missing marker is a point with
/// NaN coordinates.
///
/// # Errors
///
/// As [`smoothing_spline`], for the first coordinate that fails.
///
/// # Examples
///
/// ```
/// use dualeuler::spline::{smooth_trajectory, SplineOptions};
/// use nalgebra::Vector3;
///
/// let t: Vec<f64> = (0..50).map(|i| i as f64 / 100.0).collect();
/// let p: Vec<Vector3<f64>> = t
///     .iter()
///     .map(|&s| Vector3::new(10.0 * s, (4.0 * s).sin(), 2.0 + 0.01 * (90.0 * s).sin()))
///     .collect();
/// let fit = smooth_trajectory(&t, &p, &SplineOptions::default())?;
/// assert_eq!(fit.points.len(), 50);
/// # Ok::<(), dualeuler::spline::SmoothError>(())
/// ```
pub fn smooth_trajectory(
    x: &[f64],
    points: &[Vector3<f64>],
    options: &SplineOptions,
) -> Result<TrajectoryFit, SmoothError> {
    let fit_axis = |k: usize| {
        let y: Vec<f64> = points.iter().map(|p| p[k]).collect();
        smoothing_spline(x, &y, options)
    };
    let axes = [fit_axis(0)?, fit_axis(1)?, fit_axis(2)?];
    let points = (0..points.len())
        .map(|i| Vector3::new(axes[0].values[i], axes[1].values[i], axes[2].values[i]))
        .collect();
    Ok(TrajectoryFit { points, axes })
}
