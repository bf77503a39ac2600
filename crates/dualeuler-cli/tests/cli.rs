//! The `dualeuler` program as a user runs it: help, error paths and their exit codes, the gimbal
//! table, and emulate → record → replay.

mod support;

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use support::{assert_contains, dualeuler, root, scratch, text};

#[test]
fn help_explains_the_conventions() {
    let out = dualeuler(&["--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for needle in [
        "ZYX",
        "y′",
        "x″",
        "intrinsic",
        "millimetres",
        "θ + εd",
        "gimbal",
        "emulate",
        "record",
        "replay",
        "demo",
        "ankle",
    ] {
        assert!(help.contains(needle), "--help lacks {needle:?}:\n{help}");
    }
    // no subcommand: the help, and a usage error
    let none = dualeuler(&[]);
    assert_eq!(none.status.code(), Some(2));
    assert_contains(&none.stderr, "Usage");
}

#[test]
fn bad_arguments_exit_with_2() {
    for args in [
        &["gimbal", "--noise", "loud"][..],
        &["gimbal", "--records-per-step", "0"],
        &["frobnicate"],
        &["gimbal", "--every", "0"],
    ] {
        let out = dualeuler(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(!text(&out.stderr).is_empty());
    }
    let dir = scratch("format");
    let out = dualeuler(&[
        "record",
        "--port",
        "/dev/null",
        "--out",
        dir.join("x.bin").to_str().unwrap(),
        "--format",
        "holograms",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&out.stderr, "unknown record format \"holograms\"");
}

#[test]
fn missing_port_exits_with_4() {
    let dir = scratch("port");
    let out_file = dir.join("x.bin");
    for args in [
        vec![
            "record",
            "--port",
            "/dev/no-such-flock",
            "--out",
            out_file.to_str().unwrap(),
        ],
        vec!["gimbal", "--port", "/dev/no-such-flock"],
    ] {
        let out = dualeuler(&args);
        assert_eq!(out.status.code(), Some(4), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains("port /dev/no-such-flock"), "{err}");
        // the cause is said once (the line already shows it)
        assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    }
    assert!(!out_file.exists());
}

#[test]
fn bad_capture_files_exit_with_3() {
    let dir = scratch("replay");
    let missing = dir.join("missing.bin");
    let out = dualeuler(&["replay", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert_contains(&out.stderr, "cannot use");
    // a .bin whose sidecar is not a capture header
    let junk = dir.join("junk.bin");
    std::fs::write(&junk, [0x80u8, 1, 2, 3]).unwrap();
    std::fs::write(dir.join("junk.meta"), "this is not a sidecar\n").unwrap();
    let out = dualeuler(&["replay", junk.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_contains(&out.stderr, "junk.bin");
}

/// A short gimbal protocol: every 17th step, 2 records a step, 5 initial records.
const SHORT_GIMBAL: [&str; 6] = [
    "--every",
    "17",
    "--records-per-step",
    "2",
    "--initial-records",
    "5",
];

#[test]
fn gimbal_without_noise_prints_table_1() {
    let dir = scratch("gimbal");
    let csv = dir.join("steps.csv");
    let out = dualeuler(
        &[
            &["gimbal", "--noise", "none"][..],
            &SHORT_GIMBAL,
            &["--csv", csv.to_str().unwrap()],
        ]
        .concat(),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}\n{stdout}", text(&out.stderr));
    assert!(stdout.contains("Table 1"), "{stdout}");
    assert!(stdout.contains("7 steps"), "{stdout}");
    // the paper's values beside ours, both estimators
    for needle in [
        "0.41 ± 0.06°",
        "0.87 ± 0.08 mm",
        "0.38 ± 0.03 mm",
        "closed form",
        "paper's SQP",
    ] {
        assert!(stdout.contains(needle), "{needle}: {stdout}");
    }
    // six rows of ours (3 dual angles × rotation/translation), each below the word resolution
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains("Rotation") || l.contains("Translation"))
        .collect();
    assert_eq!(rows.len(), 6);
    for row in rows {
        let parts: Vec<&str> = row.split('±').collect();
        let means: Vec<f64> = parts[..parts.len() - 1]
            .iter()
            .filter_map(|part| part.split_whitespace().last()?.parse().ok())
            .collect();
        // [paper, closed form, SQP]
        assert_eq!(means.len(), 3, "{row}");
        assert!(means[1] < 0.2 && means[2] < 0.2, "{row}");
    }
    // one CSV line per step and estimator, prescribed angles of the protocol
    let csv = std::fs::read_to_string(csv).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 7);
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[0], "closed-form");
    assert!((first[3].parse::<f64>().unwrap() + 40.0).abs() < 1e-9);
}

#[test]
fn gimbal_resolution_noise_prints_the_former_table_1() {
    // `--noise resolution` is the emulator's model before the error field (a fixed offset per
    // sensor): on the virtual clock it prints the rows that version printed for the same
    // arguments (recorded with it before the change).
    let out = dualeuler(
        &[
            &["gimbal", "--virtual-clock", "--noise", "resolution"][..],
            &SHORT_GIMBAL,
        ]
        .concat(),
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}\n{stdout}", text(&out.stderr));
    assert!(
        stdout.contains("resolution noise (MAN p.153), seed 1"),
        "{stdout}"
    );
    for row in [
        "Dual angle about z-axis Rotation          0.41 ± 0.06°        0.030 ± 0.012°        0.030 ± 0.012°",
        "                        Translation     0.52 ± 0.07 mm      0.411 ± 0.306 mm      0.411 ± 0.306 mm",
        "Dual angle about y-axis Rotation          0.47 ± 0.06°        0.034 ± 0.023°        0.034 ± 0.023°",
        "                        Translation     0.87 ± 0.08 mm      0.095 ± 0.103 mm      0.095 ± 0.103 mm",
        "Dual angle about x-axis Rotation          0.74 ± 0.05°        0.028 ± 0.020°        0.028 ± 0.020°",
        "                        Translation     0.38 ± 0.03 mm      0.597 ± 0.336 mm      0.597 ± 0.336 mm",
        "closed form: 7 steps, largest errors 6.751e-2° and 9.067e-1 mm",
        "paper's SQP: 7 steps, largest errors 6.750e-2° and 9.067e-1 mm",
    ] {
        assert!(stdout.contains(row), "{row}\n{stdout}");
    }
}

#[test]
fn emulate_record_replay() {
    let dir = scratch("capture");
    let bin = dir.join("session.bin");
    let summary = record_replay(&["--noise", "none"], &["--count", "40"], &bin);
    // exactly the 40 records counted: those still in flight when the count was reached are
    // not part of the capture, nor is a cut record after them
    assert!(
        summary.contains(": 40 records, 0 framing errors, 0 bytes dropped\n"),
        "{summary}"
    );
    // the emulated sensor sits on the gimbal at its initial position: (235, 0, 125) mm
    let bird = summary.lines().last().unwrap();
    let cells: Vec<f64> = bird
        .split_whitespace()
        .filter_map(|c| c.parse().ok())
        .collect();
    assert_eq!(cells[1], 40.0, "{bird}");
    assert!(
        (cells[5] - 235.0).abs() < 0.2 && cells[6].abs() < 0.2 && (cells[7] - 125.0).abs() < 0.2,
        "{bird}"
    );
    // every record as CSV: as many rows as the summary counts, each at the sensor's position
    let csv = dualeuler(&["replay", bin.to_str().unwrap(), "--csv"]);
    assert!(csv.status.success(), "{}", text(&csv.stderr));
    let csv = text(&csv.stdout);
    let mut rows = csv.lines();
    assert_eq!(
        rows.next(),
        Some("time_s,bird,x_mm,y_mm,z_mm,azimuth_deg,elevation_deg,roll_deg,button")
    );
    let rows: Vec<Vec<String>> = rows
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len() as f64, cells[1]);
    for row in &rows {
        let x: f64 = row[2].parse().unwrap();
        let z: f64 = row[4].parse().unwrap();
        assert!(
            (x - 235.0).abs() < 0.2 && (z - 125.0).abs() < 0.2,
            "{row:?}"
        );
    }
}

#[test]
fn emulate_and_record_three_birds_on_an_erc() {
    let dir = scratch("erc");
    let summary = record_replay(
        &["--noise", "none", "--birds", "3", "--erc"],
        &["--count", "60", "--flock", "3", "--erc"],
        &dir.join("erc.bin"),
    );
    // the sensor Birds at 2, 3, 4 behind the ERC at 1, each on the gimbal at (235, 0, 125) mm,
    // decoded at 144 in full scale (one 14-bit step 0.45 mm)
    let birds: Vec<Vec<f64>> = summary
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .map(|l| {
            l.split_whitespace()
                .filter_map(|c| c.parse().ok())
                .collect()
        })
        .collect();
    let addresses: Vec<f64> = birds.iter().map(|b| b[0]).collect();
    assert_eq!(addresses, [2.0, 3.0, 4.0], "{summary}");
    for b in &birds {
        assert!(
            (b[5] - 235.0).abs() < 0.5 && b[6].abs() < 0.5 && (b[7] - 125.0).abs() < 0.5,
            "{summary}"
        );
    }
}

#[test]
fn record_writes_exactly_the_count_in_group_mode() {
    let dir = scratch("group-count");
    let bin = dir.join("group.bin");
    let summary = record_replay(
        &["--birds", "3", "--noise", "none"],
        &["--count", "41", "--flock", "3"],
        &bin,
    );
    assert!(
        summary.contains(": 41 records, 0 framing errors, 0 bytes dropped\n"),
        "{summary}"
    );
    // the group's records in address order: 14 of Birds 1 and 2, 13 of Bird 3
    let counts: Vec<&str> = summary
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().nth(1).unwrap())
        .collect();
    assert_eq!(counts, ["14", "14", "13"], "{summary}");
}

#[test]
fn record_killed_mid_capture_keeps_every_whole_record() {
    let dir = scratch("kill9");
    let bin = dir.join("session.bin");
    let (mut emulator, path) = emulator(&["--seconds", "60", "--noise", "none"]);
    let mut record = Command::new(env!("CARGO_BIN_EXE_dualeuler"))
        .args(["record", "--port", &path, "--out", bin.to_str().unwrap()])
        .args(["--count", "1000000000"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for a few hundred records (14 bytes each), then SIGKILL the recorder.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while std::fs::metadata(&bin).map_or(0, |m| m.len()) < 6000 {
        assert!(
            std::time::Instant::now() < deadline,
            "the recorder wrote nothing"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    record.kill().unwrap();
    assert!(!record.wait().unwrap().success());
    emulator.kill().unwrap();
    emulator.wait().unwrap();
    let file = std::fs::read(&bin).unwrap();
    // The stream after the header block (`fob-capture 2 header=<n>` and n bytes of TOML).
    let line = file.iter().position(|&b| b == b'\n').unwrap();
    let toml: usize = std::str::from_utf8(&file[21..line])
        .unwrap()
        .parse()
        .unwrap();
    let stream = file.len() - line - 1 - toml;
    let replay = dualeuler(&["replay", bin.to_str().unwrap()]);
    assert!(replay.status.success(), "{}", text(&replay.stderr));
    let summary = text(&replay.stdout);
    let first = summary.lines().next().unwrap();
    let number = |after: &str| -> usize {
        let at = first.find(after).unwrap_or_else(|| panic!("{first}")) + after.len();
        first[at..]
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let records = number(": ");
    let trailing = if first.contains("truncated (") {
        number("truncated (")
    } else {
        0
    };
    assert!(
        first.contains(" 0 framing errors, 0 bytes dropped"),
        "{first}"
    );
    // Every byte on disk is in a whole POSITION/QUATERNION record or in the one cut by the kill.
    assert!(records > 300, "{first}");
    assert!(
        trailing < 14 && records * 14 + trailing == stream,
        "{first}: {stream} bytes"
    );
    // The index lost at most the block in progress: the times of under 256 records.
    let estimated: usize = first
        .split(", ")
        .find_map(|part| part.strip_suffix(" receive times estimated (index damaged or missing)"))
        .map_or(0, |n| n.parse().unwrap());
    assert!(estimated < 256, "{first}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn capture_convert_rewrites_an_old_capture_that_replays_the_same() {
    let old = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fob-driver/tests/data/group3.bin");
    let new = scratch("convert").join("group3.bin");
    let old_s = old.to_str().unwrap();
    let new_s = new.to_str().unwrap();
    let convert = dualeuler(&["capture-convert", old_s, new_s]);
    assert!(convert.status.success(), "{}", text(&convert.stderr));
    assert!(new.with_extension("idx").exists());
    // The same records, at the same times to half a byte time (43 µs at 115 200 baud).
    let csv = |path: &str| {
        let out = dualeuler(&["replay", path, "--csv"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let (old_csv, new_csv) = (csv(old_s), csv(new_s));
    assert_eq!(old_csv.lines().count(), new_csv.lines().count());
    for (a, b) in old_csv.lines().zip(new_csv.lines()).skip(1) {
        let (ta, rest_a) = a.split_once(',').unwrap();
        let (tb, rest_b) = b.split_once(',').unwrap();
        assert_eq!(rest_a, rest_b);
        let dt = ta.parse::<f64>().unwrap() - tb.parse::<f64>().unwrap();
        assert!(dt.abs() < 45e-6, "{a} vs {b}");
    }
    // Converting a capture onto itself is refused as a bad argument.
    let onto = dualeuler(&["capture-convert", new_s, new_s]);
    assert_eq!(onto.status.code(), Some(2), "{}", text(&onto.stderr));
    std::fs::remove_dir_all(new.parent().unwrap()).unwrap();
}

#[test]
fn record_on_a_full_disk_exits_6_and_says_so_once() {
    // issue 12 item 7: the capture's write error was reported as a port failure (exit 4)
    let (mut emulator, path) = emulator(&["--seconds", "60", "--noise", "none"]);
    let record = dualeuler(&[
        "record",
        "--port",
        &path,
        "--out",
        "/dev/full",
        "--count",
        "400",
    ]);
    emulator.kill().unwrap();
    emulator.wait().unwrap();
    let stderr = text(&record.stderr);
    assert_eq!(record.status.code(), Some(6), "{stderr}");
    assert!(stderr.contains("cannot write /dev/full"), "{stderr}");
    assert_eq!(
        stderr.matches("No space left on device").count(),
        1,
        "{stderr}"
    );
}

/// `dualeuler record` (`record` arguments, `--count N` first) from `dualeuler emulate`
/// (`emulate` arguments) into `bin`, then the `dualeuler replay` summary of it.
fn record_replay(emulate: &[&str], record: &[&str], bin: &std::path::Path) -> String {
    let (mut emulator, path) = emulator(&[&["--seconds", "60"], emulate].concat());
    assert!(path.starts_with("/dev/"), "{path}");
    let out = bin.to_str().unwrap();
    let recorded = dualeuler(&[&["record", "--port", &path, "--out", out], record].concat());
    emulator.kill().unwrap();
    emulator.wait().unwrap();
    assert!(recorded.status.success(), "{}", text(&recorded.stderr));
    let captured = format!("captured {} records", record[1]);
    assert_contains(&recorded.stderr, &captured);
    let replay = dualeuler(&["replay", out]);
    assert!(replay.status.success(), "{}", text(&replay.stderr));
    text(&replay.stdout)
}

/// Spawns `dualeuler emulate` with these arguments and returns it with its port.
fn emulator(args: &[&str]) -> (std::process::Child, String) {
    let (child, mut paths) = emulator_ports(args, 1);
    (child, paths.remove(0))
}

/// Spawns `dualeuler emulate` with these arguments and returns it with the first `n` ports
/// it prints.
fn emulator_ports(args: &[&str], n: usize) -> (std::process::Child, Vec<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dualeuler"))
        .arg("emulate")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let paths = (0..n)
        .map(|_| {
            let mut path = String::new();
            out.read_line(&mut path).unwrap();
            path.trim().to_string()
        })
        .collect();
    (child, paths)
}

#[test]
fn emulate_per_bird_ports_prints_every_port() {
    let args = ["--seconds", "60", "--noise", "none", "--motion", "counter"];
    let (mut child, paths) = emulator_ports(
        &[&args[..], &["--birds", "3", "--ports", "per-bird"]].concat(),
        3,
    );
    let streamed = (|| {
        let mut flock =
            fob_driver::Flock::open_ports(&paths, 115_200, fob_driver::Options::default())?;
        flock.auto_configure(3)?;
        flock
            .stream()?
            .take(30)
            .collect::<Result<Vec<fob_driver::TimedRecord>, _>>()
    })();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(paths.iter().all(|p| p.starts_with("/dev/")), "{paths:?}");
    let records = streamed.unwrap();
    // one port per Bird, each streaming its own Bird: all three in the merged stream
    for bird in 1..=3 {
        let n = records.iter().filter(|r| r.record.bird == bird).count();
        assert!(n >= 8, "Bird {bird}: {n} of 30 records");
    }
    // a standalone Bird has no per-bird ports; an unknown wiring lists the names
    let standalone = dualeuler(&["emulate", "--ports", "per-bird", "--seconds", "0"]);
    assert_eq!(standalone.status.code(), Some(2));
    assert_contains(&standalone.stderr, "standalone");
    let unknown = dualeuler(&["emulate", "--ports", "both"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert_contains(&unknown.stderr, "single, per-bird");
}

#[test]
fn examine_and_stream_a_flock() {
    let (mut child, port) = emulator(&["--seconds", "60", "--noise", "none", "--birds", "2"]);
    let examine = dualeuler(&["examine", "--port", &port, "--flock", "2"]);
    let stream = dualeuler(&[
        "stream", "--port", &port, "--flock", "2", "--count", "10", "--format", "position",
    ]);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(examine.status.success(), "{}", text(&examine.stderr));
    let report = text(&examine.stdout);
    // the master (address 1) answers EXAMINE VALUE; the flock of two was auto-configured
    assert!(report.contains("status 0x"), "{report}");
    assert!(report.contains("master true"), "{report}");
    assert!(report.contains("error register: no error"), "{report}");
    assert_contains(&examine.stderr, "unit 2: running true");
    assert!(stream.status.success(), "{}", text(&stream.stderr));
    let csv = text(&stream.stdout);
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 10, "{csv}");
    // POSITION records: both Birds, positions present, no orientation cells
    for row in rows {
        let cells: Vec<&str> = row.split(',').collect();
        assert!(["1", "2"].contains(&cells[1]), "{row}");
        assert!(
            cells[2].parse::<f64>().is_ok() && cells[5].is_empty(),
            "{row}"
        );
    }
    // a port that does not exist: exit code 4
    let missing = dualeuler(&["examine", "--port", "/dev/nonexistent-flock"]);
    assert_eq!(missing.status.code(), Some(4), "{}", text(&missing.stderr));
}

#[test]
fn gimbal_on_the_virtual_clock_is_reproducible() {
    let args = [
        &["gimbal", "--virtual-clock", "--seed", "3"][..],
        &SHORT_GIMBAL,
    ]
    .concat();
    let table = |out: Output| -> String {
        assert!(out.status.success(), "{}", text(&out.stderr));
        // everything but the first line (it holds the run times)
        text(&out.stdout)
            .lines()
            .skip(1)
            .collect::<Vec<_>>()
            .join("\n")
    };
    let first = table(dualeuler(&args));
    assert!(first.contains("Table 1"));
    assert_eq!(first, table(dualeuler(&args)));
    // and with the real serial path excluded, --port and --virtual-clock conflict
    let out = dualeuler(&["gimbal", "--virtual-clock", "--port", "/dev/ttyS0"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `dualeuler angles FILE OPTIONS…` as parsed.
fn angles_command(file: &std::path::Path, options: &[&str]) -> dualeuler_cli::cli::Cli {
    use clap::Parser;
    let head = ["dualeuler", "angles", file.to_str().unwrap()];
    dualeuler_cli::cli::Cli::parse_from(head.iter().chain(options))
}

#[test]
/// The `angles` command on the tiny fixture: its table against the scripted truth of the
/// fixture (`tests/data/markers/truth.csv`, written by `tools/make_marker_fixtures.py`); a
/// cluster of two markers exits with 2.
fn angles_command_writes_the_table() {
    let out = std::env::temp_dir().join(format!("dualeuler-angles-{}.csv", std::process::id()));
    let markers = root().join("tests/data/markers");
    let file = markers.join("tiny.trc");
    let clusters = ["--shank", "MM,LM,HF,TT", "--foot", "FT1,FT2,FT3,FT4"];
    let landmarks = ["--landmarks", "MM,LM,HF,TT", "--out", out.to_str().unwrap()];
    dualeuler_cli::cli::run(angles_command(&file, &[&clusters[..], &landmarks].concat())).unwrap();
    let table = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(out).unwrap();
    let truth = std::fs::read_to_string(markers.join("truth.csv")).unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), truth.lines().count() - 1);
    for (row, t) in rows.iter().zip(truth.lines().skip(1)) {
        let t: Vec<f64> = t.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(row[0], t[0]);
        if row[2] == 0.0 {
            // frame 30 misses two foot markers: invalid and NaN, never a guess
            assert_eq!(row[0], 30.0);
            assert!(row[3..9].iter().all(|v| v.is_nan()));
            continue;
        }
        for k in 0..3 {
            assert!((row[3 + k] - t[1 + k]).abs() < 1e-4, "{row:?} vs {t:?}");
            assert!((row[6 + k] - t[4 + k]).abs() < 5e-3, "{row:?} vs {t:?}");
        }
    }
    let bad = angles_command(&file, &["--shank", "MM,LM,XX", "--foot", "FT1,FT2,FT3"]);
    let e = dualeuler_cli::cli::run(bad).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
}

#[test]
fn labels_lists_what_the_shared_files_hold() {
    let shared = root().join("../shared/data");
    // FunctionalWalk: ezc3d reads 146 points, 438 frames at 120 Hz, 11 events, the first a
    // left foot strike at 5.05 s on the capture's clock (first frame 479 / 120 s)
    let out = dualeuler(&[
        "labels",
        shared.join("BTKData/FunctionalWalk.c3d").to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.starts_with("rate 120 Hz, 438 frames, 3.642 s\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("labels (146), frames present:\n  LFHD\t"),
        "{stdout}"
    );
    assert!(
        stdout.contains("events (11):\n  1.0583 s\tLeft\tFoot Strike\n"),
        "{stdout}"
    );
    let out = dualeuler(&[
        "labels",
        shared
            .join("opensim-core/markers_walk.trc")
            .to_str()
            .unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with("rate 100 Hz, 238 frames, 2.370 s\n"),
        "{stdout}"
    );
    assert!(stdout.contains("  R.Shoulder\t238\n") && stdout.contains("events (0):"));
    // a truncated C3D: exit 3, one line naming the file, no panic message
    let dir = scratch("labels");
    let bytes = std::fs::read(shared.join("pyCGM/Movement_trial.c3d")).unwrap();
    let half = dir.join("half.c3d");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    let out = dualeuler(&["labels", half.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("half.c3d: truncated C3D: point data (323 frames"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}
