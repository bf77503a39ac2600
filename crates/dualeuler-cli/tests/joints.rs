//! `dualeuler joints` as a user runs it, on the shared Plug-in Gait C3Ds: the knee from
//! Vicon's stored segment frames against Vicon's own stored `KneeAngles` (read from the same
//! C3D by the trial reader, which `tests/trial.rs` checks against ezc3d), the CSV's columns,
//! the OpenSim `.mot` header, the PNG, an unknown marker, and a bad file among good ones.

mod support;

use std::path::{Path, PathBuf};
use std::process::Output;

use dualeuler::trial::Trial;
use support::{assert_contains, dualeuler, root, scratch, text};

fn shared(rel: &str) -> PathBuf {
    root().join("../shared/data").join(rel)
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `dualeuler joints FILES --proximal P --distal D --convention C --side S --out OUT EXTRA…`.
fn joints(files: &[&Path], segments: [&str; 3], side: &str, out: &Path, extra: &[&str]) -> Output {
    let [proximal, distal, convention] = segments;
    let mut args: Vec<&str> = vec!["joints"];
    args.extend(files.iter().map(|f| path(f)));
    args.extend([
        "--proximal",
        proximal,
        "--distal",
        distal,
        "--convention",
        convention,
        "--side",
        side,
        "--out",
        path(out),
    ]);
    args.extend(extra);
    dualeuler(&args)
}

/// The Plug-in Gait knee of `side` ("left"/"right") from Vicon's stored frames.
fn knee(files: &[&Path], side: &str, out: &Path, extra: &[&str]) -> Output {
    let s = if side == "left" { "L" } else { "R" };
    let (proximal, distal) = (format!("vicon:{s}FE"), format!("vicon:{s}TI"));
    joints(
        files,
        [&proximal, &distal, "plug-in-gait-knee"],
        side,
        out,
        extra,
    )
}

/// The CSV's header and rows, every cell parsed as a number.
fn read_csv(file: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(file).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| {
            r.unwrap()
                .iter()
                .map(|c| {
                    c.parse()
                        .unwrap_or_else(|_| panic!("{c:?} is not a number"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn plug_in_gait_knee_through_the_command_is_vicons_stored_knee_angles() {
    let out = scratch("knee");
    for rel in ["pyCGM/Movement_trial.c3d", "BTKData/FunctionalWalk.c3d"] {
        let file = shared(rel);
        let trial = Trial::load(&file, None).unwrap();
        let stem = file.file_stem().unwrap().to_str().unwrap().to_string();
        for (side, s) in [("right", "R"), ("left", "L")] {
            let run = knee(&[&file], side, &out, &[]);
            assert!(run.status.success(), "{rel}: {}", text(&run.stderr));
            let csv = out.join(format!("{stem}.plug-in-gait-knee.{side}.csv"));
            let (header, rows) = read_csv(&csv);
            assert_eq!(
                header,
                [
                    "time_s",
                    "flexion_deg",
                    "adduction_varus_deg",
                    "internal_rotation_deg",
                    "lateral_mm",
                    "anterior_mm",
                    "proximal_mm",
                    "conditioning",
                    "locked",
                    "valid"
                ]
            );
            let vicon = trial.trajectory(&format!("{s}KneeAngles")).unwrap();
            assert_eq!(rows.len(), vicon.len());
            let mut worst = 0.0_f64;
            for (n, (row, v)) in rows.iter().zip(&vicon).enumerate() {
                assert_eq!(row[0], trial.time_s[n]);
                // Vicon wrote the angles wherever it wrote both frames
                assert_eq!(row[9] == 1.0, v.iter().all(|x| x.is_finite()), "{rel} {n}");
                if row[9] == 1.0 {
                    for c in 0..3 {
                        worst = worst.max((row[1 + c] - v[c]).abs());
                    }
                    assert!(row[7] > 0.0 && row[7] <= 1.0 && row[8] == 0.0);
                    assert!(row[4..7].iter().all(|t| t.is_finite()));
                }
            }
            assert!(worst <= 1e-3, "{rel} {side}: worst {worst:e}°");
            // the PNG: a decodable image of the documented size
            let png = out.join(format!("{stem}.plug-in-gait-knee.{side}.png"));
            let decoder =
                png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
            let info = decoder.read_info().unwrap().info().clone();
            assert_eq!((info.width, info.height), (1500, 800));
        }
    }
    // FunctionalWalk has three right and three left foot strikes (ezc3d's EVENT group):
    // two cycles each
    let run = knee(&[&shared("BTKData/FunctionalWalk.c3d")], "right", &out, &[]);
    assert_contains(&run.stdout, "438 frames, 438 valid, 2 cycles");
}

#[test]
fn mot_has_opensims_header_and_the_csvs_values() {
    let out = scratch("mot");
    let file = shared("pyCGM/Movement_trial.c3d");
    let run = knee(&[&file], "right", &out, &["--mot", "--no-figures"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let (_, rows) = read_csv(&out.join("Movement_trial.plug-in-gait-knee.right.csv"));
    let mot =
        std::fs::read_to_string(out.join("Movement_trial.plug-in-gait-knee.right.mot")).unwrap();
    let lines: Vec<&str> = mot.lines().collect();
    // OpenSim's Storage header: name, version=1, nRows, nColumns (time included), inDegrees,
    // free text, endheader, then the column labels with time first
    assert_eq!(lines[0], "Movement_trial plug-in-gait-knee right");
    assert_eq!(lines[1], "version=1");
    assert_eq!(lines[2], format!("nRows={}", rows.len()));
    assert_eq!(lines[3], "nColumns=7");
    assert_eq!(lines[4], "inDegrees=yes");
    let end = lines.iter().position(|l| *l == "endheader").unwrap();
    let labels: Vec<&str> = lines[end + 1].split('\t').collect();
    assert_eq!(
        labels,
        [
            "time",
            "flexion",
            "adduction_varus",
            "internal_rotation",
            "lateral",
            "anterior",
            "proximal"
        ]
    );
    let data = &lines[end + 2..];
    assert_eq!(data.len(), rows.len());
    for (line, row) in data.iter().zip(&rows) {
        let v: Vec<f64> = line.split('\t').map(|c| c.parse().unwrap()).collect();
        assert_eq!(v.len(), 7);
        assert_eq!(&v[..4], &row[..4]);
        // translations in metres
        for k in 4..7 {
            assert!((v[k] * 1000.0 - row[k]).abs() <= 1e-12 * row[k].abs().max(1.0));
        }
    }
    assert!(
        !out.join("Movement_trial.plug-in-gait-knee.right.png")
            .exists()
    );
}

#[test]
fn an_unknown_marker_is_one_line_naming_the_nearest_labels() {
    let out = scratch("unknown");
    let file = shared("pyCGM/Movement_trial.c3d");
    let knee = ["vicon:RFE", "vicon:RTX", "plug-in-gait-knee"];
    let run = joints(&[&file], knee, "right", &out, &[]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(
            "Movement_trial.c3d: --distal vicon:RTX: marker \"RTXO\" is not in the trial (nearest: "
        ),
        "{stderr}"
    );
    assert!(stderr.contains("RTIO"), "{stderr}");
    // a segment text that does not parse is a usage error saying what was expected
    let bad = ["origin=RKNE,x=RANK", "vicon:RTI", "plug-in-gait-knee"];
    let run = joints(&[&file], bad, "right", &out, &[]);
    assert_eq!(run.status.code(), Some(2));
    assert_contains(&run.stderr, "expected HEAD-TAIL");
}

#[test]
fn a_bad_file_among_good_ones_does_not_stop_them() {
    let out = scratch("batch");
    let dir = scratch("batch-in");
    let bytes = std::fs::read(shared("pyCGM/Movement_trial.c3d")).unwrap();
    let half = dir.join("half.c3d");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    let (a, b) = (
        shared("pyCGM/Movement_trial.c3d"),
        shared("BTKData/FunctionalWalk.c3d"),
    );
    let run = knee(
        &[&a, &half, &b],
        "right",
        &out,
        &["--jobs", "2", "--no-figures"],
    );
    let stderr = text(&run.stderr);
    // the bad file's exit code (3, an unreadable input), its error once, then the summary
    assert_eq!(run.status.code(), Some(3), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(lines[0].contains("half.c3d: truncated C3D"), "{stderr}");
    assert_eq!(lines[1], "dualeuler: 1 of 3 files failed");
    assert_contains(&run.stdout, "2 of 3 files written, 1 failed");
    for stem in ["Movement_trial", "FunctionalWalk"] {
        let (_, rows) = read_csv(&out.join(format!("{stem}.plug-in-gait-knee.right.csv")));
        assert!(rows.len() > 300);
    }
    assert!(!out.join("half.plug-in-gait-knee.right.csv").exists());
}
