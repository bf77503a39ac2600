//! The C3D/TRC/CSV readers on small committed files (written by tools/make_marker_fixtures.py
//! with ezc3d) and on the real third-party trials in ../shared/data: values against ezc3d's
//! (golden files), the OpenSim TRCs against their headers, events against ezc3d's
//! `EVENT:TIMES`; truncated (every cut point) and corrupted files are typed errors.

mod support;

use std::path::Path;

use support::files::{fixture, load, shared};

use dualeuler::trial::c3d::read_c3d;
use dualeuler::trial::csv::read_csv;
use dualeuler::trial::trc::read_trc;
use dualeuler::trial::{Trial, TrialError};

const TINY_LABELS: [&str; 8] = ["MM", "LM", "HF", "TT", "FT1", "FT2", "FT3", "FT4"];

fn missing(v: &nalgebra::Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_nan())
}

#[test]
fn tiny_trial_reads_the_same_from_c3d_trc_and_csv() {
    let c3d = load(&fixture("tiny.c3d"));
    let trc = load(&fixture("tiny.trc"));
    let csv = load(&fixture("tiny.csv"));
    for t in [&c3d, &trc, &csv] {
        assert_eq!(t.labels, TINY_LABELS);
        assert_eq!(t.frames(), 40);
        assert!((t.rate_hz - 100.0).abs() < 1e-9, "{}", t.rate_hz);
        assert!((t.time_s[39] - 0.39).abs() < 1e-9, "{}", t.time_s[39]);
        // the gaps: FT2 in frames 10-14, FT1 and FT3 in frame 30
        for i in 0..40 {
            for j in 0..8 {
                let gap = (j == 5 && (10..15).contains(&i)) || (i == 30 && (j == 4 || j == 6));
                assert_eq!(missing(&t.point(i, j)), gap, "frame {i} marker {j}");
            }
        }
    }
    // the C3D is in metres (float32): converted to mm, equal to the text files' 1e-5 mm
    for (a, b) in c3d.points.iter().zip(&trc.points) {
        if !missing(a) {
            assert!((a - b).norm() < 2e-3, "{a} vs {b}");
        }
    }
    for (a, b) in trc.points.iter().zip(&csv.points) {
        assert!(a == b || (missing(a) && missing(b)), "{a} vs {b}");
    }
}

/// Checks our C3D reader against ezc3d's values in a golden file.
fn check_golden(golden: &str, trial: &Trial) -> usize {
    let text = std::fs::read_to_string(fixture(golden)).unwrap();
    let mut n = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let frame: usize = f[0].parse().unwrap();
        let j = trial
            .index(f[1])
            .unwrap_or_else(|e| panic!("{golden}: {e}"));
        let want: Vec<f64> = f[2..5].iter().map(|v| v.parse().unwrap()).collect();
        let got = trial.point(frame, j);
        for c in 0..3 {
            if want[c].is_nan() {
                assert!(got[c].is_nan(), "{golden} {line}");
            } else {
                assert!(
                    (got[c] - want[c]).abs() < 1e-3,
                    "{golden} {line}: got {got}"
                );
            }
        }
        n += 1;
    }
    n
}

/// The shared trial at `rel`, its frame count, label count and rate checked against a header
/// read by hand or by ezc3d.
fn shared_trial(rel: &str, frames: usize, labels: usize, rate_hz: f64) -> Trial {
    let trial = load(&shared(rel));
    assert_eq!(
        (trial.frames(), trial.labels.len()),
        (frames, labels),
        "{rel}"
    );
    assert!(
        (trial.rate_hz - rate_hz).abs() < 1e-9,
        "{rel}: {} Hz",
        trial.rate_hz
    );
    trial
}

#[test]
fn shared_c3ds_match_ezc3d_values() {
    for (rel, golden, frames, labels, rate, at_least) in [
        (
            "pyCGM/Movement_trial.c3d",
            "golden_Movement_trial.csv",
            323,
            239,
            120.0,
            15,
        ),
        (
            "BTKData/FunctionalWalk.c3d",
            "golden_FunctionalWalk.csv",
            438,
            146,
            120.0,
            30,
        ),
        (
            "c3d.org/Eb015pr.c3d",
            "golden_Eb015pr.csv",
            450,
            26,
            50.0,
            20,
        ),
        (
            "ezc3d-testFiles/Qualisys.c3d",
            "golden_Qualisys.csv",
            340,
            55,
            200.0,
            15,
        ),
        (
            "BTKData/PiG_Motion-FlatFoot-Full.c3d",
            "",
            315,
            193,
            100.0,
            0,
        ),
        (
            "ezc3d-testFiles/C3DRotationExample.c3d",
            "",
            340,
            0,
            85.0,
            0,
        ),
    ] {
        let trial = shared_trial(rel, frames, labels, rate);
        assert_eq!(trial.points.len(), frames * labels);
        if !golden.is_empty() {
            assert!(check_golden(golden, &trial) >= at_least, "{rel}");
        }
    }
}

#[test]
fn functional_walk_events_match_ezc3d_and_labels_name_their_neighbours() {
    let trial = load(&shared("BTKData/FunctionalWalk.c3d"));
    // ezc3d 1.7.2: EVENT:USED 11; labels, contexts and TIMES (minutes, seconds) of the first
    // and last, from the capture's frame 1; the trial starts at ezc3d's first_frame 479
    assert_eq!(trial.events.len(), 11);
    let offset = 479.0 / 120.0;
    for (k, label, context, seconds) in [
        (0, "Foot Strike", "Left", 5.050000190734863),
        (2, "Foot Off", "Left", 5.708333492279053),
        (10, "Foot Off", "Right", 5.1583333015441895),
    ] {
        let e = &trial.events[k];
        assert_eq!((e.label.as_str(), e.context.as_str()), (label, context));
        assert!((e.time_s - (seconds - offset)).abs() < 1e-6, "{e:?}");
    }
    let duration = trial.time_s[trial.frames() - 1];
    assert!((duration - 437.0 / 120.0).abs() < 1e-12);
    assert!(
        trial
            .events
            .iter()
            .all(|e| (0.0..=duration).contains(&e.time_s))
    );
    // no subject prefixes in this file
    assert!(trial.subjects.iter().all(String::is_empty));
    assert!(trial.index("LKNE").is_ok());
    match trial.index("LKNEE") {
        Err(TrialError::UnknownLabel { label, nearest }) => {
            assert_eq!(label, "LKNEE");
            assert_eq!(nearest[0], "LKNE");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn subject_prefixes_are_split_and_bare_labels_of_two_subjects_are_ambiguous() {
    let csv =
        "time_s,A:KNE_x,A:KNE_y,A:KNE_z,B:KNE_x,B:KNE_y,B:KNE_z\n0,1,2,3,4,5,6\n0.5,1,2,3,4,5,6\n";
    let t = read_csv(csv.as_bytes(), None).unwrap();
    assert_eq!(t.labels, ["KNE", "KNE"]);
    assert_eq!(t.subjects, ["A", "B"]);
    assert!((t.rate_hz - 2.0).abs() < 1e-12);
    assert_eq!(t.index("B:KNE").unwrap(), 1);
    assert!(matches!(
        t.index("KNE"),
        Err(TrialError::AmbiguousLabel { subjects, .. }) if subjects == ["A", "B"]
    ));
}

#[test]
fn opensim_trcs_match_their_headers_and_hand_read_values() {
    // (file, NumFrames, NumMarkers, DataRate, first label, frame 1's first x y z and frame 2's
    // time as printed)
    for (file, frames, markers, rate, first, xyz, t1) in [
        (
            "opensim-core/subject01_walk1_marker_trajectories.trc",
            151,
            41,
            60.0,
            "R.ASIS",
            [617.247620, 1055.275020, 170.781980],
            0.017,
        ),
        (
            "opensim-core/markers_walk.trc",
            238,
            41,
            100.0,
            "R.Shoulder",
            [-652.630, 1529.542, -94.520],
            0.01,
        ),
    ] {
        let trial = shared_trial(file, frames, markers, rate);
        assert_eq!(trial.labels[0], first);
        let p = trial.point(0, 0);
        for c in 0..3 {
            assert!((p[c] - xyz[c]).abs() < 1e-9, "{file}: {p}");
        }
        assert_eq!(trial.time_s[0], 0.0);
        assert!((trial.time_s[1] - t1).abs() < 1e-12, "{}", trial.time_s[1]);
    }
}

/// Equal trials, NaN equal to NaN.
fn same(a: &Trial, b: &Trial) -> bool {
    let bits = |t: &Trial| -> Vec<u64> {
        t.points
            .iter()
            .flat_map(|p| p.iter().map(|c| c.to_bits()))
            .collect()
    };
    (&a.labels, a.frames(), a.rate_hz, &a.events) == (&b.labels, b.frames(), b.rate_hz, &b.events)
        && bits(a) == bits(b)
}

#[test]
fn every_cut_of_a_shared_c3d_is_a_typed_error() {
    // the c3d.org sample: every cut point of its 307 kB (Movement_trial's 50 kB parameter
    // section makes every cut of it slow in a debug build; its half is checked below)
    let bytes = std::fs::read(shared("c3d.org/Eb015pr.c3d")).unwrap();
    let full = read_c3d(&bytes).unwrap();
    assert_eq!(full.frames(), 450);
    let mut refused = 0;
    for len in 0..bytes.len() {
        match read_c3d(&bytes[..len]) {
            // only the padding after the last frame may go
            Ok(t) => assert!(same(&t, &full), "cut at {len} read as another trial"),
            Err(TrialError::Truncated { .. } | TrialError::NotC3d(_) | TrialError::Corrupt(_)) => {
                refused += 1;
            }
            Err(e) => panic!("cut at {len}: {e}"),
        }
    }
    assert!(
        refused > bytes.len() - 512,
        "{refused} of {} cuts refused",
        bytes.len()
    );
    // issue 12 item 6: Movement_trial cut to half gave 157 of its 323 frames
    let bytes = std::fs::read(shared("pyCGM/Movement_trial.c3d")).unwrap();
    let half = read_c3d(&bytes[..bytes.len() / 2]);
    assert!(
        matches!(&half, Err(TrialError::Truncated { what, .. }) if what.contains("323 frames")),
        "{half:?}"
    );
}

#[test]
fn corrupted_c3d_headers_and_parameters_are_typed_errors() {
    assert!(matches!(
        read_c3d(b"not a c3d file at all"),
        Err(TrialError::Truncated { .. })
    ));
    let tiny = std::fs::read(fixture("tiny.c3d")).unwrap();
    assert!(matches!(
        read_c3d(&tiny[..700]),
        Err(TrialError::Truncated { .. })
    ));
    let mut bad = tiny.clone();
    bad[1] = 0x51;
    assert!(matches!(read_c3d(&bad), Err(TrialError::NotC3d(_))));
    let start = (usize::from(tiny[0]) - 1) * 512;
    bad = tiny.clone();
    bad[start + 3] = 0x60;
    assert!(matches!(read_c3d(&bad), Err(TrialError::NotC3d(_))));
    // every byte of the header and the parameter section set to 0x00, 0x7f, 0x80 and 0xff:
    // an error or a trial whose points fill its frames, never a panic
    let data_start = (usize::from(u16::from_le_bytes([tiny[16], tiny[17]])) - 1) * 512;
    let mut errors = 0;
    for at in 0..data_start {
        for value in [0x00, 0x7f, 0x80, 0xff] {
            let mut bad = tiny.clone();
            bad[at] = value;
            match read_c3d(&bad) {
                Ok(t) => assert_eq!(t.points.len(), t.frames() * t.labels.len()),
                Err(_) => errors += 1,
            }
        }
    }
    assert!(errors > 0);
    // the header's last frame beyond the data: truncated, not a shorter trial
    bad = tiny.clone();
    bad[8] = bad[8].wrapping_add(10);
    assert!(matches!(read_c3d(&bad), Err(TrialError::Truncated { .. })));
}

#[test]
fn bad_text_input_is_a_typed_error() {
    assert!(matches!(
        read_trc(b"hello\n"),
        Err(TrialError::Parse { line: 1, .. })
    ));
    let trc = std::fs::read_to_string(fixture("tiny.trc")).unwrap();
    assert!(matches!(
        read_trc(trc.replace("\tmm\t", "\tfurlong\t").as_bytes()),
        Err(TrialError::Units(_))
    ));
    let broken: String = trc.lines().take(8).collect::<Vec<_>>().join("\n") + "\n9\t0.08\tabc\n";
    assert!(matches!(
        read_trc(broken.as_bytes()),
        Err(TrialError::Parse { line: 9, .. })
    ));
    assert!(matches!(
        read_csv(b"a_x,a_y\n", None),
        Err(TrialError::Parse { line: 1, .. })
    ));
    assert!(matches!(
        read_csv(b"a_x,a_y,a_z\n1,2,3\n", None),
        Err(TrialError::Rate(_))
    ));
    assert!(matches!(
        read_csv(b"time,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n", None),
        Err(TrialError::Rate(_))
    ));
    assert!(matches!(
        read_csv(b"time,a_x,a_y,a_z\n0,1,2,3\n1,1,2,3\n0.5,1,2,3\n", None),
        Err(TrialError::Parse { line: 4, .. })
    ));
    assert!(matches!(
        read_csv(b"a_x,a_y,a_z\n1,2,3\n4,5\n", Some(50.0)),
        Err(TrialError::Parse { line: 3, .. })
    ));
    assert_eq!(
        read_csv(b"a_x,a_y,a_z\n1,2,3\n", Some(50.0))
            .unwrap()
            .frames(),
        1
    );
    assert!(matches!(
        Trial::load(Path::new("trial.xyz"), None),
        Err(TrialError::UnknownFormat(_))
    ));
}

#[test]
fn stored_segments_are_read_from_their_axis_points() {
    // frame 0: the lab axes at the origin; frame 1: turned 90° about z and moved; frame 2: the
    // x point missing
    let csv = "time_s,SEGO_x,SEGO_y,SEGO_z,SEGA_x,SEGA_y,SEGA_z,SEGL_x,SEGL_y,SEGL_z,SEGP_x,SEGP_y,SEGP_z\n\
               0,0,0,0,2,0,0,0,3,0,0,0,4\n\
               1,10,0,0,10,2,0,7,0,0,10,0,1\n\
               2,0,0,0,,,,0,3,0,0,0,4\n";
    let trial = read_csv(csv.as_bytes(), None).unwrap();
    let seg = trial.segment("SEG").unwrap();
    assert_eq!(seg.valid, [true, true, false]);
    assert!((seg.rotation[0] - nalgebra::Matrix3::identity()).norm() < 1e-15);
    let turned = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    assert!((seg.rotation[1] - turned).norm() < 1e-15);
    assert_eq!(seg.origin[1], nalgebra::Vector3::new(10.0, 0.0, 0.0));
    match trial.segment("SEX") {
        Err(TrialError::UnknownLabel { label, nearest }) => {
            assert_eq!(label, "SEXO");
            assert_eq!(nearest[0], "SEGO");
        }
        other => panic!("{other:?}"),
    }
}
