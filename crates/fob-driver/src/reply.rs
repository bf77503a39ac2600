//! Typed EXAMINE VALUE replies (MAN p.111–134; `fob-protocol.md` §9–§11). Replies are plain
//! bytes, words LSB first, no phasing bits (MAN p.111).

use crate::command::{AddressingMode, Hemisphere, Parameter, RecordFormat, Scale};
use crate::error::{DecodeError, DeviceError};
use crate::record::{AddressingModeReply, Options};

/// The Bird status word, EXAMINE 0 (MAN p.112–113; `fob-protocol.md` §10.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StatusWord(pub u16);

impl StatusWord {
    fn bit(self, n: u8) -> bool {
        self.0 & (1 << n) != 0
    }
    /// B15: this unit is the master.
    pub fn master(self) -> bool {
        self.bit(15)
    }
    /// B14: initialised (auto-configured).
    pub fn initialised(self) -> bool {
        self.bit(14)
    }
    /// B13: an error was detected.
    pub fn error(self) -> bool {
        self.bit(13)
    }
    /// B12 as sent. Disputed (`fob-protocol.md` §17 item 2); use [`StatusWord::running`].
    pub fn b12(self) -> bool {
        self.bit(12)
    }
    /// Running, judged from B5 (SLEEP) only, never from B12 (`fob-protocol.md` §16).
    pub fn running(self) -> bool {
        !self.bit(5)
    }
    /// B11: HOST SYNC.
    pub fn host_sync(self) -> bool {
        self.bit(11)
    }
    /// B10: expanded addressing (also set in super-expanded mode).
    pub fn expanded_addressing(self) -> bool {
        self.bit(10)
    }
    /// B9: CRT sync.
    pub fn crt_sync(self) -> bool {
        self.bit(9)
    }
    /// B8: no sync mode enabled.
    pub fn no_sync(self) -> bool {
        self.bit(8)
    }
    /// B7: factory test commands enabled.
    pub fn factory_test(self) -> bool {
        self.bit(7)
    }
    /// B6: XOFF in effect.
    pub fn xoff(self) -> bool {
        self.bit(6)
    }
    /// B5: asleep.
    pub fn sleeping(self) -> bool {
        self.bit(5)
    }
    /// B4..B1: the output format (`None` for code 6 "factory" and undefined codes).
    pub fn format(self) -> Option<RecordFormat> {
        RecordFormat::from_status_code(((self.0 >> 1) & 0x0F) as u8)
    }
    /// B0: streaming.
    pub fn streaming(self) -> bool {
        self.bit(0)
    }
}

/// One byte of the flock system status, EXAMINE 36 (MAN p.130; `fob-protocol.md` §10.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitStatus {
    /// FBB address 1..
    pub address: u8,
    /// The byte as sent.
    pub raw: u8,
}

impl UnitStatus {
    /// Bit 7: accessible on the FBB.
    pub fn accessible(self) -> bool {
        self.raw & 0x80 != 0
    }
    /// Bit 6: running.
    pub fn running(self) -> bool {
        self.raw & 0x40 != 0
    }
    /// Bit 5: has a sensor.
    pub fn has_sensor(self) -> bool {
        self.raw & 0x20 != 0
    }
    /// Bit 4: its transmitter is an ERT (the unit is an ERC).
    pub fn is_ert(self) -> bool {
        self.raw & 0x10 != 0
    }
    /// Bits 3..0: transmitters #3..#0 present.
    pub fn transmitters(self) -> u8 {
        self.raw & 0x0F
    }
}

/// EXAMINE 50 reply (MAN p.131–134; `fob-protocol.md` §10.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AutoConfigStatus {
    /// 0 standalone, 1 one transmitter / N sensors.
    pub mode: u8,
    /// Bit n = address n is running (n = 1..=126).
    pub running: u128,
    /// Bit n = address n is a dependent (normal/expanded, addresses 1..=14).
    pub dependents: u128,
}

impl AutoConfigStatus {
    /// Whether address `a` is running.
    pub fn is_running(&self, a: u8) -> bool {
        a < 128 && self.running & (1u128 << a) != 0
    }
}

/// System model ID, EXAMINE 15: ten ASCII bytes, space-padded (MAN p.121).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelId(pub [u8; 10]);

impl ModelId {
    /// The ID without padding (`6DFOB`, `6DERC`, …); non-ASCII bytes become `?`.
    pub fn as_string(&self) -> String {
        self.0
            .iter()
            .map(|&b| if b.is_ascii() { b as char } else { '?' })
            .collect::<String>()
            .trim_end_matches([' ', '\0'])
            .to_string()
    }

    /// The unit is an ERC (its transmitter is an ERT, so positions are at 144 in).
    pub fn is_erc(&self) -> bool {
        self.as_string() == "6DERC"
    }
}

/// A typed EXAMINE reply.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// Param 0.
    Status(StatusWord),
    /// Param 1: integer and fraction parts (2.13 → `02 0D`, MAN p.113).
    SoftwareRevision {
        /// Integer part.
        major: u8,
        /// Fraction as a decimal number.
        minor: u8,
    },
    /// Param 2: MHz.
    CrystalMhz(u8),
    /// Param 3.
    PositionScaling(Scale),
    /// Param 4.
    FilterOnOff(u8),
    /// Params 5, 13 (fractions) and 12 (Vm), as words.
    Table([i16; 7]),
    /// Param 6.
    MeasurementRateCount(u16),
    /// Param 7: Hz (word / 256).
    MeasurementRate(f64),
    /// Params 8, 14, 17, 35.
    Flag(bool),
    /// Params 9, 11, 18, 20, 21, 29 and other single bytes.
    Byte(u8),
    /// Param 10.
    ErrorCode(DeviceError),
    /// Param 15.
    ModelId(ModelId),
    /// Param 16.
    ExpandedError(DeviceError),
    /// Param 19.
    AddressingMode(AddressingMode),
    /// Param 22.
    Hemisphere(Hemisphere),
    /// Params 23, 24: A, E, R angle words.
    Angles([i16; 3]),
    /// Params 25–27, 32 and other words.
    Word(u16),
    /// Param 28: flag, sensitivity, offset, slope, alpha (LSBs).
    Metal([u8; 5]),
    /// Param 36.
    FlockStatus(Vec<UnitStatus>),
    /// Param 50.
    AutoConfig(AutoConfigStatus),
}

fn word(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[2 * i], b[2 * i + 1]])
}

impl Reply {
    /// Parse the reply to EXAMINE `param` (length checked against the addressing mode).
    pub fn parse(
        param: Parameter,
        bytes: &[u8],
        mode: AddressingMode,
        options: &Options,
    ) -> Result<Reply, DecodeError> {
        let expected = param.reply_len(mode);
        if bytes.len() != expected {
            return Err(DecodeError::UnexpectedLength {
                expected,
                got: bytes.len(),
            });
        }
        let bad = |got: u8| DecodeError::BadValue {
            what: param.number(),
            got,
        };
        Ok(match param {
            Parameter::Status => Reply::Status(StatusWord(word(bytes, 0))),
            Parameter::SoftwareRevision => Reply::SoftwareRevision {
                major: bytes[0],
                minor: bytes[1],
            },
            Parameter::CrystalSpeed => Reply::CrystalMhz(bytes[0]),
            Parameter::PositionScaling => match word(bytes, 0) {
                // MAN p.114: the code is in byte 0 (VRJ reads byte 1, §14).
                0 => Reply::PositionScaling(Scale::Inches36),
                1 => Reply::PositionScaling(Scale::Inches72),
                _ => return Err(bad(bytes[0])),
            },
            Parameter::FilterOnOff => Reply::FilterOnOff(bytes[0]),
            Parameter::DcAlphaMin | Parameter::DcVm | Parameter::AlphaMax => {
                let mut t = [0i16; 7];
                for (i, v) in t.iter_mut().enumerate() {
                    *v = word(bytes, i) as i16;
                }
                Reply::Table(t)
            }
            Parameter::MeasurementRateCount => Reply::MeasurementRateCount(word(bytes, 0)),
            Parameter::MeasurementRate => Reply::MeasurementRate(f64::from(word(bytes, 0)) / 256.0),
            Parameter::DataReadyEnable
            | Parameter::SuddenOutputChangeLock
            | Parameter::XyzReferenceFrame
            | Parameter::GroupMode => match bytes[0] {
                0 => Reply::Flag(false),
                1 => Reply::Flag(true),
                b => return Err(bad(b)),
            },
            Parameter::ErrorCode => Reply::ErrorCode(DeviceError::new(bytes[0])),
            Parameter::ModelId => {
                let mut id = [0u8; 10];
                id.copy_from_slice(bytes);
                Reply::ModelId(ModelId(id))
            }
            Parameter::ExpandedErrorCode => Reply::ExpandedError(DeviceError {
                code: bytes[0],
                extra: Some(bytes[1]),
            }),
            Parameter::AddressingMode => {
                let ascii = options.addressing_mode_reply == AddressingModeReply::BinaryOrAscii;
                match bytes[0] {
                    0 => Reply::AddressingMode(AddressingMode::Normal),
                    1 => Reply::AddressingMode(AddressingMode::Expanded),
                    3 => Reply::AddressingMode(AddressingMode::SuperExpanded),
                    b'0' if ascii => Reply::AddressingMode(AddressingMode::Normal),
                    b'1' if ascii => Reply::AddressingMode(AddressingMode::Expanded),
                    b'3' if ascii => Reply::AddressingMode(AddressingMode::SuperExpanded),
                    b => return Err(bad(b)),
                }
            }
            Parameter::Hemisphere => match Hemisphere::from_bytes(bytes[0], bytes[1]) {
                Some(h) => Reply::Hemisphere(h),
                None => return Err(bad(bytes[0])),
            },
            Parameter::AngleAlign2 | Parameter::ReferenceFrame2 => Reply::Angles([
                word(bytes, 0) as i16,
                word(bytes, 1) as i16,
                word(bytes, 2) as i16,
            ]),
            Parameter::Metal => {
                let mut m = [0u8; 5];
                for (i, v) in m.iter_mut().enumerate() {
                    *v = bytes[2 * i];
                }
                Reply::Metal(m)
            }
            Parameter::FlockStatus => Reply::FlockStatus(
                bytes
                    .iter()
                    .enumerate()
                    .map(|(i, &raw)| UnitStatus {
                        address: (i + 1) as u8,
                        raw,
                    })
                    .collect(),
            ),
            Parameter::AutoConfig => {
                // Bytes 2–3 running 1..14, 4–5 dependents; then running 15..30 and, in
                // super-expanded mode, six words for 31..126 (MAN p.131–134).
                let mut running = u128::from(u16::from_le_bytes([bytes[1], bytes[2]]) & 0x7FFE);
                let dependents = u128::from(u16::from_le_bytes([bytes[3], bytes[4]]) & 0x7FFE);
                let mode_byte = bytes[0];
                let rest = &bytes[5..];
                for (k, pair) in rest.chunks_exact(2).enumerate() {
                    let w = u128::from(u16::from_le_bytes([pair[0], pair[1]]));
                    running |= w << (15 + 16 * k);
                }
                running &= (1u128 << 127) - 2;
                Reply::AutoConfig(AutoConfigStatus {
                    mode: mode_byte,
                    running,
                    dependents,
                })
            }
            Parameter::DataReadyChar
            | Parameter::ErrorDetectMask
            | Parameter::TransmitterMode
            | Parameter::LineFrequency
            | Parameter::FbbAddress
            | Parameter::ReportRate => Reply::Byte(bytes[0]),
            Parameter::BirdSerialNumber
            | Parameter::SensorSerialNumber
            | Parameter::TransmitterSerialNumber
            | Parameter::HostResponseDelay => Reply::Word(word(bytes, 0)),
        })
    }
}
