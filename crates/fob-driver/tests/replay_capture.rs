//! Capture and replay: a committed format-1 capture (`tests/data/group3.bin` + `.meta`,
//! recorded by the driver before format 2, with line noise, an overrun and a cut last
//! record) decodes to exactly the rows an independent Python decoder (`tools/fob_decode.py`)
//! wrote to `tests/data/group3.expected.csv`; the Flock stream path over a `Replay` yields
//! the same records; a live capture replays to what was received; truncated files say so.

mod support;

use std::path::Path;
use std::time::Duration;

use fob_driver::capture::sidecar_path;
use fob_driver::emulator::Scripted;
use fob_driver::record::EulerAngles;
use fob_driver::{Options, RecordFormat, Replay, TimedRecord};
use nalgebra::{Isometry3, Vector3};

use support::{data, live_capture, scratch};

/// Slow sinusoids about a working point, different per Bird (shank, foot, stylus-like).
fn motion() -> Scripted<impl FnMut(u8, Duration) -> Isometry3<f64> + Send> {
    Scripted(|bird: u8, t: Duration| {
        let s = t.as_secs_f64();
        let b = f64::from(bird);
        EulerAngles {
            azimuth: (20.0 * b + 30.0 * (0.9 * s).sin()).to_radians(),
            elevation: (15.0 * (1.1 * s + b).sin()).to_radians(),
            roll: (-10.0 + 40.0 * (0.5 * s).sin()).to_radians(),
        }
        .pose(Vector3::new(
            300.0 + 40.0 * (1.3 * s + b).sin(),
            -120.0 + 60.0 * b,
            150.0 + 25.0 * (0.7 * s).cos(),
        ))
    })
}

fn parse_csv(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).expect("expected CSV (see tools/fob_decode.py)");
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn f(s: &str) -> f64 {
    s.parse().unwrap()
}

#[test]
fn committed_capture_matches_independent_decoder() {
    let replay = Replay::open(data("group3.bin")).unwrap();
    let out = replay.decode(Options::default());
    let rows = parse_csv(&data("group3.expected.csv"));
    assert_eq!(out.records.len(), rows.len(), "record count");
    assert_eq!(
        out.records.len(),
        178,
        "60 cycles of 3, less two lost to corruption"
    );
    assert!(
        out.summary.truncated,
        "no closing line and a cut last record"
    );
    assert!(out.summary.trailing_bytes > 0);
    assert!(!out.errors.is_empty());
    for (k, (r, row)) in out.records.iter().zip(&rows).enumerate() {
        let rec = &r.record;
        assert!((r.time.as_secs_f64() - f(&row[0])).abs() < 1e-9, "time {k}");
        assert_eq!(rec.bird.to_string(), row[1], "bird {k}");
        assert_eq!(
            rec.address.map(|a| a.to_string()).unwrap_or_default(),
            row[2]
        );
        assert_eq!(
            rec.button.map(|a| a.to_string()).unwrap_or_default(),
            row[3]
        );
        let words: Vec<String> = rec.raw.as_slice().iter().map(|w| w.to_string()).collect();
        assert_eq!(&words[..], &row[5..5 + words.len()], "words {k}");
        let p = rec.position.unwrap();
        for i in 0..3 {
            assert!((p[i] - f(&row[17 + i])).abs() < 1e-9, "position {k}");
        }
        let rs = rec.rotation().unwrap();
        // Matrix records are re-orthonormalised in Rust and used raw in Python.
        let tol = if rec.matrix.is_some() { 1e-3 } else { 1e-9 };
        for i in 0..3 {
            for j in 0..3 {
                let want = f(&row[20 + 3 * i + j]);
                assert!((rs[(i, j)] - want).abs() < tol, "R[{i},{j}] of record {k}");
            }
        }
    }
}

fn same(a: &[TimedRecord], b: &[TimedRecord]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.time, y.time);
        assert_eq!(x.record.bird, y.record.bird);
        assert_eq!(x.record.raw, y.record.raw);
    }
}

#[test]
fn flock_over_replay_yields_the_same_records() {
    let replay = Replay::open(data("group3.bin")).unwrap();
    let direct = replay.decode(Options::default()).records;
    let mut f = replay.into_flock(Options::default());
    let streamed: Vec<TimedRecord> = f.stream().unwrap().filter_map(|r| r.ok()).collect();
    same(&direct, &streamed);
    assert_eq!(
        f.transport().written(),
        b"@",
        "the driver's command went to the replay"
    );
}

#[test]
fn live_capture_replays_to_what_was_received() {
    let bin = scratch("live");
    let all = live_capture(&bin, Box::new(motion()), (2, RecordFormat::Quaternion), 200);
    let out = Replay::open(&bin).unwrap().decode(Options::default());
    assert!(!out.summary.truncated, "{:?}", out.summary);
    // The capture holds everything received, the stop reply included, at the receive
    // times to the nearest byte time (86.8 µs at 115 200 baud).
    let replayed = &out.records[..all.len()];
    for (x, y) in all.iter().zip(replayed) {
        assert!(x.time.abs_diff(y.time) <= Duration::from_nanos(43_403));
        assert_eq!(
            (x.record.bird, &x.record.raw),
            (y.record.bird, &y.record.raw)
        );
    }
    // The layout is in the data file's own header.
    let file = std::fs::read(&bin).unwrap();
    let head = String::from_utf8_lossy(&file[..400]);
    assert!(head.starts_with("fob-capture 2 header="), "{head}");
    assert!(
        head.contains("address = 2\nformat = \"quaternion\""),
        "{head}"
    );
}

#[test]
fn truncated_capture_replays_up_to_its_last_complete_record() {
    let full = Replay::open(data("group3.bin"))
        .unwrap()
        .decode(Options::default());
    let bin = scratch("trunc");
    let bytes = std::fs::read(data("group3.bin")).unwrap();
    let meta = std::fs::read_to_string(data("group3.meta")).unwrap();
    // Cut the .bin in the middle of a record and the sidecar in the middle of a line.
    let keep = bytes.len() / 2 + 5;
    std::fs::write(&bin, &bytes[..keep]).unwrap();
    std::fs::write(sidecar_path(&bin), &meta[..meta.len() * 3 / 4]).unwrap();
    let out = Replay::open(&bin).unwrap().decode(Options::default());
    assert!(out.summary.truncated);
    assert!(out.records.len() < full.records.len());
    assert!(out.records.len() > full.records.len() / 3);
    same(
        &out.records[..out.records.len() - 1],
        &full.records[..out.records.len() - 1],
    );
}

#[test]
fn garbage_sidecar_is_a_typed_error() {
    let bin = scratch("bad");
    std::fs::write(&bin, [0x80u8, 0, 0]).unwrap();
    std::fs::write(sidecar_path(&bin), "not a capture\n").unwrap();
    assert!(matches!(
        Replay::open(&bin),
        Err(fob_driver::Error::BadCapture(_))
    ));
    std::fs::remove_file(sidecar_path(&bin)).unwrap();
    assert!(matches!(Replay::open(&bin), Err(fob_driver::Error::Io(_))));
}

#[test]
fn every_orientation_is_a_unit_quaternion() {
    // the MATRIX formats go through the nearest rotation of a quantised matrix
    let out = Replay::open(data("group3.bin"))
        .unwrap()
        .decode(Options::default());
    let mut matrices = 0;
    for r in &out.records {
        let q = r
            .record
            .orientation
            .expect("every format of the capture has one");
        assert!(
            (q.coords.norm() - 1.0).abs() < 1e-12,
            "bird {}",
            r.record.bird
        );
        let m = q.to_rotation_matrix();
        assert!(
            (m.matrix().transpose() * m.matrix() - nalgebra::Matrix3::identity()).norm() < 1e-12
        );
        matrices += usize::from(r.record.matrix.is_some());
    }
    assert!(matrices > 0, "the capture has MATRIX records");
}
