//! Host commands: the [`Command`] enum, its byte encoding, the RS232-TO-FBB [`Address`]
//! prefix, [`RecordFormat`] and position [`Scale`] (`fob-protocol.md` §3, §4, §6–§9).
//!
//! Encoding is pure: [`Command::encode`] returns an [`Encoded`] fixed array, no I/O.

use crate::error::Error;

/// One of the seven output record formats (MAN p.63, 78, 89–93; `fob-protocol.md` §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RecordFormat {
    /// X, Y, Z.
    Position,
    /// Azimuth, elevation, roll.
    Angles,
    /// The nine matrix words, column by column.
    Matrix,
    /// Position then angles (power-up default, MAN p.39).
    PositionAngles,
    /// Position then matrix.
    PositionMatrix,
    /// q0 (scalar), q1, q2, q3.
    Quaternion,
    /// Position then quaternion.
    PositionQuaternion,
}

impl RecordFormat {
    /// Every format, in status-code order.
    pub const ALL: [RecordFormat; 7] = [
        RecordFormat::Position,
        RecordFormat::Angles,
        RecordFormat::Matrix,
        RecordFormat::PositionAngles,
        RecordFormat::PositionMatrix,
        RecordFormat::Quaternion,
        RecordFormat::PositionQuaternion,
    ];

    /// Number of 16-bit words in the record (MAN p.63–93).
    pub const fn words(self) -> usize {
        match self {
            RecordFormat::Position | RecordFormat::Angles => 3,
            RecordFormat::Matrix => 9,
            RecordFormat::PositionAngles => 6,
            RecordFormat::PositionMatrix => 12,
            RecordFormat::Quaternion => 4,
            RecordFormat::PositionQuaternion => 7,
        }
    }

    /// Data bytes of the record on the wire, without button, METAL or address bytes
    /// (`fob-protocol.md` §6).
    pub const fn data_len(self) -> usize {
        2 * self.words()
    }

    /// Full record length with the optional trailing plain bytes
    /// (button, METAL, group address; MAN p.40, p.71, p.80).
    pub const fn record_len(self, button: bool, metal: bool, group: bool) -> usize {
        self.data_len() + button as usize + metal as usize + group as usize
    }

    /// The status-word format code B4..B1 (MAN p.112): 1 POS … 8 PQ.
    pub const fn status_code(self) -> u8 {
        match self {
            RecordFormat::Position => 1,
            RecordFormat::Angles => 2,
            RecordFormat::Matrix => 3,
            RecordFormat::PositionAngles => 4,
            RecordFormat::PositionMatrix => 5,
            RecordFormat::Quaternion => 7,
            RecordFormat::PositionQuaternion => 8,
        }
    }

    /// The format with the given status-word code, if any (code 6 is factory use).
    pub const fn from_status_code(code: u8) -> Option<RecordFormat> {
        match code {
            1 => Some(RecordFormat::Position),
            2 => Some(RecordFormat::Angles),
            3 => Some(RecordFormat::Matrix),
            4 => Some(RecordFormat::PositionAngles),
            5 => Some(RecordFormat::PositionMatrix),
            7 => Some(RecordFormat::Quaternion),
            8 => Some(RecordFormat::PositionQuaternion),
            _ => None,
        }
    }

    /// The command byte selecting this format: 0x55 + status code (`fob-protocol.md` §3).
    pub const fn command_byte(self) -> u8 {
        0x55 + self.status_code()
    }

    /// The format selected by a command byte `V`..`]`, if it is one.
    pub const fn from_command_byte(b: u8) -> Option<RecordFormat> {
        if b < 0x56 {
            return None;
        }
        Self::from_status_code(b - 0x55)
    }

    /// Whether the record starts with three position words.
    pub const fn has_position(self) -> bool {
        matches!(
            self,
            RecordFormat::Position
                | RecordFormat::PositionAngles
                | RecordFormat::PositionMatrix
                | RecordFormat::PositionQuaternion
        )
    }

    /// Short lower-case name used in capture sidecars and the CLI.
    pub const fn name(self) -> &'static str {
        match self {
            RecordFormat::Position => "position",
            RecordFormat::Angles => "angles",
            RecordFormat::Matrix => "matrix",
            RecordFormat::PositionAngles => "position-angles",
            RecordFormat::PositionMatrix => "position-matrix",
            RecordFormat::Quaternion => "quaternion",
            RecordFormat::PositionQuaternion => "position-quaternion",
        }
    }

    /// Inverse of [`RecordFormat::name`].
    pub fn from_name(s: &str) -> Option<RecordFormat> {
        Self::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// Position full scale (MAN p.89, p.114; `fob-protocol.md` §7.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Scale {
    /// ±36 in (parameter 3 = 0, power-up default).
    #[default]
    Inches36,
    /// ±72 in (parameter 3 = 1).
    Inches72,
    /// ±144 in, fixed whenever an Extended Range Transmitter is in use (MAN p.114).
    Inches144,
}

/// Millimetres per inch.
pub const MM_PER_INCH: f64 = 25.4;

impl Scale {
    /// Full scale in inches.
    pub const fn inches(self) -> f64 {
        match self {
            Scale::Inches36 => 36.0,
            Scale::Inches72 => 72.0,
            Scale::Inches144 => 144.0,
        }
    }

    /// Full scale in millimetres.
    pub const fn full_scale_mm(self) -> f64 {
        self.inches() * MM_PER_INCH
    }

    /// Millimetres per word count: `MAX / 32768` in, times 25.4 (MAN p.89).
    pub const fn mm_per_count(self) -> f64 {
        self.full_scale_mm() / 32768.0
    }

    /// Word → millimetres.
    pub fn word_to_mm(self, w: i16) -> f64 {
        f64::from(w) * self.mm_per_count()
    }

    /// Millimetres → word, rounded and clamped to the representable range.
    pub fn mm_to_word(self, mm: f64) -> i16 {
        clamp_word(mm / self.mm_per_count())
    }

    /// From an inch value (36, 72, 144).
    pub fn from_inches(inches: u32) -> Option<Scale> {
        match inches {
            36 => Some(Scale::Inches36),
            72 => Some(Scale::Inches72),
            144 => Some(Scale::Inches144),
            _ => None,
        }
    }
}

/// Round and clamp a word count to `i16` (0x7FFF / 0x8000 at the ends; MAN p.66).
pub fn clamp_word(x: f64) -> i16 {
    if x.is_nan() {
        0
    } else {
        x.round().clamp(-32768.0, 32767.0) as i16
    }
}

/// Angle word (`180/32768` degrees per count, MAN p.64) from radians.
pub fn angle_to_word(rad: f64) -> i16 {
    clamp_word(rad / std::f64::consts::PI * 32768.0)
}

/// Radians from an angle word.
pub fn word_to_angle(w: i16) -> f64 {
    f64::from(w) * std::f64::consts::PI / 32768.0
}

/// Fraction word (matrix, quaternion, sin/cos: `w / 32768`, MAN p.66, p.79, p.93).
pub fn fraction_to_word(x: f64) -> i16 {
    clamp_word(x * 32768.0)
}

/// FBB addressing mode (MAN p.18–22; parameter 19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AddressingMode {
    /// Up to 14 units, prefix `F0 + addr`.
    #[default]
    Normal,
    /// Up to 30 units, prefixes `F0 + addr` (1..15) and `E0 + addr − 16` (16..30).
    Expanded,
    /// Up to 126 units, two-byte prefix `A0 addr` (fw ≥ 3.67).
    SuperExpanded,
}

impl AddressingMode {
    /// Highest unit address in this mode.
    pub const fn max_address(self) -> u8 {
        match self {
            AddressingMode::Normal => 14,
            AddressingMode::Expanded => 30,
            AddressingMode::SuperExpanded => 126,
        }
    }

    /// Reply length of EXAMINE 36 (flock status): one byte per address (MAN p.130).
    pub const fn flock_status_len(self) -> usize {
        match self {
            AddressingMode::Normal => 14,
            AddressingMode::Expanded => 30,
            AddressingMode::SuperExpanded => 126,
        }
    }

    /// Reply length of EXAMINE 50 (auto-configuration, MAN p.131–134).
    pub const fn auto_config_len(self) -> usize {
        match self {
            AddressingMode::Normal => 5,
            AddressingMode::Expanded => 7,
            AddressingMode::SuperExpanded => 19,
        }
    }
}

/// An RS232-TO-FBB destination (MAN p.98–99; `fob-protocol.md` §4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Address {
    mode: AddressingMode,
    addr: u8,
}

impl Address {
    /// A unit address in the given addressing mode; 1..=14 / 1..=30 / 1..=126.
    /// In expanded mode address 15 is the prefix `0xFF` (MAN p.98; `fob-protocol.md` §16).
    pub fn new(mode: AddressingMode, addr: u8) -> Result<Address, Error> {
        if addr == 0 || addr > mode.max_address() {
            return Err(Error::InvalidArgument(
                "FBB address out of range for the addressing mode",
            ));
        }
        Ok(Address { mode, addr })
    }

    /// A normal-mode address 1..=14.
    pub fn normal(addr: u8) -> Result<Address, Error> {
        Address::new(AddressingMode::Normal, addr)
    }

    /// The unit address.
    pub const fn addr(self) -> u8 {
        self.addr
    }

    /// The addressing mode.
    pub const fn mode(self) -> AddressingMode {
        self.mode
    }

    /// The prefix bytes and their count (1 or 2).
    pub const fn prefix(self) -> ([u8; 2], usize) {
        match self.mode {
            AddressingMode::Normal => ([0xF0 + self.addr, 0], 1),
            AddressingMode::Expanded if self.addr <= 15 => ([0xF0 + self.addr, 0], 1),
            AddressingMode::Expanded => ([0xE0 + (self.addr - 16), 0], 1),
            AddressingMode::SuperExpanded => ([0xA0, self.addr], 2),
        }
    }
}

/// Hemisphere of operation (command `L`, MAN p.76; `fob-protocol.md` §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Hemisphere {
    /// +X (power-up default).
    #[default]
    Forward,
    /// −X.
    Aft,
    /// +Z.
    Lower,
    /// −Z.
    Upper,
    /// +Y.
    Right,
    /// −Y.
    Left,
}

impl Hemisphere {
    /// All six hemispheres.
    pub const ALL: [Hemisphere; 6] = [
        Hemisphere::Forward,
        Hemisphere::Aft,
        Hemisphere::Lower,
        Hemisphere::Upper,
        Hemisphere::Right,
        Hemisphere::Left,
    ];

    /// `(HEMI_AXIS, HEMI_SIGN)` bytes (MAN p.76).
    pub const fn bytes(self) -> [u8; 2] {
        match self {
            Hemisphere::Forward => [0x00, 0x00],
            Hemisphere::Aft => [0x00, 0x01],
            Hemisphere::Lower => [0x0C, 0x00],
            Hemisphere::Upper => [0x0C, 0x01],
            Hemisphere::Right => [0x06, 0x00],
            Hemisphere::Left => [0x06, 0x01],
        }
    }

    /// Inverse of [`Hemisphere::bytes`].
    pub const fn from_bytes(axis: u8, sign: u8) -> Option<Hemisphere> {
        match (axis, sign) {
            (0x00, 0x00) => Some(Hemisphere::Forward),
            (0x00, 0x01) => Some(Hemisphere::Aft),
            (0x0C, 0x00) => Some(Hemisphere::Lower),
            (0x0C, 0x01) => Some(Hemisphere::Upper),
            (0x06, 0x00) => Some(Hemisphere::Right),
            (0x06, 0x01) => Some(Hemisphere::Left),
            _ => None,
        }
    }

    /// Axis index (0 = X, 1 = Y, 2 = Z) and the sign the Bird gives that component.
    pub const fn axis_sign(self) -> (usize, f64) {
        match self {
            Hemisphere::Forward => (0, 1.0),
            Hemisphere::Aft => (0, -1.0),
            Hemisphere::Right => (1, 1.0),
            Hemisphere::Left => (1, -1.0),
            Hemisphere::Lower => (2, 1.0),
            Hemisphere::Upper => (2, -1.0),
        }
    }

    /// Short lower-case name for the CLI.
    pub const fn name(self) -> &'static str {
        match self {
            Hemisphere::Forward => "forward",
            Hemisphere::Aft => "aft",
            Hemisphere::Lower => "lower",
            Hemisphere::Upper => "upper",
            Hemisphere::Right => "right",
            Hemisphere::Left => "left",
        }
    }

    /// Inverse of [`Hemisphere::name`].
    pub fn from_name(s: &str) -> Option<Hemisphere> {
        Self::ALL.into_iter().find(|h| h.name() == s)
    }
}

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

    /// The command byte.
    pub const fn command_byte(self) -> u8 {
        match self {
            ReportRate::Every1 => b'Q',
            ReportRate::Every2 => b'R',
            ReportRate::Every8 => b'S',
            ReportRate::Every32 => b'T',
        }
    }
}

/// EXAMINE VALUE / CHANGE VALUE parameter numbers (MAN p.110–134; `fob-protocol.md` §9).
#[allow(missing_docs)] // each variant is the manual's parameter name
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    Status,
    SoftwareRevision,
    CrystalSpeed,
    PositionScaling,
    FilterOnOff,
    DcAlphaMin,
    MeasurementRateCount,
    MeasurementRate,
    DataReadyEnable,
    DataReadyChar,
    ErrorCode,
    ErrorDetectMask,
    DcVm,
    AlphaMax,
    SuddenOutputChangeLock,
    ModelId,
    ExpandedErrorCode,
    XyzReferenceFrame,
    TransmitterMode,
    AddressingMode,
    LineFrequency,
    FbbAddress,
    Hemisphere,
    AngleAlign2,
    ReferenceFrame2,
    BirdSerialNumber,
    SensorSerialNumber,
    TransmitterSerialNumber,
    Metal,
    ReportRate,
    HostResponseDelay,
    GroupMode,
    FlockStatus,
    AutoConfig,
}

impl Parameter {
    /// Every parameter of the 2002 manual.
    pub const ALL: [Parameter; 34] = [
        Parameter::Status,
        Parameter::SoftwareRevision,
        Parameter::CrystalSpeed,
        Parameter::PositionScaling,
        Parameter::FilterOnOff,
        Parameter::DcAlphaMin,
        Parameter::MeasurementRateCount,
        Parameter::MeasurementRate,
        Parameter::DataReadyEnable,
        Parameter::DataReadyChar,
        Parameter::ErrorCode,
        Parameter::ErrorDetectMask,
        Parameter::DcVm,
        Parameter::AlphaMax,
        Parameter::SuddenOutputChangeLock,
        Parameter::ModelId,
        Parameter::ExpandedErrorCode,
        Parameter::XyzReferenceFrame,
        Parameter::TransmitterMode,
        Parameter::AddressingMode,
        Parameter::LineFrequency,
        Parameter::FbbAddress,
        Parameter::Hemisphere,
        Parameter::AngleAlign2,
        Parameter::ReferenceFrame2,
        Parameter::BirdSerialNumber,
        Parameter::SensorSerialNumber,
        Parameter::TransmitterSerialNumber,
        Parameter::Metal,
        Parameter::ReportRate,
        Parameter::HostResponseDelay,
        Parameter::GroupMode,
        Parameter::FlockStatus,
        Parameter::AutoConfig,
    ];

    /// The parameter number byte.
    pub const fn number(self) -> u8 {
        match self {
            Parameter::Status => 0,
            Parameter::SoftwareRevision => 1,
            Parameter::CrystalSpeed => 2,
            Parameter::PositionScaling => 3,
            Parameter::FilterOnOff => 4,
            Parameter::DcAlphaMin => 5,
            Parameter::MeasurementRateCount => 6,
            Parameter::MeasurementRate => 7,
            Parameter::DataReadyEnable => 8,
            Parameter::DataReadyChar => 9,
            Parameter::ErrorCode => 10,
            Parameter::ErrorDetectMask => 11,
            Parameter::DcVm => 12,
            Parameter::AlphaMax => 13,
            Parameter::SuddenOutputChangeLock => 14,
            Parameter::ModelId => 15,
            Parameter::ExpandedErrorCode => 16,
            Parameter::XyzReferenceFrame => 17,
            Parameter::TransmitterMode => 18,
            Parameter::AddressingMode => 19,
            Parameter::LineFrequency => 20,
            Parameter::FbbAddress => 21,
            Parameter::Hemisphere => 22,
            Parameter::AngleAlign2 => 23,
            Parameter::ReferenceFrame2 => 24,
            Parameter::BirdSerialNumber => 25,
            Parameter::SensorSerialNumber => 26,
            Parameter::TransmitterSerialNumber => 27,
            Parameter::Metal => 28,
            Parameter::ReportRate => 29,
            Parameter::HostResponseDelay => 32,
            Parameter::GroupMode => 35,
            Parameter::FlockStatus => 36,
            Parameter::AutoConfig => 50,
        }
    }

    /// The parameter with this number, if the manual defines it.
    pub fn from_number(n: u8) -> Option<Parameter> {
        Self::ALL.into_iter().find(|p| p.number() == n)
    }

    /// Bytes of the EXAMINE reply (MAN p.110–111 table; `fob-protocol.md` §9).
    pub const fn reply_len(self, mode: AddressingMode) -> usize {
        match self {
            Parameter::DataReadyEnable
            | Parameter::DataReadyChar
            | Parameter::ErrorCode
            | Parameter::ErrorDetectMask
            | Parameter::SuddenOutputChangeLock
            | Parameter::XyzReferenceFrame
            | Parameter::TransmitterMode
            | Parameter::AddressingMode
            | Parameter::LineFrequency
            | Parameter::FbbAddress
            | Parameter::ReportRate
            | Parameter::GroupMode => 1,
            Parameter::DcAlphaMin | Parameter::DcVm | Parameter::AlphaMax => 14,
            Parameter::ModelId | Parameter::Metal => 10,
            Parameter::AngleAlign2 | Parameter::ReferenceFrame2 => 6,
            Parameter::FlockStatus => mode.flock_status_len(),
            Parameter::AutoConfig => mode.auto_config_len(),
            _ => 2,
        }
    }
}

/// A CHANGE VALUE with its typed value (MAN p.110–134). Words go LSB first, plain
/// two's complement without phasing bits (MAN p.66, p.111).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// Param 3: 36 or 72 in (never with an ERT, MAN p.114). `Inches144` is rejected.
    PositionScaling(Scale),
    /// Param 4: bit2 AC-narrow OFF, bit1 AC-wide OFF, bit0 DC OFF.
    FilterOnOff(u8),
    /// Param 5: DC filter ALPHA_MIN table (7 fraction words).
    DcAlphaMin([i16; 7]),
    /// Param 6: XMTR_TIME_CNT (MAN p.116).
    MeasurementRateCount(u16),
    /// Param 7: measurement rate in Hz, sent as rate × 256 (MAN p.117).
    MeasurementRate(f64),
    /// Param 8: data-ready character every cycle.
    DataReadyEnable(bool),
    /// Param 9: the data-ready character (default `,`).
    DataReadyChar(u8),
    /// Param 11: 0, 1, 2 or 3.
    ErrorDetectMask(u8),
    /// Param 12: DC filter Vm table (7 words).
    DcVm([u16; 7]),
    /// Param 13: ALPHA_MAX table (7 fraction words).
    AlphaMax([i16; 7]),
    /// Param 14: sudden output change lock.
    SuddenOutputChangeLock(bool),
    /// Param 17: positions follow REFERENCE FRAME too.
    XyzReferenceFrame(bool),
    /// Param 18: transmitter operation mode 0/1/2.
    TransmitterMode(u8),
    /// Param 20: filter line frequency in Hz (1..255).
    LineFrequency(u8),
    /// Param 22: hemisphere.
    Hemisphere(Hemisphere),
    /// Param 23: angle align (azimuth, elevation, roll words).
    AngleAlign2([i16; 3]),
    /// Param 24: reference frame (azimuth, elevation, roll words).
    ReferenceFrame2([i16; 3]),
    /// Param 28: METAL flag, sensitivity, offset, slope, alpha (value in the LSB).
    Metal([u8; 5]),
    /// Param 29: stream every n-th cycle, 1..=127.
    ReportRate(u8),
    /// Param 32: FBB host response delay in 10 µs units.
    HostResponseDelay(u16),
    /// Param 35: group mode.
    GroupMode(bool),
    /// Param 50: FBB auto-configuration of units 1..=n (MAN p.131).
    AutoConfig(u8),
}

impl Change {
    /// The parameter this changes.
    pub const fn parameter(&self) -> Parameter {
        match self {
            Change::PositionScaling(_) => Parameter::PositionScaling,
            Change::FilterOnOff(_) => Parameter::FilterOnOff,
            Change::DcAlphaMin(_) => Parameter::DcAlphaMin,
            Change::MeasurementRateCount(_) => Parameter::MeasurementRateCount,
            Change::MeasurementRate(_) => Parameter::MeasurementRate,
            Change::DataReadyEnable(_) => Parameter::DataReadyEnable,
            Change::DataReadyChar(_) => Parameter::DataReadyChar,
            Change::ErrorDetectMask(_) => Parameter::ErrorDetectMask,
            Change::DcVm(_) => Parameter::DcVm,
            Change::AlphaMax(_) => Parameter::AlphaMax,
            Change::SuddenOutputChangeLock(_) => Parameter::SuddenOutputChangeLock,
            Change::XyzReferenceFrame(_) => Parameter::XyzReferenceFrame,
            Change::TransmitterMode(_) => Parameter::TransmitterMode,
            Change::LineFrequency(_) => Parameter::LineFrequency,
            Change::Hemisphere(_) => Parameter::Hemisphere,
            Change::AngleAlign2(_) => Parameter::AngleAlign2,
            Change::ReferenceFrame2(_) => Parameter::ReferenceFrame2,
            Change::Metal(_) => Parameter::Metal,
            Change::ReportRate(_) => Parameter::ReportRate,
            Change::HostResponseDelay(_) => Parameter::HostResponseDelay,
            Change::GroupMode(_) => Parameter::GroupMode,
            Change::AutoConfig(_) => Parameter::AutoConfig,
        }
    }

    fn value_bytes(&self, out: &mut Encoded) -> Result<(), Error> {
        match *self {
            Change::PositionScaling(Scale::Inches36) => out.word(0),
            Change::PositionScaling(Scale::Inches72) => out.word(1),
            Change::PositionScaling(Scale::Inches144) => {
                return Err(Error::InvalidArgument(
                    "144 in scale is fixed by the ERT and cannot be set (MAN p.114)",
                ));
            }
            Change::FilterOnOff(b) => out.word(u16::from(b)),
            Change::DcAlphaMin(t) | Change::AlphaMax(t) => {
                for w in t {
                    out.word(w as u16);
                }
            }
            Change::DcVm(t) => {
                for w in t {
                    out.word(w);
                }
            }
            Change::MeasurementRateCount(c) => out.word(c),
            Change::MeasurementRate(hz) => {
                if !(1.0..=255.0).contains(&hz) {
                    return Err(Error::InvalidArgument("measurement rate outside 1..255 Hz"));
                }
                out.word((hz * 256.0).round() as u16)
            }
            Change::DataReadyEnable(b)
            | Change::SuddenOutputChangeLock(b)
            | Change::XyzReferenceFrame(b)
            | Change::GroupMode(b) => out.byte(u8::from(b)),
            Change::DataReadyChar(b)
            | Change::ErrorDetectMask(b)
            | Change::TransmitterMode(b)
            | Change::LineFrequency(b) => out.byte(b),
            Change::ReportRate(n) => {
                if !(1..=127).contains(&n) {
                    return Err(Error::InvalidArgument("report rate outside 1..=127"));
                }
                out.byte(n)
            }
            Change::AutoConfig(n) => {
                if n == 0 || n > AddressingMode::SuperExpanded.max_address() {
                    return Err(Error::InvalidArgument(
                        "auto-config unit count out of range",
                    ));
                }
                out.byte(n)
            }
            Change::Hemisphere(h) => {
                let [a, s] = h.bytes();
                out.byte(a);
                out.byte(s);
            }
            Change::AngleAlign2(w) | Change::ReferenceFrame2(w) => {
                for x in w {
                    out.word(x as u16);
                }
            }
            Change::Metal(v) => {
                for x in v {
                    out.word(u16::from(x));
                }
            }
            Change::HostResponseDelay(d) => out.word(d),
        }
        Ok(())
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

/// Longest encoding: a two-byte prefix plus CHANGE VALUE with a 14-byte table.
pub const MAX_COMMAND_LEN: usize = 18;

/// A command's bytes in a small fixed array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encoded {
    buf: [u8; MAX_COMMAND_LEN],
    len: usize,
}

impl Encoded {
    const fn empty() -> Self {
        Encoded {
            buf: [0; MAX_COMMAND_LEN],
            len: 0,
        }
    }

    fn byte(&mut self, b: u8) {
        // MAX_COMMAND_LEN covers the longest command; a longer one is a bug caught in tests.
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    /// Words go LSB first, no phasing (MAN p.66, p.111).
    fn word(&mut self, w: u16) {
        let [lo, hi] = w.to_le_bytes();
        self.byte(lo);
        self.byte(hi);
    }

    /// The encoded bytes.
    pub fn as_slice(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

impl AsRef<[u8]> for Encoded {
    fn as_ref(&self) -> &[u8] {
        self.as_slice()
    }
}

impl Command {
    /// The command byte (first byte after any prefix).
    pub const fn command_byte(&self) -> u8 {
        match self {
            Command::SetFormat(f) => f.command_byte(),
            Command::Point => b'B',
            Command::Stream => b'@',
            Command::StreamStop => b'?',
            Command::ReportRate(r) => r.command_byte(),
            Command::Change(_) => b'P',
            Command::Examine(_) => b'O',
            Command::Hemisphere(_) => b'L',
            Command::ButtonMode(_) => b'M',
            Command::ButtonRead => b'N',
            Command::AngleAlign1(_) => b'J',
            Command::AngleAlign2(_) => b'q',
            Command::ReferenceFrame1(_) => b'H',
            Command::ReferenceFrame2(_) => b'r',
            Command::Boresight => b'u',
            Command::BoresightRemove => b'v',
            Command::Offset(_) => b'K',
            Command::Metal { .. } => b's',
            Command::MetalError => b't',
            Command::NextTransmitter { .. } => b'0',
            Command::Run => b'F',
            Command::Sleep => b'G',
            Command::Sync(_) => b'A',
            Command::FbbReset => b'/',
            Command::Xoff => 0x13,
            Command::Xon => 0x11,
        }
    }

    /// Encode without a prefix (the command goes to the unit on this port, or the master).
    pub fn encode(&self) -> Result<Encoded, Error> {
        self.encode_to(None)
    }

    /// Encode with an optional RS232-TO-FBB prefix (MAN p.98).
    pub fn encode_to(&self, to: Option<Address>) -> Result<Encoded, Error> {
        let mut out = Encoded::empty();
        if let Some(a) = to {
            let (p, n) = a.prefix();
            for &b in &p[..n] {
                out.byte(b);
            }
        }
        out.byte(self.command_byte());
        match *self {
            Command::Change(c) => {
                out.byte(c.parameter().number());
                c.value_bytes(&mut out)?;
            }
            Command::Examine(p) => out.byte(p.number()),
            Command::Hemisphere(h) => {
                let [a, s] = h.bytes();
                out.byte(a);
                out.byte(s);
            }
            Command::ButtonMode(b) => out.byte(u8::from(b)),
            Command::AngleAlign1(w) | Command::ReferenceFrame1(w) => {
                for x in w {
                    out.word(x as u16);
                }
            }
            Command::AngleAlign2(w) | Command::ReferenceFrame2(w) | Command::Offset(w) => {
                for x in w {
                    out.word(x as u16);
                }
            }
            Command::Metal { flag, data } => {
                if flag > 5 {
                    return Err(Error::InvalidArgument("METAL flag outside 0..=5"));
                }
                out.byte(flag);
                out.byte(data);
            }
            Command::NextTransmitter { address, number } => {
                if !(1..=14).contains(&address) || number > 3 {
                    return Err(Error::InvalidArgument(
                        "NEXT TRANSMITTER needs address 1..=14 and number 0..=3",
                    ));
                }
                // MAN p.84: (addr << 4) | number — a bitwise OR, not VRJ's AND (§14).
                out.byte((address << 4) | number);
            }
            Command::Sync(t) => out.byte(t),
            _ => {}
        }
        Ok(out)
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
