//! Joint conventions: a sequence of screw axes plus the clinical reading of its three dual
//! angles — which angle is which clinical component, its sign for each side and an offset.
//!
//! A [`Convention`] parses from any of the 24 sequence strings (`"ZXY"`, `"zyx"`, …, read as
//! they are: positive right-handed rotations about the frames' axes, every sign `+1`) or from
//! a named preset ([`PRESETS`]). Each output component `c` is
//! `angle_c = s_c θ_{order[c]} + offset_c` and `translation_c = u_c d_{order[c]}`, with the
//! dual angles `θ + ε d` in the order the screws are applied (conventions §4).
//!
//! Left and right: a left joint is read with the right's names by mirroring it through the
//! sagittal plane. For frames whose medio-lateral axis points the same way on both sides
//! (ISB: `z` to the subject's right; Plug-in Gait: `y` to the left) the mirror reverses the
//! rotations about the two other axes (pseudo-vectors) and the translation along the
//! medio-lateral one (a vector): so angles and translations change sign on different
//! components.
//!
//! # Presets
//! | name | frames' axes | sequence | components (positive) |
//! |---|---|---|---|
//! | `isb-hip` | ISB: x anterior, y superior, z right (both sides) | `ZXY` | flexion, adduction, internal rotation; lateral, anterior, proximal |
//! | `isb-ankle` | ISB tibia/calcaneus axes as above | `ZXY` | dorsiflexion, inversion, internal rotation; lateral, anterior, proximal |
//! | `grood-suntay-knee` | ISB axes as above (femur, tibia) | `ZXY` | flexion, adduction (varus), internal rotation; lateral, anterior, proximal |
//! | `ying-kim-ankle` | the paper's shank/foot axes ([`crate::anatomy`]) | `ZYX` | dorsiflexion, inversion, external rotation; lateral, anterior, distal |
//! | `plug-in-gait-hip` | Vicon PiG: x anterior, y left, z proximal | `YXZ` | flexion, adduction, internal rotation; lateral, anterior, proximal |
//! | `plug-in-gait-knee` | Vicon PiG femur, tibia | `YXZ` | flexion, adduction (varus), internal rotation; lateral, anterior, proximal |
//! | `plug-in-gait-ankle` | Vicon PiG tibia, foot (foot: x proximal, y left, z posterior) | `YXZ` | dorsiflexion, inversion, internal rotation; lateral, anterior, proximal |
//!
//! Sources. `isb-hip` and `isb-ankle`: Wu G. et al. (2002), *ISB recommendation on definitions
//! of joint coordinate system of various joints for the reporting of human joint motion —
//! part I: ankle, hip, and spine*, J. Biomech. 35, 543–548 (Sections 2.4 and 3.4: e1 the
//! proximal segment's z, e3 the distal segment's y, the floating axis between — the intrinsic
//! `ZXY` sequence for orthonormal frames). `grood-suntay-knee`: Grood E.S., Suntay W.J.
//! (1983), *A joint coordinate system for the clinical description of three-dimensional
//! motions: application to the knee*, J. Biomech. Eng. 105, 136–144 (femoral medio-lateral
//! axis, floating axis, tibial long axis; flexion is a negative turn about a rightward axis).
//! `ying-kim-ankle`: Ying N., Kim W. (2002), J. Biomech. 35, 1647–1657, Section 3.3 (z, y′,
//! x″), with [`crate::anatomy`]'s axis directions; its left-leg frames are mirrored with all
//! three axes reversed, so the angles keep their signs and the translations change all three.
//! `plug-in-gait-*`: Vicon, *Plug-in Gait Reference Guide* (joint angles from the `YXZ`
//! Cardan sequence of the distal segment in the proximal one; the ankle's foot axes turned so
//! that 90° is subtracted from the first angle); the signs and the offset were read off, and
//! are tested against, Vicon's stored `HipAngles`, `KneeAngles` and `AnkleAngles` in three
//! Plug-in Gait C3Ds (`tests/joints_vicon.rs`, ≤ 1e-3° on every frame, both sides). Their
//! translations are the dual Euler translations on Vicon's axes, which Vicon does not report.

use std::f64::consts::FRAC_PI_2;
use std::str::FromStr;

use dualeuler_core::{Axis, Frame, Sequence};

use crate::anatomy::Side;

/// The names of the presets, as parsed.
pub const PRESETS: [&str; 7] = [
    "isb-hip",
    "isb-ankle",
    "grood-suntay-knee",
    "ying-kim-ankle",
    "plug-in-gait-hip",
    "plug-in-gait-knee",
    "plug-in-gait-ankle",
];

/// A sequence and the clinical reading of its dual angles (module docs).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Convention {
    /// The screw axes.
    pub sequence: Sequence,
    /// Output component `c` is the sequence's angle `order[c]`.
    pub order: [usize; 3],
    /// The angles' signs, right side.
    pub right_angle_signs: [f64; 3],
    /// The angles' signs, left side.
    pub left_angle_signs: [f64; 3],
    /// The translations' signs, right side.
    pub right_translation_signs: [f64; 3],
    /// The translations' signs, left side.
    pub left_translation_signs: [f64; 3],
    /// Added to each angle after its sign, radians.
    pub offsets: [f64; 3],
    /// The clinical name of each positive angle.
    pub angle_names: [&'static str; 3],
    /// The clinical name of each positive translation.
    pub translation_names: [&'static str; 3],
}

/// A string that is neither a sequence nor a preset.
#[derive(Clone, PartialEq, Eq, Debug, thiserror::Error)]
#[error(
    "unknown convention {0:?}: expected one of the 24 sequences (e.g. \"ZXY\", \"zyx\") or a preset ({presets})",
    presets = PRESETS.join(", ")
)]
pub struct UnknownConvention(pub String);

const KEEP: [f64; 3] = [1.0, 1.0, 1.0];
/// A translation mirrored through the sagittal plane when the first axis is the medio-lateral
/// one (the angles about the two others change sign instead).
const MIRROR_TRANSLATIONS: [f64; 3] = [-1.0, 1.0, 1.0];
const LATERAL_ANTERIOR_PROXIMAL: [&str; 3] = ["lateral", "anterior", "proximal"];

impl Convention {
    /// The angle and translation signs for `side`.
    #[must_use]
    pub fn signs(&self, side: Side) -> ([f64; 3], [f64; 3]) {
        match side {
            Side::Right => (self.right_angle_signs, self.right_translation_signs),
            Side::Left => (self.left_angle_signs, self.left_translation_signs),
        }
    }

    /// A bare sequence: the dual angles as they are, on both sides.
    #[must_use]
    pub fn of_sequence(sequence: Sequence) -> Self {
        Self {
            sequence,
            order: [0, 1, 2],
            right_angle_signs: KEEP,
            left_angle_signs: KEEP,
            right_translation_signs: KEEP,
            left_translation_signs: KEEP,
            offsets: [0.0; 3],
            angle_names: ["angle 1", "angle 2", "angle 3"],
            translation_names: ["translation 1", "translation 2", "translation 3"],
        }
    }

    /// The named preset (module docs), `None` for another name.
    #[must_use]
    pub fn preset(name: &str) -> Option<Self> {
        let zxy = Sequence::try_new([Axis::Z, Axis::X, Axis::Y], Frame::Intrinsic).ok()?;
        let yxz = Sequence::try_new([Axis::Y, Axis::X, Axis::Z], Frame::Intrinsic).ok()?;
        // ISB (Wu et al. 2002; Grood & Suntay 1983): z to the right on both sides
        let isb = |angle_names, flexion: f64| Self {
            sequence: zxy,
            order: [0, 1, 2],
            right_angle_signs: [flexion, 1.0, 1.0],
            left_angle_signs: [flexion, -1.0, -1.0],
            right_translation_signs: KEEP,
            left_translation_signs: MIRROR_TRANSLATIONS,
            offsets: [0.0; 3],
            angle_names,
            translation_names: LATERAL_ANTERIOR_PROXIMAL,
        };
        // Plug-in Gait: y to the left on both sides, so lateral is −y on the right
        let pig = |angle_names, flexion: f64| Self {
            sequence: yxz,
            order: [0, 1, 2],
            right_angle_signs: [flexion, 1.0, 1.0],
            left_angle_signs: [flexion, -1.0, -1.0],
            right_translation_signs: [-1.0, 1.0, 1.0],
            left_translation_signs: KEEP,
            offsets: [0.0; 3],
            angle_names,
            translation_names: LATERAL_ANTERIOR_PROXIMAL,
        };
        let hip = ["flexion", "adduction", "internal rotation"];
        let knee = ["flexion", "adduction (varus)", "internal rotation"];
        let ankle = ["dorsiflexion", "inversion", "internal rotation"];
        Some(match name {
            "isb-hip" => isb(hip, 1.0),
            "isb-ankle" => isb(ankle, 1.0),
            // a flexed knee turns the tibia backwards: a negative turn about the rightward z
            "grood-suntay-knee" => isb(knee, -1.0),
            "ying-kim-ankle" => Self {
                sequence: Sequence::ZYX,
                order: [0, 1, 2],
                right_angle_signs: KEEP,
                left_angle_signs: KEEP,
                right_translation_signs: KEEP,
                left_translation_signs: [-1.0; 3],
                offsets: [0.0; 3],
                angle_names: ["dorsiflexion", "inversion", "external rotation"],
                translation_names: ["lateral", "anterior", "distal"],
            },
            // the hip flexes with a negative turn about the leftward y, the knee with a positive
            "plug-in-gait-hip" => pig(hip, -1.0),
            "plug-in-gait-knee" => pig(knee, 1.0),
            // the foot's z is its long axis (posterior), its x proximal: Vicon reports the turn
            // about z″ (inversion) before the one about the floating x′ (rotation), and
            // dorsiflexion as −θ_y − 90°
            "plug-in-gait-ankle" => Self {
                order: [0, 2, 1],
                right_translation_signs: [-1.0, -1.0, 1.0],
                left_translation_signs: [1.0, -1.0, 1.0],
                offsets: [-FRAC_PI_2, 0.0, 0.0],
                ..pig(ankle, -1.0)
            },
            _ => return None,
        })
    }
}

impl FromStr for Convention {
    type Err = UnknownConvention;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if let Some(preset) = Self::preset(s) {
            return Ok(preset);
        }
        s.parse::<Sequence>()
            .map(Self::of_sequence)
            .map_err(|_| UnknownConvention(s.to_string()))
    }
}
