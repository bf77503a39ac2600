//! The `dualeuler` command: argument definitions (clap) and the commands' I/O.
//!
//! The command-line program is the only place besides the driver and Python that does I/O
//! (style guide §5): it spawns the emulator, opens ports, draws progress bars, reads and writes
//! files, and prints; the computations are the library's ([`dualeuler_studies::gimbal`], [`crate::demo`]).
//! `main` parses the arguments, calls [`run`] and maps a [`CliError`] to its exit code.

use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand, ValueEnum};
use fob_driver::emulator::{
    Counter, Emulator, EmulatorConfig, MotionSource, NoiseModel, PoseTable, PtyEmulator,
    VirtualPort,
};
use fob_driver::{Flock, Options, RecordFormat, Replay, Serial, TimedRecord, Transport};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use dualeuler::markers;
use dualeuler::sqp::SqpOptions;
use dualeuler_studies::ankle;
use dualeuler_studies::gimbal::{
    self, Acquisition, ErrorTable, Estimator, Gimbal, GimbalError, GimbalMotion, Protocol,
    Reference, Step, StepResult, StepSelector,
};

use crate::figures;

/// The conventions, printed by `dualeuler --help`.
pub const CONVENTIONS: &str = "\
Conventions (Ying & Kim 2002; the full contract is docs/conventions.md):
  A pose maps x_F = R x_M + t (moving segment M in fixed segment F); column vectors.
  Dual Euler angles: three successive screw motions, each a dual angle θ + εd = a rotation θ
  about and a translation d along one axis. The paper's sequence is ZYX: intrinsic (moving
  axes, successive right multiplication), first about z, then the new y (y′), then the new
  x (x″). Sequences are scipy strings: upper case intrinsic, lower case extrinsic.
  Units: millimetres and radians inside; tables print degrees and millimetres.
  Flock of Birds: positions in mm in the transmitter frame, orientation sensor → transmitter.

Exit codes: 0 success, 2 bad arguments, 3 unreadable or invalid input file, 4 serial port or
device failure, 5 analysis failure, 6 output file not writable.";

/// The `dualeuler` command line.
#[derive(Parser, Debug)]
#[command(
    name = "dualeuler",
    version,
    about = "Dual Euler angles (Ying & Kim, J. Biomech. 35 (2002) 1647–1657): the gimbal test, \
             the Flock of Birds and the emulator",
    after_help = CONVENTIONS,
    arg_required_else_help = true
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Reproduce Table 1 (Section 3.1): the gimbal accuracy test through the Flock of Birds
    /// (the emulator on a pseudo-terminal unless --port names a real Flock), both estimators.
    ///
    /// Three nested frames on 1.2 mm/turn threads turn about z (frame 1, on the base), y′
    /// (frame 2, on frame 1) and x″ (frame 3, on frame 2): the ZYX dual Euler angles of frame 3
    /// relative to its initial pose are the three screws θ + εd, d = 1.2 mm · (k + θ/360°) after
    /// k whole turns. Protocol: θ = −40° … 40° in 5° steps at k = 0 … 6 turns (initial
    /// translations 0 … 7.2 mm). At each step a fresh stream of the sensor on frame 3 is
    /// recorded; four points fixed on frame 3 are computed from each record, fitted against
    /// their initial positions (closed form, and the paper's SQP), and the ZYX dual Euler angles
    /// extracted. Error: |θ̂ − θ| (degrees) and |d̂ − d| (mm) per dual angle and step; the table
    /// gives mean ± s.d. over all steps beside the paper's Table 1.
    Gimbal(GimbalArgs),
    /// Run the Flock of Birds emulator on a pseudo-terminal and print its path.
    Emulate(EmulateArgs),
    /// Capture a Flock's stream to a .bin file and its .meta sidecar.
    Record(RecordArgs),
    /// Decode a capture and print a summary of its records.
    Replay(ReplayArgs),
    /// The ankle study (Sections 3.2–4): landmarks by stylus pivoting, three
    /// dorsiflexion–plantarflexion trials through the Flock, the ZYX dual Euler angles of the
    /// foot relative to the shank as a CSV and Figs. 5–6 as PNG. Default input:
    /// the embedded captures (data/ankle, recorded through the emulator with the manual's
    /// noise); --captures reads a study directory, --record makes a new one first.
    Ankle(AnkleArgs),
    /// The ZYX dual Euler angles of the foot relative to the shank for a whole optical trial
    /// (.c3d, .trc, .csv): the named clusters are fitted to their reference-frame
    /// configuration (closed form); frames missing markers are invalid (NaN, valid = 0).
    Angles(AnglesArgs),
    /// The dual Euler angles of a sample motion in all 24 conventions.
    Demo,
}

/// Emulated noise.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Noise {
    /// The manual's specification (MAN p.153): 0.07 in / 0.5° RMS static accuracy, 0.03 in /
    /// 0.1° resolution at 12 in.
    Manual,
    /// No noise (the 16-bit words of the records still quantise).
    None,
}

impl Noise {
    fn model(self) -> NoiseModel {
        match self {
            Self::Manual => NoiseModel::manual(),
            Self::None => NoiseModel::none(),
        }
    }
}

/// How the protocol combines the frames.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProtocolArg {
    /// All three frames at the same angle at each step (119 steps).
    Together,
    /// One frame at a time, the others at zero (357 steps).
    EachFrame,
}

/// Arguments of `dualeuler gimbal`.
#[derive(Args, Debug)]
pub struct GimbalArgs {
    /// Emulator noise.
    #[arg(long, value_enum, default_value_t = Noise::Manual)]
    pub noise: Noise,
    /// Emulator noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Records kept at each step (one fresh stream per step; the fit averages them).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub records_per_step: u32,
    /// Records dropped at the start of each step's stream (the reading settles; see
    /// `dualeuler_studies::gimbal::acquire`).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub settle_records: u32,
    /// Records kept at the initial position.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub initial_records: u32,
    /// How the frames are combined at each step.
    #[arg(long, value_enum, default_value_t = ProtocolArg::Together)]
    pub protocol: ProtocolArg,
    /// Run only every N-th step of the protocol (a quick look; 1 = the whole protocol).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub every: u32,
    /// A real Flock (one standalone Bird, sensor on frame 3): the operator is asked to set the
    /// gimbal at each step. Without it the emulator runs on a pseudo-terminal.
    #[arg(long)]
    pub port: Option<String>,
    /// Run the emulator in-process on a virtual clock instead of a pseudo-terminal: no
    /// waiting, and for a given seed the same records on every run (on the pseudo-terminal
    /// the number of measurements between steps, hence the noise draws, depend on timing).
    #[arg(long, conflicts_with = "port")]
    pub virtual_clock: bool,
    /// Baud rate.
    #[arg(long, default_value_t = 115_200)]
    pub baud: u32,
    /// Write the per-step results (both estimators) to this CSV file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Arguments of `dualeuler emulate`.
#[derive(Args, Debug)]
pub struct EmulateArgs {
    /// Emulated Birds (0 = one standalone Bird).
    #[arg(long, default_value_t = 0)]
    pub birds: u8,
    /// Motion: `gimbal` (the sensor on the gimbal at its initial position), `counter`
    /// (numbered poses), or a pose-table file (lines `t_s bird x y z qw qx qy qz`).
    #[arg(long, default_value = "gimbal")]
    pub motion: String,
    /// Noise.
    #[arg(long, value_enum, default_value_t = Noise::Manual)]
    pub noise: Noise,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop after this many seconds (default: run until killed).
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// Arguments of `dualeuler record`.
#[derive(Args, Debug)]
pub struct RecordArgs {
    /// Serial port of the Flock (or of `dualeuler emulate`).
    #[arg(long)]
    pub port: String,
    /// Capture file (`.bin`; the sidecar is written beside it).
    #[arg(long)]
    pub out: PathBuf,
    /// Records to capture.
    #[arg(long, default_value_t = 1000)]
    pub count: u64,
    /// Record format: position, angles, matrix, position-angles, position-matrix,
    /// quaternion, position-quaternion.
    #[arg(long, default_value = "position-quaternion")]
    pub format: String,
    /// Birds of a flock on the port (0 = one standalone Bird).
    #[arg(long, default_value_t = 0)]
    pub flock: u8,
    /// Baud rate.
    #[arg(long, default_value_t = 115_200)]
    pub baud: u32,
}

/// Arguments of `dualeuler replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// Capture file (`.bin` with its `.meta` sidecar).
    pub file: PathBuf,
}

/// The marker-fit estimator of `ankle`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// The closed form.
    ClosedForm,
    /// The paper's SQP estimator (slow: about 0.01 s a frame in a release build).
    Paper,
}

/// Arguments of `ankle`.
#[derive(Args, Debug)]
pub struct AnkleArgs {
    /// A study directory (study.txt and the captures it names) instead of the embedded one.
    #[arg(long)]
    pub captures: Option<PathBuf>,
    /// Record a new study through the emulator into this directory, then analyse it.
    #[arg(long, conflicts_with = "captures")]
    pub record: Option<PathBuf>,
    /// Noise of a study made with --record.
    #[arg(long, value_enum, default_value_t = Noise::Manual)]
    pub noise: Noise,
    /// Emulator seed of a study made with --record.
    #[arg(long, default_value_t = ankle::DEFAULT_SEED)]
    pub seed: u64,
    /// The marker-fit estimator.
    #[arg(long, value_enum, default_value_t = MethodArg::ClosedForm)]
    pub method: MethodArg,
    /// Fit the raw foot-marker coordinates (no GCV smoothing spline).
    #[arg(long)]
    pub no_smoothing: bool,
    /// Directory for the CSV and the figures.
    #[arg(long, default_value = "ankle-out")]
    pub out: PathBuf,
    /// Write the CSV only.
    #[arg(long)]
    pub no_figures: bool,
}

/// The leg of `angles --landmarks`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SideArg {
    /// Right leg.
    Right,
    /// Left leg.
    Left,
}

/// Arguments of `angles`.
#[derive(Args, Debug)]
pub struct AnglesArgs {
    /// The marker file: .c3d, .trc or .csv (time_s,NAME_x,NAME_y,NAME_z,… in mm).
    pub file: PathBuf,
    /// Shank markers (at least three), comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    pub shank: Vec<String>,
    /// Foot markers (at least three), comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    pub foot: Vec<String>,
    /// Markers on MM,LM,HF,TT: the anatomical frame of Section 3.3 at the reference frame.
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["origin", "axes"])]
    pub landmarks: Vec<String>,
    /// The leg, for --landmarks.
    #[arg(long, value_enum, default_value_t = SideArg::Right)]
    pub side: SideArg,
    /// Lab axes with the origin at the centroid of these markers (default: the foot markers).
    #[arg(long, value_delimiter = ',', conflicts_with = "axes")]
    pub origin: Vec<String>,
    /// Axes from three markers ORIGIN,X,Y (X towards X, Y towards Y, Z = X × Y).
    #[arg(long, value_delimiter = ',')]
    pub axes: Vec<String>,
    /// The reference frame (default: the first frame with every named marker).
    #[arg(long)]
    pub reference_frame: Option<usize>,
    /// Sampling rate, Hz, of a CSV without a time column.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Write the table to this file instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// What can go wrong in a command; each kind has its own exit code ([`CliError::exit_code`]).
#[derive(Debug)]
pub enum CliError {
    /// An argument the command cannot use.
    Argument(String),
    /// An input file that cannot be read or is not valid.
    Input {
        /// The file.
        path: PathBuf,
        /// Why.
        source: fob_driver::Error,
    },
    /// The serial port or the device failed.
    Port {
        /// The port.
        path: String,
        /// Why.
        source: fob_driver::Error,
    },
    /// The gimbal test failed.
    Gimbal(GimbalError),
    /// The ankle study failed.
    Ankle(ankle::AnkleError),
    /// The figures could not be drawn (the CSV was written unless the error says otherwise).
    Figures(figures::FigureError),
    /// A marker file or its analysis failed.
    Markers {
        /// The file.
        path: PathBuf,
        /// Why.
        source: markers::MarkerError,
    },
    /// An output file could not be written.
    Output {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl CliError {
    /// The process exit code: 2 arguments, 3 input files, 4 ports and devices, 5 analysis,
    /// 6 output files.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Argument(_) => 2,
            Self::Input { .. } => 3,
            Self::Port { .. } | Self::Gimbal(GimbalError::Driver(_)) => 4,
            Self::Gimbal(_) => 5,
            Self::Ankle(
                ankle::AnkleError::Io { .. }
                | ankle::AnkleError::Manifest { .. }
                | ankle::AnkleError::Capture(_)
                | ankle::AnkleError::BadSession { .. },
            ) => 3,
            Self::Ankle(_) => 5,
            Self::Figures(_) => 6,
            Self::Markers { source, .. } => match source {
                markers::MarkerError::Io { .. }
                | markers::MarkerError::C3d(_)
                | markers::MarkerError::Parse { .. }
                | markers::MarkerError::Units(_)
                | markers::MarkerError::UnknownFormat(_)
                | markers::MarkerError::Rate(_) => 3,
                markers::MarkerError::UnknownMarker(_)
                | markers::MarkerError::TooFewMarkers { .. }
                | markers::MarkerError::ReferenceOutOfRange { .. } => 2,
                _ => 5,
            },
            Self::Output { .. } => 6,
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Argument(what) => write!(f, "{what}"),
            Self::Input { path, source } => write!(f, "cannot use {}: {source}", path.display()),
            Self::Port { path, source } => write!(f, "port {path}: {source}"),
            Self::Gimbal(e) => write!(f, "gimbal test: {e}"),
            Self::Ankle(e) => write!(f, "ankle study: {e}"),
            Self::Figures(e) => write!(f, "figures: {e}"),
            Self::Markers { path, source } => write!(f, "{}: {source}", path.display()),
            Self::Output { path, source } => write!(f, "cannot write {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for CliError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Argument(_) => None,
            Self::Input { source, .. } | Self::Port { source, .. } => Some(source),
            Self::Gimbal(e) => Some(e),
            Self::Ankle(e) => Some(e),
            Self::Figures(e) => Some(e),
            Self::Markers { source, .. } => Some(source),
            Self::Output { source, .. } => Some(source),
        }
    }
}

impl From<GimbalError> for CliError {
    fn from(e: GimbalError) -> Self {
        Self::Gimbal(e)
    }
}

/// Run one command, printing its output to stdout (progress and notes to stderr).
///
/// # Errors
/// See [`CliError`].
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Gimbal(args) => run_gimbal(&args),
        Command::Emulate(args) => run_emulate(&args),
        Command::Record(args) => run_record(&args),
        Command::Replay(args) => run_replay(&args),
        Command::Ankle(args) => run_ankle(&args),
        Command::Angles(args) => run_angles(&args),
        Command::Demo => {
            print!("{}", crate::demo::sample_motion_table());
            Ok(())
        }
    }
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
fn progress_bar(len: usize, what: &'static str) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(len as u64), target);
    if let Ok(style) =
        ProgressStyle::with_template("{msg:<12} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what);
    bar
}

fn open_port(path: &str, baud: u32) -> Result<Flock<Serial>, CliError> {
    Flock::open(path, baud, Options::default()).map_err(|source| CliError::Port {
        path: path.to_string(),
        source,
    })
}

/// Ask the operator to set the gimbal (a real Flock): one line of stdin per step.
fn prompt_operator(steps: &[Step], step: Option<usize>) -> Result<(), GimbalError> {
    let what = match step {
        None => "the initial position (all frames at 0°, no turns)".to_string(),
        Some(i) => {
            let s = steps[i];
            let [a, b, c] = s.angles.map(f64::to_degrees);
            format!(
                "step {}/{}: {} whole turns, then frame 1 {a:+.0}°, frame 2 {b:+.0}°, frame 3 {c:+.0}°",
                i + 1,
                steps.len(),
                s.turns
            )
        }
    };
    eprint!("Set the gimbal to {what}; press Enter to record (Ctrl-D aborts) ");
    let mut line = String::new();
    match std::io::stdin().lock().read_line(&mut line) {
        Ok(0) => Err(GimbalError::Aborted("end of input".into())),
        Ok(_) => Ok(()),
        Err(e) => Err(GimbalError::Aborted(e.to_string())),
    }
}

/// Record the protocol from the emulated gimbal behind `flock`, with a progress bar.
fn record_emulated<T: Transport>(
    flock: &mut Flock<T>,
    steps: &[Step],
    args: &GimbalArgs,
    selector: &StepSelector,
) -> Result<Acquisition, CliError> {
    gimbal::prepare(flock)?;
    let bar = progress_bar(steps.len(), "recording");
    let acquisition = gimbal::acquire(
        flock,
        steps,
        args.initial_records as usize,
        args.records_per_step as usize,
        args.settle_records as usize,
        &mut |step| {
            selector.set(step);
            Ok(())
        },
        &mut |done| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    Ok(acquisition)
}

fn run_gimbal(args: &GimbalArgs) -> Result<(), CliError> {
    let kind = match args.protocol {
        ProtocolArg::Together => Protocol::Together,
        ProtocolArg::EachFrame => Protocol::EachFrame,
    };
    let steps: Vec<Step> = gimbal::protocol(kind)
        .into_iter()
        .step_by(args.every as usize)
        .collect();
    let setup = Gimbal::default();
    let started = Instant::now();
    let (acquisition, source) = match &args.port {
        None => {
            let (motion, selector) = GimbalMotion::new(&setup, &steps);
            let mut config = EmulatorConfig::standalone();
            config.noise = args.noise.model();
            config.seed = args.seed;
            config.baud = args.baud;
            let emulator = Emulator::new(config, Box::new(motion));
            let noise = match args.noise {
                Noise::Manual => format!("manual noise (MAN p.153), seed {}", args.seed),
                Noise::None => "noise off".to_string(),
            };
            if args.virtual_clock {
                let mut flock = Flock::new(VirtualPort::new(emulator), Options::default());
                let acquisition = record_emulated(&mut flock, &steps, args, &selector)?;
                (
                    acquisition,
                    format!("emulated Flock on a virtual clock, {noise}"),
                )
            } else {
                let emulator = PtyEmulator::spawn(emulator).map_err(|source| CliError::Port {
                    path: "a new pseudo-terminal".into(),
                    source,
                })?;
                let path = emulator.path().to_string();
                let mut flock = open_port(&path, args.baud)?;
                let acquisition = record_emulated(&mut flock, &steps, args, &selector)?;
                drop(flock);
                emulator.disconnect();
                (acquisition, format!("emulated Flock on {path}, {noise}"))
            }
        }
        Some(path) => {
            let mut flock = open_port(path, args.baud)?;
            let birds = gimbal::prepare(&mut flock).map_err(|e| match e {
                GimbalError::Driver(source) => CliError::Port {
                    path: path.clone(),
                    source,
                },
                other => other.into(),
            })?;
            if birds != 1 {
                return Err(CliError::Argument(format!(
                    "the gimbal test needs one standalone Bird on {path}, found {birds}"
                )));
            }
            let acquisition = gimbal::acquire(
                &mut flock,
                &steps,
                args.initial_records as usize,
                args.records_per_step as usize,
                args.settle_records as usize,
                &mut |step| prompt_operator(&steps, step),
                &mut |_| {},
            )?;
            (acquisition, format!("Flock of Birds on {path}"))
        }
    };
    let recorded = started.elapsed();
    let (tables, results) = analyse_both(&setup, &acquisition)?;
    println!(
        "Gimbal accuracy test (Ying & Kim 2002, Section 3.1): {} steps ({}), records per step: {}, \
         at the initial position: {}; {source}; sensor {:.0} mm from the transmitter at the initial \
         position; recorded in {:.1} s, fitted in {:.1} s.",
        steps.len(),
        match kind {
            Protocol::Together => "all three frames at each angle",
            Protocol::EachFrame => "one frame at a time",
        },
        args.records_per_step,
        args.initial_records,
        setup.initial_sensor_pose().translation.vector.norm(),
        recorded.as_secs_f64(),
        (started.elapsed() - recorded).as_secs_f64(),
    );
    println!();
    print!("{}", gimbal::format_table(&tables));
    if let Some(path) = &args.csv {
        std::fs::write(path, gimbal::format_csv(&results)).map_err(|source| CliError::Output {
            path: path.clone(),
            source,
        })?;
        eprintln!("per-step results written to {}", path.display());
    }
    Ok(())
}

type Analysed = (
    Vec<(Estimator, ErrorTable)>,
    Vec<(Estimator, Vec<StepResult>)>,
);

fn analyse_both(setup: &Gimbal, acquisition: &Acquisition) -> Result<Analysed, CliError> {
    let reference = Reference::from_initial(setup, &acquisition.initial)?;
    let sqp = SqpOptions::default();
    let mut tables = Vec::new();
    let mut all = Vec::new();
    for estimator in [Estimator::ClosedForm, Estimator::Paper] {
        let bar = progress_bar(acquisition.steps.len(), estimator.name());
        let mut results = Vec::with_capacity(acquisition.steps.len());
        for (i, (step, poses)) in acquisition.steps.iter().enumerate() {
            results.push(reference.step(setup, i, step, poses, estimator, &sqp)?);
            bar.inc(1);
        }
        bar.finish_and_clear();
        tables.push((estimator, gimbal::error_table(&results)));
        all.push((estimator, results));
    }
    Ok((tables, all))
}

fn run_emulate(args: &EmulateArgs) -> Result<(), CliError> {
    let motion: Box<dyn MotionSource> = match args.motion.as_str() {
        "gimbal" => Box::new(GimbalMotion::new(&Gimbal::default(), &[]).0),
        "counter" => Box::new(Counter),
        file => Box::new(
            PoseTable::from_file(file).map_err(|source| CliError::Input {
                path: file.into(),
                source,
            })?,
        ),
    };
    let mut config = if args.birds == 0 {
        EmulatorConfig::standalone()
    } else {
        EmulatorConfig::flock(args.birds)
    };
    config.noise = args.noise.model();
    config.seed = args.seed;
    let emulator =
        PtyEmulator::spawn(Emulator::new(config, motion)).map_err(|source| CliError::Port {
            path: "a new pseudo-terminal".into(),
            source,
        })?;
    println!("{}", emulator.path());
    let _ = std::io::stdout().flush();
    eprintln!(
        "emulating {} ({} motion); connect with: dualeuler record --port {}{}",
        if args.birds == 0 {
            "a standalone Bird".to_string()
        } else {
            format!("{} Birds", args.birds)
        },
        args.motion,
        emulator.path(),
        if args.birds > 0 {
            format!(" --flock {}", args.birds)
        } else {
            String::new()
        }
    );
    match args.seconds {
        Some(s) => std::thread::sleep(Duration::from_secs_f64(s.max(0.0))),
        None => loop {
            std::thread::sleep(Duration::from_secs(3600));
        },
    }
    Ok(())
}

fn run_record(args: &RecordArgs) -> Result<(), CliError> {
    let format = RecordFormat::from_name(&args.format)
        .ok_or_else(|| CliError::Argument(format!("unknown record format {:?}", args.format)))?;
    let port = |source| CliError::Port {
        path: args.port.clone(),
        source,
    };
    let mut flock = open_port(&args.port, args.baud)?;
    flock.identify().map_err(port)?;
    if args.flock > 0 {
        flock.auto_configure(args.flock).map_err(port)?;
    }
    let birds: Vec<u8> = flock.birds().iter().map(|b| b.address).collect();
    for &b in &birds {
        flock.set_format(b, format).map_err(port)?;
    }
    if birds.len() > 1 {
        flock.set_group_mode(true).map_err(port)?;
    }
    let output = |source: fob_driver::Error| match source {
        fob_driver::Error::Io(source) => CliError::Output {
            path: args.out.clone(),
            source,
        },
        other => port(other),
    };
    flock
        .start_capture(
            &args.out,
            args.baud,
            fob_driver::record::DEFAULT_MEASUREMENT_RATE_HZ,
        )
        .map_err(output)?;
    let bar = progress_bar(
        usize::try_from(args.count).unwrap_or(usize::MAX),
        "recording",
    );
    let mut n = 0u64;
    let mut failure = None;
    match flock.stream() {
        Ok(stream) => {
            for item in stream {
                match item {
                    Ok(_) => {
                        n += 1;
                        bar.inc(1);
                        if n >= args.count {
                            break;
                        }
                    }
                    Err(fob_driver::Error::Decode(e)) => bar.println(format!("skipped: {e}")),
                    Err(e) => {
                        failure = Some(e);
                        break;
                    }
                }
            }
        }
        Err(e) => failure = Some(e),
    }
    bar.finish_and_clear();
    if failure.is_none() {
        flock.stop().map_err(port)?;
    }
    flock.finish_capture().map_err(output)?;
    if let Some(e) = failure {
        return Err(port(e));
    }
    eprintln!("captured {n} records to {}", args.out.display());
    Ok(())
}

/// Summary lines of decoded records, one per Bird.
fn records_summary(records: &[TimedRecord]) -> String {
    let mut birds: Vec<u8> = records.iter().map(|r| r.record.bird).collect();
    birds.sort_unstable();
    birds.dedup();
    let mut out = format!(
        "{:>4} {:>8} {:>9} {:>9} {:>8}   {:>24}   {:>8}\n",
        "bird", "records", "first s", "last s", "rate Hz", "mean position mm", "rms mm"
    );
    for bird in birds {
        let rs: Vec<&TimedRecord> = records.iter().filter(|r| r.record.bird == bird).collect();
        let first = rs.first().map_or(0.0, |r| r.time.as_secs_f64());
        let last = rs.last().map_or(0.0, |r| r.time.as_secs_f64());
        let rate = if last > first {
            (rs.len() - 1) as f64 / (last - first)
        } else {
            0.0
        };
        let positions: Vec<nalgebra::Vector3<f64>> =
            rs.iter().filter_map(|r| r.record.position).collect();
        let (mean, rms) = if positions.is_empty() {
            ("no positions".to_string(), String::new())
        } else {
            let mean = positions.iter().sum::<nalgebra::Vector3<f64>>() / positions.len() as f64;
            let rms = (positions
                .iter()
                .map(|p| (p - mean).norm_squared())
                .sum::<f64>()
                / positions.len() as f64)
                .sqrt();
            (
                format!("{:.2} {:.2} {:.2}", mean.x, mean.y, mean.z),
                format!("{rms:.3}"),
            )
        };
        out.push_str(&format!(
            "{bird:>4} {:>8} {first:>9.3} {last:>9.3} {rate:>8.2}   {mean:>24}   {rms:>8}\n",
            rs.len()
        ));
    }
    out
}

fn run_replay(args: &ReplayArgs) -> Result<(), CliError> {
    let replay = Replay::open(&args.file).map_err(|source| CliError::Input {
        path: args.file.clone(),
        source,
    })?;
    let out = replay.decode(Options::default());
    let s = out.summary;
    println!(
        "{}: {} records, {} framing errors, {} bytes dropped{}",
        args.file.display(),
        s.records,
        out.errors.len(),
        s.stats.dropped_bytes,
        if s.truncated {
            format!(", truncated ({} trailing bytes)", s.trailing_bytes)
        } else {
            String::new()
        }
    );
    print!("{}", records_summary(&out.records));
    Ok(())
}

impl From<ankle::AnkleError> for CliError {
    fn from(e: ankle::AnkleError) -> Self {
        Self::Ankle(e)
    }
}

fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

fn run_ankle(args: &AnkleArgs) -> Result<(), CliError> {
    let data = match (&args.record, &args.captures) {
        (Some(dir), _) => {
            ankle::record_study(
                dir,
                &ankle::Subject::standard(),
                &ankle::TrialScript::standard(),
                args.noise.model(),
                args.seed,
            )?;
            eprintln!("recorded a study into {}", dir.display());
            ankle::StudyData::open(dir)?
        }
        (None, Some(dir)) => ankle::StudyData::open(dir)?,
        (None, None) => ankle::StudyData::embedded()?,
    };
    let options = ankle::AnkleOptions {
        method: match args.method {
            MethodArg::ClosedForm => ankle::FitMethod::ClosedForm,
            MethodArg::Paper => ankle::FitMethod::Paper(SqpOptions::default()),
        },
        smoothing: (!args.no_smoothing).then(dualeuler::smooth::SplineOptions::default),
        ..ankle::AnkleOptions::default()
    };
    let result = ankle::run_study(&data, &options)?;
    println!(
        "Ankle study (Ying & Kim 2002, Sections 3.2-4): digitised points (transmitter frame, mm)"
    );
    for (point, cal) in &result.calibration.pivots {
        let p = cal.landmark;
        println!(
            "  {:<7} {:>9.2} {:>9.2} {:>9.2}   pivot rms {:.3} mm",
            point.name, p.x, p.y, p.z, cal.rms_residual
        );
    }
    println!("ZYX dual Euler angles of the foot relative to the shank, ranges (deg, mm):");
    for t in &result.trials {
        let mut line = format!("  {:<7} {:>4} frames", t.name, t.rows.len());
        for (k, name) in ["θz", "θy", "θx", "dz", "dy", "dx"].iter().enumerate() {
            let (lo, hi) = extent(t.rows.iter().map(|r| {
                if k < 3 {
                    r.angles_deg[k]
                } else {
                    r.displacements_mm[k - 3]
                }
            }));
            line.push_str(&format!("  {name} {lo:.1}…{hi:.1}"));
        }
        println!("{line}");
    }
    if args.no_figures {
        let csv = args.out.join(figures::CSV_FILE);
        let output = |source| CliError::Output {
            path: csv.clone(),
            source,
        };
        std::fs::create_dir_all(&args.out).map_err(output)?;
        std::fs::write(&csv, result.to_csv()).map_err(output)?;
        println!("wrote {}", csv.display());
        return Ok(());
    }
    let out = figures::write_ankle_outputs(&result, &args.out).map_err(CliError::Figures)?;
    println!(
        "wrote {}, {} (Fig. 5) and {} (Fig. 6)",
        out.csv.display(),
        out.fig5.display(),
        out.fig6.display()
    );
    Ok(())
}

fn run_angles(args: &AnglesArgs) -> Result<(), CliError> {
    let marker_error = |source| CliError::Markers {
        path: args.file.clone(),
        source,
    };
    let trial = markers::MarkerTrial::load(&args.file, args.rate).map_err(marker_error)?;
    let frame = if !args.landmarks.is_empty() {
        let labels: [String; 4] = args.landmarks.clone().try_into().map_err(|_| {
            CliError::Argument("--landmarks takes four markers: MM,LM,HF,TT".into())
        })?;
        markers::SegmentFrame::Landmarks {
            labels,
            side: match args.side {
                SideArg::Right => dualeuler::anatomy::Side::Right,
                SideArg::Left => dualeuler::anatomy::Side::Left,
            },
        }
    } else if !args.axes.is_empty() {
        let [origin, x, y]: [String; 3] = args
            .axes
            .clone()
            .try_into()
            .map_err(|_| CliError::Argument("--axes takes three markers: ORIGIN,X,Y".into()))?;
        markers::SegmentFrame::Axes { origin, x, y }
    } else if !args.origin.is_empty() {
        markers::SegmentFrame::LabAxes {
            origin: args.origin.clone(),
        }
    } else {
        markers::SegmentFrame::LabAxes {
            origin: args.foot.clone(),
        }
    };
    let options = markers::RelativeOptions {
        reference_frame: args.reference_frame,
        frame,
        fit: dualeuler_core::FitOptions::default(),
    };
    let shank: Vec<&str> = args.shank.iter().map(String::as_str).collect();
    let foot: Vec<&str> = args.foot.iter().map(String::as_str).collect();
    let motion =
        markers::foot_relative_to_shank(&trial, &shank, &foot, &options).map_err(marker_error)?;
    let valid: Vec<&markers::RelativeRow> = motion.rows.iter().filter(|r| r.valid).collect();
    let median = |f: &dyn Fn(&markers::RelativeRow) -> f64| {
        let mut v: Vec<f64> = valid.iter().map(|r| f(r)).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    eprintln!(
        "{}: {} markers, {} frames at {} Hz; {} frames valid; reference frame {}; median fit \
         rms shank {:.2} mm, foot {:.2} mm",
        args.file.display(),
        trial.labels.len(),
        trial.frames(),
        trial.rate_hz,
        valid.len(),
        motion.reference_frame,
        median(&|r| r.shank_rms_mm),
        median(&|r| r.foot_rms_mm)
    );
    match &args.out {
        Some(path) => std::fs::write(path, motion.to_csv()).map_err(|source| CliError::Output {
            path: path.clone(),
            source,
        })?,
        None => print!("{}", motion.to_csv()),
    }
    Ok(())
}
