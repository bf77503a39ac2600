//! Figs. 5 and 6 of the ankle study and the `ankle` command: what each panel plots against
//! the study's data, the PNGs, the CSV, and an unwritable output.

use std::path::{Path, PathBuf};

use dualeuler_cli::figures::{
    self, CSV_FILE, FIG5_FILE, FIG6_FILE, FigureError, Line, fig5, fig6, write_ankle_outputs,
};
use dualeuler_studies::ankle::{
    AngleRow, AnkleOptions, StudyData, StudyResult, TrialAngles, run_study,
};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dualeuler-figures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn study() -> StudyResult {
    run_study(&StudyData::embedded().unwrap(), &AnkleOptions::default()).unwrap()
}

/// Extent of one quantity over a trial, from the study's rows.
fn extent(t: &TrialAngles, f: &dyn Fn(&AngleRow) -> f64) -> [f64; 2] {
    let v: Vec<f64> = t.rows.iter().map(f).collect();
    [
        v.iter().cloned().fold(f64::MAX, f64::min),
        v.iter().cloned().fold(f64::MIN, f64::max),
    ]
}

/// Extent of a line's x (axis 0) or y (axis 1), from its points.
fn line_extent(line: &Line, axis: usize) -> [f64; 2] {
    let v: Vec<f64> = line.points.iter().map(|p| p[axis]).collect();
    [
        v.iter().cloned().fold(f64::MAX, f64::min),
        v.iter().cloned().fold(f64::MIN, f64::max),
    ]
}

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4
}

fn component(k: usize) -> Box<dyn Fn(&AngleRow) -> f64> {
    Box::new(move |r| {
        if k < 3 {
            r.angles_deg[k]
        } else {
            r.displacements_mm[k - 3]
        }
    })
}

fn inside(range: [f64; 2], lim: [f64; 2]) -> bool {
    lim[0] <= range[0] && range[1] <= lim[1]
}

#[test]
fn fig5_shows_the_six_components_of_every_trial_against_time() {
    let result = study();
    let fig = fig5(&result);
    assert_eq!(fig.panels.len(), 6);
    assert_eq!(fig.columns, 3);
    for (k, panel) in fig.panels.iter().enumerate() {
        assert_eq!(panel.lines.len(), 3, "fig5 panel {k}");
        let unit = if k < 3 { "(deg)" } else { "(mm)" };
        assert!(panel.ylabel.contains(unit), "{}", panel.ylabel);
        for (line, trial) in panel.lines.iter().zip(&result.trials) {
            assert_eq!(line.points.len(), trial.rows.len());
            assert!(close(line_extent(line, 0), extent(trial, &|r| r.time_s)));
            assert!(
                close(line_extent(line, 1), extent(trial, &*component(k))),
                "fig5 panel {k}"
            );
            assert!(inside(line_extent(line, 0), panel.xlim));
            assert!(inside(line_extent(line, 1), panel.ylim));
            assert_eq!(line.label, trial.name.replace("trial", "trial "));
        }
    }
    for (k, clinical) in [
        "dorsiflexion +",
        "inversion +",
        "external rotation +",
        "lateral shift +",
        "anterior drawer +",
        "distraction +",
    ]
    .iter()
    .enumerate()
    {
        assert!(
            fig.panels[k].ylabel.contains(clinical),
            "{}",
            fig.panels[k].ylabel
        );
    }
    assert!(fig.panels[0].ylabel.contains("about z"));
    assert!(fig.panels[4].ylabel.contains("along y′"));
    assert!(fig.panels[3].xlabel.contains("time (s)"));
    // the x axis is shared: one range, labelled on the lower row only
    assert!(fig.panels.iter().all(|p| p.xlim == fig.panels[0].xlim));
    assert!(fig.panels[..3].iter().all(|p| p.xlabel.is_empty()));
    assert!(
        fig.panels[3..]
            .iter()
            .all(|p| p.xlabel.contains("time (s)"))
    );
}

#[test]
fn fig6_shows_the_coupling_with_the_rotation_about_z() {
    let result = study();
    let fig = fig6(&result);
    // (a) two rotations, (b) three translations, per trial, against θz
    assert_eq!(fig.panels.len(), 2);
    assert_eq!(fig.panels[0].lines.len(), 2 * 3);
    assert_eq!(fig.panels[1].lines.len(), 3 * 3);
    assert!(fig.panels[0].ylabel.contains("(deg)") && fig.panels[1].ylabel.contains("(mm)"));
    assert!(fig.panels[0].title.starts_with("(a)") && fig.panels[1].title.starts_with("(b)"));
    for (panel, first) in [(&fig.panels[0], 1), (&fig.panels[1], 3)] {
        assert!(panel.xlabel.contains("rotation about z"));
        for (i, line) in panel.lines.iter().enumerate() {
            let trial = &result.trials[i % 3];
            assert_eq!(line.points.len(), trial.rows.len());
            assert!(close(
                line_extent(line, 0),
                extent(trial, &|r| r.angles_deg[0])
            ));
            assert!(
                close(
                    line_extent(line, 1),
                    extent(trial, &*component(first + i / 3))
                ),
                "{}",
                line.label
            );
            assert!(inside(line_extent(line, 0), panel.xlim));
            assert!(inside(line_extent(line, 1), panel.ylim));
            assert!(line.label.ends_with(&trial.name.replace("trial", "trial ")));
        }
    }
    // the coupling is visible: eversion to about −4.8°, external rotation to about +7°
    assert!(line_extent(&fig.panels[0].lines[0], 1)[0] < -4.0);
    assert!(line_extent(&fig.panels[0].lines[3], 1)[1] > 6.0);
}

/// Width, height and the decoded RGB(A) pixels of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>, usize) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 20_000,
        "{}",
        path.display()
    );
    // IHDR is the first chunk: length, "IHDR", width and height big-endian
    assert_eq!(&bytes[12..16], b"IHDR");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (width, height));
    (width, height, pixels, info.color_type.samples())
}

/// Not blank: mostly white paper, with dark ink (text, black lines) and coloured lines.
fn assert_drawn(path: &Path, width: u32, height: u32, coloured: bool) {
    let (w, h, pixels, samples) = decode(path);
    assert_eq!((w, h), (width, height), "{}", path.display());
    let rgb: Vec<&[u8]> = pixels.chunks(samples).map(|p| &p[..3]).collect();
    assert_eq!(rgb.len(), (w * h) as usize);
    let count = |f: &dyn Fn(&[u8]) -> bool| rgb.iter().filter(|p| f(p)).count();
    let white = count(&|p| p.iter().all(|&c| c == 255));
    let dark = count(&|p| p.iter().all(|&c| c < 80));
    let blue = count(&|p| p[2] > 150 && p[0] < 80);
    let orange = count(&|p| p[0] > 200 && p[2] < 60);
    let n = rgb.len();
    assert!(white > n / 2, "{}: {white} white of {n}", path.display());
    assert!(dark > n / 200, "{}: {dark} dark of {n}", path.display());
    if coloured {
        assert!(
            blue > 500 && orange > 500,
            "{}: blue {blue}, orange {orange}",
            path.display()
        );
    }
}

#[test]
fn write_ankle_outputs_writes_the_csv_and_both_pngs() {
    let result = study();
    let dir = scratch("outputs");
    let out = write_ankle_outputs(&result, &dir).unwrap();
    assert_eq!(
        (out.csv.clone(), out.fig5.clone(), out.fig6.clone()),
        (dir.join(CSV_FILE), dir.join(FIG5_FILE), dir.join(FIG6_FILE))
    );
    assert_eq!(std::fs::read_to_string(&out.csv).unwrap(), result.to_csv());
    let (f5, f6) = (fig5(&result), fig6(&result));
    assert_drawn(&out.fig5, f5.width, f5.height, false);
    assert_drawn(&out.fig6, f6.width, f6.height, true);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_unwritable_output_is_a_typed_error_and_earlier_files_are_intact() {
    let result = study();
    let dir = scratch("unwritable");
    // the output directory cannot be created: its parent is a file (even root cannot)
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    match write_ankle_outputs(&result, &file.join("out")) {
        Err(FigureError::Io { path, .. }) => assert_eq!(path, file.join("out")),
        other => panic!("{other:?}"),
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a directory");
    // Fig. 6 cannot be written (a directory is in its place): the CSV and Fig. 5 are there
    let out = dir.join("out");
    std::fs::create_dir_all(out.join(FIG6_FILE)).unwrap();
    match write_ankle_outputs(&result, &out) {
        Err(FigureError::Io { path, .. }) => assert_eq!(path, out.join(FIG6_FILE)),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        std::fs::read_to_string(out.join(CSV_FILE)).unwrap(),
        result.to_csv()
    );
    let f5 = fig5(&result);
    assert_drawn(&out.join(FIG5_FILE), f5.width, f5.height, false);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn ankle_command_writes_the_csv_and_both_figures() {
    use clap::Parser;
    let dir = scratch("cli");
    let cli =
        dualeuler_cli::cli::Cli::parse_from(["dualeuler", "ankle", "--out", dir.to_str().unwrap()]);
    dualeuler_cli::cli::run(cli).unwrap();
    let result = study();
    let csv = std::fs::read_to_string(dir.join(CSV_FILE)).unwrap();
    assert_eq!(csv, result.to_csv());
    assert_drawn(
        &dir.join(FIG5_FILE),
        fig5(&result).width,
        fig5(&result).height,
        false,
    );
    assert_drawn(
        &dir.join(FIG6_FILE),
        fig6(&result).width,
        fig6(&result).height,
        true,
    );
    // a figure that cannot be written: the figures error has its exit code, the CSV is there
    std::fs::remove_file(dir.join(CSV_FILE)).unwrap();
    std::fs::remove_file(dir.join(FIG5_FILE)).unwrap();
    std::fs::create_dir(dir.join(FIG5_FILE)).unwrap();
    let cli =
        dualeuler_cli::cli::Cli::parse_from(["dualeuler", "ankle", "--out", dir.to_str().unwrap()]);
    let e = dualeuler_cli::cli::run(cli).unwrap_err();
    assert_eq!(e.exit_code(), 6, "{e}");
    assert!(matches!(
        e,
        dualeuler_cli::cli::CliError::Figures(figures::FigureError::Io { .. })
    ));
    assert_eq!(
        std::fs::read_to_string(dir.join(CSV_FILE)).unwrap(),
        result.to_csv()
    );
    std::fs::remove_dir_all(dir).unwrap();
}
