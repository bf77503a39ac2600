//! What can go wrong in a command, and its exit code.

use std::path::PathBuf;

use dualeuler::markers;
use dualeuler_studies::ankle;
use dualeuler_studies::gimbal::GimbalError;

use crate::figures;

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

impl From<ankle::AnkleError> for CliError {
    fn from(e: ankle::AnkleError) -> Self {
        Self::Ankle(e)
    }
}
