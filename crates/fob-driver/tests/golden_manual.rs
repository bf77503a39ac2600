//! Golden bytes from the manual (`fob-protocol.md` §15.1, §15.2) and the synthetic vectors of
//! §15.4, against the decoder, the command encoder and the record encoder separately.

mod support;

use approx::assert_relative_eq;
use fob_driver::codec::{decode_word, encode_record, encode_word};
use fob_driver::command::{Change, Decoded, ReportRate};
use fob_driver::record::EulerAngles;
use fob_driver::reply::{Reply, StatusWord};
use fob_driver::{
    Address, AddressingMode, BirdLayout, Command, DeviceError, Hemisphere, Layout, Options,
    Parameter, RecordFormat, Scale,
};
use support::{EPS_WORD, decode_all, hex};

/// The command decoded from `bytes` (no prefix), which it must take completely.
fn dec(bytes: &[u8]) -> Command {
    match Command::decode(bytes) {
        Ok(Decoded::Complete { value, len }) if len == bytes.len() => value,
        other => panic!("{bytes:02X?} decoded as {other:?}"),
    }
}

/// The manual's bytes of `c`, in both directions: `c` encodes to them and they decode to `c`.
fn golden(c: Command, bytes: &str) {
    let bytes = hex(bytes);
    assert_eq!(c.encode().expect("encodes").as_slice(), bytes, "{c:?}");
    assert_eq!(dec(&bytes), c, "{bytes:02X?}");
}

/// As [`golden`], for `c` sent with the prefix of unit `addr` in `mode`.
fn golden_in(mode: AddressingMode, c: Command, addr: u8, bytes: &str) {
    let bytes = hex(bytes);
    let to = Address::new(mode, addr).unwrap();
    assert_eq!(
        c.encode_to(Some(to)).expect("encodes").as_slice(),
        bytes,
        "{c:?}"
    );
    let Ok(Decoded::Complete { value, len }) = Address::decode_prefix(&bytes, mode, true) else {
        panic!("{bytes:02X?}: no prefix");
    };
    assert_eq!((value, dec(&bytes[len..])), (Some(to), c), "{bytes:02X?}");
}

/// [`golden_in`] in normal addressing.
fn golden_to(c: Command, addr: u8, bytes: &str) {
    golden_in(AddressingMode::Normal, c, addr, bytes);
}

#[test]
fn worked_example_encoder_man_p41() {
    // MAN p.41–42: words 1122 3344 5566 go on the wire as C8 08 51 19 59 2A.
    let mut out = Vec::new();
    encode_record(&[0x1122, 0x3344, 0x5566], None, None, None, &mut out);
    assert_eq!(out, hex("C8 08 51 19 59 2A"));
    assert_eq!(encode_word(0x1122, true), [0xC8, 0x08]);
}

#[test]
fn worked_example_decoder_man_p42() {
    let b = hex("C8 08 51 19 59 2A");
    assert_eq!(decode_word(b[0], b[1]), 0x1120);
    assert_eq!(decode_word(b[2], b[3]), 0x3344);
    assert_eq!(decode_word(b[4], b[5]), 0x5564);
    let (recs, errs) = decode_all(support::standalone(RecordFormat::Position), &b);
    assert!(errs.is_empty());
    assert_eq!(recs.len(), 1);
    assert_eq!(recs[0].raw.as_slice(), &[0x1120, 0x3344, 0x5564]);
}

#[test]
fn prefixed_point_man_p99() {
    golden_to(Command::Point, 1, "F1 42");
    golden_to(Command::Point, 2, "F2 42");
    golden_in(AddressingMode::SuperExpanded, Command::Point, 1, "A0 01 42");
    golden_in(AddressingMode::SuperExpanded, Command::Point, 2, "A0 02 42");
    golden(Command::Point, "42");
}

#[test]
fn expanded_prefixes_man_p98() {
    let e = |a| Address::new(AddressingMode::Expanded, a).unwrap().prefix();
    assert_eq!(e(1), ([0xF1, 0], 1));
    assert_eq!(e(15), ([0xFF, 0], 1)); // address 15, not illegal (§16)
    assert_eq!(e(16), ([0xE0, 0], 1));
    assert_eq!(e(30), ([0xEE, 0], 1));
    // And back: 0xFF is address 15 only under `expanded_ff_is_address_15` (§16).
    let d = |b: &[u8], ff| Address::decode_prefix(b, AddressingMode::Expanded, ff);
    let fifteen = Address::new(AddressingMode::Expanded, 15).unwrap();
    assert_eq!(
        d(&[0xFF, 0x42], true),
        Ok(Decoded::Complete {
            value: Some(fifteen),
            len: 1
        })
    );
    assert_eq!(
        d(&[0xFF, 0x42], false),
        Ok(Decoded::Complete {
            value: None,
            len: 0
        })
    );
    assert!(Address::new(AddressingMode::Normal, 15).is_err());
    assert!(Address::new(AddressingMode::Normal, 0).is_err());
    assert!(Address::new(AddressingMode::SuperExpanded, 127).is_err());
}

#[test]
fn change_value_examples_man() {
    golden(Command::Change(Change::AutoConfig(3)), "50 32 03"); // p.131
    golden(Command::Change(Change::LineFrequency(50)), "50 14 32"); // p.124
    golden(Command::Change(Change::GroupMode(true)), "50 23 01"); // VRPN
    golden(
        Command::Change(Change::PositionScaling(Scale::Inches36)),
        "50 03 00 00",
    ); // VRUI
    golden(
        Command::Change(Change::PositionScaling(Scale::Inches72)),
        "50 03 01 00",
    );
    assert!(
        Command::Change(Change::PositionScaling(Scale::Inches144))
            .encode()
            .is_err()
    );
    // §12.1: 103.3 Hz → 26445 = 0x674D, LSB first.
    assert_eq!(
        Command::Change(Change::MeasurementRate(103.3))
            .encode()
            .unwrap()
            .as_slice(),
        hex("50 07 4D 67")
    );
    // Decoded, the word is the rate the Bird runs at: 26445 / 256 Hz (MAN p.117).
    assert_eq!(
        dec(&hex("50 07 4D 67")),
        Command::Change(Change::MeasurementRate(26445.0 / 256.0))
    );
    // ASR: REFERENCE FRAME2 via param 24.
    golden(
        Command::Change(Change::ReferenceFrame2([0, i16::MIN, 0])),
        "50 18 00 00 00 80 00 00",
    );
    golden(Command::Change(Change::ReportRate(3)), "50 1D 03");
    golden(
        Command::Change(Change::Hemisphere(Hemisphere::Upper)),
        "50 16 0C 01",
    );
    assert!(Command::Change(Change::ReportRate(0)).encode().is_err());
}

#[test]
fn next_transmitter_man_p85() {
    let c = Command::NextTransmitter {
        address: 6,
        number: 2,
    };
    golden(c, "30 62");
    assert!(
        Command::NextTransmitter {
            address: 15,
            number: 0
        }
        .encode()
        .is_err()
    );
}

#[test]
fn command_bytes_table_section3() {
    let table: &[(Command, &str)] = &[
        (Command::SetFormat(RecordFormat::Position), "56"),
        (Command::SetFormat(RecordFormat::Angles), "57"),
        (Command::SetFormat(RecordFormat::Matrix), "58"),
        (Command::SetFormat(RecordFormat::PositionAngles), "59"),
        (Command::SetFormat(RecordFormat::PositionMatrix), "5A"),
        (Command::SetFormat(RecordFormat::Quaternion), "5C"),
        (Command::SetFormat(RecordFormat::PositionQuaternion), "5D"),
        (Command::Stream, "40"),
        (Command::StreamStop, "3F"),
        (Command::ReportRate(ReportRate::Every1), "51"),
        (Command::ReportRate(ReportRate::Every2), "52"),
        (Command::ReportRate(ReportRate::Every8), "53"),
        (Command::ReportRate(ReportRate::Every32), "54"),
        (Command::Examine(Parameter::FlockStatus), "4F 24"),
        (Command::Examine(Parameter::ExpandedErrorCode), "4F 10"),
        (Command::Hemisphere(Hemisphere::Forward), "4C 00 00"),
        (Command::Hemisphere(Hemisphere::Aft), "4C 00 01"),
        (Command::Hemisphere(Hemisphere::Lower), "4C 0C 00"),
        (Command::Hemisphere(Hemisphere::Upper), "4C 0C 01"),
        (Command::Hemisphere(Hemisphere::Right), "4C 06 00"),
        (Command::Hemisphere(Hemisphere::Left), "4C 06 01"),
        (Command::ButtonMode(true), "4D 01"),
        (Command::ButtonRead, "4E"),
        (Command::Boresight, "75"),
        (Command::BoresightRemove, "76"),
        (Command::Metal { flag: 2, data: 32 }, "73 02 20"),
        (Command::MetalError, "74"),
        (Command::Run, "46"),
        (Command::Sleep, "47"),
        (Command::Sync(255), "41 FF"),
        (Command::FbbReset, "2F"),
        (Command::Xoff, "13"),
        (Command::Xon, "11"),
    ];
    for (c, bytes) in table {
        golden(*c, bytes);
    }
    // ASR: ANGLE ALIGN2 to Bird 2, A = 0x3FFF, E = 0, R = 0x8000.
    golden_to(
        Command::AngleAlign2([0x3FFF, 0, i16::MIN]),
        2,
        "F2 71 FF 3F 00 00 00 80",
    );
    // VRPN: format and hemisphere per Bird.
    golden_to(
        Command::SetFormat(RecordFormat::PositionQuaternion),
        3,
        "F3 5D",
    );
    // ANGLE ALIGN1 of zero angles: sin 0, cos 0 = 0x7FFF clamped (MAN p.66).
    golden(
        Command::AngleAlign1(Command::sin_cos_words(0.0, 0.0, 0.0)),
        "4A 00 00 FF 7F 00 00 FF 7F 00 00 FF 7F",
    );
}

#[test]
fn offset_example_man_p86() {
    let s = Scale::Inches36;
    let w = [5.4, -2.1, 1.3].map(|inch| s.mm_to_word(inch * 25.4));
    assert_eq!(w.map(|x| x as u16), [0x1333, 0xF889, 0x049F]);
    golden(Command::Offset(w), "4B 33 13 89 F8 9F 04");
}

#[test]
fn examine_replies_man_p113() {
    let o = Options::default();
    let m = AddressingMode::Normal;
    assert_eq!(
        Reply::parse(Parameter::SoftwareRevision, &hex("02 0D"), m, &o).unwrap(),
        Reply::SoftwareRevision {
            major: 2,
            minor: 13
        }
    );
    assert_eq!(
        Reply::parse(Parameter::SoftwareRevision, &hex("03 01"), m, &o).unwrap(),
        Reply::SoftwareRevision { major: 3, minor: 1 }
    );
    assert_eq!(
        Reply::parse(Parameter::CrystalSpeed, &hex("19 00"), m, &o).unwrap(),
        Reply::CrystalMhz(25)
    );
    assert_eq!(
        Reply::parse(Parameter::MeasurementRate, &hex("4D 67"), m, &o).unwrap(),
        Reply::MeasurementRate(26445.0 / 256.0)
    );
    // Parameter 19: binary and ASCII both accepted by default (§16).
    for (b, mode) in [
        (0x00, AddressingMode::Normal),
        (0x01, AddressingMode::Expanded),
        (0x03, AddressingMode::SuperExpanded),
        (b'1', AddressingMode::Expanded),
    ] {
        assert_eq!(
            Reply::parse(Parameter::AddressingMode, &[b], m, &o).unwrap(),
            Reply::AddressingMode(mode)
        );
    }
    let strict = Options {
        addressing_mode_reply: fob_driver::record::AddressingModeReply::BinaryOnly,
        ..o
    };
    assert!(Reply::parse(Parameter::AddressingMode, b"1", m, &strict).is_err());
    let model = Reply::parse(Parameter::ModelId, b"6DERC     ", m, &o).unwrap();
    match model {
        Reply::ModelId(id) => {
            assert_eq!(id.as_string(), "6DERC");
            assert!(id.is_erc());
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        Reply::parse(Parameter::ErrorCode, &[6], m, &o).unwrap(),
        Reply::ErrorCode(DeviceError::new(6))
    );
    assert!(Reply::parse(Parameter::Status, &[0], m, &o).is_err());
}

#[test]
fn status_word_bits_man_p112() {
    // master, initialised, running (B12), POSITION/ANGLES (4 << 1), stream.
    let s = StatusWord(0x8000 | 0x4000 | 0x1000 | (4 << 1) | 1);
    assert!(s.master() && s.initialised() && s.b12() && s.running() && s.streaming());
    assert_eq!(s.format(), Some(RecordFormat::PositionAngles));
    let asleep = StatusWord(0x0020 | (1 << 1));
    assert!(!asleep.running() && asleep.sleeping());
}

#[test]
fn error_code_meanings_man_p135() {
    use fob_driver::error::Severity;
    assert_eq!(DeviceError::new(6).meaning(), "invalid RS-232 command");
    assert_eq!(DeviceError::new(1).severity(), Some(Severity::Fatal));
    assert_eq!(DeviceError::new(13).severity(), Some(Severity::Warning1));
    assert_eq!(DeviceError::new(31).severity(), Some(Severity::Warning2));
    assert!(DeviceError::new(6).to_string().contains("error 6"));
    for code in 1..=35 {
        assert_ne!(DeviceError::new(code).meaning(), "undocumented error code");
    }
}

/// The EXAMINE reply of `parameter` in `bytes`, parsed with the default options.
fn parse_default(parameter: Parameter, bytes: &[u8], mode: AddressingMode) -> Reply {
    Reply::parse(parameter, bytes, mode, &Options::default()).expect("a reply the manual defines")
}

#[test]
fn flock_status_capture_szg() {
    // §15.2: EXAMINE 36 on bird/ERC/bird/bird returned e0 d1 e0 a0 00 … (14 bytes).
    let mut b = hex("e0 d1 e0 a0");
    b.resize(14, 0);
    let r = parse_default(Parameter::FlockStatus, &b, AddressingMode::Normal);
    let Reply::FlockStatus(units) = r else {
        panic!("not flock status")
    };
    assert!(units[0].accessible() && units[0].running() && units[0].has_sensor());
    assert!(units[1].accessible() && units[1].running() && !units[1].has_sensor());
    assert!(units[1].is_ert() && units[1].transmitters() == 1);
    assert!(units[3].accessible() && units[3].has_sensor() && !units[3].running());
    assert!(units[4..].iter().all(|u| !u.accessible()));
}

#[test]
fn auto_config_reply_layout_man_p131() {
    // Mode 1, devices 1..3 running (bits 1..3), no dependents.
    let r = parse_default(
        Parameter::AutoConfig,
        &hex("01 0E 00 00 00"),
        AddressingMode::Normal,
    );
    let Reply::AutoConfig(a) = r else { panic!() };
    assert_eq!(a.mode, 1);
    assert!(a.is_running(1) && a.is_running(3) && !a.is_running(4) && !a.is_running(0));
    let r = parse_default(
        Parameter::AutoConfig,
        &hex("01 00 80 00 00 03 00"),
        AddressingMode::Expanded,
    );
    let Reply::AutoConfig(a) = r else { panic!() };
    assert!(a.is_running(15) && a.is_running(16) && !a.is_running(17));
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn section_15_4_rotation() -> nalgebra::Rotation3<f64> {
    EulerAngles {
        azimuth: deg(90.0),
        elevation: deg(30.0),
        roll: deg(-45.0),
    }
    .rotation()
}

#[test]
fn synthetic_position_angles_15_4() {
    let bytes = hex("AA 15 2A 75 2A 05 00 20 55 0A 00 70");
    let mut out = Vec::new();
    encode_record(
        &[
            0x2AAB,
            0xEAABu16 as i16,
            0x0AAB,
            0x4000,
            0x1555,
            0xE000u16 as i16,
        ],
        None,
        None,
        None,
        &mut out,
    );
    assert_eq!(out, bytes);
    let (recs, errs) = decode_all(support::standalone(RecordFormat::PositionAngles), &bytes);
    assert!(errs.is_empty());
    let r = &recs[0];
    let p = r.position.unwrap() / 25.4;
    assert_relative_eq!(p.x, 11.997, epsilon = 1e-3);
    assert_relative_eq!(p.y, -6.003, epsilon = 1e-3);
    assert_relative_eq!(p.z, 2.997, epsilon = 1e-3);
    let a = r.angles.unwrap();
    assert_relative_eq!(a.azimuth.to_degrees(), 90.0, epsilon = 1e-3);
    assert_relative_eq!(a.elevation.to_degrees(), 29.993, epsilon = 1e-3);
    assert_relative_eq!(a.roll.to_degrees(), -45.0, epsilon = 1e-3);
}

#[test]
fn synthetic_matrix_is_transpose_15_4() {
    let bytes = hex("80 00 5F 52 5F 52 36 37 2F 69 50 16 00 60 67 58 18 27");
    let (recs, errs) = decode_all(support::standalone(RecordFormat::Matrix), &bytes);
    assert!(errs.is_empty(), "{errs:?}");
    let r = &recs[0];
    let rs = section_15_4_rotation();
    // The record carries M = R_sᵀ (MAN p.79); orientation is R_s.
    assert_relative_eq!(
        r.matrix.unwrap(),
        rs.matrix().transpose(),
        epsilon = EPS_WORD
    );
    assert_relative_eq!(r.rotation().unwrap(), rs, epsilon = EPS_WORD);
}

#[test]
fn synthetic_position_quaternion_15_4() {
    let bytes = hex("AA 15 2A 75 2A 05 73 23 46 1B 74 05 11 53");
    let (recs, errs) = decode_all(
        support::standalone(RecordFormat::PositionQuaternion),
        &bytes,
    );
    assert!(errs.is_empty());
    let r = &recs[0];
    let q = r.quaternion_raw.unwrap();
    for (got, want) in q.iter().zip([0.56099, 0.43046, 0.09230, -0.70106]) {
        assert_relative_eq!(*got, want, epsilon = EPS_WORD);
    }
    // Default convention: the wire quaternion is conj(q_s) (§7.5).
    assert_relative_eq!(
        r.rotation().unwrap(),
        section_15_4_rotation(),
        epsilon = EPS_WORD
    );
    let layout = Layout::single(BirdLayout::new(0, RecordFormat::PositionQuaternion));
    let opts = Options {
        quaternion: fob_driver::QuaternionConvention::AsSensor,
        ..Options::default()
    };
    let mut d = fob_driver::Decoder::new(layout, opts);
    let r2 = d.push(&bytes).next().unwrap().unwrap();
    assert_relative_eq!(
        r2.rotation().unwrap(),
        section_15_4_rotation().inverse(),
        epsilon = EPS_WORD
    );
}

#[test]
fn synthetic_identity_quaternion_15_4() {
    let bytes = hex("FF 3F 00 00 00 00 00 00");
    let (recs, _) = decode_all(support::standalone(RecordFormat::Quaternion), &bytes);
    assert_eq!(recs[0].raw.as_slice(), &[0x7FFC, 0, 0, 0]);
    assert_relative_eq!(recs[0].orientation.unwrap().angle(), 0.0, epsilon = 1e-9);
}

#[test]
fn synthetic_group_two_birds_15_4() {
    let bytes = hex("E3 11 00 00 1C 6E 02 E3 01 47 03 2A 05 03");
    let layout = Layout::group(vec![
        BirdLayout::new(2, RecordFormat::Position),
        BirdLayout::new(3, RecordFormat::Position),
    ]);
    let (recs, errs) = decode_all(layout, &bytes);
    assert!(errs.is_empty(), "{errs:?}");
    assert_eq!(recs.len(), 2);
    assert_eq!((recs[0].bird, recs[0].address), (2, Some(2)));
    assert_eq!((recs[1].bird, recs[1].address), (3, Some(3)));
    let p2 = recs[0].position.unwrap() / 25.4;
    let p3 = recs[1].position.unwrap() / 25.4;
    assert_relative_eq!(p2, nalgebra::Vector3::new(10.0, 0.0, -10.0), epsilon = 5e-3);
    assert_relative_eq!(p3, nalgebra::Vector3::new(1.0, 2.0, 3.0), epsilon = 5e-3);
}

#[test]
fn record_lengths_section6() {
    let lens: Vec<usize> = RecordFormat::ALL.iter().map(|f| f.data_len()).collect();
    assert_eq!(lens, [6, 6, 18, 12, 24, 8, 14]);
    // MAN p.71: POSITION/ANGLES with button = 13 bytes; MAN p.129 example cycle 33 bytes.
    assert_eq!(
        RecordFormat::PositionAngles.record_len(true, false, false),
        13
    );
    let l = Layout::group(vec![
        BirdLayout::new(1, RecordFormat::Position),
        BirdLayout::new(2, RecordFormat::PositionAngles),
        BirdLayout::new(3, RecordFormat::PositionAngles),
    ]);
    assert_eq!(l.cycle_len(), 33);
}
