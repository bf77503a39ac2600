//! Joint angles and translations: the motion of a distal segment frame in a proximal one,
//! `R = R_pᵀ R_d`, `t = R_pᵀ (o_d − o_p)` (conventions §1), decomposed as dual Euler angles
//! by the core's extraction (conventions §5, §6) and read in a [`Convention`].
//!
//! Every sample carries the extraction's conditioning figure (`|cos β|` or `|sin β|`, β the
//! middle angle): the translations grow like `1/conditioning` towards the dual gimbal lock
//! (conventions §6), long before the lock threshold flags a sample as locked.
//! [`JointAngles::amplified`] counts the samples beyond [`AMPLIFICATION_LIMIT`].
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
    BatchError, DEFAULT_LOCK_THRESHOLD, DualEulerExtraction, ExtractOptions, RotationError,
    extract_each,
};
use nalgebra::{Matrix3, Vector3};

use crate::anatomy::Side;
use crate::convention::Convention;
use crate::frames::Frames;

/// The translation amplification `1/conditioning` beyond which a sample counts as
/// [`JointAngles::amplified`]: 10, i.e. conditioning below 0.1, a middle angle within 5.7° of
/// the lock (β = 84.3° for a Tait–Bryan sequence turns 1 mm of joint offset across the
/// locking plane into up to 10 mm of reported translation).
pub const AMPLIFICATION_LIMIT: f64 = 10.0;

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
    /// (`1/conditioning > limit`; [`AMPLIFICATION_LIMIT`] is the documented default).
    #[must_use]
    pub fn amplified(&self, limit: f64) -> usize {
        self.conditioning
            .iter()
            .zip(&self.valid)
            .filter(|&(&c, &v)| v && c * limit < 1.0)
            .count()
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
    /// A sample's relative rotation is not a rotation (a frame given as a non-rotation).
    #[error("sample {sample}: the relative rotation R_pᵀ R_d is not a rotation: {error}")]
    NotRotation {
        /// The sample.
        sample: usize,
        /// What is wrong with it.
        error: RotationError,
    },
}

/// The common length of two frame series, one frame broadcasting against many.
///
/// # Errors
/// [`JointError::Length`] for other lengths.
pub fn broadcast_len(proximal: &Frames, distal: &Frames) -> Result<usize, JointError> {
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
pub(crate) fn frame_at(frames: &Frames, s: usize) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    let k = if frames.len() == 1 { 0 } else { s };
    frames.valid[k].then(|| (frames.rotation[k], frames.origin[k]))
}

/// The motion of `distal` in `proximal` decomposed in `convention` for `side` (module docs).
/// Samples where either frame is invalid are invalid (NaN values).
///
/// # Errors
/// [`JointError::Length`] for series of different lengths; [`JointError::NotRotation`] for a
/// sample whose frames are not rotations.
pub fn joint_angles(
    proximal: &Frames,
    distal: &Frames,
    convention: &Convention,
    side: Side,
    options: &JointOptions,
) -> Result<JointAngles, JointError> {
    let n = broadcast_len(proximal, distal)?;
    let mut samples = Vec::with_capacity(n);
    let mut rotations = Vec::with_capacity(n);
    let mut translations = Vec::with_capacity(n);
    for s in 0..n {
        if let (Some((rp, op)), Some((rd, od))) = (frame_at(proximal, s), frame_at(distal, s)) {
            samples.push(s);
            rotations.push(rp.transpose() * rd);
            translations.push(rp.transpose() * (od - op));
        }
    }
    let mut out = JointAngles {
        angles: vec![[f64::NAN; 3]; n],
        translations: vec![[f64::NAN; 3]; n],
        conditioning: vec![f64::NAN; n],
        locked: vec![false; n],
        unrepresented: vec![Vector3::repeat(f64::NAN); n],
        valid: vec![false; n],
    };
    let extract = ExtractOptions {
        lock_threshold: options.lock_threshold,
        continuous: options.continuous,
        ..ExtractOptions::default()
    };
    let (angle_signs, translation_signs) = convention.signs(side);
    let sink = |k: usize, e: DualEulerExtraction<f64>| {
        let s = samples[k];
        let (theta, d) = (e.angles.angles(), e.angles.displacements());
        for (c, &from) in convention.order.iter().enumerate() {
            out.angles[s][c] = angle_signs[c] * theta[from] + convention.offsets[c];
            out.translations[s][c] = translation_signs[c] * d[from];
        }
        out.conditioning[s] = e.conditioning;
        out.locked[s] = e.locked;
        out.unrepresented[s] = e.unrepresented;
        out.valid[s] = true;
    };
    extract_each(
        convention.sequence,
        &rotations,
        &translations,
        &extract,
        sink,
    )
    .map_err(|error| match error {
        BatchError::Frame { index, error } => JointError::NotRotation {
            sample: samples[index],
            error,
        },
        // the two slices are built together
        BatchError::LengthMismatch { .. } => {
            unreachable!("rotations and translations have one length")
        }
    })?;
    Ok(out)
}
