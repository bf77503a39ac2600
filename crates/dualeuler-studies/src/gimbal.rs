//! The gimbal accuracy test of Ying & Kim (2002), Section 3.1 and Table 1, reproduced in
//! software.
//!
//! # The gimbal
//!
//! Three nested square frames on a base (Fig. 2). Frame 1 turns on an axis fixed on the base,
//! frame 2 on an axis fixed on frame 1, frame 3 on an axis fixed on frame 2; each axis is a
//! thread of pitch [`PITCH_MM`] = 1.2 mm per turn, so turning a frame by φ also moves it
//! `φ / 2π · 1.2 mm` along its axis — a screw motion. At the initial position the three axes
//! are perpendicular and meet in one point; the fixed global frame G is defined by them there,
//! and the frame of frame 3 coincides with G. With the base axis as z, frame 1's axis as y′ and
//! frame 2's axis as x″, the pose of frame 3 in G is the paper's intrinsic z, y′, x″ sequence
//! (`ZYX`, conventions §4) of the three screws, so its dual Euler angles relative to the initial
//! pose are exactly the prescribed `(θᵢ, dᵢ)` of the frames.
//!
//! [`Gimbal::frame3_pose`] builds that pose as a chain of explicit screws (nalgebra isometries,
//! independent of [`dualeuler_core::compose`]), and [`Gimbal::sensor_pose`] puts the sensor on
//! frame 3 and the transmitter on the base, about 265 mm apart (Section 3.1).
//!
//! # The protocol ([`protocol`])
//!
//! Each frame −40° … 40° in 5° steps (17 angles), at the initial translations
//! 0, 1.2, …, 7.2 mm, i.e. after k = 0 … 6 whole turns of every frame. A step `(k, θ)` puts
//! each frame at the physical rotation `θᵢ + 2πk`, so its prescribed dual angle is
//! `θᵢ + ε · 1.2 mm · (k + θᵢ / 2π)` (rotation modulo a turn; the translation keeps the turns).
//!
//! The paper does not say how the frames are combined. It says "the three frames were rotated
//! about their own axes from −40° to 40°" and that the order of the rotations does not matter
//! because of the nesting — a remark that is only needed if all three frames are turned at each
//! step. [`Protocol::Together`] (the default) therefore sets all three frames to the same θ at
//! each step: 17 × 7 = 119 steps. [`Protocol::EachFrame`] turns one frame at a time with the
//! other two at their zero (but at the same k turns): 3 × 17 × 7 = 357 steps. The full grid
//! (17³ × 7 = 34 391 settings of a hand-turned gimbal) is not plausible and is not offered.
//!
//! # Measurement and analysis
//!
//! [`acquire`] records the sensor with the Flock (the emulator on a virtual clock or a pty,
//! or a real device) the way the paper did: the initial position first, then each step. The
//! gimbal is set first ([`StepSelector`] for the emulator's [`GimbalMotion`]), then a fresh
//! STREAM delivers the records of that step, so no record is ever attributed to the wrong step,
//! however loaded the host.
//!
//! [`analyse`] follows the paper's chain (Section 2.2 and Appendix B): points fixed on frame 3
//! ([`Gimbal::markers`]) are expressed in the transmitter frame through each measured sensor
//! pose; the base pose in the transmitter is fitted from the initial records; the points of a
//! step in G are fitted against their initial coordinates with either estimator
//! ([`Estimator`]), all records of a step together (so the fit averages them); the `ZYX` dual
//! Euler angles of the fit are compared with the prescribed ones.
//!
//! # Which error
//!
//! For each step and each of the three dual angles: the absolute rotation error
//! `|θ̂ − θ|` (wrapped to a half turn, in degrees) and the absolute translation error
//! `|d̂ − d|` (mm). Table 1 reports, over all steps, their mean ± sample standard deviation
//! ([`error_table`]); the paper's "mean error" is read as this mean absolute error.
//!
//! # Accuracy limits
//!
//! The Flock sends 16-bit words of which 14 bits are significant (7 per byte, MAN p.41):
//! positions in steps of 36 in / 2¹³ = 0.11 mm, quaternion components in steps of 2⁻¹³. So with
//! the noise off the errors through the wire are set by this quantisation (on this gimbal at
//! most about 0.015° and 0.14 mm, means about 0.005° and 0.05 mm), not 1e-6; the pipeline
//! itself, fed the exact
//! sensor poses ([`exact_acquisition`]), is exact to rounding.

use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use dualeuler_core::{
    DualMatrix3, ExtractOptions, FitError, FitOptions, Sequence, extract, fit_frame,
};
use fob_driver::emulator::MotionSource;
use fob_driver::{Flock, Record, RecordFormat, Transport};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use dualeuler::estimator::Estimator;
use dualeuler::sqp::{SqpError, SqpSolver};
use dualeuler::table::{csv_table, dual_angle_cells};

/// Thread pitch of every gimbal axis: 1.2 mm per turn (Section 3.1).
pub const PITCH_MM: f64 = 1.2;

/// The paper's sequence: intrinsic z, y′, x″ (Eq. 2.2).
pub const SEQUENCE: Sequence = Sequence::ZYX;

/// The paper's rotation range and interval: −40° … 40° in 5° steps (Section 3.1).
pub const ANGLES_DEG: [f64; 17] = [
    -40.0, -35.0, -30.0, -25.0, -20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0,
    35.0, 40.0,
];

/// The paper's initial translations 0, 1.2, …, 7.2 mm as whole turns of every frame.
pub const INITIAL_TURNS: [u32; 7] = [0, 1, 2, 3, 4, 5, 6];

/// One setting of the gimbal.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Step {
    /// Whole turns of every frame before the step (initial translation `turns · 1.2 mm`).
    pub turns: u32,
    /// Rotation of frames 1, 2, 3 (about z, y′, x″) beyond the whole turns, radians.
    pub angles: [f64; 3],
}

impl Step {
    /// The prescribed dual Euler angles of frame 3 relative to the initial pose, in `ZYX`
    /// order: rotations (radians, within a half turn) and translations (mm) `1.2 (k + θ/2π)`.
    ///
    /// # Examples
    /// ```
    /// use dualeuler_studies::gimbal::Step;
    /// let s = Step { turns: 2, angles: [0.0, std::f64::consts::PI, 0.0] };
    /// let (_, d) = s.prescribed();
    /// assert!((d[0] - 2.4).abs() < 1e-12 && (d[1] - 3.0).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn prescribed(&self) -> ([f64; 3], [f64; 3]) {
        let k = f64::from(self.turns);
        (self.angles, self.angles.map(|a| PITCH_MM * (k + a / TAU)))
    }

    /// The physical rotation of each frame from the initial position, radians (turns included).
    #[must_use]
    pub fn physical_rotations(&self) -> [f64; 3] {
        let k = f64::from(self.turns);
        self.angles.map(|a| a + TAU * k)
    }
}

/// How the protocol combines the three frames (the paper is silent; see the module docs).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Protocol {
    /// All three frames at the same angle at each step: 17 angles × 7 translations = 119 steps.
    #[default]
    Together,
    /// One frame at a time (frame 1, then 2, then 3), the others at zero: 357 steps.
    EachFrame,
}

/// The steps of the protocol, initial translation outermost, in the order the paper ran them.
///
/// # Examples
/// ```
/// use dualeuler_studies::gimbal::{protocol, Protocol};
/// assert_eq!(protocol(Protocol::Together).len(), 119);
/// assert_eq!(protocol(Protocol::EachFrame).len(), 357);
/// ```
#[must_use]
pub fn protocol(kind: Protocol) -> Vec<Step> {
    let mut steps = Vec::new();
    for turns in INITIAL_TURNS {
        match kind {
            Protocol::Together => {
                for a in ANGLES_DEG.map(f64::to_radians) {
                    steps.push(Step {
                        turns,
                        angles: [a; 3],
                    });
                }
            }
            Protocol::EachFrame => {
                for frame in 0..3 {
                    for a in ANGLES_DEG.map(f64::to_radians) {
                        let mut angles = [0.0; 3];
                        angles[frame] = a;
                        steps.push(Step { turns, angles });
                    }
                }
            }
        }
    }
    steps
}

/// The gimbal, the sensor on frame 3, the transmitter on the base, and the points on frame 3
/// used for the fitted estimators.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Gimbal {
    /// Pose of the global frame G (the axes at the initial position) in the transmitter frame.
    pub base_in_transmitter: Isometry3<f64>,
    /// Pose of the sensor in the frame of frame 3.
    pub sensor_on_frame3: Isometry3<f64>,
    /// Points fixed on frame 3 (mm, frame-3 coordinates), at least 3 and not collinear.
    pub markers: [Point3<f64>; 4],
}

impl Default for Gimbal {
    /// The paper's set-up: the transmitter aligned on the base (axes parallel to G), the sensor
    /// on frame 3 about 54 mm from the axes' intersection and 266 mm from the transmitter at the
    /// initial position, with a mounting rotation of (15°, −5°, 10°) so that no axis of the sensor
    /// coincides with a gimbal axis; four points about 60 mm from the centre of frame 3 (its
    /// corners and a post), not coplanar.
    fn default() -> Self {
        Self {
            base_in_transmitter: Isometry3::translation(205.0, -20.0, 85.0),
            sensor_on_frame3: Isometry3::from_parts(
                Translation3::new(30.0, 20.0, 40.0),
                UnitQuaternion::from_euler_angles(
                    10f64.to_radians(),
                    -5f64.to_radians(),
                    15f64.to_radians(),
                ),
            ),
            markers: [
                Point3::new(60.0, 0.0, 0.0),
                Point3::new(0.0, 60.0, 0.0),
                Point3::new(0.0, 0.0, 60.0),
                Point3::new(-40.0, -40.0, -40.0),
            ],
        }
    }
}

/// The screw of one threaded axis: rotation `φ` about, translation `φ/2π · pitch` along the unit
/// `axis` through the origin.
fn thread(axis: &nalgebra::Unit<Vector3<f64>>, phi: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(axis.into_inner() * (PITCH_MM * phi / TAU)),
        UnitQuaternion::from_axis_angle(axis, phi),
    )
}

impl Gimbal {
    /// Pose of frame 3 in G at `step`: the thread of frame 1 about the base's z axis, then frame
    /// 2's about the y axis carried by frame 1, then frame 3's about the x axis carried by
    /// frame 2 (each in the frame it is fixed on: successive right multiplication).
    #[must_use]
    pub fn frame3_pose(&self, step: &Step) -> Isometry3<f64> {
        let [p1, p2, p3] = step.physical_rotations();
        thread(&Vector3::z_axis(), p1)
            * thread(&Vector3::y_axis(), p2)
            * thread(&Vector3::x_axis(), p3)
    }

    /// Pose of the sensor in the transmitter frame (sensor → transmitter) with frame 3 at
    /// `frame3` (a pose in G).
    #[must_use]
    pub fn sensor_at(&self, frame3: &Isometry3<f64>) -> Isometry3<f64> {
        self.base_in_transmitter * frame3 * self.sensor_on_frame3
    }

    /// Pose of the sensor in the transmitter frame at `step`.
    #[must_use]
    pub fn sensor_pose(&self, step: &Step) -> Isometry3<f64> {
        self.sensor_at(&self.frame3_pose(step))
    }

    /// Pose of the sensor at the initial position.
    #[must_use]
    pub fn initial_sensor_pose(&self) -> Isometry3<f64> {
        self.sensor_at(&Isometry3::identity())
    }

    /// The points on frame 3 in the transmitter frame, from one sensor pose (Appendix B: points
    /// fixed on a segment follow its sensor).
    fn markers_from_sensor(&self, sensor: &Isometry3<f64>) -> impl Iterator<Item = Vector3<f64>> {
        let frame3 = sensor * self.sensor_on_frame3.inverse();
        self.markers.into_iter().map(move |m| (frame3 * m).coords)
    }
}

/// Which step the emulated gimbal is at, shared between the host and [`GimbalMotion`].
#[derive(Clone, Debug, Default)]
pub struct StepSelector(Arc<AtomicUsize>);

impl StepSelector {
    /// Put the gimbal at `step` (an index into the protocol), or at the initial position
    /// (`None`).
    pub fn set(&self, step: Option<usize>) {
        self.0.store(step.map_or(0, |i| i + 1), Ordering::SeqCst);
    }
}

/// The emulated sensor on the gimbal: a [`MotionSource`] that holds the pose of the step the
/// host selected with its [`StepSelector`] — the experimenter turning the frames.
#[derive(Debug)]
pub struct GimbalMotion {
    poses: Vec<Isometry3<f64>>,
    selector: StepSelector,
}

impl GimbalMotion {
    /// The sensor poses of the initial position and of every step of `steps`, and the selector
    /// that chooses among them (initially the initial position).
    #[must_use]
    pub fn new(gimbal: &Gimbal, steps: &[Step]) -> (Self, StepSelector) {
        let poses = std::iter::once(gimbal.initial_sensor_pose())
            .chain(steps.iter().map(|s| gimbal.sensor_pose(s)))
            .collect();
        let selector = StepSelector::default();
        (
            Self {
                poses,
                selector: selector.clone(),
            },
            selector,
        )
    }
}

impl MotionSource for GimbalMotion {
    fn pose(&mut self, _bird: u8, _cycle: u64, _t: Duration) -> Isometry3<f64> {
        let i = self.selector.0.load(Ordering::SeqCst);
        self.poses[i.min(self.poses.len() - 1)]
    }
}

/// Sensor poses recorded at the initial position and at each step (sensor → transmitter, mm).
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Acquisition {
    /// Records at the initial position.
    pub initial: Vec<Isometry3<f64>>,
    /// The steps and their records.
    pub steps: Vec<(Step, Vec<Isometry3<f64>>)>,
}

/// The acquisition a perfect, noiseless, unquantised tracker would make: `records` copies of
/// the exact sensor pose of each step.
#[must_use]
pub fn exact_acquisition(gimbal: &Gimbal, steps: &[Step], records: usize) -> Acquisition {
    Acquisition {
        initial: vec![gimbal.initial_sensor_pose(); records],
        steps: steps
            .iter()
            .map(|s| (*s, vec![gimbal.sensor_pose(s); records]))
            .collect(),
    }
}

/// The sensor pose a record carries, if its format has both position and orientation.
#[must_use]
pub fn record_pose(record: &Record) -> Option<Isometry3<f64>> {
    Some(Isometry3::from_parts(
        Translation3::from(record.position?),
        record.orientation?,
    ))
}

/// Everything that can go wrong in the gimbal test.
#[derive(Debug, thiserror::Error)]
pub enum GimbalError {
    /// The Flock (device, emulator or port) failed.
    #[error("Flock of Birds: {0}")]
    Driver(#[from] fob_driver::Error),
    /// The closed-form fit rejected the points.
    #[error("closed-form fit: {0}")]
    Fit(#[from] FitError),
    /// The paper's estimator rejected the points.
    #[error("paper's SQP estimator: {0}")]
    Sqp(#[from] SqpError),
    /// A record without position or orientation (the Bird is not in a POSITION/… format).
    #[error("a record at {} has no position or orientation", step_name(*.step))]
    MissingPose {
        /// The step (`None`: the initial position).
        step: Option<usize>,
    },
    /// No records at a step.
    #[error("no records at {}", step_name(*.step))]
    NoRecords {
        /// The step (`None`: the initial position).
        step: Option<usize>,
    },
    /// The operator stopped the run (or setting the gimbal failed).
    #[error("aborted: {0}")]
    Aborted(String),
}

/// How an error names a step.
fn step_name(step: Option<usize>) -> String {
    step.map_or_else(
        || "the initial position".into(),
        |i| format!("step {}", i + 1),
    )
}

/// Put the Flock into the test's configuration: identify it and set every Bird to
/// POSITION/QUATERNION (the finest orientation words). Returns the number of Birds.
///
/// # Errors
/// Driver errors.
pub fn prepare<T: Transport>(flock: &mut Flock<T>) -> Result<usize, GimbalError> {
    flock.identify()?;
    let birds: Vec<u8> = flock.birds().iter().map(|b| b.address).collect();
    for &b in &birds {
        flock.set_format(b, RecordFormat::PositionQuaternion)?;
    }
    Ok(birds.len())
}

/// Stream `n` records from a freshly started STREAM after skipping `settle` records, then stop
/// (records still in flight are dropped). Framing errors inside the stream are skipped; port
/// errors end the run.
fn take_records<T: Transport>(
    flock: &mut Flock<T>,
    n: usize,
    settle: usize,
    step: Option<usize>,
) -> Result<Vec<Isometry3<f64>>, GimbalError> {
    let mut poses = Vec::with_capacity(n);
    let mut skipped = 0;
    let mut stream = flock.stream()?;
    let mut failure = None;
    for item in stream.by_ref() {
        match item {
            Ok(_) if skipped < settle => skipped += 1,
            Ok(r) => match record_pose(&r.record) {
                Some(p) => poses.push(p),
                None => {
                    failure = Some(GimbalError::MissingPose { step });
                    break;
                }
            },
            Err(fob_driver::Error::Decode(_)) => {}
            Err(e) => {
                failure = Some(e.into());
                break;
            }
        }
        if poses.len() >= n {
            break;
        }
    }
    let stopped = stream.stop();
    if let Some(e) = failure {
        return Err(e);
    }
    stopped?;
    if poses.is_empty() {
        return Err(GimbalError::NoRecords { step });
    }
    Ok(poses)
}

/// Run the protocol on a prepared Flock (one Bird: the sensor on frame 3): for the initial
/// position and then each step, `set_gimbal` puts the gimbal there (`None` = initial
/// position), then a new STREAM starts, its first `settle` records are dropped and the next
/// `records` are kept (`initial_records` at the initial position). `progress` is called after
/// each step with the number of steps done.
///
/// Why `settle`: the paper recorded once the gimbal was set and the reading steady (the Bird's
/// DC filter needs a few cycles after a motion). On a loaded host it also protects the
/// emulator on a pseudo-terminal: if its thread stalls for longer than the driver's 30 ms
/// stop drain, a record of the previous setting still queued in it is sent after the new
/// STREAM — as the first record(s) of the new stream. Three records (29 ms at 103 Hz) are
/// enough for any stall of up to a few hundred milliseconds; the virtual clock needs none.
///
/// This is the only function of the module that does I/O, through the driver's [`Transport`].
///
/// # Errors
/// Driver errors, records without a pose, errors of `set_gimbal`.
pub fn acquire<T: Transport>(
    flock: &mut Flock<T>,
    steps: &[Step],
    initial_records: usize,
    records: usize,
    settle: usize,
    set_gimbal: &mut dyn FnMut(Option<usize>) -> Result<(), GimbalError>,
    progress: &mut dyn FnMut(usize),
) -> Result<Acquisition, GimbalError> {
    set_gimbal(None)?;
    let initial = take_records(flock, initial_records.max(1), settle, None)?;
    let mut out = Acquisition {
        initial,
        steps: Vec::with_capacity(steps.len()),
    };
    for (i, step) in steps.iter().enumerate() {
        set_gimbal(Some(i))?;
        let poses = take_records(flock, records.max(1), settle, Some(i))?;
        out.steps.push((*step, poses));
        progress(i + 1);
    }
    Ok(out)
}

/// The name of `estimator` in the tables and files of the gimbal study (Table 1's columns).
#[must_use]
pub fn label(estimator: &Estimator) -> &'static str {
    match estimator {
        Estimator::ClosedForm(_) => "closed form",
        Estimator::Paper(_) => "paper's SQP",
    }
}

/// The result of one step.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct StepResult {
    /// The step.
    pub step: Step,
    /// Prescribed rotations (rad) and translations (mm), `ZYX` order.
    pub prescribed: ([f64; 3], [f64; 3]),
    /// Estimated rotations (rad) and translations (mm), `ZYX` order.
    pub estimated: ([f64; 3], [f64; 3]),
    /// `|θ̂ − θ|` per dual angle, degrees (wrapped to a half turn).
    pub rotation_error_deg: [f64; 3],
    /// `|d̂ − d|` per dual angle, mm.
    pub translation_error_mm: [f64; 3],
    /// Whether the estimator reported convergence (always true for the closed form).
    pub converged: bool,
}

/// `a − b` wrapped to (−π, π].
fn angle_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

/// The points of `poses` (stacked record-major) in the frame `to` (from the transmitter).
fn stacked_points(
    gimbal: &Gimbal,
    poses: &[Isometry3<f64>],
    to: &Isometry3<f64>,
) -> Vec<Vector3<f64>> {
    poses
        .iter()
        .flat_map(|p| gimbal.markers_from_sensor(p))
        .map(|q| to.transform_point(&q.into()).coords)
        .collect()
}

/// Fit `current ≈ R reference + t`.
fn fit(
    estimator: &Estimator,
    reference: &[Vector3<f64>],
    current: &[Vector3<f64>],
) -> Result<(DualMatrix3<f64>, bool), GimbalError> {
    Ok(match estimator {
        Estimator::ClosedForm(options) => (
            fit_frame(reference, current, None, None, options)?.dual_matrix(),
            true,
        ),
        Estimator::Paper(options) => {
            let r = SqpSolver::new(*options).fit(reference, current)?;
            (r.dual_matrix, r.status.is_converged())
        }
    })
}

/// The global frame G as measured at the initial position, and the points' reference
/// coordinates there (Section 2.2: `r0ᵢ`).
///
/// The base pose in the transmitter frame is the closed-form fit of the points' design
/// coordinates ([`Gimbal::markers`]) to their mean measured positions at the initial position;
/// `r0` are those mean positions expressed in G.
#[derive(Clone, PartialEq, Debug)]
pub struct Reference {
    base_in_transmitter: Isometry3<f64>,
    r0: Vec<Vector3<f64>>,
}

impl Reference {
    /// The reference from the records at the initial position.
    ///
    /// # Errors
    /// No records; the closed-form fit's errors (non-finite records).
    pub fn from_initial(gimbal: &Gimbal, initial: &[Isometry3<f64>]) -> Result<Self, GimbalError> {
        if initial.is_empty() {
            return Err(GimbalError::NoRecords { step: None });
        }
        let in_transmitter = stacked_points(gimbal, initial, &Isometry3::identity());
        let m = gimbal.markers.len();
        let count = initial.len() as f64;
        let mean: Vec<Vector3<f64>> = (0..m)
            .map(|i| {
                in_transmitter
                    .iter()
                    .skip(i)
                    .step_by(m)
                    .sum::<Vector3<f64>>()
                    / count
            })
            .collect();
        let design: Vec<Vector3<f64>> = gimbal.markers.iter().map(|p| p.coords).collect();
        let fit = fit_frame(&design, &mean, None, None, &FitOptions::default())?;
        let base_in_transmitter =
            Isometry3::from_parts(fit.translation.into(), fit.rotation.into());
        let to_global = base_in_transmitter.inverse();
        let r0 = mean
            .iter()
            .map(|q| to_global.transform_point(&(*q).into()).coords)
            .collect();
        Ok(Self {
            base_in_transmitter,
            r0,
        })
    }

    /// The measured pose of G in the transmitter frame.
    #[must_use]
    pub fn base_in_transmitter(&self) -> Isometry3<f64> {
        self.base_in_transmitter
    }

    /// The dual Euler angles of frame 3 at one step and their errors against the prescribed
    /// motion: the points of every record of the step, in G, fitted against `r0` together (so
    /// the fit averages the records), then the `ZYX` extraction.
    ///
    /// # Errors
    /// No records; fit errors (non-finite records).
    pub fn step(
        &self,
        gimbal: &Gimbal,
        index: usize,
        step: &Step,
        poses: &[Isometry3<f64>],
        estimator: &Estimator,
    ) -> Result<StepResult, GimbalError> {
        if poses.is_empty() {
            return Err(GimbalError::NoRecords { step: Some(index) });
        }
        let current = stacked_points(gimbal, poses, &self.base_in_transmitter.inverse());
        let reference: Vec<Vector3<f64>> = self
            .r0
            .iter()
            .copied()
            .cycle()
            .take(current.len())
            .collect();
        let (motion, converged) = fit(estimator, &reference, &current)?;
        let e = extract(SEQUENCE, &motion, &ExtractOptions::default());
        let estimated = (e.angles.angles(), e.angles.displacements());
        let prescribed = step.prescribed();
        Ok(StepResult {
            step: *step,
            prescribed,
            estimated,
            rotation_error_deg: std::array::from_fn(|k| {
                angle_difference(estimated.0[k], prescribed.0[k])
                    .abs()
                    .to_degrees()
            }),
            translation_error_mm: std::array::from_fn(|k| (estimated.1[k] - prescribed.1[k]).abs()),
            converged,
        })
    }
}

/// The results of every step of `acquisition` with one estimator ([`Reference`]).
///
/// # Errors
/// Those of [`Reference::from_initial`] and [`Reference::step`].
pub fn analyse(
    gimbal: &Gimbal,
    acquisition: &Acquisition,
    estimator: &Estimator,
) -> Result<Vec<StepResult>, GimbalError> {
    let reference = Reference::from_initial(gimbal, &acquisition.initial)?;
    acquisition
        .steps
        .iter()
        .enumerate()
        .map(|(i, (step, poses))| reference.step(gimbal, i, step, poses, estimator))
        .collect()
}

/// Mean, sample standard deviation and maximum of a set of errors.
#[derive(Clone, Copy, PartialEq, Debug, Default)]
pub struct MeanSd {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1; 0 for fewer than two values).
    pub sd: f64,
    /// Largest value.
    pub max: f64,
}

impl MeanSd {
    /// The statistics of `values`.
    ///
    /// # Examples
    /// ```
    /// use dualeuler_studies::gimbal::MeanSd;
    /// let s = MeanSd::of([1.0, 2.0, 3.0]);
    /// assert_eq!((s.mean, s.sd, s.max), (2.0, 1.0, 3.0));
    /// ```
    #[must_use]
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return Self::default();
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = if v.len() > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Self {
            mean,
            sd,
            max: v.iter().copied().fold(0.0, f64::max),
        }
    }
}

/// Table 1: the error statistics of the three dual angles, `ZYX` order (z, y′, x″).
#[derive(Clone, Copy, PartialEq, Debug, Default)]
pub struct ErrorTable {
    /// Rotation errors, degrees.
    pub rotation_deg: [MeanSd; 3],
    /// Translation errors, mm.
    pub translation_mm: [MeanSd; 3],
    /// Number of steps.
    pub steps: usize,
    /// Steps at which the estimator did not report convergence.
    pub not_converged: usize,
}

/// The statistics of Table 1 over all steps of `results`.
#[must_use]
pub fn error_table(results: &[StepResult]) -> ErrorTable {
    ErrorTable {
        rotation_deg: std::array::from_fn(|k| {
            MeanSd::of(results.iter().map(|r| r.rotation_error_deg[k]))
        }),
        translation_mm: std::array::from_fn(|k| {
            MeanSd::of(results.iter().map(|r| r.translation_error_mm[k]))
        }),
        steps: results.len(),
        not_converged: results.iter().filter(|r| !r.converged).count(),
    }
}

/// The paper's Table 1 (mean error, s.d.): rotations in degrees, translations in mm, for the
/// dual angles about z, y′, x″.
pub const PAPER_TABLE_1: [[(f64, f64); 2]; 3] = [
    [(0.41, 0.06), (0.52, 0.07)],
    [(0.47, 0.06), (0.87, 0.08)],
    [(0.74, 0.05), (0.38, 0.03)],
];

/// Table 1 in the paper's layout, the paper's values beside ours for each estimator.
#[must_use]
pub fn format_table(tables: &[(Estimator, ErrorTable)]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Table 1  Overall mean errors of three dual angles (mean error ± s.d.)"
    );
    let _ = write!(out, "{:<24}{:<13}{:>17}", "", "", "paper");
    for (e, _) in tables {
        let _ = write!(out, "{:>22}", label(e));
    }
    let _ = writeln!(out);
    let axes = ["z", "y", "x"];
    for k in 0..3 {
        for (row, (label, unit)) in [("Rotation", "°"), ("Translation", " mm")]
            .into_iter()
            .enumerate()
        {
            let first = if row == 0 {
                format!("Dual angle about {}-axis", axes[k])
            } else {
                String::new()
            };
            let (pm, ps) = PAPER_TABLE_1[k][row];
            let paper = format!("{pm:.2} ± {ps:.2}{unit}");
            let _ = write!(out, "{first:<24}{label:<13}{paper:>17}");
            for (_, t) in tables {
                let s = if row == 0 {
                    t.rotation_deg[k]
                } else {
                    t.translation_mm[k]
                };
                let ours = if s.mean < 1e-3 && s.mean > 0.0 {
                    format!("{:.1e} ± {:.1e}{unit}", s.mean, s.sd)
                } else {
                    format!("{:.3} ± {:.3}{unit}", s.mean, s.sd)
                };
                let _ = write!(out, "{ours:>22}");
            }
            let _ = writeln!(out);
        }
    }
    for (e, t) in tables {
        let worst_rotation = t.rotation_deg.iter().map(|s| s.max).fold(0.0, f64::max);
        let worst_translation = t.translation_mm.iter().map(|s| s.max).fold(0.0, f64::max);
        let _ = writeln!(
            out,
            "{}: {} steps, largest errors {worst_rotation:.3e}° and {worst_translation:.3e} mm{}",
            label(e),
            t.steps,
            if t.not_converged > 0 {
                format!(", {} steps not converged", t.not_converged)
            } else {
                String::new()
            }
        );
    }
    out
}

/// The per-step results as CSV: one line per step and estimator, angles in degrees, mm.
#[must_use]
pub fn format_csv(results: &[(Estimator, Vec<StepResult>)]) -> String {
    let rows = results.iter().flat_map(|(estimator, rows)| {
        rows.iter().enumerate().map(move |(i, r)| {
            let mut cells = vec![
                label(estimator).replace(' ', "-"),
                (i + 1).to_string(),
                r.step.turns.to_string(),
            ];
            for (angles, displacements) in [r.prescribed, r.estimated] {
                cells.push(dual_angle_cells(angles.map(f64::to_degrees), displacements));
            }
            cells.extend(r.rotation_error_deg.map(|e| format!("{e:.3e}")));
            cells.extend(r.translation_error_mm.map(|e| format!("{e:.3e}")));
            cells.push(r.converged.to_string());
            cells.join(",")
        })
    });
    csv_table(
        "estimator,step,turns,theta_z_deg,theta_y_deg,theta_x_deg,d_z_mm,d_y_mm,d_x_mm,\
         est_theta_z_deg,est_theta_y_deg,est_theta_x_deg,est_d_z_mm,est_d_y_mm,est_d_x_mm,\
         err_rot_z_deg,err_rot_y_deg,err_rot_x_deg,err_tr_z_mm,err_tr_y_mm,err_tr_x_mm,converged",
        rows,
    )
}
