//! The ankle study of the paper (Sections 3.2–4, Figs. 5–6, Appendix B): a simulated subject
//! measured through the Flock-of-Birds emulator, and the pipeline from capture files to the
//! dual Euler angles of the foot relative to the shank.
//!
//! # The simulated subject
//!
//! [`Subject::standard`] is a right leg lying horizontally in front of the transmitter (Flock
//! axes: x away from the transmitter, z down), the shank fixed and the ankle in its neutral
//! pose, with plausible anatomy in millimetres: the malleoli (MM, LM) 70 mm apart, the head of
//! the fibula (HF) and the tibial tuberosity (TT) about 370 mm proximal, four non-collinear
//! foot markers (heel, first and fifth metatarsal heads, dorsum) and three sensors: Bird 1 on
//! the anterior tibia, Bird 2 on the lateral heel, Bird 3 on a stylus whose tip is 150 mm from
//! its sensor.
//!
//! A study is recorded in one power-on of the emulator ([`record_study`]) as four sessions:
//!
//! * `digitise`: the foot at neutral with the stylus parked (the neutral window, where the poses
//!   of the shank and foot sensors are taken), then the stylus tip held on MM, LM, HF, TT and
//!   the four foot markers in turn while the stylus pivots about it in a cone of 20°;
//! * `trial1`–`trial3`: dorsiflexion–plantarflexion from maximum plantarflexion to maximum
//!   dorsiflexion and back ([`TrialScript`], about −25° … +15°), with the coupling the paper
//!   reports: the foot everts (rotation about y′ decreases) and rotates externally (rotation
//!   about x″ increases) as it dorsiflexes, with translations of a few millimetres.
//!
//! Each session's raw bytes are captured by the driver (format 2: `.bin` with its layout in
//! a header block, `.idx` with the records' receive times); a text
//! manifest `study.toml` names the captures, the side, the Birds and the sample windows of the
//! neutral pose and of each digitised point ([`Manifest`]). The captures in `data/ankle/` are
//! embedded in the library as the default study ([`StudyData::embedded`]), recorded with the
//! `resolution` noise ([`fob_driver::emulator::NoiseModel::resolution`]: the manual's figures,
//! the static accuracy as a fixed offset per sensor) and seed [`DEFAULT_SEED`].
//!
//! # The pipeline
//!
//! Pure functions: capture → sensor poses per measurement cycle ([`sensor_cycles`]) →
//! landmarks and foot markers by pivot calibration (B.1) and the neutral sensor poses
//! ([`calibrate`]) → shank anatomical frame (Section 3.3) → foot markers in shank coordinates
//! (B.2–B.5) → smoothing spline with GCV (Dohrmann et al. 1988) → closed-form fit of the foot
//! markers to their neutral configuration (Section 2.2, `conventions.md` §7) → continuous
//! dual Euler angles in the sequence z, y′, x″ ([`trial_angles`]); [`run_study`] does all and
//! [`StudyResult::to_csv`] writes the table that the figures (`figures.rs`) are drawn
//! from.
//!
//! Time is the sample index over the capture's measurement rate (the sidecar's `rate_hz`,
//! 103.3 Hz), counted from the first complete measurement cycle of the session.
//!
//! # Examples
//!
//! ```
//! use dualeuler_studies::ankle::{run_study, AnkleOptions, StudyData};
//!
//! let study = run_study(&StudyData::embedded()?, &AnkleOptions::default())?;
//! assert_eq!(study.trials.len(), 3);
//! // every trial dorsiflexes past +10° and plantarflexes past −20° (degrees)
//! for trial in &study.trials {
//!     let z: Vec<f64> = trial.rows.iter().map(|r| r.angles_deg[0]).collect();
//!     assert!(z.iter().cloned().fold(f64::MIN, f64::max) > 10.0);
//!     assert!(z.iter().cloned().fold(f64::MAX, f64::min) < -20.0);
//! }
//! # Ok::<(), dualeuler_studies::ankle::AnkleError>(())
//! ```

mod manifest;

use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use dualeuler_core::{DualEulerAngles, ExtractOptions, FitError, Sequence, compose};
use fob_driver::emulator::{Emulator, EmulatorConfig, MotionSource, NoiseModel, VirtualPort};
use fob_driver::{Flock, Options, RecordFormat, Replay};
use nalgebra::{
    Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector4,
};

use dualeuler::anatomy::{AnatomyError, FootMarkers, ShankLandmarks, Side, shank_frame};
use dualeuler::estimator::{Estimator, FitStatus};
use dualeuler::pipeline::{PipelineError, dual_euler_angles};
use dualeuler::pivot::{PivotCalibration, PivotError, PivotOptions, pivot_calibration};
use dualeuler::spline::{SmoothError, SplineOptions, smooth_trajectory};
use dualeuler::table::{csv_table, dual_angle_cells};

pub use manifest::{DigitisedPoint, MANIFEST_FORMAT, MANIFEST_VERSION, Manifest, Window};

/// The measurement rate of the emulated Flock, Hz (the paper's 103 Hz).
pub const RATE_HZ: f64 = 103.3;
/// The FBB address of the shank sensor.
pub const SHANK_BIRD: u8 = 1;
/// The FBB address of the foot sensor (lateral heel).
pub const FOOT_BIRD: u8 = 2;
/// The FBB address of the stylus sensor.
pub const STYLUS_BIRD: u8 = 3;
/// The emulator seed of the embedded captures.
pub const DEFAULT_SEED: u64 = 2002;
/// The names of the four shank landmarks, in the order of the manifest.
pub const LANDMARK_NAMES: [&str; 4] = ["MM", "LM", "HF", "TT"];
/// The names of the four foot markers of [`Subject::standard`].
pub const FOOT_MARKER_NAMES: [&str; 4] = ["HEEL", "MT1", "MT5", "DORSUM"];

const BAUD: u32 = 115_200;
/// Neutral window, then one slot per digitised point: pivoting, with margins cut off.
const NEUTRAL_CYCLES: usize = 52;
const SLOT_START: usize = 60;
const SLOT_CYCLES: usize = 160;
const PIVOT_MARGIN: usize = 8;
const PIVOT_CONE_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Why the ankle study failed.
#[derive(Debug, thiserror::Error)]
pub enum AnkleError {
    /// Reading, decoding or recording a capture (the driver's error).
    #[error("capture: {0}")]
    Capture(#[from] fob_driver::Error),
    /// Reading or writing a study file.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        #[source]
        error: std::io::Error,
    },
    /// The manifest `study.toml` is malformed (or could not be written).
    #[error("study manifest line {line}: {message}")]
    Manifest {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A capture did not decode cleanly (truncated, framing errors or dropped bytes).
    #[error("session {session}: {message}")]
    BadSession {
        /// The session (capture stem).
        session: String,
        /// What is wrong.
        message: String,
    },
    /// A manifest window lies beyond the session's cycles.
    #[error("window of {point} ends at cycle {end}, but the session has {cycles} cycles")]
    WindowOutOfRange {
        /// The point (or `neutral`).
        point: String,
        /// Its end cycle.
        end: usize,
        /// The cycles the session has.
        cycles: usize,
    },
    /// The pivot calibration of a digitised point failed.
    #[error("pivot calibration of {point}: {error}")]
    Pivot {
        /// The point.
        point: String,
        /// Why.
        #[source]
        error: PivotError,
    },
    /// The shank frame or the sensor-to-segment chain failed.
    #[error("anatomy: {0}")]
    Anatomy(#[from] AnatomyError),
    /// Smoothing a foot-marker trajectory failed.
    #[error("smoothing {trial}: {error}")]
    Smooth {
        /// The trial.
        trial: String,
        /// Why.
        #[source]
        error: SmoothError,
    },
    /// The foot markers cannot be fitted.
    #[error("fit: {0}")]
    Fit(#[from] FitError),
    /// Frames of a trial could not be fitted (status other than valid).
    #[error("{trial}: {count} frames could not be fitted")]
    InvalidFrames {
        /// The trial.
        trial: String,
        /// How many.
        count: usize,
    },
    /// The paper's SQP estimator failed or did not converge on a frame.
    #[error("{trial} frame {frame}: paper estimator: {message}")]
    Sqp {
        /// The trial.
        trial: String,
        /// The frame.
        frame: usize,
        /// Why.
        message: String,
    },
    /// The dual Euler extraction failed.
    #[error("dual Euler extraction: {0}")]
    Extract(String),
}

// ---------------------------------------------------------------------------------------------
// The simulated subject and its motion
// ---------------------------------------------------------------------------------------------

/// A simulated subject at the neutral pose, all positions in transmitter coordinates (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct Subject {
    /// The leg.
    pub side: Side,
    /// MM, LM, HF, TT.
    pub landmarks: ShankLandmarks,
    /// The foot markers, named ([`FOOT_MARKER_NAMES`] for the standard subject).
    pub foot_markers: Vec<(String, Point3<f64>)>,
    /// The shank sensor's pose (fixed: the shank does not move).
    pub shank_sensor: Isometry3<f64>,
    /// The foot sensor's pose at neutral.
    pub foot_sensor: Isometry3<f64>,
    /// The stylus tip in the stylus sensor's frame (sensor origin → tip).
    pub stylus_tip: Vector3<f64>,
    /// Where the stylus lies when not in use.
    pub stylus_parked: Isometry3<f64>,
}

impl Subject {
    /// The standard right-leg subject described in the [module docs](self).
    #[must_use]
    pub fn standard() -> Self {
        // Shank axes in transmitter axes: X distal = +y_T, Y anterior = up = −z_T,
        // Z lateral (subject's right) = X × Y = −x_T.
        let axes = Matrix3::new(0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
        let origin = Vector3::new(300.0, 120.0, 40.0);
        let at = |x: f64, y: f64, z: f64| Point3::from(origin + axes * Vector3::new(x, y, z));
        let landmarks = ShankLandmarks {
            mm: at(-6.0, 9.0, -35.0),
            lm: at(6.0, -9.0, 35.0),
            hf: at(-372.0, -22.0, 38.0),
            tt: at(-355.0, 34.0, 4.0),
        };
        let foot_markers = [
            (62.0, -58.0, 6.0),
            (38.0, 148.0, -34.0),
            (52.0, 128.0, 41.0),
            (8.0, 72.0, 2.0),
        ]
        .iter()
        .zip(FOOT_MARKER_NAMES)
        .map(|(&(x, y, z), name)| (name.to_string(), at(x, y, z)))
        .collect();
        let rotation = |a: f64, b: f64, c: f64| {
            UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(axes))
                * UnitQuaternion::from_euler_angles(a, b, c)
        };
        let pose = |p: Point3<f64>, q: UnitQuaternion<f64>| {
            Isometry3::from_parts(Translation3::from(p.coords), q)
        };
        Self {
            side: Side::Right,
            landmarks,
            foot_markers,
            shank_sensor: pose(at(-180.0, 46.0, 6.0), rotation(0.1, -0.2, 0.3)),
            foot_sensor: pose(at(42.0, -32.0, 46.0), rotation(-0.3, 0.15, 1.1)),
            stylus_tip: Vector3::new(0.0, 0.0, 150.0),
            stylus_parked: pose(
                Point3::new(250.0, -150.0, -120.0),
                UnitQuaternion::identity(),
            ),
        }
    }

    /// The true shank anatomical frame (Section 3.3) in transmitter coordinates.
    ///
    /// # Errors
    ///
    /// [`AnkleError::Anatomy`] if the landmarks do not define a frame for [`Subject::side`].
    pub fn shank_frame(&self) -> Result<Isometry3<f64>, AnkleError> {
        Ok(shank_frame(&self.landmarks, self.side)?)
    }

    /// The points digitised in the `digitise` session, in order: the four landmarks, then the
    /// foot markers.
    #[must_use]
    pub fn digitised_points(&self) -> Vec<(String, Point3<f64>)> {
        let l = &self.landmarks;
        LANDMARK_NAMES
            .iter()
            .map(|n| n.to_string())
            .zip([l.mm, l.lm, l.hf, l.tt])
            .chain(self.foot_markers.iter().cloned())
            .collect()
    }
}

/// One scripted dorsiflexion–plantarflexion trial: the true dual Euler angles (sequence
/// z, y′, x″) of the foot relative to the shank as functions of time.
///
/// The rotation about z runs from `plantar_deg` up to `dorsal_deg` and back,
/// `θz = p + (d − p)(1 − cos 2πs)/2`, `s` the fraction of `duration_s`, with `hold_s` at
/// maximum plantarflexion before and after. The other five follow `θz` (degrees, mm), with
/// `g = coupling_gain` and `u = θz + 25°`:
///
/// * rotation about y′ (inversion > 0): `4 − 0.22 g u` — eversion grows with dorsiflexion;
/// * rotation about x″ (external > 0): `−3 + g (0.2 u + 0.002 u²)` — so does external rotation;
/// * translation along z (lateral shift): `1 + 0.05 g θz`;
/// * along y′ (anterior drawer): `−0.08 g θz + 0.002 θz²`;
/// * along x″ (distraction): `0.5 − 0.0015 g θz²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialScript {
    /// Maximum plantarflexion, degrees (negative).
    pub plantar_deg: f64,
    /// Maximum dorsiflexion, degrees.
    pub dorsal_deg: f64,
    /// Duration of the movement, s.
    pub duration_s: f64,
    /// Rest at maximum plantarflexion before and after the movement, s.
    pub hold_s: f64,
    /// Gain of the coupling, about 1.
    pub coupling_gain: f64,
}

impl TrialScript {
    /// The three trials of the embedded study.
    #[must_use]
    pub fn standard() -> [TrialScript; 3] {
        let t = |plantar_deg, dorsal_deg, duration_s, coupling_gain| TrialScript {
            plantar_deg,
            dorsal_deg,
            duration_s,
            hold_s: 0.3,
            coupling_gain,
        };
        [
            t(-25.0, 15.0, 2.6, 1.0),
            t(-27.0, 13.5, 2.9, 0.95),
            t(-23.0, 16.0, 2.4, 1.05),
        ]
    }

    /// The number of measurement cycles recorded for the trial at `rate_hz`.
    #[must_use]
    pub fn cycles(&self, rate_hz: f64) -> usize {
        ((self.duration_s + 2.0 * self.hold_s) * rate_hz).ceil() as usize
    }

    /// The true dual Euler angles at `t_s` seconds (radians, mm; sequence `ZYX`).
    #[must_use]
    pub fn truth(&self, t_s: f64) -> DualEulerAngles<f64> {
        let s = ((t_s - self.hold_s) / self.duration_s).clamp(0.0, 1.0);
        let (p, d, g) = (self.plantar_deg, self.dorsal_deg, self.coupling_gain);
        let z = p + (d - p) * (1.0 - (std::f64::consts::TAU * s).cos()) / 2.0;
        let u = z + 25.0;
        let y = 4.0 - 0.22 * g * u;
        let x = -3.0 + g * (0.2 * u + 0.002 * u * u);
        DualEulerAngles::from_parts(
            Sequence::ZYX,
            [z.to_radians(), y.to_radians(), x.to_radians()],
            [
                1.0 + 0.05 * g * z,
                -0.08 * g * z + 0.002 * z * z,
                0.5 - 0.0015 * g * z * z,
            ],
        )
    }
}

/// The session being recorded, shared by the recorder and the motion source.
#[derive(Debug, Clone, Copy)]
enum Phase {
    Digitise,
    Trial(TrialScript),
}

#[derive(Debug)]
struct PhaseState {
    phase: Phase,
    /// The emulator cycle of the session's first measurement.
    start: Option<u64>,
}

/// The motion of the three sensors during a study.
#[derive(Debug)]
struct StudyMotion {
    subject: Subject,
    /// The true shank frame at neutral (the foot frame coincides with it at neutral).
    shank: Isometry3<f64>,
    /// The foot sensor in the foot frame.
    foot_sensor_in_foot: Isometry3<f64>,
    state: Arc<Mutex<PhaseState>>,
}

impl StudyMotion {
    fn stylus(&self, k: usize) -> Isometry3<f64> {
        let points = self.subject.digitised_points();
        if k < SLOT_START {
            return self.subject.stylus_parked;
        }
        let slot = (k - SLOT_START) / SLOT_CYCLES;
        let Some((_, point)) = points.get(slot) else {
            return self.subject.stylus_parked;
        };
        // a cone of PIVOT_CONE_RAD about a slightly tilted base, one and a half turns
        let within = ((k - SLOT_START) % SLOT_CYCLES) as f64 / SLOT_CYCLES as f64;
        let phase = 3.0 * std::f64::consts::PI * within;
        let tilt = 0.15 * slot as f64 - 0.5;
        let r = UnitQuaternion::from_euler_angles(
            PIVOT_CONE_RAD * phase.sin(),
            PIVOT_CONE_RAD * phase.cos(),
            tilt + 0.3 * phase.sin(),
        );
        // the tip stays on the point: p = L − R t
        Isometry3::from_parts(
            Translation3::from(point.coords - r * self.subject.stylus_tip),
            r,
        )
    }
}

impl MotionSource for StudyMotion {
    fn pose(&mut self, bird: u8, cycle: u64, _: Duration) -> Isometry3<f64> {
        let (phase, k) = {
            let mut s = self.state.lock().unwrap_or_else(PoisonError::into_inner);
            let start = *s.start.get_or_insert(cycle);
            (s.phase, cycle.saturating_sub(start) as usize)
        };
        match (bird, phase) {
            (SHANK_BIRD, _) => self.subject.shank_sensor,
            (FOOT_BIRD, Phase::Digitise) => self.subject.foot_sensor,
            (FOOT_BIRD, Phase::Trial(script)) => {
                let relative = compose_truth(&script.truth(k as f64 / RATE_HZ));
                self.shank * relative * self.foot_sensor_in_foot
            }
            (_, Phase::Digitise) => self.stylus(k),
            (_, Phase::Trial(_)) => self.subject.stylus_parked,
        }
    }
}

/// The pose of the foot frame in the shank frame for dual Euler angles.
#[must_use]
pub fn compose_truth(angles: &DualEulerAngles<f64>) -> Isometry3<f64> {
    compose(angles.sequence, angles.angles(), angles.displacements()).to_isometry()
}

/// The manifest of a study recorded by [`record_study`] with `trials` trials.
#[must_use]
pub fn recorded_manifest(subject: &Subject, trials: usize) -> Manifest {
    let points = subject
        .digitised_points()
        .iter()
        .enumerate()
        .map(|(i, (name, _))| DigitisedPoint {
            name: name.clone(),
            landmark: i < LANDMARK_NAMES.len(),
            window: Window {
                start: SLOT_START + i * SLOT_CYCLES + PIVOT_MARGIN,
                end: SLOT_START + (i + 1) * SLOT_CYCLES - PIVOT_MARGIN,
            },
        })
        .collect();
    Manifest {
        side: subject.side,
        birds: [SHANK_BIRD, FOOT_BIRD, STYLUS_BIRD],
        digitise: "digitise".into(),
        neutral: Window {
            start: 0,
            end: NEUTRAL_CYCLES,
        },
        points,
        trials: (1..=trials)
            .map(|t| (format!("trial{t}"), format!("trial{t}")))
            .collect(),
    }
}

/// Records a study into `dir` (created if missing): `digitise.bin`, `trial1.bin`, … with
/// their `.idx` indexes and the manifest `study.toml`, in one power-on of an emulated
/// three-Bird flock (POSITION/QUATERNION records, group mode, 115 200 baud) on a virtual
/// clock, so the files depend only on the arguments.
///
/// # Errors
///
/// [`AnkleError::Capture`] from the driver or the emulator, [`AnkleError::Io`] writing the
/// manifest, [`AnkleError::Anatomy`] for a subject without a shank frame.
pub fn record_study(
    dir: &Path,
    subject: &Subject,
    trials: &[TrialScript],
    noise: NoiseModel,
    seed: u64,
) -> Result<(), AnkleError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |error| AnkleError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let shank = subject.shank_frame()?;
    let state = Arc::new(Mutex::new(PhaseState {
        phase: Phase::Digitise,
        start: None,
    }));
    let motion = StudyMotion {
        subject: subject.clone(),
        shank,
        foot_sensor_in_foot: shank.inverse() * subject.foot_sensor,
        state: Arc::clone(&state),
    };
    let mut config = EmulatorConfig::flock(3);
    config.noise = noise;
    config.seed = seed;
    config.baud = BAUD;
    let port = VirtualPort::new(Emulator::new(config, Box::new(motion))?);
    let mut flock = Flock::new(port, Options::default());
    flock.identify()?;
    flock.auto_configure(3)?;
    for bird in [SHANK_BIRD, FOOT_BIRD, STYLUS_BIRD] {
        flock.set_format(bird, RecordFormat::PositionQuaternion)?;
    }
    flock.set_group_mode(true)?;
    let digitise_cycles = SLOT_START + subject.digitised_points().len() * SLOT_CYCLES;
    let mut sessions = vec![("digitise".to_string(), Phase::Digitise, digitise_cycles)];
    for (i, t) in trials.iter().enumerate() {
        sessions.push((
            format!("trial{}", i + 1),
            Phase::Trial(*t),
            t.cycles(RATE_HZ),
        ));
    }
    for (stem, phase, cycles) in sessions {
        {
            let mut s = state.lock().unwrap_or_else(PoisonError::into_inner);
            *s = PhaseState { phase, start: None };
        }
        flock.start_capture(dir.join(format!("{stem}.bin")), BAUD, RATE_HZ)?;
        for item in flock.stream()?.take(3 * cycles) {
            item?;
        }
        flock.stop()?;
        flock.finish_capture()?;
    }
    let manifest = dir.join("study.toml");
    let text = recorded_manifest(subject, trials.len())
        .to_toml()
        .map_err(|e| AnkleError::Manifest {
            line: 1,
            message: e.to_string(),
        })?;
    std::fs::write(&manifest, text).map_err(io(&manifest))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Study files
// ---------------------------------------------------------------------------------------------

/// A study: its manifest and the captures it names.
#[derive(Debug, Clone)]
pub struct StudyData {
    /// The manifest.
    pub manifest: Manifest,
    /// The digitising session.
    pub digitise: Replay,
    /// The trials, in manifest order.
    pub trials: Vec<Replay>,
}

macro_rules! embedded_capture {
    ($stem:literal) => {
        (
            $stem,
            include_bytes!(concat!("../../data/ankle/", $stem, ".bin")).as_slice(),
            include_bytes!(concat!("../../data/ankle/", $stem, ".idx")).as_slice(),
        )
    };
}

/// The embedded default study (the captures in `data/ankle/`).
const EMBEDDED: [(&str, &[u8], &[u8]); 4] = [
    embedded_capture!("digitise"),
    embedded_capture!("trial1"),
    embedded_capture!("trial2"),
    embedded_capture!("trial3"),
];
const EMBEDDED_MANIFEST: &str = include_str!("../../data/ankle/study.toml");

impl StudyData {
    /// The embedded default study, recorded by [`record_study`] from [`Subject::standard`],
    /// [`TrialScript::standard`], the `resolution` noise and seed [`DEFAULT_SEED`].
    ///
    /// # Errors
    ///
    /// Only if the embedded files are inconsistent (a bug).
    pub fn embedded() -> Result<Self, AnkleError> {
        Self::from_sources(EMBEDDED_MANIFEST, |stem| {
            EMBEDDED
                .iter()
                .find(|(s, _, _)| *s == stem)
                .map(|(_, bin, idx)| (bin.to_vec(), Some(idx.to_vec())))
                .ok_or_else(|| AnkleError::BadSession {
                    session: stem.to_string(),
                    message: "not among the embedded captures".into(),
                })
        })
    }

    /// Reads `dir/study.toml` and the captures it names (`stem.bin` and, if present,
    /// `stem.idx`; the study does not use receive times, so a missing index costs nothing).
    ///
    /// # Errors
    ///
    /// [`AnkleError::Io`], [`AnkleError::Manifest`], [`AnkleError::Capture`].
    pub fn open(dir: &Path) -> Result<Self, AnkleError> {
        let read = |path: std::path::PathBuf| {
            std::fs::read(&path).map_err(|error| AnkleError::Io {
                path: path.display().to_string(),
                error,
            })
        };
        let manifest = String::from_utf8_lossy(&read(dir.join("study.toml"))?).into_owned();
        Self::from_sources(&manifest, |stem| {
            let bin = read(dir.join(format!("{stem}.bin")))?;
            let idx = dir.join(format!("{stem}.idx"));
            let idx = if idx.exists() { Some(read(idx)?) } else { None };
            Ok((bin, idx))
        })
    }

    fn from_sources(
        manifest: &str,
        mut load: impl FnMut(&str) -> Result<(Vec<u8>, Option<Vec<u8>>), AnkleError>,
    ) -> Result<Self, AnkleError> {
        let manifest = Manifest::parse(manifest)?;
        let mut replay = |stem: &str| -> Result<Replay, AnkleError> {
            let (bin, idx) = load(stem)?;
            Ok(Replay::from_capture(bin, idx.as_deref())?)
        };
        let digitise = replay(&manifest.digitise)?;
        let trials = manifest
            .trials
            .iter()
            .map(|(_, stem)| replay(stem))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            manifest,
            digitise,
            trials,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The pipeline
// ---------------------------------------------------------------------------------------------

/// The poses of the three sensors (shank, foot, stylus) per measurement cycle of a session.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorCycles {
    /// Measurement rate, Hz (from the capture's sidecar).
    pub rate_hz: f64,
    /// Per cycle: shank, foot and stylus sensor poses (transmitter frame, mm).
    pub poses: Vec<[Isometry3<f64>; 3]>,
    /// The capture was cut short; `poses` holds its complete cycles.
    pub truncated: bool,
}

/// Decodes a session into complete measurement cycles of the three `birds` (shank, foot,
/// stylus). A cycle starts at each record of the shank Bird.
///
/// # Errors
///
/// [`AnkleError::BadSession`] when the capture has framing errors or dropped bytes (other than
/// the cut record at the end of a truncated capture), or a cycle misses a Bird or an
/// orientation.
pub fn sensor_cycles(
    session: &str,
    replay: &Replay,
    birds: [u8; 3],
) -> Result<SensorCycles, AnkleError> {
    let bad = |message: String| AnkleError::BadSession {
        session: session.to_string(),
        message,
    };
    let out = replay.decode(Options::default());
    if let Some((at, e)) = out.errors.first() {
        return Err(bad(format!("framing error before record {at}: {e}")));
    }
    // a truncated capture (a session cut short) replays to its last complete record; any
    // other dropped byte is corruption
    let cut = if out.summary.truncated {
        out.summary.trailing_bytes
    } else {
        0
    };
    if out.summary.stats.dropped_bytes as usize > cut {
        return Err(bad(format!(
            "{} bytes dropped",
            out.summary.stats.dropped_bytes
        )));
    }
    let mut poses = Vec::new();
    let mut current: [Option<Isometry3<f64>>; 3] = [None; 3];
    let flush = |c: &mut [Option<Isometry3<f64>>; 3], poses: &mut Vec<_>, last: bool| {
        match *c {
            [Some(a), Some(b), Some(s)] => poses.push([a, b, s]),
            [None, None, None] => {}
            _ if last => {} // the stop command may cut the final cycle
            _ => return Err(bad(format!("cycle {} misses a Bird", poses.len()))),
        }
        *c = [None; 3];
        Ok(())
    };
    for r in &out.records {
        let Some(slot) = birds.iter().position(|&b| b == r.record.bird) else {
            continue;
        };
        let (Some(p), Some(q)) = (r.record.position, r.record.orientation) else {
            return Err(bad(format!("Bird {} sends no pose", r.record.bird)));
        };
        if slot == 0 {
            flush(&mut current, &mut poses, false)?;
        }
        current[slot] = Some(Isometry3::from_parts(Translation3::from(p), q));
    }
    flush(&mut current, &mut poses, true)?;
    Ok(SensorCycles {
        rate_hz: replay.header().rate_hz,
        poses,
        truncated: out.summary.truncated,
    })
}

/// The mean of poses: arithmetic mean of the positions, normalised sign-aligned mean of the
/// quaternions (exact for equal rotations, second-order accurate for a tight cluster).
fn mean_pose(poses: impl Iterator<Item = Isometry3<f64>> + Clone) -> Isometry3<f64> {
    let n = poses.clone().count().max(1) as f64;
    let first = poses.clone().next().map(|p| p.rotation).unwrap_or_default();
    let (mut t, mut q) = (Vector3::zeros(), Vector4::zeros());
    for p in poses {
        t += p.translation.vector;
        let c = p.rotation.coords;
        q += if c.dot(&first.coords) < 0.0 { -c } else { c };
    }
    Isometry3::from_parts(
        Translation3::from(t / n),
        UnitQuaternion::from_quaternion(Quaternion::from(q / n)),
    )
}

/// What the digitising session gives: landmarks, foot markers, the shank frame and the
/// sensor-to-segment chain of Appendix B.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The leg.
    pub side: Side,
    /// Pivot calibration of each digitised point, in manifest order.
    pub pivots: Vec<(DigitisedPoint, PivotCalibration)>,
    /// The four landmarks (transmitter frame).
    pub landmarks: ShankLandmarks,
    /// The shank anatomical frame at neutral (transmitter frame).
    pub shank_frame: Isometry3<f64>,
    /// The foot-marker names, in the order of [`FootMarkers::markers_in_foot`].
    pub marker_names: Vec<String>,
    /// B.2–B.5.
    pub chain: FootMarkers,
}

fn window<'a>(
    cycles: &'a SensorCycles,
    point: &str,
    w: Window,
) -> Result<&'a [[Isometry3<f64>; 3]], AnkleError> {
    cycles
        .poses
        .get(w.start..w.end)
        .ok_or_else(|| AnkleError::WindowOutOfRange {
            point: point.to_string(),
            end: w.end,
            cycles: cycles.poses.len(),
        })
}

/// Pivot calibration of every digitised point (B.1), the shank frame (Section 3.3) from the
/// landmarks, and the chain B.2–B.5 from the mean sensor poses of the neutral window.
///
/// # Errors
///
/// [`AnkleError::WindowOutOfRange`], [`AnkleError::Pivot`], [`AnkleError::Anatomy`].
pub fn calibrate(
    manifest: &Manifest,
    digitise: &SensorCycles,
    pivot: &PivotOptions,
) -> Result<Calibration, AnkleError> {
    let neutral = window(digitise, "neutral", manifest.neutral)?;
    let shank_sensor = mean_pose(neutral.iter().map(|c| c[0]));
    let foot_sensor = mean_pose(neutral.iter().map(|c| c[1]));
    let mut pivots = Vec::new();
    for p in &manifest.points {
        let stylus: Vec<Isometry3<f64>> = window(digitise, &p.name, p.window)?
            .iter()
            .map(|c| c[2])
            .collect();
        let cal = pivot_calibration(&stylus, pivot).map_err(|error| AnkleError::Pivot {
            point: p.name.clone(),
            error,
        })?;
        pivots.push((p.clone(), cal));
    }
    let landmark = |name: &str| {
        pivots
            .iter()
            .find(|(p, _)| p.landmark && p.name == name)
            .map(|(_, c)| c.landmark)
            .unwrap_or_else(|| Point3::new(f64::NAN, f64::NAN, f64::NAN))
    };
    let landmarks = ShankLandmarks {
        mm: landmark("MM"),
        lm: landmark("LM"),
        hf: landmark("HF"),
        tt: landmark("TT"),
    };
    let frame = shank_frame(&landmarks, manifest.side)?;
    let (marker_names, markers): (Vec<String>, Vec<Point3<f64>>) = pivots
        .iter()
        .filter(|(p, _)| !p.landmark)
        .map(|(p, c)| (p.name.clone(), c.landmark))
        .unzip();
    let chain = FootMarkers::from_neutral(&frame, &shank_sensor, &foot_sensor, &markers)?;
    Ok(Calibration {
        side: manifest.side,
        pivots,
        landmarks,
        shank_frame: frame,
        marker_names,
        chain,
    })
}

/// Options of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnkleOptions {
    /// The estimator of the foot markers' motion (conventions §7), with its fit options.
    /// Default: the closed form.
    pub estimator: Estimator,
    /// Smoothing of the foot-marker coordinates before the fit (the paper's GCV spline by
    /// default); `None` fits the raw coordinates.
    pub smoothing: Option<SplineOptions>,
    /// Pivot calibration options.
    pub pivot: PivotOptions,
}

impl Default for AnkleOptions {
    fn default() -> Self {
        Self {
            estimator: Estimator::default(),
            smoothing: Some(SplineOptions::default()),
            pivot: PivotOptions::default(),
        }
    }
}

/// One row of the result: a frame of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleRow {
    /// Time since the first cycle, s.
    pub time_s: f64,
    /// Rotations about z, y′, x″ in degrees: dorsiflexion (+) / plantarflexion,
    /// inversion (+) / eversion, external (+) / internal rotation.
    pub angles_deg: [f64; 3],
    /// Translations along z, y′, x″ in mm: lateral shift, anterior drawer, distraction (right
    /// leg; the left leg's are the opposites, see [`dualeuler::anatomy`]).
    pub displacements_mm: [f64; 3],
    /// RMS residual of the marker fit, mm.
    pub fit_rms_mm: f64,
}

/// The dual Euler angles of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialAngles {
    /// The trial's name.
    pub name: String,
    /// One row per measurement cycle.
    pub rows: Vec<AngleRow>,
}

/// Dual Euler angles (`ZYX`, continuous) of the foot relative to the shank for every cycle of
/// a trial: B.3–B.5 → smoothing → [`AnkleOptions::estimator`]'s fit → extraction
/// ([`dual_euler_angles`]).
///
/// # Errors
///
/// [`AnkleError::Anatomy`], [`AnkleError::Smooth`], [`AnkleError::Fit`],
/// [`AnkleError::InvalidFrames`], [`AnkleError::Sqp`] (the paper's estimator did not converge
/// on a frame), [`AnkleError::Extract`].
pub fn trial_angles(
    name: &str,
    calibration: &Calibration,
    cycles: &SensorCycles,
    options: &AnkleOptions,
) -> Result<TrialAngles, AnkleError> {
    let shank: Vec<Isometry3<f64>> = cycles.poses.iter().map(|c| c[0]).collect();
    let foot: Vec<Isometry3<f64>> = cycles.poses.iter().map(|c| c[1]).collect();
    let tracked = calibration.chain.track(&shank, &foot)?;
    let frames = tracked.len();
    let m = calibration.chain.markers_in_foot().len();
    let time: Vec<f64> = (0..frames).map(|k| k as f64 / cycles.rate_hz).collect();
    // per marker trajectories, smoothed
    let mut current = vec![Vector3::zeros(); frames * m];
    for j in 0..m {
        let raw: Vec<Vector3<f64>> = tracked.iter().map(|f| f[j].coords).collect();
        let smoothed = match &options.smoothing {
            Some(o) => {
                smooth_trajectory(&time, &raw, o)
                    .map_err(|error| AnkleError::Smooth {
                        trial: name.to_string(),
                        error,
                    })?
                    .points
            }
            None => raw,
        };
        for (k, p) in smoothed.into_iter().enumerate() {
            current[k * m + j] = p;
        }
    }
    let reference: Vec<Vector3<f64>> = calibration
        .chain
        .markers_in_foot()
        .iter()
        .map(|p| p.coords)
        .collect();
    let mut rows = Vec::with_capacity(frames);
    // frames the closed form's checks reject, and the first the paper's estimator did not
    // converge on
    let (mut invalid, mut unconverged) = (0, None);
    dual_euler_angles(
        &reference,
        &current,
        Sequence::ZYX,
        &options.estimator,
        &ExtractOptions {
            continuous: true,
            ..ExtractOptions::default()
        },
        |k, fit, extraction| match extraction {
            Some(e) if fit.status.is_valid() => rows.push(AngleRow {
                time_s: time[k],
                angles_deg: e.angles.angles().map(f64::to_degrees),
                displacements_mm: e.angles.displacements(),
                fit_rms_mm: fit.rms,
            }),
            _ if matches!(
                fit.status,
                FitStatus::TooFewMarkers | FitStatus::Collinear | FitStatus::Degenerate
            ) =>
            {
                invalid += 1;
            }
            _ => {
                unconverged.get_or_insert((k, fit.status));
            }
        },
    )
    .map_err(|error| match error {
        PipelineError::Fit(e) => AnkleError::Fit(e),
        PipelineError::Extract(e) => AnkleError::Extract(e.to_string()),
        // the study passes no weights
        e @ PipelineError::WeightedPaper => AnkleError::Extract(e.to_string()),
    })?;
    if invalid > 0 {
        return Err(AnkleError::InvalidFrames {
            trial: name.to_string(),
            count: invalid,
        });
    }
    if let Some((frame, status)) = unconverged {
        return Err(AnkleError::Sqp {
            trial: name.to_string(),
            frame,
            message: format!("not converged: {status:?}"),
        });
    }
    Ok(TrialAngles {
        name: name.to_string(),
        rows,
    })
}

/// The result of a whole study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyResult {
    /// Landmarks, markers, shank frame.
    pub calibration: Calibration,
    /// The trials, in manifest order.
    pub trials: Vec<TrialAngles>,
}

/// The header of [`StudyResult::to_csv`].
pub const CSV_HEADER: &str =
    "trial,time_s,theta_z_deg,theta_y_deg,theta_x_deg,d_z_mm,d_y_mm,d_x_mm,fit_rms_mm";

impl StudyResult {
    /// The table of all trials: [`CSV_HEADER`], then one line per frame.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let rows = self.trials.iter().flat_map(|t| {
            t.rows.iter().map(|r| {
                format!(
                    "{},{:.5},{},{:.6}",
                    t.name,
                    r.time_s,
                    dual_angle_cells(r.angles_deg, r.displacements_mm),
                    r.fit_rms_mm
                )
            })
        });
        csv_table(CSV_HEADER, rows)
    }
}

/// The whole pipeline on a study.
///
/// # Errors
///
/// Those of [`sensor_cycles`], [`calibrate`] and [`trial_angles`].
pub fn run_study(data: &StudyData, options: &AnkleOptions) -> Result<StudyResult, AnkleError> {
    let m = &data.manifest;
    let digitise = sensor_cycles(&m.digitise, &data.digitise, m.birds)?;
    let calibration = calibrate(m, &digitise, &options.pivot)?;
    let trials = m
        .trials
        .iter()
        .zip(&data.trials)
        .map(|((name, stem), replay)| {
            let cycles = sensor_cycles(stem, replay, m.birds)?;
            trial_angles(name, &calibration, &cycles, options)
        })
        .collect::<Result<_, _>>()?;
    Ok(StudyResult {
        calibration,
        trials,
    })
}
