//! End to end over a Unix pseudo-terminal: the driver opens `/dev/pts/N` through the real
//! serialport code path; the emulator runs in real time on the other end. Necessary, never
//! sufficient: only the golden, scripted and replay tests tie both sides to a real Bird.
#![cfg(unix)]

mod support;

use fob_driver::emulator::{Counter, Emulator, EmulatorConfig, PtyEmulator, counter_index};
use fob_driver::{Error, Flock, Options, RecordFormat, Serial, TimedRecord, Transport};

const RATE: f64 = 103.3;

fn spawn(cfg: EmulatorConfig) -> PtyEmulator {
    PtyEmulator::spawn(Emulator::new(cfg, Box::new(Counter)).unwrap()).expect("pty emulator")
}

fn open(emu: &PtyEmulator) -> Flock<Serial> {
    Flock::open(emu.path(), 115_200, Options::default()).expect("open pty")
}

/// Counter indices must step by exactly one: nothing lost, nothing duplicated.
fn assert_consecutive(recs: &[&TimedRecord], what: &str) {
    let idx: Vec<u64> = recs
        .iter()
        .map(|r| counter_index(&r.record).expect("counter pose"))
        .collect();
    for (k, w) in idx.windows(2).enumerate() {
        assert_eq!(
            (w[0] + 1) % 600,
            w[1],
            "{what}: gap or duplicate at record {k}"
        );
    }
}

fn rate(recs: &[&TimedRecord]) -> f64 {
    let span = recs.last().unwrap().time - recs[0].time;
    (recs.len() - 1) as f64 / span.as_secs_f64()
}

#[test]
fn standalone_every_format_over_pty() {
    let emu = spawn(EmulatorConfig::standalone());
    let mut f = open(&emu);
    assert!(!f.transport().has_modem_lines(), "a pty has no RTS/DTR");
    let info = f.identify().expect("identify");
    assert_eq!((info.address, info.revision), (0, (3, 83)));
    for format in RecordFormat::ALL {
        f.set_format(0, format).unwrap();
        let recs =
            support::stream_records(&mut f, 40).unwrap_or_else(|e| panic!("{format:?}: {e}"));
        f.stop().unwrap();
        assert!(recs.iter().all(|r| r.record.format == format));
        let refs: Vec<&TimedRecord> = recs.iter().collect();
        assert_consecutive(&refs, format.name());
    }
    // POINT after streaming.
    let p = f.point().unwrap();
    assert_eq!(p.len(), 1);
}

#[test]
fn standalone_rate_over_500_records() {
    let emu = spawn(EmulatorConfig::standalone());
    let mut f = open(&emu);
    f.identify().unwrap();
    let recs = support::stream_records(&mut f, 520).unwrap();
    f.stop().unwrap();
    let refs: Vec<&TimedRecord> = recs.iter().collect();
    assert_consecutive(&refs, "standalone");
    let r = rate(&refs);
    assert!((r - RATE).abs() < 0.02 * RATE, "rate {r} Hz");
    assert_eq!(f.decoder_stats().errors, 0);
}

#[test]
fn three_bird_group_mode_over_pty() {
    let emu = spawn(EmulatorConfig::flock(3));
    let mut f = open(&emu);
    let info = f.identify().unwrap();
    assert_eq!(info.address, 1);
    let units = f.auto_configure(3).unwrap();
    assert!(units[..3].iter().all(|u| u.running() && u.has_sensor()));
    f.set_format(1, RecordFormat::PositionAngles).unwrap();
    f.set_format(2, RecordFormat::PositionMatrix).unwrap();
    f.set_format(3, RecordFormat::PositionQuaternion).unwrap();
    f.set_group_mode(true).unwrap();
    let recs = support::stream_records(&mut f, 3 * 510).unwrap();
    f.stop().unwrap();
    for bird in 1..=3 {
        let mine: Vec<&TimedRecord> = recs.iter().filter(|r| r.record.bird == bird).collect();
        assert_eq!(mine.len(), 510, "bird {bird}");
        assert!(mine.iter().all(|r| r.record.address == Some(bird)));
        assert_consecutive(&mine, &format!("bird {bird}"));
        let r = rate(&mine);
        assert!((r - RATE).abs() < 0.02 * RATE, "bird {bird}: rate {r} Hz");
    }
    assert_eq!(f.decoder_stats().errors, 0);
}

#[test]
fn device_error_and_examine_over_pty() {
    let emu = spawn(EmulatorConfig::standalone());
    let mut f = open(&emu);
    f.send_raw(b"z").unwrap(); // factory test command: "do not use" (MAN p.74)
    match f.check_error(0) {
        Err(Error::Device(e)) => assert_eq!(e.code, 6),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        f.examine(0, fob_driver::Parameter::ModelId),
        Ok(fob_driver::Reply::ModelId(m)) if m.as_string() == "6DFOB"
    ));
    assert!(matches!(f.reset(), Err(Error::Unsupported(_))));
}

#[test]
fn port_vanishing_mid_stream_is_typed_and_keeps_records() {
    let emu = spawn(EmulatorConfig::standalone());
    let mut f = open(&emu);
    f.identify().unwrap();
    let mut s = f.stream().unwrap();
    let mut got = Vec::new();
    for _ in 0..30 {
        got.push(s.next().unwrap().unwrap());
    }
    emu.disconnect();
    let mut tail_ok = 0;
    let mut end = None;
    for item in s.by_ref().take(1000) {
        match item {
            Ok(r) => {
                tail_ok += 1;
                got.push(r);
            }
            Err(e) => {
                end = Some(e);
                break;
            }
        }
    }
    assert!(matches!(end, Some(Error::Disconnected(_))), "{end:?}");
    assert!(s.next().is_none(), "stream ends after the port vanished");
    assert!(tail_ok < 10);
    let refs: Vec<&TimedRecord> = got.iter().collect();
    assert_consecutive(&refs, "before unplug");
}
