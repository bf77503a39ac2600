//! The emulator on a virtual clock: its encoder against the §15.4 vectors, the driver
//! against it (deterministic, no sleeping), error paths, reset, rates and noise.

mod support;

use std::time::Duration;

use fob_driver::command::ReportRate;
use fob_driver::emulator::{
    Counter, Emulator, EmulatorConfig, NoiseModel, Scripted, Static, VirtualPort, counter_index,
};
use fob_driver::record::EulerAngles;
use fob_driver::{Error, Flock, Hemisphere, Options, RecordFormat, Scale, Transport};
use nalgebra::{Isometry3, Vector3};
use support::hex;

const IN: f64 = 25.4;

fn section_15_4_pose() -> Isometry3<f64> {
    EulerAngles {
        azimuth: 90f64.to_radians(),
        elevation: 30f64.to_radians(),
        roll: (-45f64).to_radians(),
    }
    .pose(Vector3::new(12.0 * IN, -6.0 * IN, 3.0 * IN))
}

fn standalone_port(motion: impl fob_driver::emulator::MotionSource + 'static) -> VirtualPort {
    VirtualPort::new(Emulator::new(EmulatorConfig::standalone(), Box::new(motion)).unwrap())
}

/// A driver on an emulated flock of two Birds (a counter's motion), after IDENTIFY.
fn identified_flock_of_two() -> Flock<VirtualPort> {
    let port =
        VirtualPort::new(Emulator::new(EmulatorConfig::flock(2), Box::new(Counter)).unwrap());
    let mut f = Flock::new(port, Options::default());
    f.identify().unwrap();
    f
}

/// POINT reply bytes straight from the emulator for a format.
fn point_bytes(port: &mut VirtualPort, format: RecordFormat) -> Vec<u8> {
    use std::io::{Read, Write};
    port.write_all(&[format.command_byte(), b'B']).unwrap();
    let mut out = vec![0u8; format.data_len()];
    let mut got = 0;
    while got < out.len() {
        got += port.read(&mut out[got..]).unwrap();
    }
    out
}

#[test]
fn emulator_encoder_matches_section_15_4_vectors() {
    let mut port = standalone_port(Static(section_15_4_pose()));
    assert_eq!(
        point_bytes(&mut port, RecordFormat::PositionAngles),
        hex("AA 15 2A 75 2A 05 00 20 55 0A 00 70")
    );
    assert_eq!(
        point_bytes(&mut port, RecordFormat::Matrix),
        hex("80 00 5F 52 5F 52 36 37 2F 69 50 16 00 60 67 58 18 27")
    );
    assert_eq!(
        point_bytes(&mut port, RecordFormat::PositionQuaternion),
        hex("AA 15 2A 75 2A 05 73 23 46 1B 74 05 11 53")
    );
    let mut port = standalone_port(Static(EulerAngles::default().pose(Vector3::zeros())));
    assert_eq!(
        point_bytes(&mut port, RecordFormat::Quaternion),
        hex("FF 3F 00 00 00 00 00 00")
    );
}

#[test]
fn emulator_group_bytes_match_section_15_4() {
    use std::io::{Read, Write};
    let motion = Scripted(|bird: u8, _t: Duration| {
        let p = if bird == 2 {
            Vector3::new(10.0, 0.0, -10.0)
        } else {
            Vector3::new(1.0, 2.0, 3.0)
        };
        EulerAngles::default().pose(p * IN)
    });
    let mut cfg = EmulatorConfig::flock(3);
    cfg.units.remove(0); // Birds 2 and 3 only … on the master's port at address 2
    cfg.units[0].transmitter = true;
    let mut port = VirtualPort::new(Emulator::new(cfg, Box::new(motion)).unwrap());
    // AUTO-CONFIG of units 1..=n needs unit 1; emulate units 2, 3 by configuring 3 units
    // would fail (error 19), so check the error and use a full flock below instead.
    port.write_all(&hex("50 32 03")).unwrap();
    port.write_all(&hex("4F 0A")).unwrap();
    let mut b = [0u8; 1];
    port.read_exact(&mut b).unwrap();
    assert_eq!(b[0], 19);

    let motion = Scripted(|bird: u8, _t: Duration| {
        let p = match bird {
            2 => Vector3::new(10.0, 0.0, -10.0),
            3 => Vector3::new(1.0, 2.0, 3.0),
            _ => Vector3::zeros(),
        };
        EulerAngles::default().pose(p * IN)
    });
    let mut cfg = EmulatorConfig::flock(3);
    cfg.units[0].sensor = false; // an ERC-like master without a sensor
    let mut port = VirtualPort::new(Emulator::new(cfg, Box::new(motion)).unwrap());
    port.write_all(&hex("50 32 03 F2 56 F3 56 50 23 01 42"))
        .unwrap();
    let mut out = vec![0u8; 14];
    port.read_exact(&mut out).unwrap();
    assert_eq!(out, hex("E3 11 00 00 1C 6E 02 E3 01 47 03 2A 05 03"));
}

#[test]
fn driver_against_virtual_flock_group_stream() {
    let port =
        VirtualPort::new(Emulator::new(EmulatorConfig::flock(3), Box::new(Counter)).unwrap());
    let mut f = Flock::new(port, Options::default());
    let info = f.identify().unwrap();
    assert_eq!(info.address, 1);
    assert_eq!(info.revision, (3, 83));
    f.auto_configure(3).unwrap();
    f.set_format(1, RecordFormat::PositionAngles).unwrap();
    f.set_format(2, RecordFormat::PositionMatrix).unwrap();
    f.set_format(3, RecordFormat::Quaternion).unwrap();
    f.set_button_mode(2, true).unwrap();
    f.set_group_mode(true).unwrap();
    let recs = support::stream_records(&mut f, 900).unwrap();
    let tail = f.stop().unwrap();
    assert!(tail.len() < 10);
    for bird in 1..=3u8 {
        let mine: Vec<_> = recs.iter().filter(|r| r.record.bird == bird).collect();
        assert_eq!(mine.len(), 300);
        let idx: Vec<u64> = mine
            .iter()
            .map(|r| counter_index(&r.record).unwrap())
            .collect();
        for w in idx.windows(2) {
            assert_eq!(
                (w[0] + 1) % 600,
                w[1],
                "bird {bird} lost or duplicated a record"
            );
        }
        let span = mine.last().unwrap().time - mine[0].time;
        let rate = 299.0 / span.as_secs_f64();
        assert!((rate - 103.3).abs() < 0.2, "rate {rate}");
    }
    assert!(
        recs.iter()
            .filter(|r| r.record.bird == 2)
            .all(|r| r.record.button == Some(0))
    );
}

#[test]
fn every_format_standalone_round_trips_pose() {
    for format in RecordFormat::ALL {
        let pose = section_15_4_pose();
        let mut f = Flock::new(standalone_port(Static(pose)), Options::default());
        f.set_format(0, format).unwrap();
        let r = f.point().unwrap().remove(0).record;
        if let Some(p) = r.position {
            assert!(
                (p - pose.translation.vector).abs().max() < 0.12,
                "{format:?}"
            );
        }
        if let Some(q) = r.orientation {
            assert!(q.angle_to(&pose.rotation) < 2e-3, "{format:?}");
        }
    }
}

#[test]
fn unknown_command_sets_error_6() {
    let mut f = Flock::new(standalone_port(Counter), Options::default());
    f.send_raw(b"[").unwrap(); // factory-only format byte (MAN p.113)
    match f.check_error(0) {
        Err(Error::Device(e)) => assert_eq!(e.code, 6),
        other => panic!("{other:?}"),
    }
    f.check_error(0)
        .expect("reading the error register cleared it");
}

#[test]
fn invalid_command_data_sets_error_6_and_the_next_command_works() {
    // Each is rejected by the command table's decoder as a whole command (MAN p.137).
    for bytes in [
        "4C 01 00",    // hemisphere axis 1 (MAN p.76)
        "50 03 02 00", // position scaling 2
        "50 1D 00",    // report rate 0
        "50 00",       // CHANGE of the status word, which can only be examined
        "4F 1E",       // EXAMINE of undefined parameter 30
        "73 06 00",    // METAL flag 6
    ] {
        let mut f = Flock::new(standalone_port(Counter), Options::default());
        f.send_raw(&hex(bytes)).unwrap();
        match f.check_error(0) {
            Err(Error::Device(e)) => assert_eq!(e.code, 6, "{bytes}"),
            other => panic!("{bytes}: {other:?}"),
        }
        // Nothing of the rejected command is left to swallow the next one.
        assert_eq!(f.point().unwrap().len(), 1, "{bytes}");
    }
}

#[test]
fn master_only_command_to_slave_sets_error_7() {
    let mut f = identified_flock_of_two();
    f.auto_configure(2).unwrap();
    f.send(2, fob_driver::Command::Stream).unwrap();
    assert!(matches!(f.check_error(2), Err(Error::Device(e)) if e.code == 7));
}

#[test]
fn auto_config_of_missing_birds_is_device_error_19() {
    let mut f = identified_flock_of_two();
    assert!(matches!(f.auto_configure(4), Err(Error::Device(e)) if e.code == 19));
}

#[test]
fn rts_reset_restores_power_up_defaults() {
    let mut f = Flock::new(standalone_port(Counter), Options::default());
    f.set_format(0, RecordFormat::Matrix).unwrap();
    let t0 = f.transport().now();
    f.reset().unwrap();
    assert!(f.transport().now() - t0 >= Duration::from_secs(3));
    assert_eq!(f.birds()[0].format, RecordFormat::PositionAngles);
    let r = f.point().unwrap().remove(0);
    assert_eq!(r.record.raw.as_slice().len(), 6);
}

#[test]
fn report_rate_divisor_halves_stream_rate() {
    let mut f = Flock::new(standalone_port(Counter), Options::default());
    f.set_report_rate(ReportRate::Every2).unwrap();
    let recs: Vec<_> = f.stream().unwrap().take(101).map(|r| r.unwrap()).collect();
    let rate = 100.0 / (recs[100].time - recs[0].time).as_secs_f64();
    assert!((rate - 103.3 / 2.0).abs() < 0.1, "{rate}");
    let a = counter_index(&recs[0].record).unwrap();
    let b = counter_index(&recs[1].record).unwrap();
    assert_eq!((a + 2) % 600, b);
}

#[test]
fn measurement_rate_change_is_followed() {
    let mut f = Flock::new(standalone_port(Counter), Options::default());
    f.set_measurement_rate(120.0).unwrap();
    let recs: Vec<_> = f.stream().unwrap().take(121).map(|r| r.unwrap()).collect();
    let rate = 120.0 / (recs[120].time - recs[0].time).as_secs_f64();
    assert!((rate - 120.0).abs() < 0.2, "{rate}");
}

#[test]
fn hemisphere_flips_position_signs() {
    let pose = EulerAngles::default().pose(Vector3::new(-100.0, 50.0, 20.0));
    let mut f = Flock::new(standalone_port(Static(pose)), Options::default());
    let p = f.point().unwrap()[0].record.position.unwrap();
    assert!(
        p.x > 0.0 && p.y < 0.0 && p.z < 0.0,
        "forward hemisphere: {p}"
    );
    f.set_hemisphere(0, Hemisphere::Aft).unwrap();
    let p = f.point().unwrap()[0].record.position.unwrap();
    assert!(
        (p - pose.translation.vector).abs().max() < 0.12,
        "aft hemisphere: {p}"
    );
}

#[test]
fn scale_72_in_and_ert_144_in() {
    let pose = EulerAngles::default().pose(Vector3::new(1500.0, 0.0, 0.0));
    let mut f = Flock::new(standalone_port(Static(pose)), Options::default());
    f.set_scale(0, Scale::Inches72).unwrap();
    let p = f.point().unwrap()[0].record.position.unwrap();
    assert!((p.x - 1500.0).abs() < 0.3, "{p}");

    let port = VirtualPort::new(
        Emulator::new(EmulatorConfig::with_erc(2), Box::new(Static(pose))).unwrap(),
    );
    let mut f = Flock::new(port, Options::default());
    f.identify().unwrap();
    f.auto_configure(3).unwrap();
    assert_eq!(f.birds().len(), 2);
    assert!(f.birds().iter().all(|b| b.scale == Scale::Inches144));
    f.set_group_mode(true).unwrap();
    let recs = f.point().unwrap();
    assert_eq!(recs.len(), 2);
    assert!((recs[0].record.position.unwrap().x - 1500.0).abs() < 0.5);
}

#[test]
fn noise_model_matches_manual_figures() {
    let pose = EulerAngles::default().pose(Vector3::new(12.0 * IN, 0.0, 0.0));
    let mut cfg = EmulatorConfig::standalone();
    cfg.noise = NoiseModel::manual();
    cfg.seed = 7;
    let port = VirtualPort::new(Emulator::new(cfg.clone(), Box::new(Static(pose))).unwrap());
    let mut f = Flock::new(port, Options::default());
    let xs: Vec<Vector3<f64>> = f
        .stream()
        .unwrap()
        .take(2000)
        .map(|r| r.unwrap().record.position.unwrap())
        .collect();
    let mean = xs.iter().sum::<Vector3<f64>>() / xs.len() as f64;
    let rms = (xs.iter().map(|x| (x - mean).norm_squared()).sum::<f64>() / xs.len() as f64).sqrt();
    let want = 0.03 * IN; // resolution at 12 in (MAN p.153)
    assert!(
        (rms - want).abs() < 0.25 * want,
        "jitter {rms} mm vs {want} mm"
    );
    // Same seed, same numbers.
    let port = VirtualPort::new(Emulator::new(cfg, Box::new(Static(pose))).unwrap());
    let mut g = Flock::new(port, Options::default());
    let first = g
        .stream()
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .record
        .position
        .unwrap();
    assert_eq!(first, xs[0]);
}

#[test]
fn dtr_low_withholds_output() {
    let mut f = Flock::new(standalone_port(Counter), Options::default());
    f.transport_mut().set_dtr(false).unwrap();
    f.set_reply_timeout(Duration::from_millis(100));
    assert!(matches!(f.point(), Err(Error::Timeout { .. })));
}

#[test]
fn reference_frame_angle_align_and_boresight() {
    use nalgebra::UnitQuaternion;
    let pose = section_15_4_pose();
    let mut f = Flock::new(standalone_port(Static(pose)), Options::default());
    f.set_format(0, RecordFormat::Quaternion).unwrap();
    let frame = EulerAngles {
        azimuth: 90f64.to_radians(),
        elevation: 0.0,
        roll: 0.0,
    };
    let rf = UnitQuaternion::from_rotation_matrix(&frame.rotation());
    f.set_reference_frame(0, frame).unwrap();
    let q = f.point().unwrap()[0].record.orientation.unwrap();
    assert!(q.angle_to(&(rf.inverse() * pose.rotation)) < 2e-3);
    f.set_reference_frame(0, EulerAngles::default()).unwrap();
    f.set_angle_align(0, frame).unwrap();
    let q = f.point().unwrap()[0].record.orientation.unwrap();
    assert!(q.angle_to(&(pose.rotation * rf.inverse())) < 2e-3);
    f.boresight(0).unwrap();
    let q = f.point().unwrap()[0].record.orientation.unwrap();
    assert!(
        q.angle() < 2e-3,
        "boresight zeroes the orientation: {}",
        q.angle()
    );
    f.boresight_remove(0).unwrap();
    let q = f.point().unwrap()[0].record.orientation.unwrap();
    assert!(q.angle_to(&pose.rotation) < 2e-3);
}

#[test]
fn every_examine_parameter_parses_from_the_emulator() {
    use fob_driver::Parameter;
    let mut f = identified_flock_of_two();
    f.auto_configure(2).unwrap();
    for p in Parameter::ALL {
        for unit in [0, 2] {
            let r = f.examine(unit, p);
            assert!(r.is_ok(), "EXAMINE {} on unit {unit}: {r:?}", p.number());
        }
    }
    let r = f.examine(0, Parameter::AutoConfig).unwrap();
    let fob_driver::Reply::AutoConfig(a) = r else {
        panic!("{r:?}")
    };
    assert!(a.is_running(1) && a.is_running(2) && !a.is_running(3));
    assert_eq!(
        f.examine(2, Parameter::FbbAddress).unwrap(),
        fob_driver::Reply::Byte(2)
    );
}

#[test]
fn expanded_and_super_expanded_addressing_end_to_end() {
    use fob_driver::AddressingMode;
    for mode in [AddressingMode::Expanded, AddressingMode::SuperExpanded] {
        let mut cfg = EmulatorConfig::flock(3);
        cfg.mode = mode;
        let port = VirtualPort::new(Emulator::new(cfg, Box::new(Counter)).unwrap());
        let mut f = Flock::new(port, Options::default());
        assert_eq!(f.identify().unwrap().mode, mode);
        let units = f.auto_configure(3).unwrap();
        assert_eq!(units.len(), mode.flock_status_len());
        f.set_format(3, RecordFormat::Position).unwrap();
        f.set_group_mode(true).unwrap();
        let recs = f.point().unwrap();
        assert_eq!(recs.len(), 3);
        assert_eq!(recs[2].record.format, RecordFormat::Position);
        assert_eq!(recs[2].record.address, Some(3));
    }
}
