//! Axis sequences of three successive screws (paper Section 2.1, conventions §4).

use core::fmt;
use core::str::FromStr;

/// A coordinate axis.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// The axis index: x 0, y 1, z 2.
    #[inline]
    #[must_use]
    pub const fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }

    /// The axis of an index 0, 1, 2 (taken modulo 3).
    #[inline]
    #[must_use]
    pub const fn from_index(i: usize) -> Self {
        match i % 3 {
            0 => Self::X,
            1 => Self::Y,
            _ => Self::Z,
        }
    }

    const fn letter(self) -> char {
        match self {
            Self::X => 'x',
            Self::Y => 'y',
            Self::Z => 'z',
        }
    }
}

/// Whether the screw axes move with the segment or stay fixed.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Hash)]
pub enum Frame {
    /// About the axes of the moving segment, each screw after the previous ones (successive right
    /// multiplication: the paper's choice). Upper-case strings, as in scipy.
    Intrinsic,
    /// About the axes of the fixed segment (successive left multiplication). Lower-case strings.
    Extrinsic,
}

/// An ordered triple of screw axes, intrinsic or extrinsic: one of the 24 conventions.
///
/// Parsed from and displayed as scipy-style strings: `"ZYX"` is intrinsic z, y′, x″ (the
/// paper's), `"zyx"` extrinsic about fixed z, then y, then x.
///
/// # Examples
/// ```
/// use dualeuler_core::{Axis, Frame, Sequence};
/// let s: Sequence = "ZYX".parse().unwrap();
/// assert_eq!(s.axes(), [Axis::Z, Axis::Y, Axis::X]);
/// assert_eq!(s.frame(), Frame::Intrinsic);
/// assert!(!s.is_proper_euler());
/// assert_eq!(s.to_string(), "ZYX");
/// assert!("ZZX".parse::<Sequence>().is_err());
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Debug, Hash)]
pub struct Sequence {
    axes: [Axis; 3],
    frame: Frame,
}

/// Why a sequence string or axis triple was rejected.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SequenceError {
    /// The string does not have three characters.
    WrongLength {
        /// Its length in characters.
        len: usize,
    },
    /// A character is not one of `xyzXYZ`.
    UnknownAxis {
        /// The character.
        found: char,
    },
    /// Upper- and lower-case letters mixed (intrinsic or extrinsic is then unclear).
    MixedCase,
    /// The same axis twice in a row, at positions `position` and `position + 1`.
    RepeatedAxis {
        /// The position of the first of the two (0 or 1).
        position: usize,
    },
}

impl fmt::Display for SequenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const HELP: &str = "expected three axes such as \"ZYX\" (intrinsic) or \"zyx\" (extrinsic)";
        match self {
            Self::WrongLength { len } => write!(f, "sequence has {len} characters; {HELP}"),
            Self::UnknownAxis { found } => write!(f, "unknown axis {found:?}; {HELP}"),
            Self::MixedCase => write!(f, "sequence mixes upper and lower case; {HELP}"),
            Self::RepeatedAxis { position } => write!(
                f,
                "axes {} and {} of the sequence are the same; consecutive axes must differ",
                position + 1,
                position + 2
            ),
        }
    }
}

impl core::error::Error for SequenceError {}

impl Sequence {
    /// The paper's convention: intrinsic z, y′, x″ (Eq. 2.2).
    pub const ZYX: Self = Self {
        axes: [Axis::Z, Axis::Y, Axis::X],
        frame: Frame::Intrinsic,
    };

    /// The sequence of `axes` in `frame`, unchecked: for the crate's constant tables only.
    pub(crate) const fn from_parts(axes: [Axis; 3], frame: Frame) -> Self {
        Self { axes, frame }
    }

    /// The sequence of `axes` in `frame`.
    ///
    /// # Errors
    /// [`SequenceError::RepeatedAxis`] when two consecutive axes are the same.
    pub const fn try_new(axes: [Axis; 3], frame: Frame) -> Result<Self, SequenceError> {
        if axes[0].index() == axes[1].index() {
            return Err(SequenceError::RepeatedAxis { position: 0 });
        }
        if axes[1].index() == axes[2].index() {
            return Err(SequenceError::RepeatedAxis { position: 1 });
        }
        Ok(Self { axes, frame })
    }

    /// The axes in the order the screws are applied.
    #[inline]
    #[must_use]
    pub const fn axes(&self) -> [Axis; 3] {
        self.axes
    }

    /// Intrinsic or extrinsic.
    #[inline]
    #[must_use]
    pub const fn frame(&self) -> Frame {
        self.frame
    }

    /// Proper Euler (first axis = third, e.g. `ZXZ`) rather than Tait–Bryan (`ZYX`).
    #[inline]
    #[must_use]
    pub const fn is_proper_euler(&self) -> bool {
        self.axes[0].index() == self.axes[2].index()
    }

    /// The equivalent intrinsic sequence with its axes reversed: extrinsic `abc` with angles
    /// `(θ₁, θ₂, θ₃)` is intrinsic `CBA` with `(θ₃, θ₂, θ₁)`, since
    /// `R̂_c(θ̂₃) R̂_b(θ̂₂) R̂_a(θ̂₁)` is both. An intrinsic sequence returns itself.
    #[inline]
    #[must_use]
    pub const fn to_intrinsic(&self) -> Self {
        match self.frame {
            Frame::Intrinsic => *self,
            Frame::Extrinsic => Self {
                axes: [self.axes[2], self.axes[1], self.axes[0]],
                frame: Frame::Intrinsic,
            },
        }
    }

    /// All 24 conventions: the 12 axis triples, intrinsic first, then extrinsic.
    #[must_use]
    pub fn all() -> [Self; 24] {
        const TRIPLES: [[usize; 3]; 12] = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
            [0, 1, 0],
            [0, 2, 0],
            [1, 0, 1],
            [1, 2, 1],
            [2, 0, 2],
            [2, 1, 2],
        ];
        core::array::from_fn(|n| Self {
            axes: TRIPLES[n % 12].map(Axis::from_index),
            frame: if n < 12 {
                Frame::Intrinsic
            } else {
                Frame::Extrinsic
            },
        })
    }
}

impl FromStr for Sequence {
    type Err = SequenceError;

    fn from_str(s: &str) -> Result<Self, SequenceError> {
        let len = s.chars().count();
        let mut chars = s.chars();
        let (Some(a), Some(b), Some(c), None) =
            (chars.next(), chars.next(), chars.next(), chars.next())
        else {
            return Err(SequenceError::WrongLength { len });
        };
        let letters = [a, b, c];
        let frame = if letters.iter().all(char::is_ascii_uppercase) {
            Frame::Intrinsic
        } else if letters.iter().all(char::is_ascii_lowercase) {
            Frame::Extrinsic
        } else if let Some(&found) = letters
            .iter()
            .find(|ch| !matches!(ch.to_ascii_lowercase(), 'x' | 'y' | 'z'))
        {
            return Err(SequenceError::UnknownAxis { found });
        } else {
            return Err(SequenceError::MixedCase);
        };
        let mut axes = [Axis::X; 3];
        for (axis, ch) in axes.iter_mut().zip(letters) {
            *axis = match ch.to_ascii_lowercase() {
                'x' => Axis::X,
                'y' => Axis::Y,
                'z' => Axis::Z,
                _ => return Err(SequenceError::UnknownAxis { found: ch }),
            };
        }
        Self::try_new(axes, frame)
    }
}

impl fmt::Display for Sequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for axis in self.axes {
            let ch = axis.letter();
            let ch = match self.frame {
                Frame::Intrinsic => ch.to_ascii_uppercase(),
                Frame::Extrinsic => ch,
            };
            write!(f, "{ch}")?;
        }
        Ok(())
    }
}
