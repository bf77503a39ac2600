//! Grood & Suntay's joint coordinate system (J. Biomech. Eng. 105 (1983) 136–144) beside the
//! dual Euler angles: an axis `e1` fixed in the proximal segment, an axis `e3` fixed in the
//! distal one — not necessarily orthogonal at neutral — and the floating axis
//! `e2 = e3 × e1 / |e3 × e1|`. docs/jcs.md compares the two.
//!
//! With `ê1` (proximal coordinates) and `ê3` (distal coordinates) given, at each sample
//! `e1 = R_p ê1`, `e3 = R_d ê3` (lab axes), and with the neutral floating axis
//! `ê2 = ê3 × ê1 / |ê3 × ê1|` as each segment's reference direction (`r_p = R_p ê2`,
//! `r_d = R_d ê2`):
//!
//! * `θ1 = atan2((r_p × e2)·e1, r_p·e2)`, the turn about `e1` that takes `r_p` to `e2`;
//! * `θ2 = π/2 − arccos(e1·e3)`, Grood & Suntay's angle between the body-fixed axes (not zero
//!   at neutral when `ê1·ê3 ≠ 0`);
//! * `θ3 = atan2((e2 × r_d)·e3, e2·r_d)`, the turn about `e3` that takes `e2` to `r_d`;
//! * the translations `S1, S2, S3`: the vector `H = o_d − o_p` as `H = S1 e1 + S2 e2 + S3 e3`
//!   (Grood & Suntay's decomposition along the non-orthogonal axes; `S2 = H·e2` since `e2` is
//!   normal to both others).
//!
//! The conditioning is `|e3 × e1|`: at 0 the floating axis is undefined (the JCS's own
//! singularity) and the sample is invalid.
//!
//! `Side::Left` reads a left joint with the right's names when `ê1` is the medio-lateral axis
//! and the frames' medio-lateral axis points the same way on both sides (ISB): mirrored
//! through the sagittal plane, `θ2`, `θ3` and `S1` change sign.

use nalgebra::{Matrix3, Vector3};

use crate::anatomy::Side;
use crate::frames::FrameSeries;
use crate::joint::{JointError, broadcast_len, frame_at};

/// Below this `|e3 × e1|` the floating axis is undefined and the sample invalid.
pub const FLOATING_AXIS_TOLERANCE: f64 = 1e-9;

/// The JCS angles and translations over the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Jcs {
    /// `θ1` (about `e1`), `θ2` (about `e2`), `θ3` (about `e3`), radians (NaN where invalid).
    pub angles: Vec<[f64; 3]>,
    /// `S1, S2, S3` along `e1, e2, e3`, mm (NaN where invalid).
    pub translations: Vec<[f64; 3]>,
    /// `|e3 × e1|` (NaN where a frame is invalid).
    pub conditioning: Vec<f64>,
    /// Whether both frames were valid and the floating axis defined.
    pub valid: Vec<bool>,
}

/// Why the JCS could not be computed.
#[derive(Clone, Copy, PartialEq, Debug, thiserror::Error)]
pub enum JcsError {
    /// The two segments have different numbers of samples.
    #[error(transparent)]
    Length(#[from] JointError),
    /// `ê1` or `ê3` is zero or not finite, or the two are parallel.
    #[error(
        "the body-fixed axes must be finite, non-zero and not parallel (e1 = {e1:?}, e3 = {e3:?})"
    )]
    Axes {
        /// The proximal axis given.
        e1: [f64; 3],
        /// The distal axis given.
        e3: [f64; 3],
    },
}

/// The JCS of `distal` relative to `proximal` with the body-fixed axes `e1` (proximal
/// coordinates) and `e3` (distal coordinates), module docs.
///
/// # Errors
/// [`JcsError::Length`] for series of different lengths; [`JcsError::Axes`] for axes that
/// cannot define a JCS.
pub fn jcs(
    proximal: &impl FrameSeries,
    distal: &impl FrameSeries,
    e1: Vector3<f64>,
    e3: Vector3<f64>,
    side: Side,
) -> Result<Jcs, JcsError> {
    let n = broadcast_len(proximal, distal)?;
    let (u1, u3) = (e1.normalize(), e3.normalize());
    let neutral = u3.cross(&u1);
    if neutral.norm().is_nan() || neutral.norm() <= FLOATING_AXIS_TOLERANCE {
        return Err(JcsError::Axes {
            e1: e1.into(),
            e3: e3.into(),
        });
    }
    let u2 = neutral.normalize();
    let mirror = match side {
        Side::Right => 1.0,
        Side::Left => -1.0,
    };
    let mut out = Jcs {
        angles: vec![[f64::NAN; 3]; n],
        translations: vec![[f64::NAN; 3]; n],
        conditioning: vec![f64::NAN; n],
        valid: vec![false; n],
    };
    for s in 0..n {
        let (Some((rp, op)), Some((rd, od))) = (frame_at(proximal, s), frame_at(distal, s)) else {
            continue;
        };
        let (a1, a3) = (rp * u1, rd * u3);
        let floating = a3.cross(&a1);
        out.conditioning[s] = floating.norm();
        if floating.norm() <= FLOATING_AXIS_TOLERANCE {
            continue;
        }
        let a2 = floating.normalize();
        let (rp2, rd2) = (rp * u2, rd * u2);
        let theta1 = rp2.cross(&a2).dot(&a1).atan2(rp2.dot(&a2));
        let theta2 = a1.dot(&a3).clamp(-1.0, 1.0).asin();
        let theta3 = a2.cross(&rd2).dot(&a3).atan2(a2.dot(&rd2));
        // H = S1 e1 + S2 e2 + S3 e3: solve the 3×3 system of the (oblique) axes
        let Some(axes) = Matrix3::from_columns(&[a1, a2, a3]).try_inverse() else {
            continue;
        };
        let h = axes * (od - op);
        out.angles[s] = [theta1, mirror * theta2, mirror * theta3];
        out.translations[s] = [mirror * h.x, h.y, h.z];
        out.valid[s] = true;
    }
    Ok(out)
}
