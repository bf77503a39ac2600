//! One estimator of the dual transformation matrix from markers (conventions §7): the closed
//! form (`closed-form`: the core's quaternion fit, unit or given weights) or the paper's
//! estimator (`paper`: the SQP on `J` subject to (A.8), Section 2.2), with one per-frame
//! status for both and one batch fit over frames, handed over frame by frame or a chunk of
//! frames at a time — the core's `FitReference::fit_batch` for the closed form, one
//! [`SqpSolver`] reused over the frames for the paper's.

use std::fmt;
use std::str::FromStr;

use dualeuler_core::{BatchOutput, FitError, FitInput, FitOptions, FitReference, FrameStatus};
use nalgebra::{Matrix3, Vector3};

use crate::sqp::{SqpError, SqpOptions, SqpSolver, SqpStatus};

/// Frames a [`FitChunk`] holds at the most (the closed form's batch fit takes this many at a
/// time, into stack buffers).
pub const CHUNK: usize = 256;

/// Which estimator fits the markers, with its settings.
///
/// # Examples
/// ```
/// use dualeuler::estimator::Estimator;
/// let paper: Estimator = "paper".parse().unwrap();
/// assert_eq!(paper.to_string(), "paper");
/// assert_eq!(Estimator::default().to_string(), "closed-form");
/// assert!("svd".parse::<Estimator>().is_err());
/// ```
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Estimator {
    /// The closed form (conventions §7 `closed-form`).
    ClosedForm(FitOptions),
    /// The paper's SQP estimator ([`SqpSolver`]), started from the closed form.
    Paper(SqpOptions),
}

/// The estimators' names, as parsed and printed ([`Estimator::name`]), in the order of the
/// enum's variants.
pub const ESTIMATOR_NAMES: [&str; 2] = ["closed-form", "paper"];

impl Estimator {
    /// The name of the estimator: one of [`ESTIMATOR_NAMES`].
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::ClosedForm(_) => ESTIMATOR_NAMES[0],
            Self::Paper(_) => ESTIMATOR_NAMES[1],
        }
    }

    /// The closed form's settings: its own, or those the paper's estimator starts from and
    /// validates the markers with.
    #[must_use]
    pub fn fit_options(&self) -> &FitOptions {
        match self {
            Self::ClosedForm(options) => options,
            Self::Paper(options) => &options.fit,
        }
    }

    /// Fits every frame of `markers` (frame-major, `reference.len()` markers a frame; NaN marks
    /// a missing marker) and hands each frame's fit to `sink(frame, fit)`, in frame order:
    /// [`Self::fit_frames_with`] without weights or residuals, frame by frame.
    ///
    /// # Errors
    /// The reference's errors (too few or collinear markers, [`FitError::LengthMismatch`] when
    /// `markers` is not whole frames) and an infinite coordinate ([`FitError::NotFinite`], its
    /// index into `markers`); `sink` has then seen some of the frames.
    pub fn fit_frames(
        &self,
        reference: &[Vector3<f64>],
        markers: &[Vector3<f64>],
        mut sink: impl FnMut(usize, FrameFit),
    ) -> Result<(), FitError> {
        let closed = FitReference::new(reference, None, self.fit_options())?;
        self.fit_each(&closed, reference, markers, None, &mut |chunk| {
            chunk.for_each(&mut sink);
        })
    }

    /// [`Self::fit_frames`] with the closed form's marker weights (`extras.weights`, one per
    /// reference marker: it minimises `Σ wᵢ ‖rᵢ − (R r0ᵢ + t)‖²`) and each frame's per-marker
    /// residuals `‖rᵢ − (R r0ᵢ + t)‖` written into `extras.residuals` (frame-major like
    /// `markers`; NaN for missing markers and frames without a fit), handing the fits over a
    /// chunk of consecutive frames at a time (at most [`CHUNK`]), in frame order: for callers
    /// that write whole chunks at once.
    ///
    /// # Errors
    /// As [`Self::fit_frames`], the core's weight errors, [`FitError::LengthMismatch`] for a
    /// residual slice of another length than `markers`, and [`FramesError::WeightedPaper`] for
    /// weights with the paper's estimator (its objective (A.8) is unweighted).
    pub fn fit_frames_with(
        &self,
        reference: &[Vector3<f64>],
        markers: &[Vector3<f64>],
        extras: FitExtras<'_>,
        mut sink: impl FnMut(&FitChunk<'_>),
    ) -> Result<(), FramesError> {
        let closed = FitReference::new(reference, extras.weights, self.fit_options())?;
        if matches!(self, Self::Paper(_)) && extras.weights.is_some() {
            return Err(FramesError::WeightedPaper);
        }
        if let Some(residuals) = &extras.residuals
            && residuals.len() != markers.len()
        {
            return Err(FitError::LengthMismatch {
                input: FitInput::Residuals,
                expected: markers.len(),
                got: residuals.len(),
            }
            .into());
        }
        Ok(self.fit_each(&closed, reference, markers, extras.residuals, &mut sink)?)
    }

    /// The frames of [`Self::fit_frames_with`], the closed form's reference work done.
    fn fit_each(
        &self,
        closed: &FitReference<'_, f64>,
        reference: &[Vector3<f64>],
        markers: &[Vector3<f64>],
        mut residuals: Option<&mut [f64]>,
        sink: &mut impl FnMut(&FitChunk<'_>),
    ) -> Result<(), FitError> {
        let m = reference.len();
        if !markers.len().is_multiple_of(m) {
            return Err(FitError::LengthMismatch {
                input: FitInput::Current,
                expected: markers.len() / m * m,
                got: markers.len(),
            });
        }
        let mut chunk = ChunkBuffers::new();
        match self {
            Self::ClosedForm(_) => fit_closed_form(closed, markers, residuals, &mut chunk, sink),
            Self::Paper(options) => {
                let mut solver = SqpSolver::new(*options);
                for (c, block) in markers.chunks(CHUNK * m).enumerate() {
                    let first = c * CHUNK;
                    for (i, frame) in block.chunks_exact(m).enumerate() {
                        let n = first + i;
                        let out = residuals.as_deref_mut().map(|r| &mut r[n * m..(n + 1) * m]);
                        let fit = fit_paper(&mut solver, reference, frame, out)
                            .map_err(|e| offset_error(e, n * m))?;
                        chunk.put(i, &fit);
                    }
                    sink(&chunk.chunk(first, block.len() / m));
                }
                Ok(())
            }
        }
    }
}

/// The fits of the frames `first..first + len()` of one call (the numbers of a frame without
/// a fit are NaN, as in [`FrameFit`]).
#[derive(Clone, Copy, Debug)]
pub struct FitChunk<'a> {
    /// The index of the chunk's first frame in the call.
    pub first: usize,
    /// The outcomes.
    pub status: &'a [FitStatus],
    /// `R` of each frame.
    pub rotations: &'a [Matrix3<f64>],
    /// `t` of each frame.
    pub translations: &'a [Vector3<f64>],
    /// The RMS residuals ([`FrameFit::rms`]).
    pub rms: &'a [f64],
    /// The paper's estimator: QP subproblems solved (0 for the closed form).
    pub iterations: &'a [usize],
    /// The paper's estimator: violation of (A.8) at the fit (0 for the closed form).
    pub constraint_violation: &'a [f64],
}

impl FitChunk<'_> {
    /// The number of frames.
    #[must_use]
    pub fn len(&self) -> usize {
        self.status.len()
    }

    /// Whether the chunk has no frames.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// The fit of the chunk's frame `i` (frame `first + i` of the call).
    #[must_use]
    pub fn frame(&self, i: usize) -> FrameFit {
        FrameFit {
            status: self.status[i],
            rotation: self.rotations[i],
            translation: self.translations[i],
            rms: self.rms[i],
            iterations: self.iterations[i],
            constraint_violation: self.constraint_violation[i],
        }
    }

    /// Hands each frame to `sink(frame, fit)`, in order.
    fn for_each(&self, sink: &mut impl FnMut(usize, FrameFit)) {
        for i in 0..self.len() {
            sink(self.first + i, self.frame(i));
        }
    }
}

/// The storage of one [`FitChunk`], reused from chunk to chunk.
struct ChunkBuffers {
    status: [FitStatus; CHUNK],
    rotations: [Matrix3<f64>; CHUNK],
    translations: [Vector3<f64>; CHUNK],
    rms: [f64; CHUNK],
    iterations: [usize; CHUNK],
    constraint_violation: [f64; CHUNK],
}

impl ChunkBuffers {
    /// Buffers of valid frames with zeros (the closed form writes only its own outputs).
    fn new() -> Self {
        Self {
            status: [FitStatus::Valid; CHUNK],
            rotations: [Matrix3::zeros(); CHUNK],
            translations: [Vector3::zeros(); CHUNK],
            rms: [0.0; CHUNK],
            iterations: [0; CHUNK],
            constraint_violation: [0.0; CHUNK],
        }
    }

    /// Stores `fit` as the chunk's frame `i`.
    fn put(&mut self, i: usize, fit: &FrameFit) {
        self.status[i] = fit.status;
        self.rotations[i] = fit.rotation;
        self.translations[i] = fit.translation;
        self.rms[i] = fit.rms;
        self.iterations[i] = fit.iterations;
        self.constraint_violation[i] = fit.constraint_violation;
    }

    /// The first `k` frames, as frames `first..first + k` of the call.
    fn chunk(&self, first: usize, k: usize) -> FitChunk<'_> {
        FitChunk {
            first,
            status: &self.status[..k],
            rotations: &self.rotations[..k],
            translations: &self.translations[..k],
            rms: &self.rms[..k],
            iterations: &self.iterations[..k],
            constraint_violation: &self.constraint_violation[..k],
        }
    }
}

/// The optional inputs and outputs of [`Estimator::fit_frames_with`] beyond the markers.
#[derive(Debug, Default)]
pub struct FitExtras<'a> {
    /// The closed form's marker weights, one per reference marker (default all 1).
    pub weights: Option<&'a [f64]>,
    /// Receives the per-marker residuals of every frame (as long as the markers).
    pub residuals: Option<&'a mut [f64]>,
}

/// Why [`Estimator::fit_frames_with`] stopped.
#[derive(Clone, Copy, PartialEq, Debug, thiserror::Error)]
pub enum FramesError {
    /// The fit's errors of the whole call (as [`Estimator::fit_frames`]'s).
    #[error(transparent)]
    Fit(#[from] FitError),
    /// Weights were given to the paper's estimator, whose objective (A.8) is unweighted.
    #[error("weights are not supported by the paper's estimator (its objective is unweighted)")]
    WeightedPaper,
}

/// `error` with its marker index moved on by `offset` (a frame's or a chunk's first marker).
fn offset_error(error: FitError, offset: usize) -> FitError {
    match error {
        FitError::NotFinite { input, index } => FitError::NotFinite {
            input,
            index: index + offset,
        },
        other => other,
    }
}

impl Default for Estimator {
    /// The closed form with its default settings.
    fn default() -> Self {
        Self::ClosedForm(FitOptions::default())
    }
}

impl fmt::Display for Estimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is none of [`ESTIMATOR_NAMES`].
#[derive(Clone, PartialEq, Eq, Debug, thiserror::Error)]
#[error("unknown estimator {0:?} (closed-form or paper)")]
pub struct UnknownEstimator(pub String);

impl FromStr for Estimator {
    type Err = UnknownEstimator;

    /// `closed-form` or `paper`, with default settings.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match ESTIMATOR_NAMES.iter().position(|&name| name == s) {
            Some(0) => Ok(Self::ClosedForm(FitOptions::default())),
            Some(_) => Ok(Self::Paper(SqpOptions::default())),
            None => Err(UnknownEstimator(s.to_owned())),
        }
    }
}

/// The outcome of one frame's fit, for both estimators.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum FitStatus {
    /// Fitted (the paper's estimator: converged).
    #[default]
    Valid,
    /// Fewer than three usable markers.
    TooFewMarkers,
    /// The usable reference markers are (nearly) collinear.
    Collinear,
    /// The cross-covariance does not determine a unique rotation.
    Degenerate,
    /// The paper's estimator: its iteration limit came first (the last iterate is the fit).
    IterationLimit,
    /// The paper's estimator: the trust region shrank to nothing (the best iterate is the fit).
    Stalled,
    /// The paper's estimator: a QP subproblem failed (no fit).
    SubproblemFailed,
}

impl FitStatus {
    /// Whether the frame was fitted to the estimator's tolerances.
    #[must_use]
    pub fn is_valid(self) -> bool {
        self == Self::Valid
    }

    /// Whether the frame has a fit at all (valid, or the paper's estimator's last or best
    /// iterate).
    #[must_use]
    pub fn has_fit(self) -> bool {
        matches!(self, Self::Valid | Self::IterationLimit | Self::Stalled)
    }

    /// The status of a frame error of the closed form's checks (`None` for the errors of the
    /// whole call: lengths, weights, infinite coordinates).
    #[must_use]
    pub fn of_frame_error(error: &FitError) -> Option<Self> {
        match error {
            FitError::TooFewMarkers { .. } => Some(Self::TooFewMarkers),
            FitError::Collinear { .. } => Some(Self::Collinear),
            FitError::Degenerate { .. } => Some(Self::Degenerate),
            _ => None,
        }
    }
}

impl From<FrameStatus> for FitStatus {
    fn from(status: FrameStatus) -> Self {
        match status {
            FrameStatus::Valid => Self::Valid,
            FrameStatus::TooFewMarkers => Self::TooFewMarkers,
            FrameStatus::Collinear => Self::Collinear,
            FrameStatus::Degenerate => Self::Degenerate,
        }
    }
}

impl From<SqpStatus> for FitStatus {
    fn from(status: SqpStatus) -> Self {
        match status {
            SqpStatus::Converged => Self::Valid,
            SqpStatus::IterationLimit => Self::IterationLimit,
            SqpStatus::Stalled => Self::Stalled,
            SqpStatus::Subproblem(_) => Self::SubproblemFailed,
        }
    }
}

/// One frame's fit, `r ≈ R r0 + t`; NaN numbers in a frame without a fit
/// ([`FitStatus::has_fit`]).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct FrameFit {
    /// The outcome.
    pub status: FitStatus,
    /// `R`.
    pub rotation: Matrix3<f64>,
    /// `t`.
    pub translation: Vector3<f64>,
    /// RMS of `‖rᵢ − (R r0ᵢ + t)‖` over the markers present in both clouds (the closed form:
    /// weighted as fitted).
    pub rms: f64,
    /// The paper's estimator: QP subproblems solved (0 for the closed form).
    pub iterations: usize,
    /// The paper's estimator: violation of (A.8) at the fit (0 for the closed form).
    pub constraint_violation: f64,
}

impl FrameFit {
    /// A frame without a fit.
    #[must_use]
    pub fn failed(status: FitStatus) -> Self {
        Self {
            status,
            rotation: Matrix3::repeat(f64::NAN),
            translation: Vector3::repeat(f64::NAN),
            rms: f64::NAN,
            iterations: 0,
            constraint_violation: f64::NAN,
        }
    }
}

/// The closed form over the frames, [`CHUNK`] frames at a time through the core's batch fit.
fn fit_closed_form(
    closed: &FitReference<'_, f64>,
    markers: &[Vector3<f64>],
    mut residuals: Option<&mut [f64]>,
    chunk: &mut ChunkBuffers,
    sink: &mut impl FnMut(&FitChunk<'_>),
) -> Result<(), FitError> {
    let m = closed.markers();
    let mut status = [FrameStatus::Valid; CHUNK];
    for (c, block) in markers.chunks(CHUNK * m).enumerate() {
        let (k, first) = (block.len() / m, c * CHUNK * m);
        closed
            .fit_batch(
                block,
                BatchOutput {
                    rotations: &mut chunk.rotations[..k],
                    translations: &mut chunk.translations[..k],
                    rms: &mut chunk.rms[..k],
                    status: &mut status[..k],
                    residuals: residuals
                        .as_deref_mut()
                        .map(|r| &mut r[first..first + block.len()]),
                },
            )
            .map_err(|e| offset_error(e, first))?;
        for (to, from) in chunk.status.iter_mut().zip(&status[..k]) {
            *to = (*from).into();
        }
        sink(&chunk.chunk(c * CHUNK, k));
    }
    Ok(())
}

/// The paper's estimator on one frame, its residuals into `residuals` (NaN without a fit);
/// its frame errors become statuses.
fn fit_paper(
    solver: &mut SqpSolver,
    reference: &[Vector3<f64>],
    frame: &[Vector3<f64>],
    mut residuals: Option<&mut [f64]>,
) -> Result<FrameFit, FitError> {
    if let Some(r) = residuals.as_deref_mut() {
        r.fill(f64::NAN);
    }
    let report = match solver.fit(reference, frame) {
        Ok(report) => report,
        Err(SqpError::Fit(error)) => {
            return FitStatus::of_frame_error(&error)
                .map(FrameFit::failed)
                .ok_or(error);
        }
        Err(SqpError::Setup | SqpError::StartNotFinite) => {
            return Ok(FrameFit::failed(FitStatus::SubproblemFailed));
        }
    };
    let status = FitStatus::from(report.status);
    if !status.has_fit() {
        return Ok(FrameFit::failed(status));
    }
    let (rotation, translation) = (report.rotation(), report.translation());
    Ok(FrameFit {
        status,
        rotation,
        translation,
        rms: rms_residual(reference, frame, &rotation, &translation, residuals),
        iterations: report.iterations,
        constraint_violation: report.constraint_violation,
    })
}

/// The residual distances of a fit, `‖rᵢ − (R r0ᵢ + t)‖` (into `out` when given, NaN for
/// missing markers), and their RMS over the markers present in both clouds: the paper's
/// estimator's RMS (the core computes it for its closed form).
pub fn rms_residual(
    reference: &[Vector3<f64>],
    frame: &[Vector3<f64>],
    rotation: &Matrix3<f64>,
    translation: &Vector3<f64>,
    mut out: Option<&mut [f64]>,
) -> f64 {
    let (mut sum, mut used) = (0.0, 0.0);
    for (i, (r0, r)) in reference.iter().zip(frame).enumerate() {
        let e = (r - (rotation * r0 + translation)).norm();
        if let Some(out) = out.as_deref_mut() {
            out[i] = e;
        }
        if e.is_finite() {
            sum += e * e;
            used += 1.0;
        }
    }
    (sum / used).sqrt()
}
