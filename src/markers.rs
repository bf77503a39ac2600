//! The dual Euler angles of the foot relative to the shank for a whole marker [`Trial`]
//! (read by [`crate::trial`]).
//!
//! [`foot_relative_to_shank`] takes user-named shank and foot markers (clusters, landmarks, or
//! both). At the reference frame (the first frame where every named marker is present, or one
//! chosen) the anatomical frame `A` is set up — from the four shank landmarks MM, LM, HF, TT as
//! in Section 3.3 ([`SegmentFrame::Landmarks`]) or as lab axes at the centroid of named markers
//! ([`SegmentFrame::LabAxes`]) — and, as in the paper's neutral pose, the foot frame coincides
//! with it there. Every frame `i`, each cluster is fitted to its reference configuration by
//! [`RelativeOptions::estimator`] (the closed form by default, `conventions.md` §7):
//! `x_i = S_i x_ref`, `x_i = F_i x_ref`; the foot
//! relative to the shank is `A⁻¹ S_i⁻¹ F_i A`: the shank's and the foot's frames `S_i A` and
//! `F_i A` are tracked ([`crate::track`]) and their relative motion decomposed by
//! [`crate::joint::joint_angles`] as continuous ZYX dual Euler angles. Frames where either cluster has fewer than three markers, or a degenerate fit,
//! are invalid: NaN in the output with [`RelativeRow::valid`] false, never a guess.

use dualeuler_core::{FitError, Sequence};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::anatomy::{AnatomyError, ShankLandmarks, Side, shank_frame};
use crate::convention::Convention;
use crate::estimator::{Estimator, FramesError};
use crate::joint::{JointError, JointOptions, joint_angles};
use crate::table::{csv_table, dual_angle_cells};
use crate::track::{TrackError, Tracked, track};
use crate::trial::{Trial, TrialError};

/// Why a trial's markers could not be processed.
#[derive(Debug, thiserror::Error)]
pub enum MarkerError {
    /// A named marker is not in the trial.
    #[error(transparent)]
    Label(#[from] TrialError),
    /// Fewer than three markers named for a segment.
    #[error("{segment}: {got} markers named, at least 3 needed")]
    TooFewMarkers {
        /// `shank` or `foot`.
        segment: &'static str,
        /// How many.
        got: usize,
    },
    /// No frame has every named marker (or the chosen reference frame misses some).
    #[error("no frame has every named marker")]
    NoReferenceFrame,
    /// The chosen reference frame is beyond the trial.
    #[error("reference frame {frame} beyond the trial's {frames} frames")]
    ReferenceOutOfRange {
        /// The frame asked for.
        frame: usize,
        /// Frames in the trial.
        frames: usize,
    },
    /// The reference configuration cannot be fitted (collinear markers, …).
    #[error("reference configuration: {0}")]
    Fit(#[from] FitError),
    /// A cluster could not be tracked.
    #[error("cluster tracking: {0}")]
    Track(TrackError),
    /// The anatomical frame.
    #[error("anatomical frame: {0}")]
    Anatomy(#[from] AnatomyError),
    /// The three points of [`SegmentFrame::Axes`] are collinear or coincident.
    #[error("the points of the axes are collinear")]
    DegenerateAxes,
    /// The dual Euler extraction.
    #[error("dual Euler extraction: {0}")]
    Extract(#[from] JointError),
}

/// How the anatomical frame (the shank frame, which the foot frame equals at the reference
/// frame) is set up at the reference frame.
#[derive(Debug, Clone, PartialEq)]
pub enum SegmentFrame {
    /// Section 3.3 from four markers on the landmarks MM, LM, HF, TT (in that order).
    Landmarks {
        /// Labels of MM, LM, HF, TT.
        labels: [String; 4],
        /// The leg.
        side: Side,
    },
    /// The lab's axes, with the origin at the centroid of these markers (e.g. the ankle
    /// marker, or both malleoli).
    LabAxes {
        /// The markers whose centroid is the origin.
        origin: Vec<String>,
    },
    /// Axes from three points (e.g. a segment frame exported as virtual points, such as
    /// Plug-in Gait's `LTIO`, `LTIA`, `LTIL`): origin at `origin`, `X` towards `x`, `Y` the part
    /// of `origin → y` normal to `X`, `Z = X × Y`.
    Axes {
        /// The origin.
        origin: String,
        /// A point on the `X` axis.
        x: String,
        /// A point in the `XY` plane, on the side of `+Y`.
        y: String,
    },
}

/// Options of [`foot_relative_to_shank`].
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeOptions {
    /// The reference frame (`None`: the first frame where every named marker is present).
    pub reference_frame: Option<usize>,
    /// The anatomical frame.
    pub frame: SegmentFrame,
    /// The estimator of both clusters' motions (conventions §7), with its fit options.
    pub estimator: Estimator,
}

/// One frame of [`foot_relative_to_shank`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeRow {
    /// Frame index.
    pub frame: usize,
    /// Time from the first frame, s.
    pub time_s: f64,
    /// Both clusters fitted; otherwise every number below is NaN.
    pub valid: bool,
    /// Rotations about z, y′, x″, degrees.
    pub angles_deg: [f64; 3],
    /// Translations along z, y′, x″, mm.
    pub displacements_mm: [f64; 3],
    /// RMS residual of the shank cluster fit, mm.
    pub shank_rms_mm: f64,
    /// RMS residual of the foot cluster fit, mm.
    pub foot_rms_mm: f64,
}

/// The foot relative to the shank over a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeMotion {
    /// The reference frame used.
    pub reference_frame: usize,
    /// The anatomical frame at the reference frame (lab coordinates).
    pub anatomical_frame: Isometry3<f64>,
    /// One row per frame.
    pub rows: Vec<RelativeRow>,
}

/// The header of [`RelativeMotion::to_csv`].
pub const RELATIVE_CSV_HEADER: &str = "frame,time_s,valid,theta_z_deg,theta_y_deg,theta_x_deg,d_z_mm,d_y_mm,d_x_mm,shank_rms_mm,foot_rms_mm";

impl RelativeMotion {
    /// The table: [`RELATIVE_CSV_HEADER`], then one line per frame (`NaN` in invalid frames).
    #[must_use]
    pub fn to_csv(&self) -> String {
        csv_table(
            RELATIVE_CSV_HEADER,
            self.rows.iter().map(|r| {
                format!(
                    "{},{:.5},{},{},{:.6},{:.6}",
                    r.frame,
                    r.time_s,
                    u8::from(r.valid),
                    dual_angle_cells(r.angles_deg, r.displacements_mm),
                    r.shank_rms_mm,
                    r.foot_rms_mm
                )
            }),
        )
    }
}

/// The cluster of `columns` tracked over `trial` from its configuration at `reference_frame`,
/// carrying the anatomical frame.
fn track_cluster(
    trial: &Trial,
    columns: &[usize],
    reference_frame: usize,
    anatomical: &Isometry3<f64>,
    estimator: &Estimator,
) -> Result<Tracked, MarkerError> {
    let reference: Vec<Vector3<f64>> = columns
        .iter()
        .map(|&j| trial.point(reference_frame, j))
        .collect();
    let current: Vec<Vector3<f64>> = (0..trial.frames())
        .flat_map(|i| columns.iter().map(move |&j| (i, j)))
        .map(|(i, j)| trial.point(i, j))
        .collect();
    let frame = (
        *anatomical.rotation.to_rotation_matrix().matrix(),
        anatomical.translation.vector,
    );
    let mut tracked =
        track(&reference, &current, Some(frame), estimator).map_err(|error| match error {
            TrackError::Fit(FramesError::Fit(e)) => MarkerError::Fit(e),
            e => MarkerError::Track(e),
        })?;
    for (rms, &valid) in tracked.rms.iter_mut().zip(&tracked.frames.valid) {
        if !valid {
            *rms = f64::NAN;
        }
    }
    Ok(tracked)
}

/// Dual Euler angles (`ZYX`, continuous over valid frames) of the foot relative to the
/// shank for every frame of `trial`, from the named shank and foot markers.
///
/// # Errors
///
/// [`MarkerError::Label`], [`MarkerError::TooFewMarkers`],
/// [`MarkerError::NoReferenceFrame`], [`MarkerError::ReferenceOutOfRange`],
/// [`MarkerError::Fit`], [`MarkerError::Anatomy`], [`MarkerError::Extract`].
pub fn foot_relative_to_shank(
    trial: &Trial,
    shank: &[&str],
    foot: &[&str],
    options: &RelativeOptions,
) -> Result<RelativeMotion, MarkerError> {
    let columns = |names: &[&str], segment: &'static str| -> Result<Vec<usize>, MarkerError> {
        if names.len() < 3 {
            return Err(MarkerError::TooFewMarkers {
                segment,
                got: names.len(),
            });
        }
        names
            .iter()
            .map(|n| trial.index(n).map_err(MarkerError::from))
            .collect()
    };
    let (s_cols, f_cols) = (columns(shank, "shank")?, columns(foot, "foot")?);
    let frame_labels: Vec<&str> = match &options.frame {
        SegmentFrame::Landmarks { labels, .. } => labels.iter().map(String::as_str).collect(),
        SegmentFrame::LabAxes { origin } => origin.iter().map(String::as_str).collect(),
        SegmentFrame::Axes { origin, x, y } => vec![origin, x, y],
    };
    let a_cols: Vec<usize> = frame_labels
        .iter()
        .map(|n| trial.index(n).map_err(MarkerError::from))
        .collect::<Result<_, _>>()?;
    let frames = trial.frames();
    let complete = |i: usize| {
        s_cols
            .iter()
            .chain(&f_cols)
            .chain(&a_cols)
            .all(|&j| trial.point(i, j).iter().all(|c| c.is_finite()))
    };
    let reference_frame = match options.reference_frame {
        Some(r) if r >= frames => {
            return Err(MarkerError::ReferenceOutOfRange { frame: r, frames });
        }
        Some(r) if complete(r) => r,
        Some(_) => return Err(MarkerError::NoReferenceFrame),
        None => (0..frames)
            .find(|&i| complete(i))
            .ok_or(MarkerError::NoReferenceFrame)?,
    };
    let at = |j: usize| Point3::from(trial.point(reference_frame, j));
    let anatomical = match &options.frame {
        SegmentFrame::Landmarks { side, .. } => shank_frame(
            &ShankLandmarks {
                mm: at(a_cols[0]),
                lm: at(a_cols[1]),
                hf: at(a_cols[2]),
                tt: at(a_cols[3]),
            },
            *side,
        )?,
        SegmentFrame::LabAxes { .. } => {
            let c = a_cols.iter().map(|&j| at(j).coords).sum::<Vector3<f64>>()
                / a_cols.len().max(1) as f64;
            Isometry3::translation(c.x, c.y, c.z)
        }
        SegmentFrame::Axes { .. } => {
            let o = at(a_cols[0]).coords;
            let x = at(a_cols[1]).coords - o;
            let y = at(a_cols[2]).coords - o;
            let z = x.cross(&y);
            if x.norm() == 0.0 || z.norm() <= 1e-9 * x.norm() * y.norm() {
                return Err(MarkerError::DegenerateAxes);
            }
            let (x, z) = (x.normalize(), z.normalize());
            let rotation =
                Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
            Isometry3::from_parts(
                Translation3::from(o),
                UnitQuaternion::from_rotation_matrix(&rotation),
            )
        }
    };
    let shank = track_cluster(
        trial,
        &s_cols,
        reference_frame,
        &anatomical,
        &options.estimator,
    )?;
    let foot = track_cluster(
        trial,
        &f_cols,
        reference_frame,
        &anatomical,
        &options.estimator,
    )?;
    let relative = joint_angles(
        &shank.frames,
        &foot.frames,
        &Convention::of_sequence(Sequence::ZYX),
        Side::Right,
        &JointOptions::default(),
    )?;
    let rows: Vec<RelativeRow> = (0..frames)
        .map(|i| RelativeRow {
            frame: i,
            time_s: trial.time_s[i],
            valid: relative.valid[i],
            angles_deg: relative.angles[i].map(f64::to_degrees),
            displacements_mm: relative.translations[i],
            shank_rms_mm: shank.rms[i],
            foot_rms_mm: foot.rms[i],
        })
        .collect();
    Ok(RelativeMotion {
        reference_frame,
        anatomical_frame: anatomical,
        rows,
    })
}
