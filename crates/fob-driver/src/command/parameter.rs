//! EXAMINE VALUE / CHANGE VALUE parameters: one table of numbers, EXAMINE reply lengths
//! and CHANGE VALUE value lengths (MAN p.110–111 table, p.112–134; `fob-protocol.md` §9).

use super::AddressingMode;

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

/// Bytes of an EXAMINE reply (MAN p.110–111 "EXAMINE" column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ReplyLen {
    /// A fixed count.
    Bytes(usize),
    /// One byte per FBB address of the addressing mode (EXAMINE 36, MAN p.130).
    PerAddress,
    /// The auto-configuration reply of the addressing mode (EXAMINE 50, MAN p.131–134).
    AutoConfig,
}

/// Whether CHANGE VALUE takes the parameter, and the bytes of its value
/// (MAN p.110–111 "CHANGE" total − 2; parameter 29 per `fob-protocol.md` §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Changeable {
    /// EXAMINE only.
    ReadOnly,
    /// Any unit takes the change.
    Unit(usize),
    /// Only the master (or a standalone Bird) takes it; a slave posts error 7 (MAN p.137).
    Master(usize),
}

/// One row of the parameter table.
#[derive(Debug, Clone, Copy)]
struct Spec {
    parameter: Parameter,
    number: u8,
    reply: ReplyLen,
    change: Changeable,
}

const fn spec(parameter: Parameter, number: u8, reply: ReplyLen, change: Changeable) -> Spec {
    Spec {
        parameter,
        number,
        reply,
        change,
    }
}

/// The parameter table, in [`Parameter`] declaration order (checked at compile time).
const PARAMETERS: [Spec; 34] = [
    spec(
        Parameter::Status,
        0,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::SoftwareRevision,
        1,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::CrystalSpeed,
        2,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::PositionScaling,
        3,
        ReplyLen::Bytes(2),
        Changeable::Unit(2),
    ),
    spec(
        Parameter::FilterOnOff,
        4,
        ReplyLen::Bytes(2),
        Changeable::Unit(2),
    ),
    spec(
        Parameter::DcAlphaMin,
        5,
        ReplyLen::Bytes(14),
        Changeable::Unit(14),
    ),
    spec(
        Parameter::MeasurementRateCount,
        6,
        ReplyLen::Bytes(2),
        Changeable::Master(2),
    ),
    spec(
        Parameter::MeasurementRate,
        7,
        ReplyLen::Bytes(2),
        Changeable::Master(2),
    ),
    spec(
        Parameter::DataReadyEnable,
        8,
        ReplyLen::Bytes(1),
        Changeable::Master(1),
    ),
    spec(
        Parameter::DataReadyChar,
        9,
        ReplyLen::Bytes(1),
        Changeable::Master(1),
    ),
    spec(
        Parameter::ErrorCode,
        10,
        ReplyLen::Bytes(1),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::ErrorDetectMask,
        11,
        ReplyLen::Bytes(1),
        Changeable::Unit(1),
    ),
    spec(
        Parameter::DcVm,
        12,
        ReplyLen::Bytes(14),
        Changeable::Unit(14),
    ),
    spec(
        Parameter::AlphaMax,
        13,
        ReplyLen::Bytes(14),
        Changeable::Unit(14),
    ),
    spec(
        Parameter::SuddenOutputChangeLock,
        14,
        ReplyLen::Bytes(1),
        Changeable::Unit(1),
    ),
    spec(
        Parameter::ModelId,
        15,
        ReplyLen::Bytes(10),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::ExpandedErrorCode,
        16,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::XyzReferenceFrame,
        17,
        ReplyLen::Bytes(1),
        Changeable::Unit(1),
    ),
    spec(
        Parameter::TransmitterMode,
        18,
        ReplyLen::Bytes(1),
        Changeable::Unit(1),
    ),
    spec(
        Parameter::AddressingMode,
        19,
        ReplyLen::Bytes(1),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::LineFrequency,
        20,
        ReplyLen::Bytes(1),
        Changeable::Unit(1),
    ),
    spec(
        Parameter::FbbAddress,
        21,
        ReplyLen::Bytes(1),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::Hemisphere,
        22,
        ReplyLen::Bytes(2),
        Changeable::Unit(2),
    ),
    spec(
        Parameter::AngleAlign2,
        23,
        ReplyLen::Bytes(6),
        Changeable::Unit(6),
    ),
    spec(
        Parameter::ReferenceFrame2,
        24,
        ReplyLen::Bytes(6),
        Changeable::Unit(6),
    ),
    spec(
        Parameter::BirdSerialNumber,
        25,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::SensorSerialNumber,
        26,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::TransmitterSerialNumber,
        27,
        ReplyLen::Bytes(2),
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::Metal,
        28,
        ReplyLen::Bytes(10),
        Changeable::Unit(10),
    ),
    spec(
        Parameter::ReportRate,
        29,
        ReplyLen::Bytes(1),
        Changeable::Master(1),
    ),
    spec(
        Parameter::HostResponseDelay,
        32,
        ReplyLen::Bytes(2),
        Changeable::Unit(2),
    ),
    spec(
        Parameter::GroupMode,
        35,
        ReplyLen::Bytes(1),
        Changeable::Master(1),
    ),
    spec(
        Parameter::FlockStatus,
        36,
        ReplyLen::PerAddress,
        Changeable::ReadOnly,
    ),
    spec(
        Parameter::AutoConfig,
        50,
        ReplyLen::AutoConfig,
        Changeable::Master(1),
    ),
];

const _: () = {
    let mut i = 0;
    while i < PARAMETERS.len() {
        assert!(
            PARAMETERS[i].parameter as usize == i,
            "PARAMETERS out of order"
        );
        i += 1;
    }
};

impl Parameter {
    /// Every parameter of the 2002 manual.
    pub const ALL: [Parameter; 34] = {
        let mut all = [Parameter::Status; 34];
        let mut i = 0;
        while i < all.len() {
            all[i] = PARAMETERS[i].parameter;
            i += 1;
        }
        all
    };

    const fn spec(self) -> Spec {
        PARAMETERS[self as usize]
    }

    /// The parameter number byte.
    pub const fn number(self) -> u8 {
        self.spec().number
    }

    /// The parameter with this number, if the manual defines it.
    pub fn from_number(n: u8) -> Option<Parameter> {
        PARAMETERS
            .iter()
            .find(|s| s.number == n)
            .map(|s| s.parameter)
    }

    /// Bytes of the EXAMINE reply (MAN p.110–111 table; `fob-protocol.md` §9).
    pub const fn reply_len(self, mode: AddressingMode) -> usize {
        match self.spec().reply {
            ReplyLen::Bytes(n) => n,
            ReplyLen::PerAddress => mode.flock_status_len(),
            ReplyLen::AutoConfig => mode.auto_config_len(),
        }
    }

    /// Bytes of the CHANGE VALUE value after the parameter number, `None` if the parameter
    /// can only be examined.
    pub const fn change_len(self) -> Option<usize> {
        match self.spec().change {
            Changeable::ReadOnly => None,
            Changeable::Unit(n) | Changeable::Master(n) => Some(n),
        }
    }

    /// Whether only the master (or a standalone Bird) takes CHANGE VALUE of this parameter.
    pub const fn change_master_only(self) -> bool {
        matches!(self.spec().change, Changeable::Master(_))
    }
}
