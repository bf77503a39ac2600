//! The seven output record formats: word counts, record lengths, status-word codes
//! (MAN p.63, 78, 89–93, p.112; `fob-protocol.md` §6).

use super::Command;
use crate::names::names;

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

    /// The command byte selecting this format (`V`..`]`, from the command table).
    pub fn command_byte(self) -> u8 {
        Command::SetFormat(self).command_byte()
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
}

names!(RecordFormat, "record format", {
    Position => "position",
    Angles => "angles",
    Matrix => "matrix",
    PositionAngles => "position-angles",
    PositionMatrix => "position-matrix",
    Quaternion => "quaternion",
    PositionQuaternion => "position-quaternion",
});
