//! Decoded records in project units (millimetres, radians), the raw words they came from,
//! and the [`Options`] naming every disputed protocol behaviour (`fob-protocol.md` §16).
//!
//! # Orientation convention
//!
//! [`Record::orientation`] is always the **sensor orientation** `R_s`: the rotation taking
//! sensor-frame coordinates to transmitter-frame coordinates, `R_s = Rz(A)·Ry(E)·Rx(R)`
//! (MAN p.63, intrinsic Z-Y'-X''). The MATRIX record carries `M = R_sᵀ` column by column
//! (MAN p.78–79), kept as it came in [`Record::matrix`]. The quaternion record is read per
//! [`QuaternionConvention`].

use std::time::Duration;

use nalgebra::{Isometry3, Matrix3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::command::{RecordFormat, Scale, angle_to_word, fraction_to_word, word_to_angle};
use crate::names::names;

/// How to read the Bird's quaternion (MAN p.92–93 is silent; `fob-protocol.md` §7.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum QuaternionConvention {
    /// `(q0, q1, q2, q3)` is the Hamilton quaternion of `M = R_sᵀ`; the sensor orientation is
    /// its conjugate (default: five independent drivers invert it, §7.5).
    #[default]
    Conjugate,
    /// `(q0, q1, q2, q3)` is the sensor orientation itself (VRPN's current default).
    AsSensor,
}

names!(QuaternionConvention, "quaternion convention", {
    Conjugate => "conjugate",
    AsSensor => "as-sensor",
});

/// Which parameter-19 (addressing mode) replies to accept (`fob-protocol.md` §9, §17 item 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AddressingModeReply {
    /// Binary 0/1/3 (manual) and the ASCII digits `'0' '1' '3'` (VESS). Default.
    #[default]
    BinaryOrAscii,
    /// Binary only, as the manual says.
    BinaryOnly,
}

/// Emulated measurement rate default, ≈103.3 Hz (MAN p.117 "nominally 103";
/// `fob-protocol.md` §12.1 names this working value; the manual's lists also say 100).
pub const DEFAULT_MEASUREMENT_RATE_HZ: f64 = 103.3;

/// Every disputed behaviour as one named field, shared by the driver and the emulator so
/// both implement the same assumption (`fob-protocol.md` §16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Quaternion reading; default [`QuaternionConvention::Conjugate`].
    pub quaternion: QuaternionConvention,
    /// Position full scale used instead of the detected one (EXAMINE 3, or 144 in whenever
    /// an ERT is present). Default `None` = detect.
    pub scale_override: Option<Scale>,
    /// Accepted parameter-19 replies; default binary or ASCII.
    pub addressing_mode_reply: AddressingModeReply,
    /// Emulator: B12 of the status word is 1 while running (MAN p.112). The driver never
    /// decides "running" from B12 alone; it uses B5 and flock-status bit 6 (§10.1).
    pub b12_set_while_running: bool,
    /// Guard before and after AUTO-CONFIG (600 ms per the 2002 manual, MAN p.131).
    pub auto_config_guard: Duration,
    /// Measurement rate the emulator starts at; ≈103.3 Hz.
    pub measurement_rate_hz: f64,
    /// Emulator power-up value of the sudden-output-change lock (parameter 14): `false`
    /// per the RS-232 lists (MAN p.39); the FBB list p.56 says 1.
    pub sudden_output_change_lock: bool,
    /// Expanded-mode prefix `0xFF` means address 15 (MAN p.98), not illegal (LIBFLOCK).
    pub expanded_ff_is_address_15: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            quaternion: QuaternionConvention::Conjugate,
            scale_override: None,
            addressing_mode_reply: AddressingModeReply::BinaryOrAscii,
            b12_set_while_running: true,
            auto_config_guard: Duration::from_millis(600),
            measurement_rate_hz: DEFAULT_MEASUREMENT_RATE_HZ,
            sudden_output_change_lock: false,
            expanded_ff_is_address_15: true,
        }
    }
}

/// Azimuth (about Z), elevation (about Y), roll (about X) in radians (MAN p.63).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerAngles {
    /// Zang, ±π.
    pub azimuth: f64,
    /// Yang, ±π/2.
    pub elevation: f64,
    /// Xang, ±π.
    pub roll: f64,
}

impl EulerAngles {
    /// The sensor orientation `R_s = Rz(A)·Ry(E)·Rx(R)` (MAN p.63, `fob-protocol.md` §7.3).
    pub fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_euler_angles(self.roll, self.elevation, self.azimuth)
    }

    /// The sensor pose (sensor → transmitter) with these angles at `position` (mm):
    /// rotation `R_s`, translation `position`.
    pub fn pose(&self, position: Vector3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(position),
            UnitQuaternion::from_rotation_matrix(&self.rotation()),
        )
    }

    /// Angles of a sensor orientation (inverse of [`EulerAngles::rotation`]).
    pub fn from_rotation(r: &Rotation3<f64>) -> EulerAngles {
        let (roll, elevation, azimuth) = r.euler_angles();
        EulerAngles {
            azimuth,
            elevation,
            roll,
        }
    }
}

/// The 16-bit words of one record after 7-bit unpacking (low two bits always 0, MAN p.41).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawWords {
    words: [i16; 12],
    len: u8,
}

impl RawWords {
    /// Up to 12 words (excess words are ignored).
    pub fn new(words: &[i16]) -> RawWords {
        let mut w = [0i16; 12];
        let n = words.len().min(12);
        w[..n].copy_from_slice(&words[..n]);
        RawWords {
            words: w,
            len: n as u8,
        }
    }

    /// The words in wire order.
    pub fn as_slice(&self) -> &[i16] {
        &self.words[..usize::from(self.len)]
    }
}

/// One decoded record (one Bird, one measurement).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// The Bird it belongs to: its FBB address from the decoder layout (0 = standalone).
    pub bird: u8,
    /// The format it was decoded with.
    pub format: RecordFormat,
    /// Group-mode address byte (MAN p.129); `None` outside group mode.
    pub address: Option<u8>,
    /// The raw words.
    pub raw: RawWords,
    /// Button byte (BUTTON MODE 1, MAN p.71): 0x00, 0x10, 0x30 or 0x70.
    pub button: Option<u8>,
    /// METAL byte 0..=127 (MAN p.80).
    pub metal: Option<u8>,
    /// Position in millimetres, transmitter frame (formats with position).
    pub position: Option<Vector3<f64>>,
    /// Angles in radians (ANGLES formats).
    pub angles: Option<EulerAngles>,
    /// The matrix as transmitted, `M = R_sᵀ` (MATRIX formats).
    pub matrix: Option<Matrix3<f64>>,
    /// The quaternion as transmitted `(q0, q1, q2, q3)`, divided by 32768 (QUATERNION formats).
    pub quaternion_raw: Option<[f64; 4]>,
    /// Sensor orientation `R_s` (every format except POSITION). For MATRIX formats it is the
    /// nearest rotation to `Mᵀ`; for QUATERNION formats it follows [`QuaternionConvention`].
    pub orientation: Option<UnitQuaternion<f64>>,
}

impl Record {
    /// Scale raw words into a record (MAN p.64, p.79, p.89, p.93; `fob-protocol.md` §7).
    pub fn from_words(
        format: RecordFormat,
        words: &[i16],
        scale: Scale,
        options: &Options,
    ) -> Record {
        let raw = RawWords::new(words);
        let w = |i: usize| words.get(i).copied().unwrap_or(0);
        let frac = |i: usize| f64::from(w(i)) / 32768.0;
        let mut rec = Record {
            bird: 0,
            format,
            address: None,
            raw,
            button: None,
            metal: None,
            position: None,
            angles: None,
            matrix: None,
            quaternion_raw: None,
            orientation: None,
        };
        let base = if format.has_position() {
            rec.position = Some(Vector3::new(
                scale.word_to_mm(w(0)),
                scale.word_to_mm(w(1)),
                scale.word_to_mm(w(2)),
            ));
            3
        } else {
            0
        };
        match format {
            RecordFormat::Position => {}
            RecordFormat::Angles | RecordFormat::PositionAngles => {
                let a = EulerAngles {
                    azimuth: word_to_angle(w(base)),
                    elevation: word_to_angle(w(base + 1)),
                    roll: word_to_angle(w(base + 2)),
                };
                rec.angles = Some(a);
                rec.orientation = Some(UnitQuaternion::from_rotation_matrix(&a.rotation()));
            }
            RecordFormat::Matrix | RecordFormat::PositionMatrix => {
                // Column-major on the wire: M11, M21, M31, M12, … (MAN p.79).
                let m = Matrix3::from_fn(|r, c| frac(base + 3 * c + r));
                rec.matrix = Some(m);
                rec.orientation = Some(nearest_rotation(&m.transpose()));
            }
            RecordFormat::Quaternion | RecordFormat::PositionQuaternion => {
                let q = [frac(base), frac(base + 1), frac(base + 2), frac(base + 3)];
                rec.quaternion_raw = Some(q);
                let wire = Quaternion::new(q[0], q[1], q[2], q[3]);
                if wire.norm() > 1e-6 {
                    let u = UnitQuaternion::from_quaternion(wire);
                    rec.orientation = Some(match options.quaternion {
                        QuaternionConvention::Conjugate => u.conjugate(),
                        QuaternionConvention::AsSensor => u,
                    });
                }
            }
        }
        rec
    }

    /// Sensor orientation as a rotation matrix `R_s` (sensor → transmitter).
    pub fn rotation(&self) -> Option<Rotation3<f64>> {
        self.orientation.map(|q| q.to_rotation_matrix())
    }
}

/// The words a Bird sends for a sensor pose (the emulator's encoder; MAN p.63–93):
/// position in mm (transmitter frame), orientation `R_s`. The quaternion is sent with
/// `q0 ≥ 0` and, under [`QuaternionConvention::Conjugate`], as `conj(q_s)` (§7.5).
pub fn pose_words(
    format: RecordFormat,
    position: &Vector3<f64>,
    orientation: &UnitQuaternion<f64>,
    scale: Scale,
    options: &Options,
) -> RawWords {
    let mut w = [0i16; 12];
    let mut n = 0;
    let mut put = |x: i16| {
        w[n] = x;
        n += 1;
    };
    if format.has_position() {
        for i in 0..3 {
            put(scale.mm_to_word(position[i]));
        }
    }
    match format {
        RecordFormat::Position => {}
        RecordFormat::Angles | RecordFormat::PositionAngles => {
            let a = EulerAngles::from_rotation(&orientation.to_rotation_matrix());
            put(angle_to_word(a.azimuth));
            put(angle_to_word(a.elevation));
            put(angle_to_word(a.roll));
        }
        RecordFormat::Matrix | RecordFormat::PositionMatrix => {
            // M = R_sᵀ, sent column by column: M11, M21, M31, M12, … (MAN p.79).
            let m = orientation.to_rotation_matrix().matrix().transpose();
            for c in 0..3 {
                for r in 0..3 {
                    put(fraction_to_word(m[(r, c)]));
                }
            }
        }
        RecordFormat::Quaternion | RecordFormat::PositionQuaternion => {
            let q = match options.quaternion {
                QuaternionConvention::Conjugate => orientation.conjugate(),
                QuaternionConvention::AsSensor => *orientation,
            };
            let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
            for x in [q.w, q.i, q.j, q.k] {
                put(fraction_to_word(sign * x));
            }
        }
    }
    RawWords::new(&w[..n])
}

/// Most steps in [`nearest_rotation`]; words a Bird sends take two, the cap bounds garbage.
const NEAREST_ROTATION_STEPS: usize = 64;

/// Nearest rotation to a 14-bit quantised matrix: the `R` maximising `tr(Rᵀ m)`, the
/// orthogonal polar factor of `m` (an all-zero matrix — saturated sensor, MAN p.79 —
/// gives the identity).
fn nearest_rotation(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    // A direct (Shepperd-style) conversion as the starting guess (normalised: that of a
    // quantised, not exactly orthogonal, matrix is not of unit norm), then Newton's method
    // on f(R) = tr(Rᵀ m) over R ← exp([ω]×) R. With B = m Rᵀ,
    //   f ≈ f₀ + aᵀω − ½ ωᵀHω,  a = vee(B − Bᵀ) = Σ rᵢ × mᵢ,  H = tr(B) I − (B + Bᵀ)/2,
    // so ω = H⁻¹a. Müller's step a / tr(B) (Müller et al. 2016, "A robust method to extract
    // the rotational part of deformations") is this with H ≈ tr(B) I and removes only
    // two thirds of the error a step (about 23 steps from 14-bit words to rounding);
    // Newton squares it. Where H is not positive definite (far from the maximum:
    // garbage words) Müller's step is taken. A Newton step below √ε leaves an error of
    // the order of its square, i.e. rounding: the iteration stops there.
    let start = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m));
    let mut q = UnitQuaternion::try_new(start.into_inner(), 0.0)
        .filter(|q| q.coords.iter().all(|x| x.is_finite()))
        .unwrap_or_else(UnitQuaternion::identity);
    for _ in 0..NEAREST_ROTATION_STEPS {
        let b = m * q.to_rotation_matrix().matrix().transpose();
        let a = Vector3::new(
            b[(2, 1)] - b[(1, 2)],
            b[(0, 2)] - b[(2, 0)],
            b[(1, 0)] - b[(0, 1)],
        );
        let h = Matrix3::from_diagonal_element(b.trace()) - (b + b.transpose()) * 0.5;
        let (omega, newton) = match h.cholesky() {
            Some(h) => (h.solve(&a), true),
            None => (a / (b.trace().abs() + f64::EPSILON), false),
        };
        let turn = omega.norm();
        if !turn.is_finite() || turn == 0.0 {
            break;
        }
        q = UnitQuaternion::from_scaled_axis(omega) * q;
        if newton && turn <= f64::EPSILON.sqrt() {
            break;
        }
    }
    UnitQuaternion::try_new(q.into_inner(), 0.0)
        .filter(|q| q.coords.iter().all(|x| x.is_finite()))
        .unwrap_or_else(UnitQuaternion::identity)
}

/// A record with the time its last byte was received, measured from the session start on
/// the transport's clock (real, virtual or replayed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedRecord {
    /// Receive time of the chunk that completed the record.
    pub time: Duration,
    /// The record.
    pub record: Record,
}
