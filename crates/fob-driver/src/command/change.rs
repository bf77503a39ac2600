//! CHANGE VALUE (`P param value…`) with its typed value, encoded and decoded
//! (MAN p.110–134; `fob-protocol.md` §9).

use super::wire::{Encoded, Reader};
use super::{AddressingMode, Hemisphere, Parameter, Scale};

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

    /// The value bytes after the parameter number.
    pub(super) fn put(&self, out: &mut Encoded) {
        match *self {
            Change::PositionScaling(s) => out.word(u16::from(s == Scale::Inches72)),
            Change::FilterOnOff(b) => out.word(u16::from(b)),
            Change::DcAlphaMin(t) | Change::AlphaMax(t) => out.signed_words(&t),
            Change::DcVm(t) => t.into_iter().for_each(|w| out.word(w)),
            Change::MeasurementRateCount(c) | Change::HostResponseDelay(c) => out.word(c),
            // Rate × 256 (MAN p.117); `check` keeps it inside 1..=255 Hz.
            Change::MeasurementRate(hz) => out.word((hz * 256.0).round() as u16),
            Change::DataReadyEnable(b)
            | Change::SuddenOutputChangeLock(b)
            | Change::XyzReferenceFrame(b)
            | Change::GroupMode(b) => out.byte(u8::from(b)),
            Change::DataReadyChar(b)
            | Change::ErrorDetectMask(b)
            | Change::TransmitterMode(b)
            | Change::LineFrequency(b)
            | Change::ReportRate(b)
            | Change::AutoConfig(b) => out.byte(b),
            Change::Hemisphere(h) => h.bytes().into_iter().for_each(|b| out.byte(b)),
            Change::AngleAlign2(w) | Change::ReferenceFrame2(w) => out.signed_words(&w),
            Change::Metal(v) => v.into_iter().for_each(|x| out.word(u16::from(x))),
        }
    }

    /// The value of `parameter` read back from its value bytes.
    pub(super) fn take(parameter: Parameter, r: &mut Reader<'_>) -> Result<Change, &'static str> {
        let change = match parameter {
            Parameter::PositionScaling => Change::PositionScaling(match r.word()? {
                0 => Scale::Inches36,
                1 => Scale::Inches72,
                _ => return Err("position scaling other than 0 (36 in) or 1 (72 in)"),
            }),
            Parameter::FilterOnOff => Change::FilterOnOff(r.byte_word()?),
            Parameter::DcAlphaMin => Change::DcAlphaMin(r.signed_words()?),
            Parameter::MeasurementRateCount => Change::MeasurementRateCount(r.word()?),
            Parameter::MeasurementRate => Change::MeasurementRate(f64::from(r.word()?) / 256.0),
            Parameter::DataReadyEnable => Change::DataReadyEnable(r.flag()?),
            Parameter::DataReadyChar => Change::DataReadyChar(r.byte()?),
            Parameter::ErrorDetectMask => Change::ErrorDetectMask(r.byte()?),
            Parameter::DcVm => Change::DcVm(r.words()?),
            Parameter::AlphaMax => Change::AlphaMax(r.signed_words()?),
            Parameter::SuddenOutputChangeLock => Change::SuddenOutputChangeLock(r.flag()?),
            Parameter::XyzReferenceFrame => Change::XyzReferenceFrame(r.flag()?),
            Parameter::TransmitterMode => Change::TransmitterMode(r.byte()?),
            Parameter::LineFrequency => Change::LineFrequency(r.byte()?),
            Parameter::Hemisphere => Change::Hemisphere(
                Hemisphere::from_bytes(r.byte()?, r.byte()?)
                    .ok_or("hemisphere bytes the manual does not define")?,
            ),
            Parameter::AngleAlign2 => Change::AngleAlign2(r.signed_words()?),
            Parameter::ReferenceFrame2 => Change::ReferenceFrame2(r.signed_words()?),
            Parameter::Metal => Change::Metal([
                r.byte_word()?,
                r.byte_word()?,
                r.byte_word()?,
                r.byte_word()?,
                r.byte_word()?,
            ]),
            Parameter::ReportRate => Change::ReportRate(r.byte()?),
            Parameter::HostResponseDelay => Change::HostResponseDelay(r.word()?),
            Parameter::GroupMode => Change::GroupMode(r.flag()?),
            Parameter::AutoConfig => Change::AutoConfig(r.byte()?),
            _ => return Err("parameter that CHANGE VALUE does not take"),
        };
        change.check()?;
        Ok(change)
    }

    /// The manual's limits on the value, checked before encoding and after decoding.
    pub(super) fn check(&self) -> Result<(), &'static str> {
        match *self {
            Change::PositionScaling(Scale::Inches144) => {
                Err("144 in scale is fixed by the ERT and cannot be set (MAN p.114)")
            }
            Change::MeasurementRate(hz) if !(1.0..=255.0).contains(&hz) => {
                Err("measurement rate outside 1..255 Hz")
            }
            Change::ReportRate(n) if !(1..=127).contains(&n) => Err("report rate outside 1..=127"),
            Change::AutoConfig(n) if n == 0 || n > AddressingMode::SuperExpanded.max_address() => {
                Err("auto-config unit count out of range")
            }
            _ => Ok(()),
        }
    }
}
