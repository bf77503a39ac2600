//! Marker data from optical motion capture: C3D, TRC and CSV readers into one [`MarkerTrial`],
//! and the dual Euler angles of the foot relative to the shank for a whole trial.
//!
//! # Readers
//!
//! * [`read_c3d`]: C3D through the `c3dio` crate (integer and float storage, Intel, DEC and
//!   SGI processors). A point whose residual word is negative is missing (C3D spec); only the
//!   first `POINT:USED` labels are kept; `POINT:UNITS` `m`, `cm` or `mm` are converted to mm.
//! * [`read_trc`]: OpenSim/Motion Analysis TRC (tab-separated; the `Units` field converts to
//!   mm; empty fields are missing).
//! * [`read_csv`]: a plain table `time_s,NAME_x,NAME_y,NAME_z,…` in mm (the first column may be
//!   omitted; then the rate must be given); empty, `NaN` or `nan` fields are missing.
//!
//! All give frames × markers points in mm with NaN for missing coordinates.
//!
//! # Foot relative to shank
//!
//! [`foot_relative_to_shank`] takes user-named shank and foot markers (clusters, landmarks, or
//! both). At the reference frame (the first frame where every named marker is present, or one
//! chosen) the anatomical frame `A` is set up — from the four shank landmarks MM, LM, HF, TT as
//! in Section 3.3 ([`SegmentFrame::Landmarks`]) or as lab axes at the centroid of named markers
//! ([`SegmentFrame::LabAxes`]) — and, as in the paper's neutral pose, the foot frame coincides
//! with it there. Every frame `i`, each cluster is fitted to its reference configuration by
//! [`RelativeOptions::estimator`] (the closed form by default, `conventions.md` §7):
//! `x_i = S_i x_ref`, `x_i = F_i x_ref`; the foot
//! relative to the shank is `A⁻¹ S_i⁻¹ F_i A`, whose continuous ZYX dual Euler angles are
//! reported. Frames where either cluster has fewer than three markers, or a degenerate fit,
//! are invalid: NaN in the output with [`RelativeRow::valid`] false, never a guess.

use std::path::Path;

use dualeuler_core::{
    DualEulerAngles, DualEulerExtraction, ExtractOptions, FitError, Sequence, extract_batch,
};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::anatomy::{AnatomyError, ShankLandmarks, Side, shank_frame};
use crate::estimator::Estimator;
use crate::table::dual_angle_cells;

/// Why marker data could not be read or processed.
#[derive(Debug, thiserror::Error)]
pub enum MarkerError {
    /// Reading a file.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        #[source]
        error: std::io::Error,
    },
    /// The C3D library rejected the file.
    #[error("C3D: {0}")]
    C3d(String),
    /// A text file (TRC, CSV) is malformed.
    #[error("{format} line {line}: {message}")]
    Parse {
        /// The format.
        format: &'static str,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Units other than m, cm, mm.
    #[error("unsupported point units {0:?} (m, cm, mm)")]
    Units(String),
    /// The file's extension is not .c3d, .trc or .csv.
    #[error("{0}: not a .c3d, .trc or .csv file")]
    UnknownFormat(String),
    /// The sampling rate is missing or not positive.
    #[error("sampling rate {0} Hz is not positive")]
    Rate(f64),
    /// A named marker is not in the trial.
    #[error("marker {0:?} is not in the trial")]
    UnknownMarker(String),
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
    /// The anatomical frame.
    #[error("anatomical frame: {0}")]
    Anatomy(#[from] AnatomyError),
    /// The three points of [`SegmentFrame::Axes`] are collinear or coincident.
    #[error("the points of the axes are collinear")]
    DegenerateAxes,
    /// The dual Euler extraction.
    #[error("dual Euler extraction: {0}")]
    Extract(String),
}

/// Marker trajectories of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTrial {
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Marker labels (trimmed).
    pub labels: Vec<String>,
    /// `frames × markers` points, frame-major, in mm; NaN coordinates mark missing markers.
    pub points: Vec<Vector3<f64>>,
}

impl MarkerTrial {
    /// The number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.points
            .len()
            .checked_div(self.labels.len())
            .unwrap_or(0)
    }

    /// The index of a label.
    #[must_use]
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Marker `marker` at `frame` (NaN if missing).
    #[must_use]
    pub fn point(&self, frame: usize, marker: usize) -> Vector3<f64> {
        self.points[frame * self.labels.len() + marker]
    }

    /// Reads a file by its extension (`.c3d`, `.trc`, `.csv`); `csv_rate_hz` is used for CSV
    /// files without a time column.
    ///
    /// # Errors
    ///
    /// [`MarkerError::Io`], [`MarkerError::UnknownFormat`] and those of the readers.
    pub fn load(path: &Path, csv_rate_hz: Option<f64>) -> Result<Self, MarkerError> {
        let read = || {
            std::fs::read(path).map_err(|error| MarkerError::Io {
                path: path.display().to_string(),
                error,
            })
        };
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("c3d") => read_c3d(&read()?),
            Some("trc") => read_trc(&String::from_utf8_lossy(&read()?)),
            Some("csv") => read_csv(&String::from_utf8_lossy(&read()?), csv_rate_hz),
            _ => Err(MarkerError::UnknownFormat(path.display().to_string())),
        }
    }
}

fn mm_per_unit(units: &str) -> Result<f64, MarkerError> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" | "" => Ok(1.0),
        "cm" => Ok(10.0),
        "m" => Ok(1000.0),
        _ => Err(MarkerError::Units(units.trim().to_string())),
    }
}

fn check_rate(rate_hz: f64) -> Result<f64, MarkerError> {
    if rate_hz.is_finite() && rate_hz > 0.0 {
        Ok(rate_hz)
    } else {
        Err(MarkerError::Rate(rate_hz))
    }
}

/// Reads a C3D file's points.
///
/// # Errors
///
/// [`MarkerError::C3d`] for a file the library rejects, [`MarkerError::Units`],
/// [`MarkerError::Rate`].
pub fn read_c3d(bytes: &[u8]) -> Result<MarkerTrial, MarkerError> {
    // the library indexes slices from header fields; a malformed file must not panic here
    let parsed = std::panic::catch_unwind(|| {
        c3dio::C3d::from_bytes(bytes).map_err(|e| MarkerError::C3d(format!("{e:?}")))
    })
    .map_err(|_| MarkerError::C3d("malformed file (the parser gave up)".into()))??;
    let p = &parsed.points;
    let units: String = p.units.iter().collect();
    let scale = mm_per_unit(units.trim_matches(char::from(0)))?;
    let rate_hz = check_rate(f64::from(p.frame_rate))?;
    let (frames, markers) = (p.rows(), p.cols());
    let labels: Vec<String> = (0..markers)
        .map(|j| {
            p.labels
                .get(j)
                .map_or_else(|| format!("POINT{}", j + 1), |l| l.trim().to_string())
        })
        .collect();
    let mut points = Vec::with_capacity(frames * markers);
    for i in 0..frames {
        for j in 0..markers {
            let m = &p[(i, j)];
            let v = Vector3::new(m[0], m[1], m[2]).map(f64::from) * scale;
            let missing = m.residual < 0.0 || !v.iter().all(|c| c.is_finite());
            points.push(if missing {
                Vector3::repeat(f64::NAN)
            } else {
                v
            });
        }
    }
    Ok(MarkerTrial {
        rate_hz,
        labels,
        points,
    })
}

fn parse_value(field: &str) -> Option<f64> {
    let f = field.trim();
    if f.is_empty() || f.eq_ignore_ascii_case("nan") {
        return Some(f64::NAN);
    }
    f.parse().ok()
}

/// Reads a TRC file.
///
/// # Errors
///
/// [`MarkerError::Parse`] with the line, [`MarkerError::Units`], [`MarkerError::Rate`].
pub fn read_trc(text: &str) -> Result<MarkerTrial, MarkerError> {
    let bad = |line: usize, message: &str| MarkerError::Parse {
        format: "TRC",
        line,
        message: message.to_string(),
    };
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(bad(1, "not a TRC file (no PathFileType line)"));
    }
    // some writers pad the header with extra tabs: its fields never contain blanks
    let keys: Vec<&str> = lines[1].split_whitespace().collect();
    let values: Vec<&str> = lines[2].split_whitespace().collect();
    let field = |name: &str| {
        keys.iter()
            .position(|k| *k == name)
            .and_then(|i| values.get(i))
            .copied()
            .ok_or_else(|| bad(3, &format!("no {name} field")))
    };
    let rate_hz: f64 = field("DataRate")?
        .parse()
        .map_err(|_| bad(3, "bad DataRate"))?;
    let rate_hz = check_rate(rate_hz)?;
    let scale = mm_per_unit(field("Units")?)?;
    let n_markers: usize = field("NumMarkers")?
        .parse()
        .map_err(|_| bad(3, "bad NumMarkers"))?;
    let labels: Vec<String> = lines[3]
        .split('\t')
        .skip(2)
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect();
    if labels.len() != n_markers {
        return Err(bad(
            4,
            &format!("{} labels, NumMarkers says {n_markers}", labels.len()),
        ));
    }
    let mut points = Vec::new();
    for (i, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() > 2 + 3 * n_markers + 1 {
            return Err(bad(i + 1, "more fields than markers"));
        }
        for j in 0..n_markers {
            let mut v = Vector3::repeat(f64::NAN);
            for c in 0..3 {
                let f = fields.get(2 + 3 * j + c).copied().unwrap_or("");
                v[c] = parse_value(f).ok_or_else(|| bad(i + 1, &format!("bad number {f:?}")))?;
            }
            if v.iter().any(|c| c.is_nan()) {
                v = Vector3::repeat(f64::NAN);
            }
            points.push(v * scale);
        }
    }
    Ok(MarkerTrial {
        rate_hz,
        labels,
        points,
    })
}

/// Reads a CSV table `time_s,NAME_x,NAME_y,NAME_z,…` (mm). Without a leading time column
/// `rate_hz` is required; with one, the rate is `1 / (mean time step)`.
///
/// # Errors
///
/// [`MarkerError::Parse`] with the line, [`MarkerError::Rate`].
pub fn read_csv(text: &str, rate_hz: Option<f64>) -> Result<MarkerTrial, MarkerError> {
    let bad = |line: usize, message: &str| MarkerError::Parse {
        format: "CSV",
        line,
        message: message.to_string(),
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| bad(1, "empty file"))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let timed = columns
        .first()
        .is_some_and(|c| c.eq_ignore_ascii_case("time_s") || c.eq_ignore_ascii_case("time"));
    let coords = &columns[usize::from(timed)..];
    if coords.is_empty() || !coords.len().is_multiple_of(3) {
        return Err(bad(1, "coordinate columns must come in x, y, z triplets"));
    }
    let mut labels = Vec::new();
    for triplet in coords.chunks(3) {
        let mut name = None;
        for (c, axis) in triplet.iter().zip(["x", "y", "z"]) {
            let n = c
                .len()
                .checked_sub(2)
                .filter(|&k| c.is_char_boundary(k))
                .map(|k| (&c[..k], &c[k..]))
                .filter(|(_, s)| s.eq_ignore_ascii_case(&format!("_{axis}")))
                .map(|(n, _)| n)
                .ok_or_else(|| bad(1, &format!("column {c:?} is not NAME_{axis}")))?;
            if name.is_some_and(|m| m != n) {
                return Err(bad(1, &format!("column {c:?} breaks the triplet")));
            }
            name = Some(n);
        }
        labels.push(name.unwrap_or_default().to_string());
    }
    let (mut points, mut times) = (Vec::new(), Vec::new());
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != columns.len() {
            return Err(bad(
                i + 1,
                &format!("{} fields, header has {}", fields.len(), columns.len()),
            ));
        }
        let values = fields
            .iter()
            .map(|f| parse_value(f).ok_or_else(|| bad(i + 1, &format!("bad number {f:?}"))))
            .collect::<Result<Vec<f64>, _>>()?;
        if timed {
            times.push(values[0]);
        }
        for c in values[usize::from(timed)..].chunks(3) {
            let v = Vector3::new(c[0], c[1], c[2]);
            points.push(if v.iter().any(|x| x.is_nan()) {
                Vector3::repeat(f64::NAN)
            } else {
                v
            });
        }
    }
    let rate_hz = match (rate_hz, times.as_slice()) {
        (Some(r), _) => r,
        (None, [first, .., last]) => (times.len() - 1) as f64 / (last - first),
        (None, _) => f64::NAN,
    };
    Ok(MarkerTrial {
        rate_hz: check_rate(rate_hz)?,
        labels,
        points,
    })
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
        let mut s = String::from(RELATIVE_CSV_HEADER);
        s.push('\n');
        for r in &self.rows {
            s.push_str(&format!(
                "{},{:.5},{},{},{:.6},{:.6}\n",
                r.frame,
                r.time_s,
                u8::from(r.valid),
                dual_angle_cells(r.angles_deg, r.displacements_mm),
                r.shank_rms_mm,
                r.foot_rms_mm
            ));
        }
        s
    }
}

/// Per-frame rigid fits of a cluster to its reference configuration.
struct ClusterFits {
    poses: Vec<Option<Isometry3<f64>>>,
    rms: Vec<f64>,
}

fn fit_cluster(
    trial: &MarkerTrial,
    columns: &[usize],
    reference_frame: usize,
    estimator: &Estimator,
) -> Result<ClusterFits, MarkerError> {
    let frames = trial.frames();
    let reference: Vec<Vector3<f64>> = columns
        .iter()
        .map(|&j| trial.point(reference_frame, j))
        .collect();
    let current: Vec<Vector3<f64>> = (0..frames)
        .flat_map(|i| columns.iter().map(move |&j| (i, j)))
        .map(|(i, j)| trial.point(i, j))
        .collect();
    let mut fits = ClusterFits {
        poses: vec![None; frames],
        rms: vec![f64::NAN; frames],
    };
    estimator.fit_frames(&reference, &current, |i, fit| {
        if fit.status.is_valid() {
            fits.poses[i] = Some(Isometry3::from_parts(
                Translation3::from(fit.translation),
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                    fit.rotation,
                )),
            ));
            fits.rms[i] = fit.rms;
        }
    })?;
    Ok(fits)
}

/// Dual Euler angles (`ZYX`, continuous over valid frames) of the foot relative to the
/// shank for every frame of `trial`, from the named shank and foot markers.
///
/// # Errors
///
/// [`MarkerError::UnknownMarker`], [`MarkerError::TooFewMarkers`],
/// [`MarkerError::NoReferenceFrame`], [`MarkerError::ReferenceOutOfRange`],
/// [`MarkerError::Fit`], [`MarkerError::Anatomy`], [`MarkerError::Extract`].
pub fn foot_relative_to_shank(
    trial: &MarkerTrial,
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
            .map(|n| {
                trial
                    .index(n)
                    .ok_or_else(|| MarkerError::UnknownMarker(n.to_string()))
            })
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
        .map(|n| {
            trial
                .index(n)
                .ok_or_else(|| MarkerError::UnknownMarker(n.to_string()))
        })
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
    let s_fit = fit_cluster(trial, &s_cols, reference_frame, &options.estimator)?;
    let f_fit = fit_cluster(trial, &f_cols, reference_frame, &options.estimator)?;
    let inverse = anatomical.inverse();
    let mut valid_frames = Vec::new();
    let (mut rotations, mut translations) = (Vec::new(), Vec::new());
    for i in 0..frames {
        if let (Some(s), Some(f)) = (s_fit.poses[i], f_fit.poses[i]) {
            let relative = inverse * s.inverse() * f * anatomical;
            valid_frames.push(i);
            rotations.push(*relative.rotation.to_rotation_matrix().matrix());
            translations.push(relative.translation.vector);
        }
    }
    let blank = DualEulerExtraction {
        angles: DualEulerAngles::from_parts(Sequence::ZYX, [0.0; 3], [0.0; 3]),
        conditioning: 0.0,
        locked: false,
        unrepresented: Vector3::zeros(),
    };
    let mut out = vec![blank; valid_frames.len()];
    extract_batch(
        Sequence::ZYX,
        &rotations,
        &translations,
        &ExtractOptions {
            continuous: true,
            ..ExtractOptions::default()
        },
        &mut out,
    )
    .map_err(|e| MarkerError::Extract(e.to_string()))?;
    let nan = [f64::NAN; 3];
    let mut rows: Vec<RelativeRow> = (0..frames)
        .map(|i| RelativeRow {
            frame: i,
            time_s: i as f64 / trial.rate_hz,
            valid: false,
            angles_deg: nan,
            displacements_mm: nan,
            shank_rms_mm: s_fit.rms[i],
            foot_rms_mm: f_fit.rms[i],
        })
        .collect();
    for (&i, e) in valid_frames.iter().zip(&out) {
        let r = &mut rows[i];
        r.valid = true;
        r.angles_deg = e.angles.angles().map(f64::to_degrees);
        r.displacements_mm = e.angles.displacements();
    }
    Ok(RelativeMotion {
        reference_frame,
        anatomical_frame: anatomical,
        rows,
    })
}
