//! The foot relative to the shank on small committed files (written by
//! tools/make_marker_fixtures.py with ezc3d, scripted truth) and on the real third-party trials
//! in ../shared/data (rigid clusters, Vicon's own ankle angles). The readers: tests/trial.rs.

mod support;

use support::files::{fixture, load, shared};

use dualeuler::anatomy::Side;
use dualeuler::estimator::Estimator;
use dualeuler::markers::{
    MarkerError, RelativeMotion, RelativeOptions, RelativeRow, SegmentFrame, foot_relative_to_shank,
};
use dualeuler::trial::{Trial, TrialError};

const TINY_LABELS: [&str; 8] = ["MM", "LM", "HF", "TT", "FT1", "FT2", "FT3", "FT4"];

fn truth() -> Vec<[f64; 6]> {
    std::fs::read_to_string(fixture("truth.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            std::array::from_fn(|i| v[i])
        })
        .collect()
}

fn tiny_motion(trial: &Trial) -> RelativeMotion {
    let options = RelativeOptions {
        reference_frame: None,
        frame: SegmentFrame::Landmarks {
            labels: ["MM", "LM", "HF", "TT"].map(String::from),
            side: Side::Right,
        },
        estimator: Estimator::default(),
    };
    foot_relative_to_shank(trial, &TINY_LABELS[..4], &TINY_LABELS[4..], &options).unwrap()
}

#[test]
fn foot_relative_to_shank_recovers_the_scripted_dual_euler_angles_with_gaps() {
    let truth = truth();
    for file in ["tiny.c3d", "tiny.trc", "tiny.csv"] {
        let motion = tiny_motion(&load(&fixture(file)));
        assert_eq!(motion.reference_frame, 0);
        assert_eq!(motion.rows.len(), truth.len());
        for (r, t) in motion.rows.iter().zip(&truth) {
            if r.frame == 30 {
                // two foot markers missing: invalid, NaN, never a guess
                assert!(!r.valid);
                assert!(
                    r.angles_deg
                        .iter()
                        .chain(&r.displacements_mm)
                        .all(|v| v.is_nan())
                );
                continue;
            }
            assert!(r.valid, "{file} frame {}", r.frame);
            for i in 0..3 {
                assert!(
                    (r.angles_deg[i] - t[i]).abs() < 1e-4,
                    "{file} frame {} angle {i}",
                    r.frame
                );
                assert!(
                    (r.displacements_mm[i] - t[i + 3]).abs() < 5e-3,
                    "{file} frame {} translation {i}: {} vs {}",
                    r.frame,
                    r.displacements_mm[i],
                    t[i + 3]
                );
            }
            assert!(r.foot_rms_mm < 5e-3 && r.shank_rms_mm < 5e-3);
        }
        let csv = motion.to_csv();
        assert!(
            csv.lines().nth(31).unwrap().starts_with("30,0.30000,0,NaN"),
            "{csv}"
        );
    }
}

#[test]
fn bad_segment_input_is_a_typed_error() {
    let trial = load(&fixture("tiny.csv"));
    let options = RelativeOptions {
        reference_frame: Some(30),
        frame: SegmentFrame::LabAxes {
            origin: vec!["LM".into()],
        },
        estimator: Estimator::default(),
    };
    let run = |shank: &[&str], foot: &[&str], o: &RelativeOptions| {
        foot_relative_to_shank(&trial, shank, foot, o)
    };
    assert!(matches!(
        run(&TINY_LABELS[..4], &TINY_LABELS[4..], &options),
        Err(MarkerError::NoReferenceFrame)
    ));
    let far = RelativeOptions {
        reference_frame: Some(99),
        ..options.clone()
    };
    assert!(matches!(
        run(&TINY_LABELS[..4], &TINY_LABELS[4..], &far),
        Err(MarkerError::ReferenceOutOfRange {
            frame: 99,
            frames: 40
        })
    ));
    let first = RelativeOptions {
        reference_frame: None,
        ..options
    };
    assert!(matches!(
        run(&["MM", "LM"], &TINY_LABELS[4..], &first),
        Err(MarkerError::TooFewMarkers { .. })
    ));
    assert!(
        matches!(run(&TINY_LABELS[..4], &["FT1", "FT2", "FT5"], &first),
            Err(MarkerError::Label(TrialError::UnknownLabel { label, nearest }))
                if label == "FT5" && nearest.len() == 3 && nearest.iter().all(|n| n.starts_with("FT")))
    );
}

/// max − min of the first angle (°) over `rows`; NaN angles are passed over, as by `f64::max`.
fn first_angle_range_deg<'a>(rows: impl IntoIterator<Item = &'a RelativeRow>) -> f64 {
    let (min, max) = rows
        .into_iter()
        .map(|r| r.angles_deg[0])
        .fold((f64::MAX, f64::MIN), |(min, max), z| {
            (min.min(z), max.max(z))
        });
    max - min
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn functional_walk_cluster_is_rigid_and_our_dorsiflexion_follows_vicons() {
    let trial = load(&shared("BTKData/FunctionalWalk.c3d"));
    assert!((trial.rate_hz - 120.0).abs() < 1e-6);
    assert_eq!(trial.frames(), 438);
    let shank = ["LT01", "LT02", "LT03", "LT04", "LT05"];
    let foot = ["LHEE", "LTOE", "LANK"];
    // Vicon's own tibia frame (virtual points LTIO origin, LTIA anterior, LTIP proximal) at
    // the reference frame: X anterior, Y proximal, Z = X × Y medio-lateral
    let options = RelativeOptions {
        reference_frame: None,
        frame: SegmentFrame::Axes {
            origin: "LTIO".into(),
            x: "LTIA".into(),
            y: "LTIP".into(),
        },
        estimator: Estimator::default(),
    };
    let m = foot_relative_to_shank(&trial, &shank, &foot, &options).unwrap();
    let valid: Vec<_> = m.rows.iter().filter(|r| r.valid).collect();
    let rms = median(valid.iter().map(|r| r.shank_rms_mm).collect());
    eprintln!(
        "FunctionalWalk: {} of {} frames valid, LT01-05 median fit rms {rms:.2} mm",
        valid.len(),
        m.rows.len()
    );
    assert!(valid.len() > 300);
    assert!((0.3..3.0).contains(&rms), "{rms}");
    // Vicon's own left ankle angles (Plug-in Gait, stored as the point LAnkleAngles, x =
    // dorsiflexion) follow the same sagittal motion; the frames and sequences differ, so
    // compare the shape (correlation) of the changes, not the values
    let vicon = trial.index("LAnkleAngles").expect("LAnkleAngles");
    let pairs: Vec<(f64, f64)> = valid
        .iter()
        .map(|r| (r.angles_deg[0], trial.point(r.frame, vicon)[0]))
        .filter(|(_, v)| v.is_finite())
        .collect();
    let n = pairs.len() as f64;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    let corr = cov / (va * vb).sqrt();
    eprintln!(
        "FunctionalWalk: correlation of our θz with Vicon's LAnkleAngles x: {corr:.3} over {n} frames"
    );
    assert!(corr.abs() > 0.9, "{corr}");
}

#[test]
fn eb015pr_shank_and_foot_triads() {
    let trial = load(&shared("c3d.org/Eb015pr.c3d"));
    assert!((trial.rate_hz - 50.0).abs() < 1e-6);
    assert_eq!((trial.frames(), trial.labels.len()), (450, 26));
    let options = RelativeOptions {
        reference_frame: None,
        frame: SegmentFrame::LabAxes {
            origin: vec!["RFT1".into(), "RFT2".into(), "RFT3".into()],
        },
        estimator: Estimator::default(),
    };
    let m = foot_relative_to_shank(
        &trial,
        &["RSK1", "RSK2", "RSK3", "RSK4"],
        &["RFT1", "RFT2", "RFT3"],
        &options,
    )
    .unwrap();
    let valid: Vec<_> = m.rows.iter().filter(|r| r.valid).collect();
    let shank_rms = median(valid.iter().map(|r| r.shank_rms_mm).collect());
    let foot_rms = median(valid.iter().map(|r| r.foot_rms_mm).collect());
    let range = first_angle_range_deg(valid.iter().copied());
    eprintln!(
        "Eb015pr: {} of {} frames valid, median rms RSK {shank_rms:.2} mm, RFT {foot_rms:.2} mm, θz range {range:.1}°",
        valid.len(),
        m.rows.len()
    );
    assert!(valid.len() > 200);
    // RSK has real skin artefact (distance SD up to 8.6 mm), the foot triad is rigid to ~2 mm
    assert!(shank_rms < 10.0 && foot_rms < 3.0);
    assert!((10.0..90.0).contains(&range), "{range}");
}

#[test]
fn qualisys_isb_landmarks_give_a_right_shank_frame() {
    let trial = load(&shared("ezc3d-testFiles/Qualisys.c3d"));
    assert!((trial.rate_hz - 200.0).abs() < 1e-6);
    // MM = TAM, LM = FAL, HF = FAX, TT = TTC (Section 3.3 with ISB names)
    let shank = ["R_TAM", "R_FAL", "R_FAX", "R_TTC"];
    let options = RelativeOptions {
        reference_frame: None,
        frame: SegmentFrame::Landmarks {
            labels: shank.map(String::from),
            side: Side::Right,
        },
        estimator: Estimator::default(),
    };
    let m = foot_relative_to_shank(&trial, &shank, &["R_FCC", "R_FM1", "R_FM5"], &options).unwrap();
    // the side check of the shank frame passed (TT anterior of the malleoli–fibula plane);
    // the left leg's landmarks are refused as a right leg
    let left = RelativeOptions {
        frame: SegmentFrame::Landmarks {
            labels: ["L_TAM", "L_FAL", "L_FAX", "L_TTC"].map(String::from),
            side: Side::Right,
        },
        ..options.clone()
    };
    assert!(matches!(
        foot_relative_to_shank(
            &trial,
            &["L_TAM", "L_FAL", "L_FAX", "L_TTC"],
            &["L_FCC", "L_FM1", "L_FM5"],
            &left
        ),
        Err(MarkerError::Anatomy(_))
    ));
    let valid: Vec<_> = m.rows.iter().filter(|r| r.valid).collect();
    let range = first_angle_range_deg(valid.iter().copied());
    eprintln!(
        "Qualisys: {} of {} frames valid (reference {}), θz range {range:.1}°, median shank rms {:.2} mm",
        valid.len(),
        m.rows.len(),
        m.reference_frame,
        median(valid.iter().map(|r| r.shank_rms_mm).collect())
    );
    assert!(
        valid.len() > 100 && (10.0..90.0).contains(&range),
        "{range}"
    );
}

#[test]
fn opensim_trcs_read_and_give_rigid_shank_clusters() {
    for (file, shank, foot, frames, rate) in [
        (
            "opensim-core/subject01_walk1_marker_trajectories.trc",
            vec!["R.Shank.Upper", "R.Shank.Front", "R.Shank.Rear"],
            vec!["R.Heel", "R.Midfoot.Sup", "R.Midfoot.Lat", "R.Toe.Tip"],
            151,
            60.0,
        ),
        (
            "opensim-core/markers_walk.trc",
            vec!["R.SH1", "R.SH2", "R.SH3", "R.SH4"],
            vec!["R.Heel", "R.MT5", "R.Toe"],
            238,
            100.0,
        ),
    ] {
        let trial = load(&shared(file));
        assert_eq!(trial.frames(), frames, "{file}");
        assert!((trial.rate_hz - rate).abs() < 1e-9);
        assert!(
            trial.points.iter().all(|p| p.iter().all(|c| c.is_finite())),
            "{file}: no gaps"
        );
        let options = RelativeOptions {
            reference_frame: None,
            frame: SegmentFrame::LabAxes {
                origin: foot.iter().map(|s| s.to_string()).collect(),
            },
            estimator: Estimator::default(),
        };
        let m = foot_relative_to_shank(&trial, &shank, &foot, &options).unwrap();
        assert!(m.rows.iter().all(|r| r.valid));
        let rms = median(m.rows.iter().map(|r| r.shank_rms_mm).collect());
        let range = first_angle_range_deg(&m.rows);
        eprintln!("{file}: median shank fit rms {rms:.2} mm, θz range {range:.1}°");
        assert!(rms < 2.0, "{file}: {rms}");
        assert!((5.0..90.0).contains(&range), "{file}: {range}");
    }
}
