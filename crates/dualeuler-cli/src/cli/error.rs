//! What can go wrong in a command, and its exit code.

use std::path::PathBuf;

use dualeuler::markers;
use dualeuler::trial::TrialError;
use dualeuler_studies::ankle;
use dualeuler_studies::gimbal::GimbalError;

use crate::figures;

/// What can go wrong in a command; each kind has its own exit code ([`CliError::exit_code`]).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An argument the command cannot use.
    #[error("{0}")]
    Argument(String),
    /// An input file that cannot be read or is not valid.
    #[error("cannot use {}: {source}", .path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// Why.
        source: fob_driver::Error,
    },
    /// The serial port or the device failed.
    #[error("port {path}: {source}")]
    Port {
        /// The port.
        path: String,
        /// Why.
        source: fob_driver::Error,
    },
    /// The gimbal test failed.
    #[error("gimbal test: {0}")]
    Gimbal(#[from] GimbalError),
    /// The ankle study failed.
    #[error("ankle study: {0}")]
    Ankle(#[from] ankle::AnkleError),
    /// The figures could not be drawn (the CSV was written unless the error says otherwise).
    #[error("figures: {0}")]
    Figures(#[source] figures::FigureError),
    /// A marker file could not be read.
    #[error("{}: {source}", .path.display())]
    Trial {
        /// The file.
        path: PathBuf,
        /// Why.
        source: TrialError,
    },
    /// A marker trial's analysis failed.
    #[error("{}: {source}", .path.display())]
    Markers {
        /// The file.
        path: PathBuf,
        /// Why.
        source: markers::MarkerError,
    },
    /// An output file could not be written.
    #[error("cannot write {}: {source}", .path.display())]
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
            Self::Trial { .. } => 3,
            Self::Markers { source, .. } => match source {
                markers::MarkerError::Label(_)
                | markers::MarkerError::TooFewMarkers { .. }
                | markers::MarkerError::ReferenceOutOfRange { .. } => 2,
                _ => 5,
            },
            Self::Output { .. } => 6,
        }
    }
}
