//! `fob`: list ports, examine a Flock, stream poses to the terminal, capture to a file,
//! replay a capture, or run the emulator on a pseudo-terminal.
//!
//! ```text
//! fob ports
//! fob emulate --birds 3                      # prints /dev/pts/N, runs until killed
//! fob examine --port /dev/ttyUSB0 --flock 3
//! fob stream --emulate 3 --format position-quaternion --count 20
//! fob capture --port /dev/pts/5 --flock 3 --out session.bin --count 1000
//! fob replay session.bin
//! ```

use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use fob_driver::emulator::{
    Counter, Emulator, EmulatorConfig, MotionSource, NoiseModel, Pose, PoseTable, PtyEmulator,
    Scripted, Static,
};
use fob_driver::record::EulerAngles;
use fob_driver::reply::Reply;
use fob_driver::{
    Error, Flock, Hemisphere, Options, Parameter, RecordFormat, Replay, Serial, TimedRecord,
};
use nalgebra::Vector3;

#[derive(Parser)]
#[command(name = "fob", version, about = "Ascension Flock of Birds over RS-232")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List serial ports.
    Ports,
    /// Identify the unit, read its status, flock status and error register.
    Examine(Conn),
    /// Stream records to the terminal as CSV (mm, degrees).
    Stream {
        #[command(flatten)]
        conn: Conn,
        #[command(flatten)]
        setup: Setup,
        /// Records to print (0 = until interrupted).
        #[arg(long, default_value_t = 0)]
        count: usize,
    },
    /// Stream and record the raw bytes to a capture (.bin + .meta).
    Capture {
        #[command(flatten)]
        conn: Conn,
        #[command(flatten)]
        setup: Setup,
        /// Output .bin file (the sidecar goes beside it as .meta).
        #[arg(long)]
        out: String,
        /// Records to capture.
        #[arg(long, default_value_t = 1000)]
        count: usize,
    },
    /// Decode a capture and print its records as CSV.
    Replay {
        /// The .bin file.
        file: String,
    },
    /// Run the emulator on a pseudo-terminal and print its path.
    Emulate {
        #[command(flatten)]
        emu: EmuArgs,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        seconds: Option<f64>,
    },
}

#[derive(Args)]
struct Conn {
    /// Serial port (e.g. /dev/ttyUSB0, /dev/pts/5).
    #[arg(long)]
    port: Option<String>,
    /// Baud rate as set on the DIP switches.
    #[arg(long, default_value_t = 115_200)]
    baud: u32,
    /// Units to AUTO-CONFIGURE (0 = standalone Bird).
    #[arg(long, default_value_t = 0)]
    flock: u8,
    /// RTS hardware reset first (needs real modem lines).
    #[arg(long)]
    reset: bool,
    /// Start an emulator with this many Birds (0 = standalone) and talk to it over a pty.
    #[arg(long)]
    emulate: Option<u8>,
    #[command(flatten)]
    emu: EmuArgs,
}

#[derive(Args)]
struct EmuArgs {
    /// Emulated Birds (0 = one standalone Bird).
    #[arg(long, default_value_t = 0)]
    birds: u8,
    /// Motion: static, sway, counter, or a pose-table file (t_s bird x y z qw qx qy qz).
    #[arg(long, default_value = "sway")]
    motion: String,
    /// Noise: manual (MAN p.153 figures) or none.
    #[arg(long, default_value = "manual")]
    noise: String,
    /// Measurement rate in Hz.
    #[arg(long, default_value_t = fob_driver::record::DEFAULT_MEASUREMENT_RATE_HZ)]
    rate: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct Setup {
    /// Record format for every Bird.
    #[arg(long, default_value = "position-angles")]
    format: String,
    /// Hemisphere for every Bird.
    #[arg(long)]
    hemisphere: Option<String>,
}

fn motion(name: &str) -> Result<Box<dyn MotionSource>, Error> {
    Ok(match name {
        "static" => Box::new(Static(Pose::new(
            Vector3::new(300.0, 0.0, 100.0),
            EulerAngles::default(),
        ))),
        "counter" => Box::new(Counter),
        "sway" => Box::new(Scripted(|bird: u8, t: Duration| {
            let s = t.as_secs_f64();
            let b = f64::from(bird);
            Pose::new(
                Vector3::new(300.0 + 50.0 * (s + b).sin(), -150.0 + 75.0 * b, 120.0),
                EulerAngles {
                    azimuth: (30.0 * (0.8 * s).sin()).to_radians(),
                    elevation: (20.0 * (0.5 * s + b).sin()).to_radians(),
                    roll: (45.0 * (0.3 * s).sin()).to_radians(),
                },
            )
        })),
        file => Box::new(PoseTable::from_file(file)?),
    })
}

fn spawn_emulator(args: &EmuArgs, birds: u8) -> Result<PtyEmulator, Error> {
    let mut cfg = if birds == 0 {
        EmulatorConfig::standalone()
    } else {
        EmulatorConfig::flock(birds)
    };
    cfg.options.measurement_rate_hz = args.rate;
    cfg.seed = args.seed;
    cfg.noise = match args.noise.as_str() {
        "none" => NoiseModel::none(),
        _ => NoiseModel::manual(),
    };
    PtyEmulator::spawn(Emulator::new(cfg, motion(&args.motion)?))
}

/// Open the port (or an emulator), reset if asked, identify, auto-configure.
fn connect(conn: &Conn) -> Result<(Flock<Serial>, Option<PtyEmulator>, u8), Error> {
    let (emu, path, units) = match conn.emulate {
        Some(n) => {
            let e = spawn_emulator(&conn.emu, n)?;
            let p = e.path().to_string();
            (Some(e), p, n)
        }
        None => {
            let p = conn
                .port
                .clone()
                .ok_or(Error::InvalidArgument("--port or --emulate is required"))?;
            (None, p, conn.flock)
        }
    };
    eprintln!("port {path}");
    let mut f = Flock::open(&path, conn.baud, Options::default())?;
    if conn.reset {
        f.reset()?;
    }
    let info = f.identify()?;
    eprintln!(
        "{} rev {}.{} crystal {} MHz address {} ({:?} addressing)",
        info.model.as_string(),
        info.revision.0,
        info.revision.1,
        info.crystal_mhz,
        info.address,
        info.mode
    );
    if units > 0 {
        for u in f.auto_configure(units)?.iter().filter(|u| u.accessible()) {
            eprintln!(
                "unit {}: running {} sensor {} ERT {}",
                u.address,
                u.running(),
                u.has_sensor(),
                u.is_ert()
            );
        }
    }
    Ok((f, emu, units))
}

fn configure(f: &mut Flock<Serial>, setup: &Setup) -> Result<(), Error> {
    let format =
        RecordFormat::from_name(&setup.format).ok_or(Error::InvalidArgument("unknown --format"))?;
    let hemisphere = match &setup.hemisphere {
        Some(h) => Some(Hemisphere::from_name(h).ok_or(Error::InvalidArgument("--hemisphere"))?),
        None => None,
    };
    let birds: Vec<u8> = f.birds().iter().map(|b| b.address).collect();
    for &b in &birds {
        f.set_format(b, format)?;
        if let Some(h) = hemisphere {
            f.set_hemisphere(b, h)?;
        }
    }
    if birds.len() > 1 {
        f.set_group_mode(true)?;
    }
    Ok(())
}

fn print_header() {
    println!("time_s,bird,x_mm,y_mm,z_mm,azimuth_deg,elevation_deg,roll_deg,button");
}

fn print_record(r: &TimedRecord) {
    let p = r.record.position;
    let a = r.record.rotation().map(|m| EulerAngles::from_rotation(&m));
    let num = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    println!(
        "{:.6},{},{},{},{},{},{},{},{}",
        r.time.as_secs_f64(),
        r.record.bird,
        num(p.map(|p| p.x)),
        num(p.map(|p| p.y)),
        num(p.map(|p| p.z)),
        num(a.map(|a| a.azimuth.to_degrees())),
        num(a.map(|a| a.elevation.to_degrees())),
        num(a.map(|a| a.roll.to_degrees())),
        r.record.button.map(|b| b.to_string()).unwrap_or_default()
    );
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Cmd::Ports => {
            for p in serialport::available_ports()? {
                println!("{}\t{:?}", p.port_name, p.port_type);
            }
        }
        Cmd::Examine(conn) => {
            let (mut f, _emu, units) = connect(&conn)?;
            let unit = if units > 0 { 1 } else { 0 };
            if let Reply::Status(s) = f.examine(0, Parameter::Status)? {
                println!(
                    "status 0x{:04X}: master {} initialised {} running {} format {:?} stream {}",
                    s.0,
                    s.master(),
                    s.initialised(),
                    s.running(),
                    s.format(),
                    s.streaming()
                );
            }
            for p in [
                Parameter::PositionScaling,
                Parameter::MeasurementRate,
                Parameter::Hemisphere,
                Parameter::GroupMode,
            ] {
                match f.examine(unit, p) {
                    Ok(r) => println!("{p:?}: {r:?}"),
                    Err(e) => println!("{p:?}: {e}"),
                }
            }
            match f.check_error(0) {
                Ok(()) => println!("error register: no error"),
                Err(Error::Device(e)) => println!("error register: {e}"),
                Err(e) => return Err(e),
            }
        }
        Cmd::Stream { conn, setup, count } => {
            let (mut f, _emu, _) = connect(&conn)?;
            configure(&mut f, &setup)?;
            print_header();
            let mut n = 0;
            for item in f.stream()? {
                match item {
                    Ok(r) => {
                        print_record(&r);
                        n += 1;
                        if count > 0 && n >= count {
                            break;
                        }
                    }
                    Err(e @ (Error::Disconnected(_) | Error::Io(_))) => return Err(e),
                    Err(e) => eprintln!("{e}"),
                }
            }
            f.stop()?;
        }
        Cmd::Capture {
            conn,
            setup,
            out,
            count,
        } => {
            let (mut f, _emu, _) = connect(&conn)?;
            configure(&mut f, &setup)?;
            let rate = match f.examine(0, Parameter::MeasurementRate) {
                Ok(Reply::MeasurementRate(hz)) => hz,
                _ => fob_driver::record::DEFAULT_MEASUREMENT_RATE_HZ,
            };
            f.start_capture(&out, conn.baud, rate)?;
            let mut n = 0;
            let mut result = Ok(());
            for item in f.stream()? {
                match item {
                    Ok(_) => {
                        n += 1;
                        if n >= count {
                            break;
                        }
                    }
                    Err(e @ (Error::Disconnected(_) | Error::Io(_))) => {
                        result = Err(e);
                        break;
                    }
                    Err(e) => eprintln!("{e}"),
                }
            }
            if result.is_ok() {
                f.stop()?;
            }
            f.finish_capture()?;
            eprintln!("captured {n} records to {out}");
            result?;
        }
        Cmd::Replay { file } => {
            let out = Replay::open(&file)?.decode(Options::default());
            print_header();
            for r in &out.records {
                print_record(r);
            }
            for (at, e) in &out.errors {
                eprintln!("before record {at}: {e}");
            }
            let s = out.summary;
            eprintln!(
                "{} records, {} bytes dropped{}",
                s.records,
                s.stats.dropped_bytes,
                if s.truncated {
                    format!(", truncated ({} trailing bytes)", s.trailing_bytes)
                } else {
                    String::new()
                }
            );
        }
        Cmd::Emulate { emu, seconds } => {
            let e = spawn_emulator(&emu, emu.birds)?;
            println!("{}", e.path());
            eprintln!(
                "emulating {} at {} Hz; connect with: fob stream --port {}{}",
                if emu.birds == 0 {
                    "a standalone Bird".to_string()
                } else {
                    format!("{} Birds", emu.birds)
                },
                emu.rate,
                e.path(),
                if emu.birds > 0 {
                    format!(" --flock {}", emu.birds)
                } else {
                    String::new()
                }
            );
            match seconds {
                Some(s) => std::thread::sleep(Duration::from_secs_f64(s.max(0.0))),
                None => loop {
                    std::thread::sleep(Duration::from_secs(3600));
                },
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fob: {e}");
            ExitCode::FAILURE
        }
    }
}
