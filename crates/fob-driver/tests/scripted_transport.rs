//! Scripted transport: exact bytes the driver writes, canned replies in (layer 3 of the
//! style guide). The command sequences follow `fob-protocol.md` §16 and §15.3.

mod support;

use std::time::Duration;

use fob_driver::codec::encode_record;
use fob_driver::command::ReportRate;
use fob_driver::flock::StopCommand;
use fob_driver::{
    DecodeError, Error, Flock, Hemisphere, Options, Parameter, RecordFormat, Reply, Scale,
    Transport,
};
use support::{Script, Step, step, stream_records};

fn pq_record(words: &[i16], addr: u8) -> Vec<u8> {
    let mut v = Vec::new();
    encode_record(words, None, None, Some(addr), &mut v);
    v
}

fn bytes_step(expect: &str, reply: Vec<u8>) -> Step {
    Step {
        expect: support::hex(expect),
        reply,
    }
}

/// The conversation of a successful `auto_configure(status.len())`, then `more`: CHANGE VALUE
/// 50 with the unit count, EXAMINE 36 answered with `status` (one byte per FBB address, padded
/// to the 14 of the normal addressing mode), EXAMINE 10 answered "no error" (MAN p.131–134).
fn auto_config_then(status: &[u8], more: impl IntoIterator<Item = Step>) -> Script {
    let mut flock_status = status.to_vec();
    flock_status.resize(14, 0);
    let units = u8::try_from(status.len()).expect("a unit count");
    let mut steps = vec![
        Step {
            expect: vec![0x50, 0x32, units],
            reply: Vec::new(),
        },
        bytes_step("4F 24", flock_status),
        step("4F 0A", "00"),
    ];
    steps.extend(more);
    Script::new(steps)
}

#[test]
fn identify_standalone() {
    let script = Script::new(vec![
        step("42", "80 00 00 00 00 00 00 00 00 00 00 00"), // leave stream; drained
        step("4F 01", "03 53"),
        step("4F 02", "19 00"),
        bytes_step("4F 0F", b"6DFOB     ".to_vec()),
        step("4F 15", "00"),
        step("4F 13", "00"),
        step("4F 03", "01 00"),
        step("4F 00", "00 51"), // 0x5100: B14 init, B12, B8; format bits 0 → unknown
    ]);
    let mut f = Flock::new(script, Options::default());
    let info = f.identify().expect("identify");
    assert_eq!(info.revision, (3, 83));
    assert_eq!(info.crystal_mhz, 25);
    assert_eq!(info.model.as_string(), "6DFOB");
    assert_eq!(info.address, 0);
    assert_eq!(f.birds()[0].scale, Scale::Inches72);
    assert!(f.transport().done());
}

#[test]
fn flock_auto_config_group_stream_three_birds() {
    let w1 = [100, -200, 300, 0x7FFC, 0, 0, 0];
    let w2 = [400, 500, -600, 0, 0x7FFC, 0, 0];
    let w3 = [-4, 8, 12, 0, 0, 0x7FFC, 0];
    let mut cycle = Vec::new();
    cycle.extend(pq_record(&w1, 1));
    cycle.extend(pq_record(&w2, 2));
    cycle.extend(pq_record(&w3, 3));
    let two_cycles = [cycle.clone(), cycle.clone()].concat();
    let script = auto_config_then(
        &[0xE1, 0xE0, 0xE0],
        [
            step("F1 5D", ""),
            step("F2 5D", ""),
            step("F3 5D", ""),
            step("F1 4C 0C 00", ""), // lower hemisphere (MAN p.76)
            step("50 23 01", ""),
            step("51", ""),
            bytes_step("40", two_cycles),
            step("42", ""),
        ],
    );
    let mut f = Flock::new(script, Options::default());
    let units = f.auto_configure(3).expect("auto-config");
    assert!(units[0].accessible() && units[0].running() && units[0].has_sensor());
    assert_eq!(f.birds().len(), 3);
    for b in 1..=3 {
        f.set_format(b, RecordFormat::PositionQuaternion).unwrap();
    }
    f.set_hemisphere(1, Hemisphere::Lower).unwrap();
    f.set_group_mode(true).unwrap();
    f.set_report_rate(ReportRate::Every1).unwrap();
    let got = stream_records(&mut f, 6).unwrap();
    assert_eq!(
        got.iter().map(|r| r.record.bird).collect::<Vec<_>>(),
        [1, 2, 3, 1, 2, 3]
    );
    assert_eq!(
        got[1].record.raw.as_slice(),
        &[400, 500, -600, 0, 0x7FFC, 0, 0]
    );
    f.set_stop_command(StopCommand::Point);
    f.stop().unwrap();
    // 600 ms guard before and after AUTO-CONFIG on the transport's clock (MAN p.131).
    assert!(f.transport().now() >= Duration::from_millis(1200));
    assert!(f.transport().done());
}

#[test]
fn several_birds_stream_needs_group_mode() {
    let script = auto_config_then(&[0xE1, 0xE0], []);
    let mut f = Flock::new(script, Options::default());
    f.auto_configure(2).unwrap();
    assert!(matches!(f.stream(), Err(Error::InvalidArgument(_))));
}

#[test]
fn point_without_group_mode_asks_each_bird() {
    let mut r1 = Vec::new();
    encode_record(&[4, 8, 12], None, None, None, &mut r1);
    let mut r2 = Vec::new();
    encode_record(&[16, 20, 24], None, None, None, &mut r2);
    let script = auto_config_then(
        &[0xE1, 0xE0],
        [
            step("F1 56", ""),
            step("F2 56", ""),
            bytes_step("F1 42", r1),
            bytes_step("F2 42", r2),
        ],
    );
    let mut f = Flock::new(script, Options::default());
    f.auto_configure(2).unwrap();
    f.set_format(1, RecordFormat::Position).unwrap();
    f.set_format(2, RecordFormat::Position).unwrap();
    let recs = f.point().unwrap();
    assert_eq!(recs[0].record.bird, 1);
    assert_eq!(recs[1].record.raw.as_slice(), &[16, 20, 24]);
}

#[test]
fn ert_present_means_144_inch_scale() {
    // §15.2 capture: addr 2 is an ERC (bit 4); sensors at 1, 3, 4 (4 not running).
    let script = auto_config_then(&[0xE0, 0xD1, 0xE0, 0xA0], []);
    let mut f = Flock::new(script, Options::default());
    f.auto_configure(4).unwrap();
    let addrs: Vec<u8> = f.birds().iter().map(|b| b.address).collect();
    assert_eq!(addrs, [1, 3, 4]);
    assert!(f.birds().iter().all(|b| b.scale == Scale::Inches144));
}

#[test]
fn device_error_code_is_typed() {
    let script = Script::new(vec![step("4F 0A", "06")]);
    let mut f = Flock::new(script, Options::default());
    match f.check_error(0) {
        Err(Error::Device(e)) => {
            assert_eq!(e.code, 6);
            assert_eq!(e.meaning(), "invalid RS-232 command");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn auto_config_failure_reports_device_error() {
    let script = Script::new(vec![
        step("50 32 03", ""),
        step("4F 24", "E1 00 00 00 00 00 00 00 00 00 00 00 00 00"),
        step("4F 0A", "13"), // 19: slave acknowledge error (MAN p.139)
    ]);
    let mut f = Flock::new(script, Options::default());
    assert!(matches!(
        f.auto_configure(3),
        Err(Error::Device(e)) if e.code == 19
    ));
}

#[test]
fn timeout_without_and_with_partial_reply() {
    for (reply, bytes) in [("", 0), ("51", 1)] {
        let script = Script::new(vec![step("4F 00", reply)]);
        let mut f = Flock::new(script, Options::default());
        f.set_reply_timeout(Duration::from_millis(200));
        let result = f.examine(0, Parameter::Status);
        assert!(
            matches!(result, Err(Error::Timeout { got, .. }) if got == bytes),
            "{reply:?}: {result:?}"
        );
    }
}

#[test]
fn bad_reply_is_typed() {
    let script = Script::new(vec![step("4F 16", "05 07")]);
    let mut f = Flock::new(script, Options::default());
    assert!(matches!(
        f.examine(0, Parameter::Hemisphere),
        Err(Error::Decode(DecodeError::BadValue { what: 22, got: 5 }))
    ));
    let script = Script::new(vec![step("42", "00 11 22")]);
    let mut f = Flock::new(script, Options::default());
    f.set_reply_timeout(Duration::from_millis(200));
    assert!(f.point().is_err());
}

#[test]
fn port_vanishing_mid_stream_keeps_received_records() {
    let mut bytes = Vec::new();
    for k in 0..3 {
        encode_record(&[k * 4, 0, 0, 0, 0, 0], None, None, None, &mut bytes);
    }
    bytes.truncate(bytes.len() - 5); // the third record is cut by the unplug
    let mut script = Script::new(vec![Step {
        expect: vec![0x40],
        reply: bytes,
    }]);
    script.vanish = true;
    let mut f = Flock::new(script, Options::default());
    let items: Vec<_> = f.stream().unwrap().collect();
    assert_eq!(items.len(), 3, "{items:?}");
    assert_eq!(items[0].as_ref().unwrap().record.raw.as_slice()[0], 0);
    assert_eq!(items[1].as_ref().unwrap().record.raw.as_slice()[0], 4);
    assert!(matches!(items[2], Err(Error::Disconnected(_))));
}

#[test]
fn silence_while_streaming_is_a_timeout_and_stream_goes_on() {
    let mut bytes = Vec::new();
    encode_record(&[0, 0, 0, 0, 0, 0], None, None, None, &mut bytes);
    let script = Script::new(vec![Step {
        expect: vec![0x40],
        reply: bytes,
    }]);
    let mut f = Flock::new(script, Options::default());
    f.set_stream_timeout(Duration::from_millis(100));
    let mut s = f.stream().unwrap();
    assert!(s.next().unwrap().is_ok());
    assert!(matches!(s.next(), Some(Err(Error::Timeout { .. }))));
    assert!(matches!(s.next(), Some(Err(Error::Timeout { .. }))));
}

#[test]
fn corrupt_bytes_in_stream_are_reported_and_skipped() {
    let mut bytes = vec![0x12, 0x34];
    encode_record(&[8, 0, 0, 0, 0, 0], None, None, None, &mut bytes);
    let script = Script::new(vec![Step {
        expect: vec![0x40],
        reply: bytes,
    }]);
    let mut f = Flock::new(script, Options::default());
    let mut s = f.stream().unwrap();
    assert!(matches!(
        s.next(),
        Some(Err(Error::Decode(DecodeError::LostSync { skipped: 2 })))
    ));
    assert_eq!(s.next().unwrap().unwrap().record.raw.as_slice()[0], 8);
}

#[test]
fn examine_typed_reply_through_driver() {
    let script = Script::new(vec![step("F2 4F 16", "0C 01")]);
    let mut f = Flock::with_layout(script, Options::default(), 1, vec![], false);
    assert_eq!(
        f.examine(2, Parameter::Hemisphere).unwrap(),
        Reply::Hemisphere(Hemisphere::Upper)
    );
}

#[test]
fn identify_old_firmware_reads_b10_for_expanded_addressing() {
    let script = Script::new(vec![
        step("42", ""),
        step("4F 01", "03 40"), // 3.64: no parameter 19
        step("4F 02", "14 00"),
        bytes_step("4F 0F", b"6DFOB     ".to_vec()),
        step("4F 15", "02"),
        step("4F 00", "08 44"), // B14, B10 expanded, PA
    ]);
    let mut f = Flock::new(script, Options::default());
    let info = f.identify().unwrap();
    assert_eq!(info.mode, fob_driver::AddressingMode::Expanded);
    assert_eq!(info.address, 2);
    // Old firmware: streams are stopped with B (MAN p.101).
    assert!(f.transport().done());
}
