//! Position full scale and the word conversions of the record and command data
//! (MAN p.64, p.66, p.89, p.114; `fob-protocol.md` §7.1).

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
