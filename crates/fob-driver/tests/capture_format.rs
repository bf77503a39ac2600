//! Format-2 captures (`docs/capture-format.md`): the committed format-1 capture converts to
//! the committed format-2 fixture and replays to the independent decoder's rows; a live
//! capture replays to what was received; the index stays under 10 % of the data for an
//! hour of three Birds; a missing, damaged or cut index costs only the times it covered,
//! a cut `.bin` only the bytes cut; a damaged header is a typed error.

mod support;

use std::path::Path;
use std::time::Duration;

use fob_driver::capture::{BLOCK_RECORDS, CaptureHeader, CaptureWriter, index_path};
use fob_driver::codec::encode_record;
use fob_driver::emulator::Counter;
use fob_driver::{
    BirdLayout, Error, Layout, Options, QuaternionConvention, RecordFormat, Replay, TimedRecord,
};

use support::{data, scratch};

/// Half a byte time at 115 200 baud: the index keeps times to the nearest byte time.
const HALF_TICK: Duration = Duration::from_nanos(43_403);

fn close(a: Duration, b: Duration) -> bool {
    a.abs_diff(b) <= HALF_TICK
}

fn decode(replay: &Replay) -> fob_driver::replay::ReplayOutput {
    replay.decode(Options::default())
}

/// Same records (Bird and raw words) in the same order, times within half a tick.
fn same_records(a: &[TimedRecord], b: &[TimedRecord]) {
    assert_eq!(a.len(), b.len(), "record count");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.record.bird, y.record.bird, "bird of record {k}");
        assert_eq!(x.record.raw, y.record.raw, "words of record {k}");
        assert!(
            close(x.time, y.time),
            "record {k}: {:?} vs {:?}",
            x.time,
            y.time
        );
    }
}

#[test]
fn old_capture_converts_to_the_committed_format_2_fixture() {
    // Set FOB_WRITE_CAPTURE_FIXTURES=1 to rewrite tests/data/group3v2.{bin,idx}.
    let bin = scratch("convert");
    let bytes = Replay::open(data("group3.bin"))
        .unwrap()
        .save_as(&bin)
        .unwrap();
    assert_eq!(
        bytes,
        std::fs::read(data("group3.bin")).unwrap().len() as u64
    );
    for (fresh, committed) in [
        (bin.clone(), data("group3v2.bin")),
        (index_path(&bin), data("group3v2.idx")),
    ] {
        let fresh = std::fs::read(fresh).unwrap();
        if std::env::var_os("FOB_WRITE_CAPTURE_FIXTURES").is_some() {
            std::fs::write(&committed, &fresh).unwrap();
        }
        assert!(
            fresh == std::fs::read(&committed).unwrap(),
            "{committed:?} differs"
        );
    }
    // The same records as the format-1 original, at its times to half a byte time.
    let old = decode(&Replay::open(data("group3.bin")).unwrap());
    let new = decode(&Replay::open(&bin).unwrap());
    same_records(&old.records, &new.records);
    assert_eq!(new.summary.estimated_times, 0);
    assert_eq!(
        new.summary.stats.dropped_bytes,
        old.summary.stats.dropped_bytes
    );
    assert!(
        new.summary.trailing_bytes > 0,
        "the cut last record is still cut"
    );
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn format_2_fixture_replays_to_the_independent_decoder_rows() {
    let out = decode(&Replay::open(data("group3v2.bin")).unwrap());
    let rows = csv_rows(&data("group3.expected.csv"));
    assert_eq!(out.records.len(), rows.len());
    for (k, (r, row)) in out.records.iter().zip(&rows).enumerate() {
        let t: f64 = row[0].parse().unwrap();
        assert!(
            close(r.time, Duration::from_secs_f64(t)),
            "time of record {k}"
        );
        assert_eq!(r.record.bird.to_string(), row[1], "bird {k}");
        let words: Vec<String> = r
            .record
            .raw
            .as_slice()
            .iter()
            .map(|w| w.to_string())
            .collect();
        assert_eq!(&words[..], &row[5..5 + words.len()], "words {k}");
    }
}

/// A two-Bird live capture on the virtual clock, Bird 2 in QUATERNION: the records as the
/// driver received them.
fn live_capture(bin: &Path, count: usize) -> Vec<TimedRecord> {
    support::live_capture(bin, Box::new(Counter), (2, RecordFormat::Quaternion), count)
}

#[test]
fn live_capture_replays_every_record_at_its_receive_time() {
    let bin = scratch("live");
    let live = live_capture(&bin, 2 * BLOCK_RECORDS + 40);
    let out = decode(&Replay::open(&bin).unwrap());
    assert!(!out.summary.truncated, "{:?}", out.summary);
    assert_eq!(out.summary.estimated_times, 0);
    same_records(&live, &out.records[..live.len()]);
}

#[test]
fn without_its_index_a_capture_replays_every_record_at_estimated_times() {
    let bin = scratch("no-index");
    let live = live_capture(&bin, 600);
    let full = decode(&Replay::open(&bin).unwrap()).records;
    std::fs::remove_file(index_path(&bin)).unwrap();
    let out = decode(&Replay::open(&bin).unwrap());
    assert_eq!(out.records.len(), full.len(), "every record replays");
    assert_eq!(out.summary.estimated_times, full.len() as u64);
    assert!(
        out.summary.truncated,
        "without the final block nobody says it ended"
    );
    // Estimated at the measurement rate: within a few cycles of the received times.
    let t0 = live[0].time;
    for (k, (r, l)) in out.records.iter().zip(&live).enumerate() {
        assert_eq!(r.record.raw, l.record.raw, "record {k}");
        let err = (r.time + t0).abs_diff(l.time);
        assert!(
            err < Duration::from_millis(30),
            "record {k}: off by {err:?}"
        );
    }
}

/// The byte range of index block `k` (the blocks follow the first line back to back).
fn block_range(idx: &[u8], k: usize) -> std::ops::Range<usize> {
    let starts: Vec<usize> = idx
        .windows(4)
        .enumerate()
        .filter(|(_, w)| *w == [0xFB, b'I', b'D', b'X'])
        .map(|(i, _)| i)
        .collect();
    starts[k]..starts.get(k + 1).copied().unwrap_or(idx.len())
}

#[test]
fn index_damage_costs_only_the_times_of_the_damaged_blocks() {
    let bin = scratch("damage");
    live_capture(&bin, 4 * BLOCK_RECORDS);
    let idx = std::fs::read(index_path(&bin)).unwrap();
    let full = decode(&Replay::open(&bin).unwrap()).records;
    let with_index = |damaged: &[u8]| {
        std::fs::write(index_path(&bin), damaged).unwrap();
        decode(&Replay::open(&bin).unwrap())
    };
    // The index's "middle line": block 1 deleted. Its records are timed between their
    // neighbours, everything else as recorded.
    let b1 = block_range(&idx, 1);
    let mut cut = idx.clone();
    cut.drain(b1.clone());
    let out = with_index(&cut);
    assert_eq!(out.summary.estimated_times, BLOCK_RECORDS as u64);
    assert_eq!(out.records.len(), full.len());
    for (k, (r, f)) in out.records.iter().zip(&full).enumerate() {
        assert_eq!(r.record.raw, f.record.raw);
        if (BLOCK_RECORDS..2 * BLOCK_RECORDS).contains(&k) {
            assert!(
                full[BLOCK_RECORDS - 1].time <= r.time && r.time <= full[2 * BLOCK_RECORDS].time
            );
            assert!(
                r.time.abs_diff(f.time) < Duration::from_millis(10),
                "record {k}"
            );
        } else {
            assert_eq!(r.time, f.time, "record {k}");
        }
    }
    // One corrupted byte in block 2: its CRC fails, the same cost.
    let mut flipped = idx.clone();
    flipped[block_range(&idx, 2).start + 50] ^= 0x10;
    assert_eq!(
        with_index(&flipped).summary.estimated_times,
        BLOCK_RECORDS as u64
    );
    // A duplicated block, and an arbitrary byte range cut across blocks 0 and 1.
    let mut doubled = idx.clone();
    doubled.splice(b1.end..b1.end, idx[b1.clone()].to_vec());
    assert_eq!(with_index(&doubled).summary.estimated_times, 0);
    let mut torn = idx.clone();
    torn.drain(b1.start - 20..b1.start + 20);
    assert_eq!(
        with_index(&torn).summary.estimated_times,
        2 * BLOCK_RECORDS as u64
    );
    // The index cut by a crash: the records after its last whole block.
    let out = with_index(&idx[..block_range(&idx, 3).start + 10]);
    assert_eq!(
        out.summary.estimated_times,
        (full.len() - 3 * BLOCK_RECORDS) as u64
    );
    assert_eq!(out.records.len(), full.len());
}

#[test]
fn a_cut_bin_replays_up_to_its_last_whole_record_at_recorded_times() {
    let bin = scratch("cut");
    live_capture(&bin, 500);
    let full = decode(&Replay::open(&bin).unwrap()).records;
    let file = std::fs::read(&bin).unwrap();
    std::fs::write(&bin, &file[..file.len() * 2 / 3 + 3]).unwrap();
    let out = decode(&Replay::open(&bin).unwrap());
    assert!(out.summary.truncated && out.summary.trailing_bytes > 0);
    assert_eq!(
        out.summary.estimated_times, 0,
        "the index still times what is left"
    );
    assert!(out.records.len() > full.len() / 2);
    for (r, f) in out.records.iter().zip(&full) {
        assert_eq!((r.time, &r.record.raw), (f.time, &f.record.raw));
    }
}

/// `cycles` cycles of three POSITION/QUATERNION Birds in group mode at `rate_hz` and
/// 115 200 baud, read in pieces of 1 to 6 bytes at the time their last byte arrived.
/// Returns the stream length and every record's receive time: that of the read holding
/// its last byte.
fn long_capture(bin: &Path, cycles: usize, rate_hz: f64) -> (usize, Vec<Duration>) {
    let birds: Vec<BirdLayout> = (1..=3)
        .map(|a| BirdLayout::new(a, RecordFormat::PositionQuaternion))
        .collect();
    let header = CaptureHeader {
        baud: 115_200,
        rate_hz,
        master: 1,
        layout: Layout::group(birds.clone()),
        quaternion: QuaternionConvention::Conjugate,
    };
    let byte = 10.0 / 115_200.0;
    let mut w = CaptureWriter::create(bin, &header).unwrap();
    let mut cycle = Vec::new();
    let mut piece = 0usize;
    let mut times = Vec::with_capacity(3 * cycles);
    for c in 0..cycles {
        cycle.clear();
        for b in &birds {
            let words: Vec<i16> = (0..7)
                .map(|i| ((c * 37 + i * 1001) % 8000) as i16 * 4)
                .collect();
            encode_record(&words, None, None, Some(b.address), &mut cycle);
        }
        let start = c as f64 / rate_hz;
        let mut at = 0;
        while at < cycle.len() {
            piece = piece % 6 + 1;
            let n = piece.min(cycle.len() - at);
            let t = Duration::from_secs_f64(start + (at + n) as f64 * byte);
            w.chunk(&cycle[at..at + n], t).unwrap();
            // Records end at bytes 15, 30 and 45 of the cycle.
            times.extend((at + 1..=at + n).filter(|e| e % 15 == 0).map(|_| t));
            at += n;
        }
    }
    w.finish().unwrap();
    (cycles * cycle.len(), times)
}

#[test]
fn an_hour_of_three_birds_has_an_index_under_a_tenth_of_its_data() {
    // One hour at the default 103.3 Hz: 371 880 cycles, 1 115 640 records, 16.7 MB.
    let bin = scratch("hour");
    let rate = 103.3;
    let cycles = (3600.0 * rate) as usize;
    let (data, times) = long_capture(&bin, cycles, rate);
    let idx = std::fs::metadata(index_path(&bin)).unwrap().len() as f64;
    let ratio = idx / data as f64;
    eprintln!(
        "index {idx} bytes for {data} bytes of data: {:.2} %",
        100.0 * ratio
    );
    // Per record one delta byte (15 bytes on the wire), per block of 256 records 43 bytes:
    // (1 + 43/256) / 15 = 7.8 %.
    let formula = (1.0 + 43.0 / BLOCK_RECORDS as f64) / 15.0;
    assert!(
        (ratio - formula).abs() < 0.002,
        "index {ratio:.4} of the data, formula {formula:.4}"
    );
    assert!(ratio <= 0.10, "index {ratio:.4} of the data");
    // The times come back: every record at its arrival to half a byte time.
    let out = decode(&Replay::open(&bin).unwrap());
    assert_eq!(out.records.len(), 3 * cycles);
    assert!(!out.summary.truncated && out.summary.estimated_times == 0);
    for (k, (r, &want)) in out.records.iter().zip(&times).enumerate() {
        assert!(close(r.time, want), "record {k}: {:?} for {want:?}", r.time);
    }
    std::fs::remove_dir_all(bin.parent().unwrap()).unwrap();
}

/// The format-2 fixture with the first `from` in its header's TOML replaced by `to` (the
/// length line follows).
fn with_toml(from: &str, to: &str) -> Vec<u8> {
    let file = std::fs::read(data("group3v2.bin")).unwrap();
    let line = file.iter().position(|&b| b == b'\n').unwrap();
    let len: usize = std::str::from_utf8(&file[21..line])
        .unwrap()
        .parse()
        .unwrap();
    let toml = std::str::from_utf8(&file[line + 1..line + 1 + len])
        .unwrap()
        .replacen(from, to, 1);
    let mut out = format!("fob-capture 2 header={}\n{toml}", toml.len()).into_bytes();
    out.extend_from_slice(&file[line + 1 + len..]);
    out
}

#[test]
fn a_damaged_header_is_a_typed_error_naming_the_problem() {
    let file = std::fs::read(data("group3v2.bin")).unwrap();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (
            file[..60].to_vec(),
            "header bytes announced, the file ends first",
        ),
        (
            with_toml("\"position-angles\"", "\"position-angels\""),
            "unknown record format \"position-angels\"",
        ),
        (
            with_toml("group = true", "group = false"),
            "3 Birds in a single-Bird capture",
        ),
        (
            with_toml("scale_inches = 36", "scale_inches = 37"),
            "no scale of 37 in",
        ),
        (
            with_toml("baud = 115200", "baud = 2"),
            "baud 2 gives no byte time",
        ),
        (with_toml("master", "mastex"), "unknown field `mastex`"),
        (with_toml("baud = 115200\n", ""), "missing field `baud`"),
        (
            b"fob-capture 2 header=99999999\n".to_vec(),
            "no header length",
        ),
        (
            b"fob-capture 2 header=12 \n".to_vec(),
            "does not end after the header length",
        ),
    ];
    for (bytes, want) in cases {
        match Replay::from_capture(bytes, None) {
            Err(Error::BadCapture(what)) => assert!(
                what.starts_with("capture header: ") && what.contains(want),
                "{want:?}: {what}"
            ),
            other => panic!("{want}: {other:?}"),
        }
    }
}
