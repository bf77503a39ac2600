//! A virtual Flock of Birds: a standalone Bird or N Birds on one port, answering the
//! host commands as the manual describes (`fob-protocol.md` §16 "Emulator state").
//!
//! * [`Emulator`] is the sans-IO state machine: bytes in with a time stamp, paced bytes
//!   out (10 bits per byte at the configured baud), measurement cycles at the configured
//!   rate (≈103.3 Hz by default). It takes the same [`Options`] as the driver.
//! * [`VirtualPort`] runs it in-process on a virtual clock (deterministic unit tests).
//! * [`PtyEmulator`] runs it on a pseudo-terminal in real time, so a driver opens
//!   `/dev/pts/N` through the real serialport code path.
//!
//! Poses come from a [`MotionSource`] ([`Static`], [`Scripted`], [`PoseTable`],
//! [`Counter`]) and get noise from a seeded [`NoiseModel`] based on the manual's
//! specification (MAN p.153).

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::{UnitQuaternion, Vector3};

use crate::codec::encode_record;
use crate::command::{AddressingMode, Hemisphere, Parameter, RecordFormat, Scale, word_to_angle};
use crate::error::{Error, Result};
use crate::record::{EulerAngles, Options, Record, pose_words};
use crate::transport::{Transport, byte_time};

/// A sensor pose: position in mm (transmitter frame) and orientation `R_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Millimetres.
    pub position: Vector3<f64>,
    /// Sensor orientation (sensor → transmitter).
    pub orientation: UnitQuaternion<f64>,
}

impl Pose {
    /// A pose from position (mm) and azimuth, elevation, roll (radians).
    pub fn new(position: Vector3<f64>, angles: EulerAngles) -> Pose {
        Pose {
            position,
            orientation: UnitQuaternion::from_rotation_matrix(&angles.rotation()),
        }
    }
}

/// Where the emulated sensors are.
pub trait MotionSource: Send {
    /// Pose of `bird`'s sensor at measurement `cycle`, `t` after power-up.
    fn pose(&mut self, bird: u8, cycle: u64, t: Duration) -> Pose;
}

/// Every sensor at one fixed pose.
#[derive(Debug, Clone, Copy)]
pub struct Static(pub Pose);

impl MotionSource for Static {
    fn pose(&mut self, _: u8, _: u64, _: Duration) -> Pose {
        self.0
    }
}

/// A pose computed by a closure of (bird address, time since power-up).
pub struct Scripted<F>(pub F);

impl<F> std::fmt::Debug for Scripted<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scripted(..)")
    }
}

impl<F: FnMut(u8, Duration) -> Pose + Send> MotionSource for Scripted<F> {
    fn pose(&mut self, bird: u8, _: u64, t: Duration) -> Pose {
        (self.0)(bird, t)
    }
}

/// Number of distinct poses of [`Counter`] before it repeats.
pub const COUNTER_PERIOD: u64 = 600;

/// Numbered poses for tests: measurement cycle `n` puts the sensor at
/// x = 50 + (n mod 600) mm and azimuth (n mod 600)·0.5° − 150°, so every record says which
/// cycle it came from ([`counter_index`]), whatever its format.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counter;

impl MotionSource for Counter {
    fn pose(&mut self, bird: u8, cycle: u64, _: Duration) -> Pose {
        let n = (cycle % COUNTER_PERIOD) as f64;
        Pose::new(
            Vector3::new(50.0 + n, -100.0 + 10.0 * f64::from(bird), 20.0),
            EulerAngles {
                azimuth: (n * 0.5 - 150.0).to_radians(),
                elevation: 10f64.to_radians(),
                roll: 5f64.to_radians(),
            },
        )
    }
}

/// The [`Counter`] cycle number (mod [`COUNTER_PERIOD`]) a decoded record carries.
pub fn counter_index(record: &Record) -> Option<u64> {
    if let Some(p) = record.position {
        let n = (p.x - 50.0).round();
        return (0.0..COUNTER_PERIOD as f64)
            .contains(&n)
            .then_some(n as u64);
    }
    let r = record.rotation()?;
    let a = EulerAngles::from_rotation(&r).azimuth.to_degrees();
    let n = ((a + 150.0) / 0.5).round();
    (0.0..COUNTER_PERIOD as f64)
        .contains(&n)
        .then_some(n as u64)
}

/// Poses read from a table: lines `t_s bird x_mm y_mm z_mm qw qx qy qz` (whitespace or
/// comma separated, `#` comments), linearly interpolated in time (slerp for the
/// orientation), held constant outside the table.
#[derive(Debug, Clone, Default)]
pub struct PoseTable {
    rows: Vec<(u8, Vec<(f64, Pose)>)>,
}

impl PoseTable {
    /// Parse table text.
    pub fn parse(text: &str) -> Result<PoseTable> {
        let mut t = PoseTable::default();
        for (i, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let v: Vec<f64> = line
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .map(|s| s.parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| Error::InvalidArgument("pose table: not a number"))?;
            if v.len() != 9 {
                return Err(Error::BadCapture(format!(
                    "pose table line {}: 9 numbers expected",
                    i + 1
                )));
            }
            let q = nalgebra::Quaternion::new(v[5], v[6], v[7], v[8]);
            let pose = Pose {
                position: Vector3::new(v[2], v[3], v[4]),
                orientation: UnitQuaternion::from_quaternion(q),
            };
            t.push(v[1] as u8, v[0], pose);
        }
        Ok(t)
    }

    /// Read a table file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<PoseTable> {
        PoseTable::parse(&std::fs::read_to_string(path)?)
    }

    /// Add one keyframe for `bird` at `t_s` seconds.
    pub fn push(&mut self, bird: u8, t_s: f64, pose: Pose) {
        match self.rows.iter_mut().find(|(b, _)| *b == bird) {
            Some((_, k)) => k.push((t_s, pose)),
            None => self.rows.push((bird, vec![(t_s, pose)])),
        }
        for (_, k) in &mut self.rows {
            k.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }

    /// The interpolated pose of `bird` at `t_s` (identity at the origin if the table has
    /// no rows for it).
    pub fn at(&self, bird: u8, t_s: f64) -> Pose {
        let identity = Pose {
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
        };
        let Some((_, k)) = self.rows.iter().find(|(b, _)| *b == bird) else {
            return identity;
        };
        let i = k.partition_point(|(t, _)| *t <= t_s);
        match (i.checked_sub(1).and_then(|j| k.get(j)), k.get(i)) {
            (Some(&(t0, a)), Some(&(t1, b))) if t1 > t0 => {
                let s = (t_s - t0) / (t1 - t0);
                Pose {
                    position: a.position.lerp(&b.position, s),
                    orientation: a.orientation.slerp(&b.orientation, s),
                }
            }
            (Some(&(_, a)), _) => a,
            (None, Some(&(_, b))) => b,
            (None, None) => identity,
        }
    }
}

impl MotionSource for PoseTable {
    fn pose(&mut self, bird: u8, _: u64, t: Duration) -> Pose {
        self.at(bird, t.as_secs_f64())
    }
}

/// Measurement noise after the manual's specification (MAN p.153): static accuracy
/// 0.07 in RMS position and 0.5° RMS orientation (a fixed error per sensor), resolution
/// 0.03 in and 0.1° at 12 in (white noise per measurement) growing with range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// RMS of the fixed position error per sensor, mm (over the three axes).
    pub accuracy_mm: f64,
    /// RMS of the fixed orientation error per sensor, radians.
    pub accuracy_rad: f64,
    /// RMS of the per-measurement position noise at the reference range, mm.
    pub resolution_mm: f64,
    /// RMS of the per-measurement orientation noise at the reference range, radians.
    pub resolution_rad: f64,
    /// Range at which the resolution figures hold, mm (12 in).
    pub reference_range_mm: f64,
    /// Noise ∝ (range / reference)^exponent. The manual gives figures at 12 in only; 2 is
    /// an assumption (`fob-protocol.md` is silent).
    pub range_exponent: f64,
}

impl NoiseModel {
    /// The manual's figures.
    pub fn manual() -> NoiseModel {
        NoiseModel {
            accuracy_mm: 0.07 * 25.4,
            accuracy_rad: 0.5f64.to_radians(),
            resolution_mm: 0.03 * 25.4,
            resolution_rad: 0.1f64.to_radians(),
            reference_range_mm: 12.0 * 25.4,
            range_exponent: 2.0,
        }
    }

    /// No noise at all.
    pub fn none() -> NoiseModel {
        NoiseModel {
            accuracy_mm: 0.0,
            accuracy_rad: 0.0,
            resolution_mm: 0.0,
            resolution_rad: 0.0,
            reference_range_mm: 12.0 * 25.4,
            range_exponent: 0.0,
        }
    }
}

/// Deterministic generator (SplitMix64) with Gaussian samples (Box–Muller).
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    /// Isotropic 3-vector whose RMS length is `rms`.
    fn vector(&mut self, rms: f64) -> Vector3<f64> {
        let s = rms / 3f64.sqrt();
        Vector3::new(self.normal() * s, self.normal() * s, self.normal() * s)
    }
}

/// One FBB unit of the emulated flock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitConfig {
    /// FBB address (0 = standalone).
    pub address: u8,
    /// Has a sensor (an ERC has none).
    pub sensor: bool,
    /// Its transmitter is an Extended Range Transmitter (the unit is an ERC).
    pub ert: bool,
    /// Has a (standard or extended) transmitter.
    pub transmitter: bool,
}

/// What to emulate.
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorConfig {
    /// The same options type the driver uses (§16).
    pub options: Options,
    /// Units; the first is the one on the port (address 0 standalone, else the master).
    pub units: Vec<UnitConfig>,
    /// Addressing mode.
    pub mode: AddressingMode,
    /// Baud rate for byte pacing.
    pub baud: u32,
    /// Crystal MHz (EXAMINE 2).
    pub crystal_mhz: u8,
    /// PROM revision reported by EXAMINE 1.
    pub revision: (u8, u8),
    /// Noise seed.
    pub seed: u64,
    /// Noise model.
    pub noise: NoiseModel,
    /// Button byte the emulated buttons report (0x00, 0x10, 0x30, 0x70).
    pub button: u8,
}

impl EmulatorConfig {
    /// One standalone Bird (address 0) at 115200 baud.
    pub fn standalone() -> EmulatorConfig {
        EmulatorConfig {
            options: Options::default(),
            units: vec![UnitConfig {
                address: 0,
                sensor: true,
                ert: false,
                transmitter: true,
            }],
            mode: AddressingMode::Normal,
            baud: 115_200,
            crystal_mhz: 25,
            revision: (3, 83),
            seed: 1,
            noise: NoiseModel::none(),
            button: 0,
        }
    }

    /// `n` Birds with sensors at addresses 1..=n on one port, the transmitter on the
    /// master (address 1). Needs AUTO-CONFIG before it measures (MAN p.36).
    pub fn flock(n: u8) -> EmulatorConfig {
        EmulatorConfig {
            units: (1..=n.max(1))
                .map(|a| UnitConfig {
                    address: a,
                    sensor: true,
                    ert: false,
                    transmitter: a == 1,
                })
                .collect(),
            ..EmulatorConfig::standalone()
        }
    }

    /// An ERC (address 1, no sensor, ERT) and `n` sensor Birds at 2..=n+1.
    pub fn with_erc(n: u8) -> EmulatorConfig {
        let mut c = EmulatorConfig::flock(n + 1);
        c.units[0] = UnitConfig {
            address: 1,
            sensor: false,
            ert: true,
            transmitter: true,
        };
        c
    }
}

/// Per-unit state (MAN p.39 power-up defaults).
#[derive(Debug, Clone)]
struct Unit {
    cfg: UnitConfig,
    format: RecordFormat,
    button_mode: bool,
    metal: [u8; 5],
    hemisphere: Hemisphere,
    scale: Scale,
    angle_align2: [i16; 3],
    reference_frame2: [i16; 3],
    /// Sensor misalignment removed from the output (ANGLE ALIGN / BORESIGHT, MAN p.65–69).
    align: UnitQuaternion<f64>,
    /// Orientation of the reference frame in transmitter axes (REFERENCE FRAME, MAN p.94).
    reference: UnitQuaternion<f64>,
    offset: [i16; 3],
    filter: u8,
    alpha_min: [i16; 7],
    vm: [i16; 7],
    alpha_max: [i16; 7],
    sudden_lock: bool,
    xyz_reference: bool,
    line_frequency: u8,
    error: u8,
    error_extra: u8,
    host_delay: u16,
    bias_position: Vector3<f64>,
    bias_rotation: UnitQuaternion<f64>,
    frozen: Option<Pose>,
}

impl Unit {
    fn power_up(cfg: UnitConfig, options: &Options, rng: &mut Rng, noise: &NoiseModel) -> Unit {
        let b = rng.vector(noise.accuracy_rad);
        Unit {
            cfg,
            format: RecordFormat::PositionAngles,
            button_mode: false,
            metal: [0, 32, 0, 0, 12],
            hemisphere: Hemisphere::Forward,
            scale: if cfg.ert {
                Scale::Inches144
            } else {
                Scale::Inches36
            },
            angle_align2: [0; 3],
            reference_frame2: [0; 3],
            align: UnitQuaternion::identity(),
            reference: UnitQuaternion::identity(),
            offset: [0; 3],
            filter: 0x04,
            alpha_min: [0x028F; 7],
            vm: [2, 4, 8, 32, 64, 256, 512],
            alpha_max: [0x7333; 7],
            sudden_lock: options.sudden_output_change_lock,
            xyz_reference: false,
            line_frequency: 60,
            error: 0,
            error_extra: 0,
            host_delay: 0,
            bias_position: rng.vector(noise.accuracy_mm),
            bias_rotation: UnitQuaternion::from_scaled_axis(b),
            frozen: None,
        }
    }
}

/// Data bytes after a command byte (MAN p.63–109, p.110–111 table).
fn data_len(cmd: u8, first_data: Option<u8>) -> Option<usize> {
    Some(match cmd {
        b'O' | b'M' | b'0' | b'A' => 1,
        b'L' | b's' => 2,
        b'J' | b'H' => 12,
        b'q' | b'r' | b'K' => 6,
        b'P' => match first_data {
            None => 1,
            Some(p) => 1 + change_value_len(p)?,
        },
        _ => 0,
    })
}

/// Value bytes of CHANGE VALUE per parameter ("CHANGE total" − 2; param 29 per §9).
fn change_value_len(p: u8) -> Option<usize> {
    Some(match p {
        3 | 4 | 6 | 7 | 22 | 32 => 2,
        8 | 9 | 11 | 14 | 17 | 18 | 20 | 29 | 35 | 50 => 1,
        5 | 12 | 13 => 14,
        23 | 24 => 6,
        28 => 10,
        _ => return None,
    })
}

/// The sans-IO emulated flock.
pub struct Emulator {
    config: EmulatorConfig,
    motion: Box<dyn MotionSource>,
    rng: Rng,
    units: Vec<Unit>,
    // master state
    configured: bool,
    running_units: u8,
    asleep: bool,
    group: bool,
    streaming: bool,
    divisor: u32,
    rate_hz: f64,
    data_ready: bool,
    data_ready_char: u8,
    xoff: bool,
    sync: u8,
    transmitter_mode: u8,
    error_mask: u8,
    // timing
    epoch: Duration,
    cycle_base: u64,
    next_cycle: u64,
    stream_base: u64,
    // line
    reset_held: bool,
    dtr_low: bool,
    out: VecDeque<(Duration, u8)>,
    line_free: Duration,
    // parser
    target: Option<u8>,
    super_prefix: bool,
    cmd: Option<(Option<u8>, u8, Vec<u8>)>,
    last_input: Duration,
}

impl std::fmt::Debug for Emulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Emulator")
            .field("units", &self.units.len())
            .field("streaming", &self.streaming)
            .field("group", &self.group)
            .finish_non_exhaustive()
    }
}

impl Emulator {
    /// A powered-up emulator (FLY, RTS released) at time zero.
    pub fn new(config: EmulatorConfig, motion: Box<dyn MotionSource>) -> Emulator {
        let mut e = Emulator {
            rng: Rng(config.seed),
            motion,
            units: Vec::new(),
            configured: false,
            running_units: 0,
            asleep: false,
            group: false,
            streaming: false,
            divisor: 1,
            rate_hz: config.options.measurement_rate_hz,
            data_ready: false,
            data_ready_char: b',',
            xoff: false,
            sync: 0,
            transmitter_mode: 0,
            error_mask: 0,
            epoch: Duration::ZERO,
            cycle_base: 0,
            next_cycle: 0,
            stream_base: 0,
            reset_held: false,
            dtr_low: false,
            out: VecDeque::new(),
            line_free: Duration::ZERO,
            target: None,
            super_prefix: false,
            cmd: None,
            last_input: Duration::ZERO,
            config,
        };
        e.power_up(Duration::ZERO);
        e
    }

    /// The configuration.
    pub fn config(&self) -> &EmulatorConfig {
        &self.config
    }

    fn standalone(&self) -> bool {
        self.units.first().is_some_and(|u| u.cfg.address == 0)
    }

    fn port_address(&self) -> u8 {
        self.units.first().map_or(0, |u| u.cfg.address)
    }

    /// Power-up functions (MAN p.36): every parameter back to its default.
    fn power_up(&mut self, now: Duration) {
        let mut rng = self.rng.clone();
        self.units = self
            .config
            .units
            .iter()
            .map(|c| Unit::power_up(*c, &self.config.options, &mut rng, &self.config.noise))
            .collect();
        if self.config.units.iter().any(|u| u.ert) {
            // Every position is 144-in scaled while an ERT drives the flock (MAN p.114).
            for u in &mut self.units {
                u.scale = Scale::Inches144;
            }
        }
        self.rng = rng;
        let standalone = self.standalone();
        self.configured = standalone;
        self.running_units = u8::from(standalone);
        self.asleep = false;
        self.group = false;
        self.streaming = false;
        self.divisor = 1;
        self.rate_hz = self.config.options.measurement_rate_hz;
        self.data_ready = false;
        self.xoff = false;
        self.sync = 0;
        self.epoch = now;
        self.cycle_base = 0;
        self.next_cycle = 1;
        self.out.clear();
        self.line_free = now;
        self.target = None;
        self.super_prefix = false;
        self.cmd = None;
    }

    /// RTS: asserted holds the unit in reset and mutes it; releasing it powers up again
    /// with the defaults (MAN p.29–30, p.36; §18 q11 assumed yes).
    pub fn set_reset(&mut self, held: bool, now: Duration) {
        if held && !self.reset_held {
            self.out.clear();
        }
        if !held && self.reset_held {
            self.power_up(now);
        }
        self.reset_held = held;
    }

    /// DTR low withholds all output (MAN p.30).
    pub fn set_dtr(&mut self, asserted: bool) {
        self.dtr_low = !asserted;
    }

    /// Whether the unit is flying (CD/DSR/CTS high).
    pub fn flying(&self) -> bool {
        !self.reset_held
    }

    fn period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.rate_hz.max(1.0))
    }

    fn cycle_time(&self, k: u64) -> Duration {
        self.epoch
            + self
                .period()
                .mul_f64(k.saturating_sub(self.cycle_base) as f64)
    }

    /// Time of the next thing the emulator will do on its own (a measurement cycle).
    pub fn next_event(&self) -> Duration {
        self.cycle_time(self.next_cycle)
    }

    /// Index of the last completed measurement cycle.
    fn current_cycle(&self) -> u64 {
        self.next_cycle - 1
    }

    /// Advance the measurement cycles to `now`, streaming as configured.
    pub fn tick(&mut self, now: Duration) {
        if self.reset_held {
            return;
        }
        while self.cycle_time(self.next_cycle) <= now {
            let k = self.next_cycle;
            let t = self.cycle_time(k);
            self.next_cycle += 1;
            if self.data_ready {
                self.emit(&[self.data_ready_char], t);
            }
            if self.streaming
                && k.wrapping_sub(self.stream_base)
                    .is_multiple_of(u64::from(self.divisor))
            {
                let port = self.port_address();
                self.emit_records(port, k, t);
            }
        }
    }

    /// Feed host bytes received at `now`.
    pub fn input(&mut self, bytes: &[u8], now: Duration) {
        self.tick(now);
        if self.reset_held {
            return;
        }
        // An unfinished command abandoned for a long time: the Bird may hang (MAN p.150);
        // the emulator drops it instead.
        if self.cmd.is_some() && now.saturating_sub(self.last_input) > Duration::from_secs(1) {
            self.cmd = None;
        }
        self.last_input = now;
        for &b in bytes {
            self.byte(b, now);
        }
    }

    fn byte(&mut self, b: u8, now: Duration) {
        if self.super_prefix {
            self.super_prefix = false;
            self.target = Some(b);
            return;
        }
        if let Some((target, cmd, mut data)) = self.cmd.take() {
            data.push(b);
            let first = data.first().copied();
            match data_len(cmd, first) {
                Some(n) if data.len() < n => self.cmd = Some((target, cmd, data)),
                Some(_) => self.execute(target, cmd, &data, now),
                None => self.set_error(target, 6),
            }
            return;
        }
        // RS232 TO FBB prefixes (MAN p.98).
        let prefix = match (self.config.mode, b) {
            (AddressingMode::SuperExpanded, 0xA0) => {
                self.super_prefix = true;
                return;
            }
            (AddressingMode::Normal, 0xF1..=0xFE) => Some(b - 0xF0),
            (AddressingMode::Expanded, 0xF1..=0xFE) => Some(b - 0xF0),
            (AddressingMode::Expanded, 0xFF) if self.config.options.expanded_ff_is_address_15 => {
                Some(15)
            }
            (AddressingMode::Expanded, 0xE0..=0xEE) => Some(b - 0xE0 + 16),
            _ => None,
        };
        if let Some(a) = prefix {
            self.target = Some(a);
            return;
        }
        let target = self.target.take();
        match data_len(b, None) {
            Some(0) => self.execute(target, b, &[], now),
            Some(_) => self.cmd = Some((target, b, Vec::new())),
            None => self.set_error(target, 6),
        }
    }

    fn unit_index(&self, address: u8) -> Option<usize> {
        self.units.iter().position(|u| u.cfg.address == address)
    }

    fn set_error(&mut self, target: Option<u8>, code: u8) {
        let a = target.unwrap_or(self.port_address());
        let i = self.unit_index(a).unwrap_or(0);
        if let Some(u) = self.units.get_mut(i) {
            u.error = code;
            u.error_extra = 0;
        }
    }

    fn execute(&mut self, target: Option<u8>, cmd: u8, data: &[u8], now: Duration) {
        let port = self.port_address();
        let addr = target.unwrap_or(port);
        let Some(i) = self.unit_index(addr) else {
            // No such unit on the FBB: the master reports "no FBB command response".
            self.set_error(None, 13);
            if let Some(u) = self.units.first_mut() {
                u.error_extra = addr;
            }
            return;
        };
        let master_only = matches!(
            cmd,
            b'@' | b'?' | b'Q' | b'R' | b'S' | b'T' | b'F' | b'G' | b'A' | b'/' | b'0'
        ) || (cmd == b'P'
            && matches!(data.first(), Some(6 | 7 | 8 | 9 | 29 | 35 | 50)));
        if master_only && addr != port {
            self.set_error(target, 7);
            return;
        }
        if let Some(f) = RecordFormat::from_command_byte(cmd) {
            // A format command also ends STREAM (MAN p.101).
            self.units[i].format = f;
            self.streaming = false;
            return;
        }
        match cmd {
            b'B' => {
                self.streaming = false;
                let k = self.current_cycle();
                self.emit_records(addr, k, now);
            }
            b'@' => {
                if !self.configured {
                    self.set_error(target, 9);
                } else if !self.streaming {
                    self.streaming = true;
                    // Reports start with the next cycle and follow the divisor from there.
                    self.stream_base = self.next_cycle;
                }
            }
            b'?' => self.streaming = false,
            b'Q' => self.divisor = 1,
            b'R' => self.divisor = 2,
            b'S' => self.divisor = 8,
            b'T' => self.divisor = 32,
            b'P' => self.change(i, target, data, now),
            b'O' => self.examine(i, target, data[0], now),
            b'L' => match Hemisphere::from_bytes(data[0], data[1]) {
                Some(h) => self.units[i].hemisphere = h,
                None => self.set_error(target, 6),
            },
            b'M' => self.units[i].button_mode = data[0] == 1,
            b'N' => {
                let b = self.config.button;
                self.emit(&[b], now);
            }
            b'J' => self.units[i].align = rotation_of(sin_cos_angles(data)),
            b'q' => {
                self.units[i].angle_align2 = words3(data);
                self.units[i].align = rotation_of(angle_words(words3(data)));
            }
            b'H' => self.set_reference(i, addr == port, sin_cos_angles(data)),
            b'r' => {
                self.units[i].reference_frame2 = words3(data);
                self.set_reference(i, addr == port, angle_words(words3(data)));
            }
            b'u' => {
                // BORESIGHT: the current orientation (relative to the reference frame)
                // becomes zero (MAN p.69).
                let k = self.current_cycle();
                self.units[i].align = UnitQuaternion::identity();
                let q = self.measure(i, k).orientation;
                self.units[i].align = q;
            }
            b'v' => self.units[i].align = UnitQuaternion::identity(),
            b'K' => self.units[i].offset = words3(data),
            b's' => {
                let u = &mut self.units[i];
                match data[0] {
                    0 => u.metal[0] = 0,
                    1 => u.metal[0] = 1,
                    f @ 2..=5 => u.metal[usize::from(f) - 1] = data[1],
                    _ => u.error = 6,
                }
            }
            b't' => {
                let m = self.metal_value(i);
                self.emit(&[m], now);
            }
            b'0' => {
                let (a, n) = (data[0] >> 4, data[0] & 0x0F);
                let ok = self
                    .unit_index(a)
                    .is_some_and(|j| self.units[j].cfg.transmitter && n <= 3);
                if !ok {
                    self.set_error(target, 29);
                }
            }
            b'F' => self.asleep = false,
            b'G' => self.asleep = true,
            b'A' => {
                self.sync = data[0];
                if data[0] == 255 {
                    // Pickup diagnostics: voltage word, count word (MAN p.105).
                    let counts = (500_000.0 * f64::from(self.config.crystal_mhz)
                        / (8.0 * self.rate_hz)) as u16;
                    let [c0, c1] = counts.to_le_bytes();
                    self.emit(&[0xFF, 0x7F, c0, c1], now);
                }
            }
            b'/' => {
                // FBB RESET: slaves return to power-up; the flock needs AUTO-CONFIG.
                let standalone = self.standalone();
                for u in self.units.iter_mut().skip(1) {
                    *u = Unit::power_up(
                        u.cfg,
                        &self.config.options,
                        &mut self.rng,
                        &self.config.noise,
                    );
                }
                self.configured = standalone;
                self.streaming = false;
            }
            0x13 => self.xoff = true,
            0x11 => self.xoff = false,
            _ => self.set_error(target, 6),
        }
    }

    /// REFERENCE FRAME sent to the master applies to every Bird, to a slave only to it
    /// (MAN p.94–96).
    fn set_reference(&mut self, i: usize, to_master: bool, a: EulerAngles) {
        let r = rotation_of(a);
        if to_master {
            for u in &mut self.units {
                u.reference = r;
            }
        } else {
            self.units[i].reference = r;
        }
    }

    fn metal_value(&self, i: usize) -> u8 {
        let u = &self.units[i];
        if u.metal[0] == 0 { 0 } else { u.metal[1] / 8 }
    }

    fn change(&mut self, i: usize, target: Option<u8>, data: &[u8], now: Duration) {
        let p = data[0];
        let v = &data[1..];
        let w = |k: usize| u16::from_le_bytes([v[2 * k], v[2 * k + 1]]);
        let table = || -> [i16; 7] { std::array::from_fn(|k| w(k) as i16) };
        match p {
            3 => {
                // 144 in is fixed with an ERT (MAN p.114): the change is ignored.
                if !self.units.iter().any(|x| x.cfg.ert) {
                    self.units[i].scale = if w(0) == 1 {
                        Scale::Inches72
                    } else {
                        Scale::Inches36
                    };
                }
            }
            4 => self.units[i].filter = v[0],
            5 => self.units[i].alpha_min = table(),
            12 => self.units[i].vm = table(),
            13 => self.units[i].alpha_max = table(),
            6 => {
                // rate = 1000 / (4·COUNT·8/crystal/1000 + 0.3) (MAN p.116).
                let ms = f64::from(w(0)) * 8.0 / f64::from(self.config.crystal_mhz) / 1000.0;
                self.set_rate(1000.0 / (4.0 * ms + 0.3), now);
            }
            7 => self.set_rate(f64::from(w(0)) / 256.0, now),
            8 => self.data_ready = v[0] == 1,
            9 => self.data_ready_char = v[0],
            11 => self.error_mask = v[0],
            14 => self.units[i].sudden_lock = v[0] == 1,
            17 => self.units[i].xyz_reference = v[0] == 1,
            18 => self.transmitter_mode = v[0],
            20 => self.units[i].line_frequency = v[0],
            22 => match Hemisphere::from_bytes(v[0], v[1]) {
                Some(h) => self.units[i].hemisphere = h,
                None => self.set_error(target, 6),
            },
            23 => {
                self.units[i].angle_align2 = words3(v);
                self.units[i].align = rotation_of(angle_words(words3(v)));
            }
            24 => {
                let port = self.port_address();
                self.units[i].reference_frame2 = words3(v);
                let master = self.units[i].cfg.address == port;
                self.set_reference(i, master, angle_words(words3(v)));
            }
            28 => {
                for k in 0..5 {
                    self.units[i].metal[k] = v[2 * k];
                }
            }
            29 => {
                if (1..=127).contains(&v[0]) {
                    self.divisor = u32::from(v[0]);
                } else {
                    self.set_error(target, 6);
                }
            }
            32 => self.units[i].host_delay = w(0),
            35 => self.group = v[0] == 1 && !self.standalone(),
            50 => self.auto_config(target, v[0]),
            _ => self.set_error(target, 6),
        }
    }

    fn set_rate(&mut self, hz: f64, now: Duration) {
        if !(1.0..=200.0).contains(&hz) {
            self.set_error(None, 6);
            return;
        }
        // The next cycle comes one new period after the change.
        self.tick(now);
        self.cycle_base = self.next_cycle - 1;
        self.epoch = now;
        self.rate_hz = hz;
    }

    /// FBB AUTO-CONFIGURATION (MAN p.131): units 1..=n must all be present.
    fn auto_config(&mut self, target: Option<u8>, n: u8) {
        if self.standalone() {
            self.set_error(target, 6);
            return;
        }
        let present = (1..=n).all(|a| self.unit_index(a).is_some());
        if n == 0 || !present {
            self.configured = false;
            self.running_units = 0;
            self.set_error(target, 19);
            return;
        }
        if (1..=n).any(|a| {
            self.unit_index(a)
                .is_some_and(|i| !self.units[i].cfg.sensor && a != 1)
        }) {
            // A slave without a sensor (MAN p.140 error 33).
            self.set_error(target, 33);
        }
        // Re-sending AUTO-CONFIG clears most errors (MAN p.135).
        for u in &mut self.units {
            if u.error != 33 {
                u.error = 0;
            }
        }
        self.configured = true;
        self.running_units = n;
        self.group = false;
        self.streaming = false;
    }

    fn running(&self, u: &Unit) -> bool {
        self.configured && (self.standalone() || u.cfg.address <= self.running_units)
    }

    fn examine(&mut self, i: usize, target: Option<u8>, p: u8, now: Duration) {
        let Some(param) = Parameter::from_number(p) else {
            self.set_error(target, 6);
            return;
        };
        let mut r: Vec<u8> = Vec::with_capacity(16);
        let word = |r: &mut Vec<u8>, w: u16| r.extend_from_slice(&w.to_le_bytes());
        let u = self.units[i].clone();
        match param {
            Parameter::Status => {
                let running = self.running(&u) && !self.asleep;
                let mut s: u16 = 0;
                if u.cfg.address == 1 || self.standalone() {
                    s |= 1 << 15;
                }
                if self.configured {
                    s |= 1 << 14;
                }
                if u.error != 0 {
                    s |= 1 << 13;
                }
                if running == self.config.options.b12_set_while_running {
                    s |= 1 << 12;
                }
                if self.config.mode != AddressingMode::Normal {
                    s |= 1 << 10;
                }
                if self.sync == 0 {
                    s |= 1 << 8;
                }
                if self.xoff {
                    s |= 1 << 6;
                }
                if !running {
                    s |= 1 << 5;
                }
                s |= u16::from(u.format.status_code()) << 1;
                if self.streaming {
                    s |= 1;
                }
                word(&mut r, s);
            }
            Parameter::SoftwareRevision => {
                r.extend_from_slice(&[self.config.revision.0, self.config.revision.1])
            }
            Parameter::CrystalSpeed => r.extend_from_slice(&[self.config.crystal_mhz, 0]),
            Parameter::PositionScaling => {
                // With an ERT the Bird may still say 36 (SZG, §7.1): it says 0 here.
                word(&mut r, u16::from(u.scale == Scale::Inches72))
            }
            Parameter::FilterOnOff => word(&mut r, u16::from(u.filter)),
            Parameter::DcAlphaMin => u.alpha_min.iter().for_each(|&x| word(&mut r, x as u16)),
            Parameter::DcVm => u.vm.iter().for_each(|&x| word(&mut r, x as u16)),
            Parameter::AlphaMax => u.alpha_max.iter().for_each(|&x| word(&mut r, x as u16)),
            Parameter::MeasurementRateCount => {
                let count = ((1000.0 / self.rate_hz - 0.3) / 4.0
                    * 1000.0
                    * f64::from(self.config.crystal_mhz)
                    / 8.0)
                    .round() as u16;
                word(&mut r, count)
            }
            Parameter::MeasurementRate => word(&mut r, (self.rate_hz * 256.0).round() as u16),
            Parameter::DataReadyEnable => r.push(u8::from(self.data_ready)),
            Parameter::DataReadyChar => r.push(self.data_ready_char),
            Parameter::ErrorCode => {
                r.push(u.error);
                self.units[i].error = 0; // reading clears it (MAN p.119)
            }
            Parameter::ErrorDetectMask => r.push(self.error_mask),
            Parameter::SuddenOutputChangeLock => r.push(u8::from(u.sudden_lock)),
            Parameter::ModelId => {
                let id = if u.cfg.ert {
                    b"6DERC     "
                } else {
                    b"6DFOB     "
                };
                r.extend_from_slice(id)
            }
            Parameter::ExpandedErrorCode => {
                r.extend_from_slice(&[u.error, u.error_extra]);
                self.units[i].error = 0;
            }
            Parameter::XyzReferenceFrame => r.push(u8::from(u.xyz_reference)),
            Parameter::TransmitterMode => r.push(self.transmitter_mode),
            Parameter::AddressingMode => r.push(match self.config.mode {
                AddressingMode::Normal => 0,
                AddressingMode::Expanded => 1,
                AddressingMode::SuperExpanded => 3,
            }),
            Parameter::LineFrequency => r.push(u.line_frequency),
            Parameter::FbbAddress => r.push(u.cfg.address),
            Parameter::Hemisphere => r.extend_from_slice(&u.hemisphere.bytes()),
            Parameter::AngleAlign2 => u.angle_align2.iter().for_each(|&x| word(&mut r, x as u16)),
            Parameter::ReferenceFrame2 => u
                .reference_frame2
                .iter()
                .for_each(|&x| word(&mut r, x as u16)),
            Parameter::BirdSerialNumber
            | Parameter::SensorSerialNumber
            | Parameter::TransmitterSerialNumber => word(&mut r, 1000 + u16::from(u.cfg.address)),
            Parameter::Metal => u.metal.iter().for_each(|&x| word(&mut r, u16::from(x))),
            Parameter::ReportRate => r.push(self.divisor.min(127) as u8),
            Parameter::HostResponseDelay => word(&mut r, u.host_delay),
            Parameter::GroupMode => r.push(u8::from(self.group)),
            Parameter::FlockStatus => {
                let n = self.config.mode.flock_status_len();
                for a in 1..=n as u8 {
                    let b = match self.unit_index(a) {
                        Some(j) => {
                            let x = &self.units[j];
                            let mut b = 0x80;
                            if self.running(x) && !self.asleep {
                                b |= 0x40;
                            }
                            if x.cfg.sensor {
                                b |= 0x20;
                            }
                            if x.cfg.ert {
                                b |= 0x10;
                            }
                            if x.cfg.transmitter {
                                b |= 0x01;
                            }
                            b
                        }
                        None => 0,
                    };
                    r.push(b);
                }
            }
            Parameter::AutoConfig => {
                let mut running: u128 = 0;
                for x in &self.units {
                    if self.running(x) && x.cfg.address > 0 {
                        running |= 1u128 << x.cfg.address;
                    }
                }
                r.push(u8::from(!self.standalone()));
                word(&mut r, (running & 0x7FFE) as u16);
                word(&mut r, 0);
                let extra = self.config.mode.auto_config_len() - 5;
                for k in 0..extra / 2 {
                    word(&mut r, (running >> (15 + 16 * k)) as u16);
                }
            }
        }
        self.emit(&r, now);
    }

    /// The records a POINT to `addr` (or a stream cycle) produces at cycle `k`.
    fn emit_records(&mut self, addr: u8, k: u64, now: Duration) {
        if !self.configured {
            // Not documented (§18 q2): an unconfigured flock stays silent.
            return;
        }
        let port = self.port_address();
        let indices: Vec<usize> = if self.group && addr == port {
            (0..self.units.len())
                .filter(|&j| self.units[j].cfg.sensor && self.running(&self.units[j]))
                .collect()
        } else {
            self.unit_index(addr).into_iter().collect()
        };
        let mut bytes = Vec::with_capacity(40 * indices.len());
        for j in indices {
            self.record(j, k, &mut bytes);
        }
        self.emit(&bytes, now);
    }

    fn measure(&mut self, j: usize, k: u64) -> Pose {
        let t = self.cycle_time(k);
        let u = &self.units[j];
        if let (true, Some(p)) = (self.asleep, u.frozen) {
            // SLEEP: the transmitter is off, the Bird answers with frozen data (MAN p.100).
            return p;
        }
        let addr = u.cfg.address;
        let truth = self.motion.pose(addr, k, t);
        let n = self.config.noise;
        let range = truth.position.norm().max(1.0);
        let grow = (range / n.reference_range_mm).powf(n.range_exponent);
        let dp = self.rng.vector(n.resolution_mm * grow);
        let dr = self.rng.vector(n.resolution_rad * grow);
        let u = &mut self.units[j];
        let mut p = truth.position + u.bias_position + dp;
        let q = UnitQuaternion::from_scaled_axis(dr) * u.bias_rotation * truth.orientation;
        // REFERENCE FRAME rotates the orientation reference (positions too if parameter 17
        // is set); ANGLE ALIGN removes the sensor's misalignment (MAN p.65, p.94, p.122).
        let q = u.reference.inverse() * q * u.align.inverse();
        if u.xyz_reference {
            p = u.reference.inverse() * p;
        }
        // OFFSET: positions of a point fixed on the sensor (MAN p.86).
        let o = Vector3::new(
            u.scale.word_to_mm(u.offset[0]),
            u.scale.word_to_mm(u.offset[1]),
            u.scale.word_to_mm(u.offset[2]),
        );
        p += q * o;
        // Hemisphere: the selected component carries the hemisphere's sign (MAN p.76).
        let (axis, sign) = u.hemisphere.axis_sign();
        if sign * p[axis] < 0.0 {
            p = -p;
        }
        let pose = Pose {
            position: p,
            orientation: q,
        };
        u.frozen = Some(pose);
        pose
    }

    fn record(&mut self, j: usize, k: u64, out: &mut Vec<u8>) {
        let pose = self.measure(j, k);
        let metal = self.metal_value(j);
        let u = &self.units[j];
        let words = pose_words(
            u.format,
            &pose.position,
            &pose.orientation,
            u.scale,
            &self.config.options,
        );
        encode_record(
            words.as_slice(),
            u.button_mode.then_some(self.config.button),
            (u.metal[0] != 0).then_some(metal),
            self.group.then_some(u.cfg.address),
            out,
        );
    }

    fn emit(&mut self, bytes: &[u8], now: Duration) {
        if self.reset_held || (self.xoff && !bytes.is_empty()) {
            return;
        }
        let bt = byte_time(self.config.baud);
        self.line_free = self.line_free.max(now);
        for &b in bytes {
            self.line_free += bt;
            self.out.push_back((self.line_free, b));
        }
    }

    /// Bytes whose last bit has left the line by `now`.
    pub fn take_output(&mut self, now: Duration, out: &mut Vec<u8>) {
        self.tick(now);
        if self.dtr_low {
            return;
        }
        while let Some(&(t, b)) = self.out.front() {
            if t > now {
                break;
            }
            out.push(b);
            self.out.pop_front();
        }
    }

    /// When the next queued byte finishes on the line, if any.
    pub fn next_output(&self) -> Option<Duration> {
        if self.dtr_low {
            return None;
        }
        self.out.front().map(|&(t, _)| t)
    }

    /// Discard queued output (the host flushed its input and the line carried nothing).
    pub fn drop_output_until(&mut self, now: Duration) {
        while self.out.front().is_some_and(|&(t, _)| t <= now) {
            self.out.pop_front();
        }
    }
}

/// Azimuth, elevation, roll from the six sin/cos words of `J` / `H` (MAN p.65, p.95).
fn sin_cos_angles(data: &[u8]) -> EulerAngles {
    let w = |k: usize| f64::from(i16::from_le_bytes([data[2 * k], data[2 * k + 1]]));
    EulerAngles {
        azimuth: w(0).atan2(w(1)),
        elevation: w(2).atan2(w(3)),
        roll: w(4).atan2(w(5)),
    }
}

/// Azimuth, elevation, roll from three angle words (`q` / `r`, MAN p.67, p.96).
fn angle_words(w: [i16; 3]) -> EulerAngles {
    EulerAngles {
        azimuth: word_to_angle(w[0]),
        elevation: word_to_angle(w[1]),
        roll: word_to_angle(w[2]),
    }
}

fn rotation_of(a: EulerAngles) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&a.rotation())
}

fn words3(v: &[u8]) -> [i16; 3] {
    std::array::from_fn(|k| i16::from_le_bytes([v[2 * k], v[2 * k + 1]]))
}

/// The emulator as an in-process [`Transport`] on a virtual clock: `wait` and reads
/// advance time; nothing sleeps. Deterministic for a given seed.
#[derive(Debug)]
pub struct VirtualPort {
    emulator: Emulator,
    now: Duration,
    timeout: Duration,
    pending: VecDeque<u8>,
}

impl VirtualPort {
    /// A virtual port onto `emulator`.
    pub fn new(emulator: Emulator) -> VirtualPort {
        VirtualPort {
            emulator,
            now: Duration::ZERO,
            timeout: Duration::from_millis(50),
            pending: VecDeque::new(),
        }
    }

    /// The emulator behind the port.
    pub fn emulator(&self) -> &Emulator {
        &self.emulator
    }

    /// The emulator, mutably.
    pub fn emulator_mut(&mut self) -> &mut Emulator {
        &mut self.emulator
    }
}

impl Read for VirtualPort {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.pending.is_empty() {
            let deadline = self.now + self.timeout;
            let mut out = Vec::new();
            loop {
                self.emulator.take_output(self.now, &mut out);
                if !out.is_empty() {
                    break;
                }
                let next = self
                    .emulator
                    .next_output()
                    .unwrap_or(self.emulator.next_event())
                    .min(self.emulator.next_event());
                if next > deadline {
                    self.now = deadline;
                    return Err(io::ErrorKind::TimedOut.into());
                }
                self.now = next.max(self.now);
            }
            self.pending.extend(out);
        }
        let n = buf.len().min(self.pending.len());
        for (slot, b) in buf.iter_mut().zip(self.pending.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }
}

impl Write for VirtualPort {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        // The host's bytes take line time too.
        self.now += byte_time(self.emulator.config.baud).mul_f64(buf.len() as f64);
        self.emulator.input(buf, self.now);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Transport for VirtualPort {
    fn set_rts(&mut self, asserted: bool) -> Result<()> {
        self.emulator.set_reset(asserted, self.now);
        Ok(())
    }
    fn set_dtr(&mut self, asserted: bool) -> Result<()> {
        self.emulator.set_dtr(asserted);
        Ok(())
    }
    fn carrier_detect(&mut self) -> Result<Option<bool>> {
        Ok(Some(self.emulator.flying()))
    }
    fn has_modem_lines(&self) -> bool {
        true
    }
    fn clear_input(&mut self) -> Result<()> {
        self.pending.clear();
        self.emulator.drop_output_until(self.now);
        Ok(())
    }
    fn wait(&mut self, d: Duration) {
        self.now += d;
        self.emulator.tick(self.now);
    }
    fn now(&self) -> Duration {
        self.now
    }
    fn set_read_timeout(&mut self, d: Duration) -> Result<()> {
        self.timeout = d;
        Ok(())
    }
}

/// The emulator on a pseudo-terminal, in real time. The driver opens [`PtyEmulator::path`]
/// like any serial port. Dropping it (or [`PtyEmulator::disconnect`]) closes the pty, which
/// the driver sees as a vanished port.
#[derive(Debug)]
pub struct PtyEmulator {
    path: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl PtyEmulator {
    /// Start the emulator on a new pty pair (unix).
    #[cfg(unix)]
    pub fn spawn(emulator: Emulator) -> Result<PtyEmulator> {
        use serialport::{SerialPort, TTYPort};
        let (mut master, slave) = TTYPort::pair()?;
        let path = slave
            .name()
            .ok_or(Error::Unsupported("pty without a name"))?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("fob-emulator".into())
            .spawn(move || {
                // Holding the slave keeps the pty alive while the driver reopens it.
                let _slave = slave;
                let mut emu = emulator;
                let epoch = Instant::now();
                let mut buf = [0u8; 256];
                let mut out = Vec::new();
                while !flag.load(Ordering::Relaxed) {
                    let now = epoch.elapsed();
                    out.clear();
                    emu.take_output(now, &mut out);
                    if !out.is_empty() && master.write_all(&out).is_err() {
                        std::thread::sleep(Duration::from_millis(1));
                    }
                    let now = epoch.elapsed();
                    let next = emu
                        .next_output()
                        .unwrap_or(emu.next_event())
                        .min(emu.next_event());
                    let wait = next
                        .saturating_sub(now)
                        .clamp(Duration::from_micros(100), Duration::from_millis(5));
                    let _ = master.set_timeout(wait);
                    match master.read(&mut buf) {
                        Ok(n) if n > 0 => emu.input(&buf[..n], epoch.elapsed()),
                        Ok(_) => {}
                        Err(e) if e.kind() == io::ErrorKind::TimedOut => {}
                        Err(_) => std::thread::sleep(wait),
                    }
                }
            })?;
        Ok(PtyEmulator {
            path,
            stop,
            thread: Some(thread),
        })
    }

    /// The device path to open (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Stop the emulator and close the pty (the port vanishes for the driver).
    pub fn disconnect(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for PtyEmulator {
    fn drop(&mut self) {
        self.shutdown();
    }
}
