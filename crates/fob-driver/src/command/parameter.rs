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

/// A parameter whose EXAMINE reply is `bytes` long and which CHANGE VALUE does not take.
const fn read_only(parameter: Parameter, number: u8, bytes: usize) -> Spec {
    spec(
        parameter,
        number,
        ReplyLen::Bytes(bytes),
        Changeable::ReadOnly,
    )
}

/// A parameter any unit changes, its value as long as its EXAMINE reply (`bytes`).
const fn unit(parameter: Parameter, number: u8, bytes: usize) -> Spec {
    spec(
        parameter,
        number,
        ReplyLen::Bytes(bytes),
        Changeable::Unit(bytes),
    )
}

/// A parameter only the master changes, its value as long as its EXAMINE reply (`bytes`).
const fn master(parameter: Parameter, number: u8, bytes: usize) -> Spec {
    spec(
        parameter,
        number,
        ReplyLen::Bytes(bytes),
        Changeable::Master(bytes),
    )
}

/// The parameter table, in [`Parameter`] declaration order (checked at compile time).
const PARAMETERS: [Spec; 34] = [
    read_only(Parameter::Status, 0, 2),
    read_only(Parameter::SoftwareRevision, 1, 2),
    read_only(Parameter::CrystalSpeed, 2, 2),
    unit(Parameter::PositionScaling, 3, 2),
    unit(Parameter::FilterOnOff, 4, 2),
    unit(Parameter::DcAlphaMin, 5, 14),
    master(Parameter::MeasurementRateCount, 6, 2),
    master(Parameter::MeasurementRate, 7, 2),
    master(Parameter::DataReadyEnable, 8, 1),
    master(Parameter::DataReadyChar, 9, 1),
    read_only(Parameter::ErrorCode, 10, 1),
    unit(Parameter::ErrorDetectMask, 11, 1),
    unit(Parameter::DcVm, 12, 14),
    unit(Parameter::AlphaMax, 13, 14),
    unit(Parameter::SuddenOutputChangeLock, 14, 1),
    read_only(Parameter::ModelId, 15, 10),
    read_only(Parameter::ExpandedErrorCode, 16, 2),
    unit(Parameter::XyzReferenceFrame, 17, 1),
    unit(Parameter::TransmitterMode, 18, 1),
    read_only(Parameter::AddressingMode, 19, 1),
    unit(Parameter::LineFrequency, 20, 1),
    read_only(Parameter::FbbAddress, 21, 1),
    unit(Parameter::Hemisphere, 22, 2),
    unit(Parameter::AngleAlign2, 23, 6),
    unit(Parameter::ReferenceFrame2, 24, 6),
    read_only(Parameter::BirdSerialNumber, 25, 2),
    read_only(Parameter::SensorSerialNumber, 26, 2),
    read_only(Parameter::TransmitterSerialNumber, 27, 2),
    unit(Parameter::Metal, 28, 10),
    master(Parameter::ReportRate, 29, 1),
    unit(Parameter::HostResponseDelay, 32, 2),
    master(Parameter::GroupMode, 35, 1),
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
