//! Figs. 5 and 6 of the paper as PNG plots, drawn with matplotlib from the ankle-study CSV.
//!
//! [`write_ankle_outputs`] writes the table of [`StudyResult::to_csv`] first, then runs the
//! project's Python on the embedded plotting script [`PLOT_SCRIPT`] (`src/figures.py`):
//!
//! * `fig5_dual_euler_angles.png` — Fig. 5: six panels against time, the trials overlaid:
//!   rotations about z, y′, x″ (degrees; dorsiflexion, inversion, external rotation positive)
//!   above, translations along them (mm; lateral shift, anterior drawer, distraction) below;
//! * `fig6_coupling.png` — Fig. 6: the other five against the rotation about z, (a) the two
//!   rotations, (b) the three translations;
//! * `figures_summary.tsv` — what each panel shows, read back from the drawn axes (labels,
//!   limits, every line's point count and extent), parsed into [`PlotSummary`] so that tests
//!   check the plotted data and not only that files exist.
//!
//! Python is any interpreter with matplotlib (`scripts/venv.sh` prints one); without it the
//! CSV is still written and the error says so ([`FigureError::PythonNotFound`],
//! [`FigureError::MatplotlibMissing`]).

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

use dualeuler_studies::ankle::StudyResult;

/// The plotting script (`src/figures.py`).
pub const PLOT_SCRIPT: &str = include_str!("figures.py");
/// File name of the table.
pub const CSV_FILE: &str = "ankle_dual_euler.csv";
/// File name of Fig. 5.
pub const FIG5_FILE: &str = "fig5_dual_euler_angles.png";
/// File name of Fig. 6.
pub const FIG6_FILE: &str = "fig6_coupling.png";
/// File name of the plot summary.
pub const SUMMARY_FILE: &str = "figures_summary.tsv";

/// Why the outputs could not be written.
#[derive(Debug)]
pub enum FigureError {
    /// Writing or reading an output file.
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// The Python interpreter could not be started. The CSV was written.
    PythonNotFound {
        /// The interpreter asked for.
        python: PathBuf,
        /// The CSV written.
        csv: PathBuf,
        /// The error starting it.
        error: std::io::Error,
    },
    /// The interpreter has no matplotlib. The CSV was written.
    MatplotlibMissing {
        /// The interpreter.
        python: PathBuf,
        /// The CSV written.
        csv: PathBuf,
    },
    /// The plotting script failed. The CSV was written.
    PlotFailed {
        /// Its exit status, if it exited.
        status: Option<i32>,
        /// Its standard error.
        stderr: String,
        /// The CSV written.
        csv: PathBuf,
    },
    /// The plot summary is malformed (a bug in the script).
    BadSummary {
        /// 1-based line.
        line: usize,
    },
}

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, error } => write!(f, "{}: {error}", path.display()),
            Self::PythonNotFound { python, csv, error } => write!(
                f,
                "cannot run Python {}: {error} (the table {} was written; give --python, e.g. \
                 the one scripts/venv.sh prints)",
                python.display(),
                csv.display()
            ),
            Self::MatplotlibMissing { python, csv } => write!(
                f,
                "{} has no matplotlib (the table {} was written; scripts/venv.sh makes a Python \
                 with it)",
                python.display(),
                csv.display()
            ),
            Self::PlotFailed {
                status,
                stderr,
                csv,
            } => write!(
                f,
                "the plotting script failed (status {status:?}; the table {} was written): {}",
                csv.display(),
                stderr.trim()
            ),
            Self::BadSummary { line } => write!(f, "plot summary line {line} is malformed"),
        }
    }
}

impl std::error::Error for FigureError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { error, .. } | Self::PythonNotFound { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// One drawn line of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct PlottedLine {
    /// Its legend label.
    pub label: String,
    /// Number of points.
    pub points: usize,
    /// Extent of its x data.
    pub x: [f64; 2],
    /// Extent of its y data.
    pub y: [f64; 2],
}

/// One panel (matplotlib axes) of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// `fig5` or `fig6`.
    pub figure: String,
    /// Index in the figure (row-major).
    pub index: usize,
    /// x limits.
    pub xlim: [f64; 2],
    /// y limits.
    pub ylim: [f64; 2],
    /// x label.
    pub xlabel: String,
    /// y label.
    pub ylabel: String,
    /// Title.
    pub title: String,
    /// Its labelled lines.
    pub lines: Vec<PlottedLine>,
}

/// What the figures show, read back from matplotlib's axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotSummary {
    /// All panels of both figures.
    pub panels: Vec<Panel>,
}

impl PlotSummary {
    /// Parses the script's summary file (see `src/figures.py`).
    ///
    /// # Errors
    ///
    /// [`FigureError::BadSummary`].
    pub fn parse(text: &str) -> Result<Self, FigureError> {
        let mut panels: Vec<Panel> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let bad = || FigureError::BadSummary { line: i + 1 };
            let f: Vec<&str> = line.split('\t').collect();
            let num = |k: usize| -> Result<f64, FigureError> {
                f.get(k).and_then(|v| v.parse().ok()).ok_or_else(bad)
            };
            let text = |k: usize| f.get(k).map(|s| s.to_string()).ok_or_else(bad);
            let index: usize = f.get(2).and_then(|v| v.parse().ok()).ok_or_else(bad)?;
            match f.first() {
                Some(&"axes") if f.len() == 10 => panels.push(Panel {
                    figure: text(1)?,
                    index,
                    xlim: [num(3)?, num(4)?],
                    ylim: [num(5)?, num(6)?],
                    xlabel: text(7)?,
                    ylabel: text(8)?,
                    title: text(9)?,
                    lines: Vec::new(),
                }),
                Some(&"line") if f.len() == 9 => {
                    let points = f[3].parse().map_err(|_| bad())?;
                    let line = PlottedLine {
                        label: text(8)?,
                        points,
                        x: [num(4)?, num(5)?],
                        y: [num(6)?, num(7)?],
                    };
                    match panels.last_mut() {
                        Some(p) if p.figure == f[1] && p.index == index => p.lines.push(line),
                        _ => return Err(bad()),
                    }
                }
                _ => return Err(bad()),
            }
        }
        Ok(Self { panels })
    }

    /// The panels of one figure (`fig5` or `fig6`), in order.
    #[must_use]
    pub fn figure(&self, name: &str) -> Vec<&Panel> {
        self.panels.iter().filter(|p| p.figure == name).collect()
    }
}

/// The files written by [`write_ankle_outputs`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnkleOutputs {
    /// The table.
    pub csv: PathBuf,
    /// Fig. 5.
    pub fig5: PathBuf,
    /// Fig. 6.
    pub fig6: PathBuf,
    /// What the figures show.
    pub summary: PlotSummary,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FigureError + '_ {
    move |error| FigureError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// Writes the CSV of `result` into `out_dir` (created if missing), then Figs. 5 and 6 with
/// `python` (e.g. `python3`, or the interpreter `scripts/venv.sh` prints).
///
/// # Errors
///
/// [`FigureError`]; in every case but [`FigureError::Io`] on the CSV, the CSV was written.
pub fn write_ankle_outputs(
    result: &StudyResult,
    out_dir: &Path,
    python: &Path,
) -> Result<AnkleOutputs, FigureError> {
    std::fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let csv = out_dir.join(CSV_FILE);
    std::fs::write(&csv, result.to_csv()).map_err(io(&csv))?;
    let (fig5, fig6, summary) = (
        out_dir.join(FIG5_FILE),
        out_dir.join(FIG6_FILE),
        out_dir.join(SUMMARY_FILE),
    );
    let output = Command::new(python)
        .arg("-c")
        .arg(PLOT_SCRIPT)
        .args([&csv, &fig5, &fig6, &summary])
        .output()
        .map_err(|error| FigureError::PythonNotFound {
            python: python.to_path_buf(),
            csv: csv.clone(),
            error,
        })?;
    match output.status.code() {
        Some(0) => {}
        Some(3) => {
            return Err(FigureError::MatplotlibMissing {
                python: python.to_path_buf(),
                csv,
            });
        }
        status => {
            return Err(FigureError::PlotFailed {
                status,
                stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
                csv,
            });
        }
    }
    let text = std::fs::read_to_string(&summary).map_err(io(&summary))?;
    Ok(AnkleOutputs {
        csv,
        fig5,
        fig6,
        summary: PlotSummary::parse(&text)?,
    })
}
