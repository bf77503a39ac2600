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

/// A parameter CHANGE VALUE takes (`change`), its EXAMINE reply as long as the value.
const fn changeable(parameter: Parameter, number: u8, change: Changeable) -> Spec {
    let bytes = match change {
        Changeable::Unit(bytes) | Changeable::Master(bytes) => bytes,
        // evaluated at compile time: the table does not build
        Changeable::ReadOnly => panic!("a read-only parameter is a `read_only` row"),
    };
    spec(parameter, number, ReplyLen::Bytes(bytes), change)
}

/// The parameter table, in [`Parameter`] declaration order (checked at compile time).
const PARAMETERS: [Spec; 34] = [
    read_only(Parameter::Status, 0, 2),
    read_only(Parameter::SoftwareRevision, 1, 2),
    read_only(Parameter::CrystalSpeed, 2, 2),
    changeable(Parameter::PositionScaling, 3, Changeable::Unit(2)),
    changeable(Parameter::FilterOnOff, 4, Changeable::Unit(2)),
    changeable(Parameter::DcAlphaMin, 5, Changeable::Unit(14)),
    changeable(Parameter::MeasurementRateCount, 6, Changeable::Master(2)),
    changeable(Parameter::MeasurementRate, 7, Changeable::Master(2)),
    changeable(Parameter::DataReadyEnable, 8, Changeable::Master(1)),
    changeable(Parameter::DataReadyChar, 9, Changeable::Master(1)),
    read_only(Parameter::ErrorCode, 10, 1),
    changeable(Parameter::ErrorDetectMask, 11, Changeable::Unit(1)),
    changeable(Parameter::DcVm, 12, Changeable::Unit(14)),
    changeable(Parameter::AlphaMax, 13, Changeable::Unit(14)),
    changeable(Parameter::SuddenOutputChangeLock, 14, Changeable::Unit(1)),
    read_only(Parameter::ModelId, 15, 10),
    read_only(Parameter::ExpandedErrorCode, 16, 2),
    changeable(Parameter::XyzReferenceFrame, 17, Changeable::Unit(1)),
    changeable(Parameter::TransmitterMode, 18, Changeable::Unit(1)),
    read_only(Parameter::AddressingMode, 19, 1),
    changeable(Parameter::LineFrequency, 20, Changeable::Unit(1)),
    read_only(Parameter::FbbAddress, 21, 1),
    changeable(Parameter::Hemisphere, 22, Changeable::Unit(2)),
    changeable(Parameter::AngleAlign2, 23, Changeable::Unit(6)),
    changeable(Parameter::ReferenceFrame2, 24, Changeable::Unit(6)),
    read_only(Parameter::BirdSerialNumber, 25, 2),
    read_only(Parameter::SensorSerialNumber, 26, 2),
    read_only(Parameter::TransmitterSerialNumber, 27, 2),
    changeable(Parameter::Metal, 28, Changeable::Unit(10)),
    changeable(Parameter::ReportRate, 29, Changeable::Master(1)),
    changeable(Parameter::HostResponseDelay, 32, Changeable::Unit(2)),
    changeable(Parameter::GroupMode, 35, Changeable::Master(1)),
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
