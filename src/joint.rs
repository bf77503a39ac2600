//! Joint angles and translations: the motion of a distal segment frame in a proximal one,
//! `R = R_pᵀ R_d`, `t = R_pᵀ (o_d − o_p)` (conventions §1), decomposed as dual Euler angles
//! by the core's extraction (conventions §5, §6) and read in a [`Convention`].
//!
//! Every sample carries the extraction's conditioning figure (`|cos β|` or `|sin β|`, β the
//! middle angle): the translations grow like `1/conditioning` towards the dual gimbal lock
//! (conventions §6), long before the lock threshold flags a sample as locked.
//! [`JointAngles::amplified`] counts the samples beyond [`AMPLIFICATION_LIMIT`].
//!
//! [`joint_angles_each`] hands the samples to a sink as they are made, chunk by chunk (the
//! relative motions of [`CHUNK`] samples at a time, then the core's vectorised extraction
//! over them), so that callers write into their own layout without intermediate series;
//! [`joint_angles`] collects them.
//!
//! # Examples
//! ```
//! use dualeuler::{anatomy::Side, frames::Frames, joint::{joint_angles, JointOptions}};
//! use nalgebra::{Matrix3, Rotation3, Vector3};
//! // a right hip on ISB axes flexed 30° about z, the femur origin 80 mm lateral, 90 mm down
//! let pelvis = Frames::new(vec![Matrix3::identity()], vec![Vector3::zeros()])?;
//! let flexed = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5236);
//! let femur = Frames::new(vec![*flexed.matrix()], vec![Vector3::new(0.0, -90.0, 80.0)])?;
//! let hip = joint_angles(&pelvis, &femur, &"isb-hip".parse()?, Side::Right, &JointOptions::default())?;
//! assert!((hip.angles[0][0] - 0.5236).abs() < 1e-12);
//! assert!((hip.translations[0][0] - 80.0).abs() < 1e-9); // lateral
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use dualeuler_core::{
    BatchError, Continuity, DEFAULT_LOCK_THRESHOLD, DualEulerExtraction, ExtractOptions,
    RotationError, extract_each_continuing, validate_rotation,
};
use nalgebra::{Matrix3, Vector3};

use crate::anatomy::Side;
use crate::convention::Convention;
use crate::frames::FrameSeries;

/// The translation amplification `1/conditioning` beyond which a sample counts as
/// [`JointAngles::amplified`]: 10, i.e. conditioning below 0.1, a middle angle within 5.7° of
/// the lock (β = 84.3° for a Tait–Bryan sequence turns 1 mm of joint offset across the
/// locking plane into up to 10 mm of reported translation).
pub const AMPLIFICATION_LIMIT: f64 = 10.0;

/// Samples whose relative motions [`joint_angles_each`] forms before each extraction call.
pub const CHUNK: usize = 256;

/// Options of [`joint_angles`].
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct JointOptions {
    /// Each sample takes the solution nearest to the previous valid one (conventions §5).
    /// Default `true`.
    pub continuous: bool,
    /// The conditioning below which a sample is locked (conventions §6); default
    /// [`DEFAULT_LOCK_THRESHOLD`].
    pub lock_threshold: f64,
}

impl Default for JointOptions {
    fn default() -> Self {
        Self {
            continuous: true,
            lock_threshold: DEFAULT_LOCK_THRESHOLD,
        }
    }
}

/// One valid sample of a joint, in a convention's components.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct JointSample {
    /// The clinical angles, radians.
    pub angles: [f64; 3],
    /// The translations along the screw axes, mm, with the convention's signs.
    pub translations: [f64; 3],
    /// The conditioning figure (`|cos β|` or `|sin β|`).
    pub conditioning: f64,
    /// Whether the sample is at the dual gimbal lock (conventions §6).
    pub locked: bool,
    /// The part of `t` the screws cannot produce, proximal axes, mm: zero unless locked.
    pub unrepresented: Vector3<f64>,
}

/// Whether a conditioning figure amplifies translations beyond `limit` (`1/conditioning >
/// limit`).
#[must_use]
pub fn is_amplified(conditioning: f64, limit: f64) -> bool {
    conditioning * limit < 1.0
}

/// A joint's angles and translations over the samples, in a convention's components.
#[derive(Clone, Debug, PartialEq)]
pub struct JointAngles {
    /// The clinical angles, radians (NaN where invalid).
    pub angles: Vec<[f64; 3]>,
    /// The translations along the screw axes, mm, with the convention's signs (NaN where
    /// invalid).
    pub translations: Vec<[f64; 3]>,
    /// The conditioning figure of each sample (NaN where invalid).
    pub conditioning: Vec<f64>,
    /// Whether the sample is at the dual gimbal lock (conventions §6).
    pub locked: Vec<bool>,
    /// The part of `t` the screws cannot produce, proximal axes, mm: zero unless locked.
    pub unrepresented: Vec<Vector3<f64>>,
    /// Whether both frames were valid.
    pub valid: Vec<bool>,
}

impl JointAngles {
    /// The number of valid samples whose translations are amplified beyond `limit`
    /// ([`is_amplified`]; [`AMPLIFICATION_LIMIT`] is the documented default).
    #[must_use]
    pub fn amplified(&self, limit: f64) -> usize {
        self.conditioning
            .iter()
            .zip(&self.valid)
            .filter(|&(&c, &v)| v && is_amplified(c, limit))
            .count()
    }

    /// Appends a sample (NaN values for an invalid one).
    fn push(&mut self, sample: Option<JointSample>) {
        let nan = [f64::NAN; 3];
        let s = sample.unwrap_or(JointSample {
            angles: nan,
            translations: nan,
            conditioning: f64::NAN,
            locked: false,
            unrepresented: nan.into(),
        });
        self.angles.push(s.angles);
        self.translations.push(s.translations);
        self.conditioning.push(s.conditioning);
        self.locked.push(s.locked);
        self.unrepresented.push(s.unrepresented);
        self.valid.push(sample.is_some());
    }
}

/// Which rotation of a sample is not one.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Culprit {
    /// The proximal segment's frame.
    Proximal,
    /// The distal segment's frame.
    Distal,
    /// Neither frame alone, but their relative rotation `R_pᵀ R_d` (two rotations each just
    /// within the tolerance).
    Relative,
}

impl std::fmt::Display for Culprit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Proximal => "the proximal frame's rotation",
            Self::Distal => "the distal frame's rotation",
            Self::Relative => "the relative rotation R_pᵀ R_d",
        })
    }
}

/// Why joint angles could not be computed.
#[derive(Clone, Copy, PartialEq, Debug, thiserror::Error)]
pub enum JointError {
    /// The two segments have different numbers of samples, neither one.
    #[error(
        "the proximal frames have {proximal} samples and the distal {distal}; expected equal (or 1 to broadcast)"
    )]
    Length {
        /// Samples of the proximal segment.
        proximal: usize,
        /// Samples of the distal segment.
        distal: usize,
    },
    /// A sample's frame is not a rotation.
    #[error("sample {sample}: {culprit} is not a rotation: {error}")]
    NotRotation {
        /// The sample.
        sample: usize,
        /// Which rotation.
        culprit: Culprit,
        /// What is wrong with it.
        error: RotationError,
    },
}

/// The common length of two frame series, one frame broadcasting against many.
///
/// # Errors
/// [`JointError::Length`] for other lengths.
pub fn broadcast_len(
    proximal: &impl FrameSeries,
    distal: &impl FrameSeries,
) -> Result<usize, JointError> {
    let (p, d) = (proximal.len(), distal.len());
    match (p, d) {
        _ if p == d => Ok(p),
        (1, _) => Ok(d),
        (_, 1) => Ok(p),
        _ => Err(JointError::Length {
            proximal: p,
            distal: d,
        }),
    }
}

/// Sample `s` of a series, or its only frame.
#[inline(always)]
pub(crate) fn frame_at(
    frames: &impl FrameSeries,
    s: usize,
) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    frames.frame(if frames.len() == 1 { 0 } else { s })
}

/// The motion of `distal` in `proximal` decomposed in `convention` for `side` (module docs).
/// Samples where either frame is invalid are invalid (NaN values).
///
/// # Errors
/// [`JointError::Length`] for series of different lengths; [`JointError::NotRotation`] for a
/// sample whose frames are not rotations.
pub fn joint_angles(
    proximal: &impl FrameSeries,
    distal: &impl FrameSeries,
    convention: &Convention,
    side: Side,
    options: &JointOptions,
) -> Result<JointAngles, JointError> {
    let n = broadcast_len(proximal, distal)?;
    let mut out = JointAngles {
        angles: Vec::with_capacity(n),
        translations: Vec::with_capacity(n),
        conditioning: Vec::with_capacity(n),
        locked: Vec::with_capacity(n),
        unrepresented: Vec::with_capacity(n),
        valid: Vec::with_capacity(n),
    };
    joint_angles_each(proximal, distal, convention, side, options, |_, sample| {
        out.push(sample);
    })?;
    Ok(out)
}

/// [`joint_angles`] handing each sample to `sink(s, sample)` in order of `s` (`None` where
/// either frame is invalid) instead of collecting them.
///
/// # Errors
/// As [`joint_angles`]; `sink` has then seen the samples of the chunks before the failing
/// sample's and some of its chunk's.
pub fn joint_angles_each(
    proximal: &impl FrameSeries,
    distal: &impl FrameSeries,
    convention: &Convention,
    side: Side,
    options: &JointOptions,
    mut sink: impl FnMut(usize, Option<JointSample>),
) -> Result<(), JointError> {
    let n = broadcast_len(proximal, distal)?;
    let extract = ExtractOptions {
        lock_threshold: options.lock_threshold,
        ..ExtractOptions::default()
    };
    let mut continuity = Continuity::new(options.continuous);
    let (angle_signs, translation_signs) = convention.signs(side);
    let in_convention = |e: DualEulerExtraction<f64>| {
        let (theta, d) = (e.angles.angles(), e.angles.displacements());
        let mut sample = JointSample {
            angles: [0.0; 3],
            translations: [0.0; 3],
            conditioning: e.conditioning,
            locked: e.locked,
            unrepresented: e.unrepresented,
        };
        for (c, &from) in convention.order.iter().enumerate() {
            sample.angles[c] = angle_signs[c] * theta[from] + convention.offsets[c];
            sample.translations[c] = translation_signs[c] * d[from];
        }
        sample
    };
    let mut samples = Vec::with_capacity(CHUNK);
    let mut rotations = Vec::with_capacity(CHUNK);
    let mut translations = Vec::with_capacity(CHUNK);
    for start in (0..n).step_by(CHUNK) {
        let end = (start + CHUNK).min(n);
        samples.clear();
        rotations.clear();
        translations.clear();
        for s in start..end {
            if let (Some((rp, op)), Some((rd, od))) = (frame_at(proximal, s), frame_at(distal, s)) {
                // conventions §1: R = R_pᵀ R_d, t = R_pᵀ (o_d − o_p)
                samples.push(s);
                rotations.push(rp.tr_mul(&rd));
                translations.push(rp.tr_mul(&(od - op)));
            }
        }
        let mut next = start;
        // one continuity state across the chunks
        extract_each_continuing(
            convention.sequence,
            &rotations,
            &translations,
            &extract,
            &mut continuity,
            |k, e| {
                let s = samples[k];
                (next..s).for_each(|missing| sink(missing, None));
                sink(s, Some(in_convention(e)));
                next = s + 1;
            },
        )
        .map_err(|error| match error {
            BatchError::Frame { index, error } => {
                culprit(proximal, distal, samples[index], error, extract.tolerance)
            }
            // the two slices are built together
            BatchError::LengthMismatch { .. } => {
                unreachable!("rotations and translations have one length")
            }
        })?;
        (next..end).for_each(|missing| sink(missing, None));
    }
    Ok(())
}

/// The error of sample `s`, whose relative rotation failed with `relative`: the frame that is
/// not a rotation itself (within the extraction's `tolerance`) when one is not.
fn culprit(
    proximal: &impl FrameSeries,
    distal: &impl FrameSeries,
    s: usize,
    relative: RotationError,
    tolerance: f64,
) -> JointError {
    let own = |frame: Option<(Matrix3<f64>, Vector3<f64>)>| {
        frame.and_then(|(r, _)| validate_rotation(&r, tolerance).err())
    };
    let (culprit, error) = match (own(frame_at(proximal, s)), own(frame_at(distal, s))) {
        (Some(e), _) => (Culprit::Proximal, e),
        (None, Some(e)) => (Culprit::Distal, e),
        (None, None) => (Culprit::Relative, relative),
    };
    JointError::NotRotation {
        sample: s,
        culprit,
        error,
    }
}
