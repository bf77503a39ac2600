//! Hemisphere of operation (command `L` and parameter 22, MAN p.76; `fob-protocol.md` §8).

use crate::names::names;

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
}

names!(Hemisphere, "hemisphere", {
    Forward => "forward",
    Aft => "aft",
    Lower => "lower",
    Upper => "upper",
    Right => "right",
    Left => "left",
});
