//! Host commands: the [`Command`] enum, encoded to bytes and decoded from them through one
//! command table (which byte is which command, how many data bytes follow, who takes it),
//! the RS232-TO-FBB [`Address`] prefix, [`RecordFormat`], position [`Scale`], the
//! EXAMINE/CHANGE [`Parameter`] table (`fob-protocol.md` §3, §4, §6–§9; MAN p.63–134).
//!
//! Both directions are pure: [`Command::encode`] returns an [`Encoded`] fixed array;
//! [`Command::decode`] reads a byte buffer and says [`Decoded::NeedMore`], a command of
//! `len` bytes, or a [`CommandError`] naming what is invalid and how many bytes it spans.

mod address;
mod change;
mod hemisphere;
mod parameter;
mod record_format;
mod scale;
mod wire;

pub use address::{Address, AddressingMode};
pub use change::Change;
pub use hemisphere::Hemisphere;
pub use parameter::Parameter;
pub use record_format::RecordFormat;
pub use scale::{MM_PER_INCH, Scale, angle_to_word, clamp_word, fraction_to_word, word_to_angle};
pub use wire::{Encoded, MAX_COMMAND_LEN};

use crate::error::{CommandError, CommandErrorKind, Error};
use wire::Reader;

/// Stream report-rate divisor commands `Q R S T` (MAN p.97).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ReportRate {
    /// Every measurement cycle (`Q`, default).
    #[default]
    Every1,
    /// Every 2nd cycle (`R`).
    Every2,
    /// Every 8th cycle (`S`).
    Every8,
    /// Every 32nd cycle (`T`).
    Every32,
}

impl ReportRate {
    /// Measurement cycles per streamed record.
    pub const fn divisor(self) -> u8 {
        match self {
            ReportRate::Every1 => 1,
            ReportRate::Every2 => 2,
            ReportRate::Every8 => 8,
            ReportRate::Every32 => 32,
        }
    }
}

/// A host command (MAN p.63–109; `fob-protocol.md` §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Select the output record format (`V W X Y Z \ ]`).
    SetFormat(RecordFormat),
    /// `B`: one record (group mode: one per running sensor Bird). Also stops STREAM.
    Point,
    /// `@`: continuous records.
    Stream,
    /// `?`: stop streaming (fw ≥ 3.83).
    StreamStop,
    /// `Q R S T`: stream report-rate divisor.
    ReportRate(ReportRate),
    /// `P param value…`.
    Change(Change),
    /// `O param`.
    Examine(Parameter),
    /// `L axis sign`.
    Hemisphere(Hemisphere),
    /// `M 0|1`: append the button byte to every record.
    ButtonMode(bool),
    /// `N`: read the button byte.
    ButtonRead,
    /// `J`: sin/cos of azimuth, elevation, roll (6 fraction words).
    AngleAlign1([i16; 6]),
    /// `q`: azimuth, elevation, roll angle words (fw ≥ 3.63).
    AngleAlign2([i16; 3]),
    /// `H`: sin/cos of azimuth, elevation, roll.
    ReferenceFrame1([i16; 6]),
    /// `r`: azimuth, elevation, roll angle words.
    ReferenceFrame2([i16; 3]),
    /// `u` (fw ≥ 3.83).
    Boresight,
    /// `v` (fw ≥ 3.83).
    BoresightRemove,
    /// `K`: X, Y, Z offset words in position scaling (fw ≥ 3.83).
    Offset([i16; 3]),
    /// `s flag data` (fw ≥ 3.83).
    Metal {
        /// 0 off, 1 on, 2 sensitivity, 3 offset, 4 slope, 5 alpha.
        flag: u8,
        /// The value for the flag.
        data: u8,
    },
    /// `t`: one METAL error byte.
    MetalError,
    /// `0 (addr << 4 | n)`.
    NextTransmitter {
        /// FBB address 1..=14 of the unit holding the transmitter.
        address: u8,
        /// Transmitter number 0..=3.
        number: u8,
    },
    /// `F`.
    Run,
    /// `G`.
    Sleep,
    /// `A type`; type 255 replies with 4 bytes.
    Sync(u8),
    /// `/`: reset the slaves (MAN p.75).
    FbbReset,
    /// DC3.
    Xoff,
    /// DC1.
    Xon,
}

/// The kind of a command without its data: what a command byte stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    SetFormat(RecordFormat),
    Point,
    Stream,
    StreamStop,
    ReportRate(ReportRate),
    Change,
    Examine,
    Hemisphere,
    ButtonMode,
    ButtonRead,
    AngleAlign1,
    AngleAlign2,
    ReferenceFrame1,
    ReferenceFrame2,
    Boresight,
    BoresightRemove,
    Offset,
    Metal,
    MetalError,
    NextTransmitter,
    Run,
    Sleep,
    Sync,
    FbbReset,
    Xoff,
    Xon,
}

/// What follows a command byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Follows {
    /// A fixed number of data bytes.
    Bytes(usize),
    /// CHANGE VALUE: the parameter number, then as many value bytes as the parameter table
    /// gives for it.
    ChangeValue,
}

/// One row of the command table.
#[derive(Debug, Clone, Copy)]
struct Entry {
    byte: u8,
    kind: Kind,
    follows: Follows,
    /// Only the unit on the port (master or standalone Bird) takes it; a slave posts error 7
    /// (MAN p.137; `fob-protocol.md` §18).
    master_only: bool,
}

const fn entry(byte: u8, kind: Kind, follows: Follows, master_only: bool) -> Entry {
    Entry {
        byte,
        kind,
        follows,
        master_only,
    }
}

/// The command table (MAN p.63–109; `fob-protocol.md` §3): the only place that says which
/// byte is which command and how many data bytes follow it. Format bytes are 0x55 + the
/// status-word code (MAN p.112).
#[rustfmt::skip]
const COMMANDS: [Entry; 35] = {
    use Follows::{Bytes, ChangeValue};
    use RecordFormat as F;
    [
        entry(0x56, Kind::SetFormat(F::Position), Bytes(0), false),
        entry(0x57, Kind::SetFormat(F::Angles), Bytes(0), false),
        entry(0x58, Kind::SetFormat(F::Matrix), Bytes(0), false),
        entry(0x59, Kind::SetFormat(F::PositionAngles), Bytes(0), false),
        entry(0x5A, Kind::SetFormat(F::PositionMatrix), Bytes(0), false),
        entry(0x5C, Kind::SetFormat(F::Quaternion), Bytes(0), false),
        entry(0x5D, Kind::SetFormat(F::PositionQuaternion), Bytes(0), false),
        entry(b'B', Kind::Point, Bytes(0), false),
        entry(b'@', Kind::Stream, Bytes(0), true),
        entry(b'?', Kind::StreamStop, Bytes(0), true),
        entry(b'Q', Kind::ReportRate(ReportRate::Every1), Bytes(0), true),
        entry(b'R', Kind::ReportRate(ReportRate::Every2), Bytes(0), true),
        entry(b'S', Kind::ReportRate(ReportRate::Every8), Bytes(0), true),
        entry(b'T', Kind::ReportRate(ReportRate::Every32), Bytes(0), true),
        entry(b'P', Kind::Change, ChangeValue, false),
        entry(b'O', Kind::Examine, Bytes(1), false),
        entry(b'L', Kind::Hemisphere, Bytes(2), false),
        entry(b'M', Kind::ButtonMode, Bytes(1), false),
        entry(b'N', Kind::ButtonRead, Bytes(0), false),
        entry(b'J', Kind::AngleAlign1, Bytes(12), false),
        entry(b'q', Kind::AngleAlign2, Bytes(6), false),
        entry(b'H', Kind::ReferenceFrame1, Bytes(12), false),
        entry(b'r', Kind::ReferenceFrame2, Bytes(6), false),
        entry(b'u', Kind::Boresight, Bytes(0), false),
        entry(b'v', Kind::BoresightRemove, Bytes(0), false),
        entry(b'K', Kind::Offset, Bytes(6), false),
        entry(b's', Kind::Metal, Bytes(2), false),
        entry(b't', Kind::MetalError, Bytes(0), false),
        entry(b'0', Kind::NextTransmitter, Bytes(1), true),
        entry(b'F', Kind::Run, Bytes(0), true),
        entry(b'G', Kind::Sleep, Bytes(0), true),
        entry(b'A', Kind::Sync, Bytes(1), true),
        entry(b'/', Kind::FbbReset, Bytes(0), true),
        entry(0x13, Kind::Xoff, Bytes(0), false),
        entry(0x11, Kind::Xon, Bytes(0), false),
    ]
};

impl Kind {
    fn entry(self) -> &'static Entry {
        COMMANDS
            .iter()
            .find(|e| e.kind == self)
            .expect("every command kind has a row in COMMANDS") // checked by a unit test
    }
}

/// The result of decoding the start of a byte buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decoded<T> {
    /// The buffer holds the beginning of one; more bytes are needed.
    NeedMore,
    /// A complete value taking the first `len` bytes.
    Complete {
        /// The decoded value.
        value: T,
        /// Bytes it took.
        len: usize,
    },
}

impl Command {
    fn kind(&self) -> Kind {
        match *self {
            Command::SetFormat(f) => Kind::SetFormat(f),
            Command::Point => Kind::Point,
            Command::Stream => Kind::Stream,
            Command::StreamStop => Kind::StreamStop,
            Command::ReportRate(r) => Kind::ReportRate(r),
            Command::Change(_) => Kind::Change,
            Command::Examine(_) => Kind::Examine,
            Command::Hemisphere(_) => Kind::Hemisphere,
            Command::ButtonMode(_) => Kind::ButtonMode,
            Command::ButtonRead => Kind::ButtonRead,
            Command::AngleAlign1(_) => Kind::AngleAlign1,
            Command::AngleAlign2(_) => Kind::AngleAlign2,
            Command::ReferenceFrame1(_) => Kind::ReferenceFrame1,
            Command::ReferenceFrame2(_) => Kind::ReferenceFrame2,
            Command::Boresight => Kind::Boresight,
            Command::BoresightRemove => Kind::BoresightRemove,
            Command::Offset(_) => Kind::Offset,
            Command::Metal { .. } => Kind::Metal,
            Command::MetalError => Kind::MetalError,
            Command::NextTransmitter { .. } => Kind::NextTransmitter,
            Command::Run => Kind::Run,
            Command::Sleep => Kind::Sleep,
            Command::Sync(_) => Kind::Sync,
            Command::FbbReset => Kind::FbbReset,
            Command::Xoff => Kind::Xoff,
            Command::Xon => Kind::Xon,
        }
    }

    /// The command byte (first byte after any prefix).
    pub fn command_byte(&self) -> u8 {
        self.kind().entry().byte
    }

    /// Whether only the unit on the port (the master or a standalone Bird) takes this
    /// command; sent to a slave it posts error 7 (MAN p.137).
    pub fn master_only(&self) -> bool {
        match self {
            Command::Change(c) => c.parameter().change_master_only(),
            _ => self.kind().entry().master_only,
        }
    }

    /// The manual's limits on the data, checked before encoding.
    fn check(&self) -> Result<(), &'static str> {
        match *self {
            Command::Change(c) => c.check(),
            Command::Metal { flag, .. } if flag > 5 => Err("METAL flag outside 0..=5"),
            Command::NextTransmitter { address, number }
                if !(1..=14).contains(&address) || number > 3 =>
            {
                Err("NEXT TRANSMITTER needs address 1..=14 and number 0..=3")
            }
            _ => Ok(()),
        }
    }

    /// Encode without a prefix (the command goes to the unit on this port, or the master).
    pub fn encode(&self) -> Result<Encoded, Error> {
        self.encode_to(None)
    }

    /// Encode with an optional RS232-TO-FBB prefix (MAN p.98).
    pub fn encode_to(&self, to: Option<Address>) -> Result<Encoded, Error> {
        self.check().map_err(Error::InvalidArgument)?;
        let mut out = Encoded::empty();
        if let Some(a) = to {
            let (p, n) = a.prefix();
            p[..n].iter().for_each(|&b| out.byte(b));
        }
        out.byte(self.command_byte());
        match *self {
            Command::Change(c) => {
                out.byte(c.parameter().number());
                c.put(&mut out);
            }
            Command::Examine(p) => out.byte(p.number()),
            Command::Hemisphere(h) => h.bytes().into_iter().for_each(|b| out.byte(b)),
            Command::ButtonMode(b) => out.byte(u8::from(b)),
            Command::AngleAlign1(w) | Command::ReferenceFrame1(w) => out.signed_words(&w),
            Command::AngleAlign2(w) | Command::ReferenceFrame2(w) | Command::Offset(w) => {
                out.signed_words(&w)
            }
            Command::Metal { flag, data } => {
                out.byte(flag);
                out.byte(data);
            }
            // MAN p.84: (addr << 4) | number — a bitwise OR, not VRJ's AND (§14).
            Command::NextTransmitter { address, number } => out.byte((address << 4) | number),
            Command::Sync(t) => out.byte(t),
            _ => {}
        }
        Ok(out)
    }

    /// Decode the command at the start of `buf` (no prefix: see
    /// [`Address::decode_prefix`]). The inverse of [`Command::encode`], with the lengths of
    /// the same command table. NEXT TRANSMITTER decodes any address and number nibble: the
    /// device, not the wire format, rejects an absent transmitter (error 29, MAN p.139).
    pub fn decode(buf: &[u8]) -> Result<Decoded<Command>, CommandError> {
        let Some(&byte) = buf.first() else {
            return Ok(Decoded::NeedMore);
        };
        let invalid = |kind, len| CommandError { kind, len };
        let entry = COMMANDS
            .iter()
            .find(|e| e.byte == byte)
            .ok_or(invalid(CommandErrorKind::UnknownCommand { byte }, 1))?;
        let data_len = match entry.follows {
            Follows::Bytes(n) => n,
            Follows::ChangeValue => {
                let Some(&number) = buf.get(1) else {
                    return Ok(Decoded::NeedMore);
                };
                let parameter = Parameter::from_number(number).ok_or(invalid(
                    CommandErrorKind::UnknownParameter {
                        command: byte,
                        number,
                    },
                    2,
                ))?;
                let value_len = parameter.change_len().ok_or(invalid(
                    CommandErrorKind::ReadOnlyParameter { parameter },
                    2,
                ))?;
                1 + value_len
            }
        };
        let len = 1 + data_len;
        let Some(data) = buf.get(1..len) else {
            return Ok(Decoded::NeedMore);
        };
        let value = Command::from_data(entry.kind, data).map_err(|kind| invalid(kind, len))?;
        Ok(Decoded::Complete { value, len })
    }

    /// The command of `kind` from exactly its data bytes.
    fn from_data(kind: Kind, data: &[u8]) -> Result<Command, CommandErrorKind> {
        let command = kind.entry().byte;
        let bad = |what| CommandErrorKind::InvalidValue { command, what };
        let mut r = Reader::new(data);
        Ok(match kind {
            Kind::SetFormat(f) => Command::SetFormat(f),
            Kind::Point => Command::Point,
            Kind::Stream => Command::Stream,
            Kind::StreamStop => Command::StreamStop,
            Kind::ReportRate(rate) => Command::ReportRate(rate),
            Kind::Change => {
                let number = r.byte().map_err(bad)?;
                let parameter = Parameter::from_number(number)
                    .ok_or(CommandErrorKind::UnknownParameter { command, number })?;
                Command::Change(Change::take(parameter, &mut r).map_err(bad)?)
            }
            Kind::Examine => {
                let number = r.byte().map_err(bad)?;
                Command::Examine(
                    Parameter::from_number(number)
                        .ok_or(CommandErrorKind::UnknownParameter { command, number })?,
                )
            }
            Kind::Hemisphere => {
                let (axis, sign) = (r.byte().map_err(bad)?, r.byte().map_err(bad)?);
                Command::Hemisphere(
                    Hemisphere::from_bytes(axis, sign)
                        .ok_or(bad("hemisphere bytes the manual does not define"))?,
                )
            }
            Kind::ButtonMode => Command::ButtonMode(r.flag().map_err(bad)?),
            Kind::ButtonRead => Command::ButtonRead,
            Kind::AngleAlign1 => Command::AngleAlign1(r.signed_words().map_err(bad)?),
            Kind::AngleAlign2 => Command::AngleAlign2(r.signed_words().map_err(bad)?),
            Kind::ReferenceFrame1 => Command::ReferenceFrame1(r.signed_words().map_err(bad)?),
            Kind::ReferenceFrame2 => Command::ReferenceFrame2(r.signed_words().map_err(bad)?),
            Kind::Boresight => Command::Boresight,
            Kind::BoresightRemove => Command::BoresightRemove,
            Kind::Offset => Command::Offset(r.signed_words().map_err(bad)?),
            Kind::Metal => {
                let (flag, data) = (r.byte().map_err(bad)?, r.byte().map_err(bad)?);
                let metal = Command::Metal { flag, data };
                metal.check().map_err(bad)?;
                metal
            }
            Kind::MetalError => Command::MetalError,
            Kind::NextTransmitter => {
                let b = r.byte().map_err(bad)?;
                Command::NextTransmitter {
                    address: b >> 4,
                    number: b & 0x0F,
                }
            }
            Kind::Run => Command::Run,
            Kind::Sleep => Command::Sleep,
            Kind::Sync => Command::Sync(r.byte().map_err(bad)?),
            Kind::FbbReset => Command::FbbReset,
            Kind::Xoff => Command::Xoff,
            Kind::Xon => Command::Xon,
        })
    }

    /// Bytes the Bird sends back for this command, apart from records
    /// (EXAMINE, BUTTON READ, METAL ERROR, SYNC 255). Record replies (POINT) depend on the
    /// layout and are counted by the caller.
    pub const fn reply_len(&self, mode: AddressingMode) -> usize {
        match self {
            Command::Examine(p) => p.reply_len(mode),
            Command::ButtonRead | Command::MetalError => 1,
            Command::Sync(255) => 4,
            _ => 0,
        }
    }

    /// ANGLE ALIGN1 / REFERENCE FRAME1 words from azimuth, elevation, roll in radians:
    /// sinA cosA sinE cosE sinR cosR (MAN p.65–66).
    pub fn sin_cos_words(azimuth: f64, elevation: f64, roll: f64) -> [i16; 6] {
        let f = fraction_to_word;
        [
            f(azimuth.sin()),
            f(azimuth.cos()),
            f(elevation.sin()),
            f(elevation.cos()),
            f(roll.sin()),
            f(roll.cos()),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_one_row_and_every_byte_one_kind() {
        for (i, a) in COMMANDS.iter().enumerate() {
            assert_eq!(a.kind.entry().byte, a.byte, "{:?}", a.kind);
            for b in &COMMANDS[i + 1..] {
                assert_ne!(a.byte, b.byte, "{:?} and {:?}", a.kind, b.kind);
                assert_ne!(a.kind, b.kind);
            }
        }
        for f in RecordFormat::ALL {
            // The status-word rule of MAN p.112 agrees with the table.
            assert_eq!(f.command_byte(), 0x55 + f.status_code());
        }
    }
}
