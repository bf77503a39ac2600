//! Figs. 5 and 6 of the ankle study and the `ankle` command: the PNGs, the CSV, and what each
//! panel plots against the study's data.

use std::path::{Path, PathBuf};

use dualeuler_cli::figures::{FigureError, write_ankle_outputs};
use dualeuler_studies::ankle::{AnkleOptions, StudyData, run_study};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dualeuler-figures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The project's Python with matplotlib: `DUALEULER_PYTHON`, else the one `scripts/venv.sh`
/// makes (and reuses).
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("DUALEULER_PYTHON") {
        return p.into();
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::process::Command::new("bash")
        .arg(root.join("scripts/venv.sh"))
        .output()
        .expect("scripts/venv.sh runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8(out.stdout).unwrap().trim())
}

#[test]
fn figures_show_the_study_data() {
    let result = run_study(&StudyData::embedded().unwrap(), &AnkleOptions::default()).unwrap();
    let dir = scratch("figures");
    let out = write_ankle_outputs(&result, &dir, &python()).unwrap();
    for png in [&out.fig5, &out.fig6] {
        let bytes = std::fs::read(png).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000,
            "{}",
            png.display()
        );
    }
    assert_eq!(std::fs::read_to_string(&out.csv).unwrap(), result.to_csv());
    let extent = |t: &dualeuler_studies::ankle::TrialAngles,
                  f: &dyn Fn(&dualeuler_studies::ankle::AngleRow) -> f64| {
        let v: Vec<f64> = t.rows.iter().map(f).collect();
        [
            v.iter().cloned().fold(f64::MAX, f64::min),
            v.iter().cloned().fold(f64::MIN, f64::max),
        ]
    };
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4;
    let component = |k: usize| -> Box<dyn Fn(&dualeuler_studies::ankle::AngleRow) -> f64> {
        Box::new(move |r| {
            if k < 3 {
                r.angles_deg[k]
            } else {
                r.displacements_mm[k - 3]
            }
        })
    };
    // Fig. 5: six panels, each with the three trials against time, inside the axes limits
    let fig5 = out.summary.figure("fig5");
    assert_eq!(fig5.len(), 6);
    for (k, panel) in fig5.iter().enumerate() {
        assert_eq!(panel.lines.len(), 3, "fig5 panel {k}");
        let unit = if k < 3 { "(deg)" } else { "(mm)" };
        assert!(panel.ylabel.contains(unit), "{}", panel.ylabel);
        for (line, trial) in panel.lines.iter().zip(&result.trials) {
            assert_eq!(line.points, trial.rows.len());
            assert!(close(line.x, extent(trial, &|r| r.time_s)));
            assert!(
                close(line.y, extent(trial, &*component(k))),
                "fig5 panel {k}"
            );
            assert!(panel.ylim[0] <= line.y[0] && line.y[1] <= panel.ylim[1]);
        }
    }
    assert!(fig5[3].xlabel.contains("time (s)"));
    // Fig. 6: (a) two rotations, (b) three translations, per trial, against θz
    let fig6 = out.summary.figure("fig6");
    assert_eq!(fig6.len(), 2);
    assert_eq!(fig6[0].lines.len(), 2 * 3);
    assert_eq!(fig6[1].lines.len(), 3 * 3);
    for (panel, first) in [(fig6[0], 1), (fig6[1], 3)] {
        assert!(panel.xlabel.contains("rotation about z"));
        for (i, line) in panel.lines.iter().enumerate() {
            let trial = &result.trials[i % 3];
            assert!(close(line.x, extent(trial, &|r| r.angles_deg[0])));
            assert!(
                close(line.y, extent(trial, &*component(first + i / 3))),
                "{}",
                line.label
            );
        }
    }
    // the coupling is visible: eversion to about −4.8°, external rotation to about +7°
    assert!(fig6[0].lines[0].y[0] < -4.0 && fig6[0].lines[3].y[1] > 6.0);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn missing_python_is_a_typed_error_and_the_csv_is_still_written() {
    let result = run_study(&StudyData::embedded().unwrap(), &AnkleOptions::default()).unwrap();
    let dir = scratch("nopython");
    match write_ankle_outputs(&result, &dir, Path::new("/nonexistent/python3")) {
        Err(FigureError::PythonNotFound { csv, .. }) => {
            assert_eq!(std::fs::read_to_string(csv).unwrap(), result.to_csv());
        }
        other => panic!("{other:?}"),
    }
    // a Python without matplotlib: a stub interpreter whose import fails
    let stub = dir.join("python-without-matplotlib");
    std::fs::write(
        &stub,
        "#!/bin/sh\necho 'matplotlib is not available' >&2\nexit 3\n",
    )
    .unwrap();
    std::process::Command::new("chmod")
        .arg("+x")
        .arg(&stub)
        .status()
        .unwrap();
    assert!(matches!(
        write_ankle_outputs(&result, &dir, &stub),
        Err(FigureError::MatplotlibMissing { .. })
    ));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ankle_command_writes_the_csv_and_both_figures() {
    use clap::Parser;
    let dir = scratch("cli");
    let python = python();
    let cli = dualeuler_cli::cli::Cli::parse_from([
        "dualeuler",
        "ankle",
        "--out",
        dir.to_str().unwrap(),
        "--python",
        python.to_str().unwrap(),
    ]);
    dualeuler_cli::cli::run(cli).unwrap();
    let result = run_study(&StudyData::embedded().unwrap(), &AnkleOptions::default()).unwrap();
    let csv = std::fs::read_to_string(dir.join(dualeuler_cli::figures::CSV_FILE)).unwrap();
    assert_eq!(csv, result.to_csv());
    for png in [
        dualeuler_cli::figures::FIG5_FILE,
        dualeuler_cli::figures::FIG6_FILE,
    ] {
        assert!(
            std::fs::read(dir.join(png))
                .unwrap()
                .starts_with(b"\x89PNG")
        );
    }
    // without Python: the figures error has its exit code, the CSV is there
    let cli = dualeuler_cli::cli::Cli::parse_from([
        "dualeuler",
        "ankle",
        "--out",
        dir.to_str().unwrap(),
        "--python",
        "/nonexistent/python3",
    ]);
    std::fs::remove_file(dir.join(dualeuler_cli::figures::CSV_FILE)).unwrap();
    let e = dualeuler_cli::cli::run(cli).unwrap_err();
    assert_eq!(e.exit_code(), 6, "{e}");
    assert!(dir.join(dualeuler_cli::figures::CSV_FILE).exists());
    std::fs::remove_dir_all(dir).unwrap();
}
