//! The zero-lag Butterworth low-pass that gait laboratories filter marker trajectories with
//! (Winter, *Biomechanics and Motor Control of Human Movement*, §3.4), as scipy designs and
//! applies it (`signal.butter(..., output="sos")`, `sosfiltfilt`).
//!
//! [`Butterworth`] designs an order-`n` digital low-pass by the bilinear transform with
//! prewarping (the analogue cut-off is `tan(π f_c / f_s)` in units of `2 f_s`) and stores it as
//! second-order sections. [`Butterworth::filtfilt`] runs it forward and backward exactly as
//! `scipy.signal.sosfiltfilt` / `filtfilt` do by default: odd extension by `3 (n + 1)` samples
//! at each end and steady-state initial conditions scaled by the first sample of each pass.
//!
//! The double pass squares the magnitude response, `|H|² = 1 / (1 + (Ω/Ω_c)^{2n})` in the
//! warped frequency `Ω = tan(π f / f_s)`, so at the single-pass cut-off the zero-lag output is
//! at −6 dB, not −3 dB. [`Cutoff`] makes the caller say which is meant:
//! [`Cutoff::SinglePass`] is the −3 dB point of one pass (scipy's `Wn`; the zero-lag output is
//! at −6 dB there); [`Cutoff::ZeroLag`] is the −3 dB point of the whole forward-backward
//! filter, reached by designing at the corrected cut-off
//! `f_d = (f_s/π) · atan( tan(π f/f_s) / C )`, `C = (√2 − 1)^{1/(2n)}` (Winter's correction,
//! here in its exact prewarped form; `C ≈ 0.802` for `n = 2`).
//!

use std::f64::consts::PI;

use nalgebra::{Complex, Vector3};

/// Highest Butterworth order accepted.
pub const MAX_BUTTERWORTH_ORDER: usize = 16;

/// Why a Butterworth design or filtering was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// Order 0 or above [`MAX_BUTTERWORTH_ORDER`].
    #[error("Butterworth order must be 1..={MAX_BUTTERWORTH_ORDER}, got {order}")]
    InvalidOrder {
        /// The order given.
        order: usize,
    },
    /// Sampling rate not finite and positive.
    #[error("sampling rate must be finite and > 0, got {sample_rate_hz} Hz")]
    InvalidSampleRate {
        /// The rate given, Hz.
        sample_rate_hz: f64,
    },
    /// Cut-off not strictly between 0 and the Nyquist frequency.
    #[error(
        "cut-off must lie strictly between 0 and the Nyquist frequency {nyquist_hz} Hz, got {cutoff_hz} Hz"
    )]
    InvalidCutoff {
        /// The cut-off given, Hz.
        cutoff_hz: f64,
        /// Half the sampling rate, Hz.
        nyquist_hz: f64,
    },
    /// Signal not longer than the odd padding (`3 (order + 1)` samples).
    #[error("forward-backward filtering needs at least {needed} samples, got {got}")]
    TooShort {
        /// Samples required.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// A sample is NaN or infinite (a recursive filter cannot bridge gaps; fill them first,
    /// e.g. with [`crate::spline::smoothing_spline`]).
    #[error("sample {index} is not finite")]
    NonFinite {
        /// Index of the offending sample.
        index: usize,
    },
}

/// Which −3 dB point a cut-off frequency names; see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cutoff {
    /// −3 dB point of a single pass (scipy's `Wn`); the zero-lag output is at −6 dB there.
    SinglePass(f64),
    /// −3 dB point of the forward-backward (zero-lag) filter; the single-pass design cut-off is
    /// raised by the double-pass correction.
    ZeroLag(f64),
}

/// One second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`; a first-order
/// section has `b[2] = a[2] = 0`. `a[0]` is always 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator `1, a1, a2`.
    pub a: [f64; 3],
}

impl Biquad {
    /// Gain at z = 1.
    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (self.a[0] + self.a[1] + self.a[2])
    }
}

/// A digital Butterworth low-pass as second-order sections, each with unit DC gain.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    sample_rate_hz: f64,
    design_cutoff_hz: f64,
    sections: Vec<Biquad>,
}

impl Butterworth {
    /// Designs an order-`order` low-pass for data sampled at `sample_rate_hz`, by the bilinear
    /// transform with prewarping; `cutoff` says which −3 dB point is meant.
    ///
    /// # Errors
    ///
    /// [`FilterError::InvalidOrder`], [`FilterError::InvalidSampleRate`] or
    /// [`FilterError::InvalidCutoff`].
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// // 4th order, zero-lag −3 dB at 6 Hz, Flock of Birds at 103 Hz
    /// let f = Butterworth::low_pass(4, Cutoff::ZeroLag(6.0), 103.0)?;
    /// assert!((f.zero_lag_gain(6.0) - 0.5f64.sqrt()).abs() < 1e-12);
    /// assert!(f.design_cutoff_hz() > 6.0);
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    pub fn low_pass(
        order: usize,
        cutoff: Cutoff,
        sample_rate_hz: f64,
    ) -> Result<Self, FilterError> {
        if order == 0 || order > MAX_BUTTERWORTH_ORDER {
            return Err(FilterError::InvalidOrder { order });
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::InvalidSampleRate { sample_rate_hz });
        }
        let nyquist_hz = 0.5 * sample_rate_hz;
        let given = match cutoff {
            Cutoff::SinglePass(f) | Cutoff::ZeroLag(f) => f,
        };
        if !(given > 0.0 && given < nyquist_hz) {
            return Err(FilterError::InvalidCutoff {
                cutoff_hz: given,
                nyquist_hz,
            });
        }
        // prewarped analogue cut-off, in units of 2 f_s
        let mut warped = (PI * given / sample_rate_hz).tan();
        if let Cutoff::ZeroLag(_) = cutoff {
            // |H|² = 1/(1 + (Ω/Ω_c)^{2n}) = 1/√2  ⇔  Ω = Ω_c (√2 − 1)^{1/(2n)}
            let c = (2f64.sqrt() - 1.0).powf(1.0 / (2.0 * order as f64));
            warped /= c;
        }
        let design_cutoff_hz = sample_rate_hz / PI * warped.atan();
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        if order % 2 == 1 {
            // real analogue pole s = −Ω_c, bilinear z = (1 + s)/(1 − s), zero at z = −1
            let z = (1.0 - warped) / (1.0 + warped);
            let g = (1.0 - z) / 2.0;
            sections.push(Biquad {
                b: [g, g, 0.0],
                a: [1.0, -z, 0.0],
            });
        }
        for k in 0..order / 2 {
            // analogue Butterworth pole pair Ω_c·exp(±iθ), θ = π/2 + π(2k+1)/(2n)
            let theta = PI / 2.0 + PI * (2 * k + 1) as f64 / (2.0 * order as f64);
            let s = Complex::new(warped * theta.cos(), warped * theta.sin());
            let one = Complex::new(1.0, 0.0);
            let z = (one + s) / (one - s);
            let a1 = -2.0 * z.re;
            let a2 = z.norm_sqr();
            // double zero at z = −1, gain for unit DC response
            let g = (1.0 + a1 + a2) / 4.0;
            sections.push(Biquad {
                b: [g, 2.0 * g, g],
                a: [1.0, a1, a2],
            });
        }
        Ok(Self {
            order,
            sample_rate_hz,
            design_cutoff_hz,
            sections,
        })
    }

    /// Filter order.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// let f = Butterworth::low_pass(5, Cutoff::SinglePass(10.0), 103.0)?;
    /// assert_eq!((f.order(), f.sample_rate_hz()), (5, 103.0));
    /// // one first-order and two second-order sections, unit gain at DC
    /// assert_eq!(f.sections().len(), 3);
    /// assert_eq!(f.sections()[0].b[2], 0.0);
    /// assert_eq!(f.padding_len(), 18);
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    #[must_use]
    pub fn order(&self) -> usize {
        self.order
    }

    /// Sampling rate, Hz (see [`order`](Self::order) for an example).
    #[must_use]
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The single-pass −3 dB frequency the filter was designed for, Hz (equal to the given
    /// cut-off for [`Cutoff::SinglePass`], above it for [`Cutoff::ZeroLag`]).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// // Winter's corrected design for a 2nd-order filter run twice: 6 Hz → about 7.4 Hz at 100 Hz
    /// let f = Butterworth::low_pass(2, Cutoff::ZeroLag(6.0), 100.0)?;
    /// assert!((f.design_cutoff_hz() - 7.431).abs() < 1e-3);
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    #[must_use]
    pub fn design_cutoff_hz(&self) -> f64 {
        self.design_cutoff_hz
    }

    /// The second-order sections (first-order section first for odd orders; see
    /// [`order`](Self::order) for an example).
    #[must_use]
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Samples of odd extension at each end in [`filtfilt`](Self::filtfilt): `3 (order + 1)`,
    /// scipy's default (see [`order`](Self::order) for an example).
    #[must_use]
    pub fn padding_len(&self) -> usize {
        3 * (self.order + 1)
    }

    /// Single-pass complex frequency response `H(e^{iω})`, `ω = 2π f / f_s`.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// let f = Butterworth::low_pass(2, Cutoff::SinglePass(6.0), 100.0)?;
    /// assert!((f.response(0.0).norm() - 1.0).abs() < 1e-12);
    /// assert!((f.response(6.0).norm() - 0.5f64.sqrt()).abs() < 1e-12);
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    #[must_use]
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let w = 2.0 * PI * f_hz / self.sample_rate_hz;
        let z1 = Complex::from_polar(1.0, -w);
        let z2 = z1 * z1;
        self.sections.iter().fold(Complex::new(1.0, 0.0), |h, s| {
            h * (s.b[0] + z1 * s.b[1] + z2 * s.b[2]) / (s.a[0] + z1 * s.a[1] + z2 * s.a[2])
        })
    }

    /// Magnitude of the forward-backward filter at `f_hz`: `|H|²`, with zero phase.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// let f = Butterworth::low_pass(2, Cutoff::SinglePass(6.0), 100.0)?;
    /// assert!((f.zero_lag_gain(6.0) - 0.5).abs() < 1e-12); // −6 dB at the single-pass cut-off
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    #[must_use]
    pub fn zero_lag_gain(&self, f_hz: f64) -> f64 {
        self.response(f_hz).norm_sqr()
    }

    /// One causal pass through the cascade (direct form II transposed), each section started
    /// in its steady state for a constant input equal to `x[0]`.
    fn pass(&self, x: &mut [f64]) {
        let mut input_level = x[0];
        let mut state: Vec<[f64; 2]> = self
            .sections
            .iter()
            .map(|s| {
                // steady state for constant input u and output G·u
                let y = s.dc_gain() * input_level;
                let z1 = s.b[2] * input_level - s.a[2] * y;
                let z0 = y - s.b[0] * input_level;
                input_level = y;
                [z0, z1]
            })
            .collect();
        for v in x.iter_mut() {
            let mut u = *v;
            for (s, z) in self.sections.iter().zip(state.iter_mut()) {
                let y = s.b[0] * u + z[0];
                z[0] = s.b[1] * u - s.a[1] * y + z[1];
                z[1] = s.b[2] * u - s.a[2] * y;
                u = y;
            }
            *v = u;
        }
    }

    /// Zero-lag forward-backward filtering with odd extension, as `scipy.signal.sosfiltfilt`
    /// (and `filtfilt`) with default arguments.
    ///
    /// # Errors
    ///
    /// [`FilterError::TooShort`] when `x.len() <= padding_len()`, [`FilterError::NonFinite`]
    /// for a NaN or infinite sample.
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    ///
    /// let f = Butterworth::low_pass(2, Cutoff::ZeroLag(6.0), 100.0)?;
    /// // a constant passes unchanged (steady-state initial conditions)
    /// let y = f.filtfilt(&[5.0; 100])?;
    /// assert!(y.iter().all(|v| (v - 5.0).abs() < 1e-12));
    /// // a 1 Hz sine, well inside the pass band, keeps its amplitude and phase
    /// let x: Vec<f64> = (0..300).map(|i| (2.0 * std::f64::consts::PI * i as f64 / 100.0).sin()).collect();
    /// let y = f.filtfilt(&x)?;
    /// assert!(x[50..250].iter().zip(&y[50..250]).all(|(a, b)| (a - b).abs() < 1e-3));
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, FilterError> {
        let pad = self.padding_len();
        if x.len() <= pad {
            return Err(FilterError::TooShort {
                needed: pad + 1,
                got: x.len(),
            });
        }
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(FilterError::NonFinite { index });
        }
        let n = x.len();
        let (first, last) = (x[0], x[n - 1]);
        // odd extension: 2 x[0] − x[pad..1], x, 2 x[n−1] − x[n−2..n−2−pad]
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * first - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * last - x[n - 1 - i]));
        self.pass(&mut ext);
        ext.reverse();
        self.pass(&mut ext);
        ext.reverse();
        Ok(ext[pad..pad + n].to_vec())
    }

    /// [`filtfilt`](Self::filtfilt) of each coordinate of an (N, 3) trajectory.
    ///
    /// # Errors
    ///
    /// As [`filtfilt`](Self::filtfilt).
    ///
    /// # Examples
    ///
    /// ```
    /// use dualeuler::butterworth::{Butterworth, Cutoff};
    /// use nalgebra::Vector3;
    ///
    /// let f = Butterworth::low_pass(4, Cutoff::ZeroLag(6.0), 100.0)?;
    /// let p = vec![Vector3::new(1.0, 2.0, 3.0); 64];
    /// let q = f.filtfilt_trajectory(&p)?;
    /// assert!((q[10] - p[10]).norm() < 1e-9);
    /// # Ok::<(), dualeuler::butterworth::FilterError>(())
    /// ```
    pub fn filtfilt_trajectory(
        &self,
        points: &[Vector3<f64>],
    ) -> Result<Vec<Vector3<f64>>, FilterError> {
        let axis = |k: usize| {
            let v: Vec<f64> = points.iter().map(|p| p[k]).collect();
            self.filtfilt(&v)
        };
        let (x, y, z) = (axis(0)?, axis(1)?, axis(2)?);
        Ok((0..points.len())
            .map(|i| Vector3::new(x[i], y[i], z[i]))
            .collect())
    }
}
