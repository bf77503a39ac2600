//! Ascension Flock of Birds driver over RS-232.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod codec;
pub mod command;
pub mod error;
pub mod record;
pub mod reply;

pub use codec::{BirdLayout, Decoder, Layout};
pub use command::{Address, AddressingMode, Command, Hemisphere, Parameter, RecordFormat, Scale};
pub use error::{DecodeError, DeviceError, Error, Result};
pub use record::{Options, QuaternionConvention, Record, TimedRecord};
pub use reply::Reply;
pub mod flock;
pub mod transport;
pub use flock::{Flock, Stream};
pub use transport::{Serial, Transport};
pub mod capture;
pub mod replay;
pub use replay::Replay;
pub mod emulator;
