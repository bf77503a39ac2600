//! The closed-form fit over a batch of frames, in groups of [`LANES`] frames (structure of
//! arrays) run by the same formulas as one frame (`docs/fit.md`, ARCHITECTURE "Batch kernels");
//! lanes the fast path does not cover are refitted frame by frame.

use nalgebra::{Matrix3, RealField, Vector3};

use super::{
    BatchOutput, BatchSummary, FitError, FitInput, FitOptions, FitReference, FrameStatus,
    has_infinity, lit, nan, reference_centroid, weight,
};
use crate::lanes::{Batch, LANES, Lanes, lanes, vectorized};
use crate::qcp::{
    NEWTON_ITERATIONS, Polynomial, characteristic, eigen_rotation, key_matrix, needs_normalising,
    newton_step, normalised,
};

impl<T: RealField + Copy> FitReference<'_, T> {
    /// Fits `N` frames against this reference. `current` holds `N · M` markers, frame-major
    /// (`current[n * M + i]` is marker `i` of frame `n`), `N` is the length of the output slices.
    /// Frames with missing (NaN) markers are fitted from the markers present; frames that cannot
    /// be fitted are flagged in [`BatchOutput::status`] and get NaN outputs.
    ///
    /// # Errors
    /// [`FitError::LengthMismatch`] for inconsistent slice lengths, [`FitError::NotFinite`] for an
    /// infinite coordinate (index `n · M + i`; the outputs of earlier frames are written, later
    /// ones are unspecified).
    ///
    /// # Examples
    /// ```
    /// use dualeuler_core::{BatchOutput, FitOptions, FitReference, FrameStatus};
    /// use nalgebra::{Matrix3, Vector3};
    /// let reference = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(30.0, 0.0, 0.0),
    ///                  Vector3::new(0.0, 30.0, 0.0), Vector3::new(0.0, 0.0, 30.0)];
    /// let mut current = Vec::new();
    /// for n in 0..3 {
    ///     current.extend(reference.iter().map(|r| r + Vector3::new(n as f64, 0.0, 0.0)));
    /// }
    /// current[5] = Vector3::repeat(f64::NAN); // frame 1 misses marker 1: fitted from the others
    /// current[8] = Vector3::repeat(f64::NAN); // frame 2 misses two markers: invalid
    /// current[9] = Vector3::repeat(f64::NAN);
    /// let (mut rot, mut tr) = ([Matrix3::zeros(); 3], [Vector3::zeros(); 3]);
    /// let (mut rms, mut status) = ([0.0; 3], [FrameStatus::Valid; 3]);
    /// let fitter = FitReference::new(&reference, None, &FitOptions::default()).unwrap();
    /// let summary = fitter.fit_batch(&current, BatchOutput {
    ///     rotations: &mut rot, translations: &mut tr, rms: &mut rms, status: &mut status,
    ///     residuals: None,
    /// }).unwrap();
    /// assert_eq!(summary.valid, 2);
    /// assert_eq!(status[2], FrameStatus::TooFewMarkers);
    /// assert!((tr[1] - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
    /// ```
    pub fn fit_batch(
        &self,
        current: &[Vector3<T>],
        out: BatchOutput<'_, T>,
    ) -> Result<BatchSummary, FitError> {
        let m = self.markers();
        let frames = out.rotations.len();
        let check = |input, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(FitError::LengthMismatch {
                    input,
                    expected,
                    got,
                })
            }
        };
        check(FitInput::Current, current.len(), frames * m)?;
        check(FitInput::Translations, out.translations.len(), frames)?;
        check(FitInput::Rms, out.rms.len(), frames)?;
        check(FitInput::Status, out.status.len(), frames)?;
        if let Some(r) = &out.residuals {
            check(FitInput::Residuals, r.len(), frames * m)?;
        }
        vectorized(FitBatch {
            fitter: self,
            current,
            out,
        })
    }

    /// Frame `n` of a batch by the frame-by-frame kernels, into the outputs.
    fn fit_batch_frame(
        &self,
        n: usize,
        frame: &[Vector3<T>],
        out: &mut BatchOutput<'_, T>,
        summary: &mut BatchSummary,
    ) -> Result<(), FitError> {
        let m = self.markers();
        let res = out
            .residuals
            .as_deref_mut()
            .map(|r| &mut r[n * m..(n + 1) * m]);
        // one pass for the centroid also detects NaN/∞ (the sum is then not finite)
        let (cen, _, _) = reference_centroid(frame, self.weights, |_| true);
        let result = if self.dense && cen.iter().all(|x| x.is_finite()) {
            self.solve(frame, res, |_| true, self.centroid, cen, self.spread)
        } else {
            if let Some(i) = frame.iter().position(has_infinity) {
                return Err(FitError::NotFinite {
                    input: FitInput::Current,
                    index: n * m + i,
                });
            }
            self.fit_unchecked(frame, res)
        };
        match result {
            Ok(report) => {
                out.rotations[n] = *report.rotation.matrix();
                out.translations[n] = report.translation;
                out.rms[n] = report.rms;
                out.status[n] = FrameStatus::Valid;
                summary.valid += 1;
            }
            Err(e) => {
                out.rotations[n] = Matrix3::repeat(nan::<T>());
                out.translations[n] = Vector3::repeat(nan::<T>());
                out.rms[n] = nan::<T>();
                out.status[n] = match e {
                    FitError::TooFewMarkers { .. } => {
                        summary.too_few_markers += 1;
                        FrameStatus::TooFewMarkers
                    }
                    FitError::Collinear { .. } => {
                        summary.collinear += 1;
                        FrameStatus::Collinear
                    }
                    _ => {
                        summary.degenerate += 1;
                        FrameStatus::Degenerate
                    }
                };
                if let Some(r) = out.residuals.as_deref_mut() {
                    r[n * m..(n + 1) * m].fill(nan::<T>());
                }
            }
        }
        Ok(())
    }

    /// The fit of [`LANES`] complete frames (`frames`: `LANES · M` markers, frame-major) at once:
    /// [`FitReference::solve`] for all markers, the same operations lane by lane, with QCP's
    /// phases across the lanes. Residuals, if asked for, go straight into `residuals`
    /// (`LANES · M`). Covered are the lanes with finite markers whose key matrix has a
    /// well-separated largest eigenvalue; the others must be redone frame by frame.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lane loops index several arrays by one lane
    fn fit_lanes(&self, frames: &[Vector3<T>], mut residuals: Option<&mut [T]>) -> FitLanes<T> {
        let m = self.markers();
        let w = |i: usize| weight(self.weights, i);
        // marker `i` of the group's frames, gathered into lanes: the arithmetic on them then
        // runs on contiguous lanes
        let gather = |i: usize| {
            let mut p = [[T::zero(); LANES]; 3];
            for l in 0..LANES {
                let r = &frames[l * m + i];
                (p[0][l], p[1][l], p[2][l]) = (r.x, r.y, r.z);
            }
            p
        };
        // current centroids as `reference_centroid`
        let mut c = [[T::zero(); LANES]; 3];
        let mut wsum = T::zero();
        for i in 0..m {
            let (p, wi) = (gather(i), w(i));
            for e in 0..3 {
                for l in 0..LANES {
                    c[e][l] += p[e][l] * wi;
                }
            }
            wsum += wi;
        }
        for e in 0..3 {
            for l in 0..LANES {
                c[e][l] /= wsum;
            }
        }
        let finite =
            lanes!(bool | l | c[0][l].is_finite() & c[1][l].is_finite() & c[2][l].is_finite());
        // cross-covariance S = Σ wᵢ xᵢ yᵢᵀ and Σ wᵢ ‖yᵢ‖², as in `solve_weighted`
        let c0 = self.centroid;
        let mut s = [[[T::zero(); LANES]; 3]; 3];
        let mut spread_current = [T::zero(); LANES];
        for (i, r0) in self.reference.iter().enumerate() {
            let (p, wi) = (gather(i), w(i));
            let x = [r0.x - c0.x, r0.y - c0.y, r0.z - c0.z];
            for l in 0..LANES {
                let d = [p[0][l] - c[0][l], p[1][l] - c[1][l], p[2][l] - c[2][l]];
                let y = [d[0] * wi, d[1] * wi, d[2] * wi];
                for a in 0..3 {
                    for b in 0..3 {
                        s[a][b][l] += x[a] * y[b];
                    }
                }
                spread_current[l] += y[0] * d[0] + y[1] * d[1] + y[2] * d[2];
            }
        }
        // normalised by its bound as in `solve_weighted`, only in the rare groups with a lane
        // that needs it: one branch per group (a test per lane was if-converted into divisions
        // of every lane); an overflowing bound leaves the lane to the frame-by-frame kernel,
        // which reports it
        let half = lit::<T>(0.5);
        let mut bound = lanes!(|l| (self.spread + spread_current[l]) * half);
        if bound.iter().any(|&b| needs_normalising(b)) {
            for l in 0..LANES {
                let (sl, bl) = normalised(&covariance_of(&s, l), bound[l]);
                for a in 0..3 {
                    for b in 0..3 {
                        s[a][b][l] = sl[(a, b)];
                    }
                }
                bound[l] = bl;
            }
        }
        // QCP's phases across the lanes (`rotation_from_covariance`)
        let (mut c2, mut c1, mut cc0) =
            ([T::zero(); LANES], [T::zero(); LANES], [T::zero(); LANES]);
        let mut lambda = [T::zero(); LANES];
        for l in 0..LANES {
            let sl = covariance_of(&s, l);
            let (p, start) = characteristic(&sl, &key_matrix(&sl), bound[l]);
            (c2[l], c1[l], cc0[l], lambda[l]) = (p.c2, p.c1, p.c0, start);
        }
        let started = lanes!(bool | l | lambda[l] > T::zero());
        let mut active = started;
        for _ in 0..NEWTON_ITERATIONS {
            for l in 0..LANES {
                let p = Polynomial {
                    c2: c2[l],
                    c1: c1[l],
                    c0: cc0[l],
                };
                let (next, more) = newton_step(&p, lambda[l]);
                lambda[l] = if active[l] { next } else { lambda[l] };
                active[l] &= more;
            }
            if !active.contains(&true) {
                break;
            }
        }
        let mut rotation = [[T::zero(); LANES]; 9];
        let mut covered = [false; LANES];
        for l in 0..LANES {
            let (r, separated) = eigen_rotation(&key_matrix(&covariance_of(&s, l)), lambda[l]);
            for e in 0..9 {
                rotation[e][l] = r[e];
            }
            let in_range = (self.spread + spread_current[l]).is_finite();
            covered[l] = finite[l] & started[l] & separated & in_range;
        }
        let rot = |l: usize, a: usize, b: usize| rotation[3 * b + a][l];
        // t = c − R c0
        let mut translation = c;
        for a in 0..3 {
            for l in 0..LANES {
                let rc0 = rot(l, a, 0) * c0.x + rot(l, a, 1) * c0.y + rot(l, a, 2) * c0.z;
                translation[a][l] = c[a][l] - rc0;
            }
        }
        // residuals eᵢ = (rᵢ − c) − R (r0ᵢ − c0)
        let mut sq = [T::zero(); LANES];
        for (i, r0) in self.reference.iter().enumerate() {
            let (p, wi) = (gather(i), w(i));
            let x = [r0.x - c0.x, r0.y - c0.y, r0.z - c0.z];
            let mut distance = [T::zero(); LANES];
            for l in 0..LANES {
                let mut e2 = T::zero();
                for a in 0..3 {
                    let rx = rot(l, a, 0) * x[0] + rot(l, a, 1) * x[1] + rot(l, a, 2) * x[2];
                    let e = (p[a][l] - c[a][l]) - rx;
                    e2 += e * e;
                }
                sq[l] += e2 * wi;
                distance[l] = e2.sqrt();
            }
            if let Some(out) = residuals.as_deref_mut() {
                for l in 0..LANES {
                    out[l * m + i] = distance[l];
                }
            }
        }
        FitLanes {
            rotation,
            translation,
            rms: lanes!(|l| (sq[l] / wsum).sqrt()),
            covered,
        }
    }
}

/// Lane `l` of the cross-covariance held as lanes (`s[a][b][l]`).
#[inline(always)]
fn covariance_of<T: RealField + Copy>(s: &[[Lanes<T>; 3]; 3], l: usize) -> Matrix3<T> {
    Matrix3::from_fn(|a, b| s[a][b][l])
}

/// The rigid motions of [`LANES`] frames fitted at once, with the lanes fitted (see
/// [`FitReference::fit_lanes`]).
struct FitLanes<T> {
    /// Column-major, as `Matrix3`'s storage.
    rotation: [Lanes<T>; 9],
    translation: [Lanes<T>; 3],
    rms: Lanes<T>,
    covered: Lanes<bool>,
}

/// The arguments of [`FitReference::fit_batch`], as a [`Batch`] for [`vectorized`].
struct FitBatch<'a, 'r, T: RealField + Copy> {
    fitter: &'a FitReference<'r, T>,
    current: &'a [Vector3<T>],
    out: BatchOutput<'a, T>,
}

impl<T: RealField + Copy> Batch for FitBatch<'_, '_, T> {
    type Output = Result<BatchSummary, FitError>;

    /// Groups of [`LANES`] frames through [`FitReference::fit_lanes`] (for a reference with all
    /// markers usable), the lanes it does not cover and the last frames one by one.
    #[inline(always)]
    fn run(self) -> Self::Output {
        let Self {
            fitter,
            current,
            mut out,
        } = self;
        let m = fitter.markers();
        let frames = out.rotations.len();
        let mut summary = BatchSummary::default();
        let grouped = if fitter.dense { frames / LANES } else { 0 };
        for g in 0..grouped {
            let first = g * LANES;
            let group = &current[first * m..(first + LANES) * m];
            let residuals = out
                .residuals
                .as_deref_mut()
                .map(|r| &mut r[first * m..(first + LANES) * m]);
            let fit = fitter.fit_lanes(group, residuals);
            for l in 0..LANES {
                let n = first + l;
                if fit.covered[l] {
                    let r = &fit.rotation;
                    out.rotations[n] = Matrix3::new(
                        r[0][l], r[3][l], r[6][l], r[1][l], r[4][l], r[7][l], r[2][l], r[5][l],
                        r[8][l],
                    );
                    out.translations[n] = Vector3::new(
                        fit.translation[0][l],
                        fit.translation[1][l],
                        fit.translation[2][l],
                    );
                    out.rms[n] = fit.rms[l];
                    out.status[n] = FrameStatus::Valid;
                    summary.valid += 1;
                } else {
                    fitter.fit_batch_frame(
                        n,
                        &group[l * m..(l + 1) * m],
                        &mut out,
                        &mut summary,
                    )?;
                }
            }
        }
        for n in grouped * LANES..frames {
            fitter.fit_batch_frame(n, &current[n * m..(n + 1) * m], &mut out, &mut summary)?;
        }
        Ok(summary)
    }
}

/// [`FitReference::fit_batch`] with a fresh [`FitReference`].
///
/// # Errors
/// Those of [`FitReference::new`] and [`FitReference::fit_batch`].
pub fn fit_batch<T: RealField + Copy>(
    reference: &[Vector3<T>],
    current: &[Vector3<T>],
    weights: Option<&[T]>,
    out: BatchOutput<'_, T>,
    options: &FitOptions,
) -> Result<BatchSummary, FitError> {
    FitReference::new(reference, weights, options)?.fit_batch(current, out)
}
