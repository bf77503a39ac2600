//! Figs. 5 and 6 of Ying & Kim (2002) as [`Figure`] descriptions of a [`StudyResult`]: the ZYX
//! dual Euler angles of the foot relative to the shank, three trials.

use dualeuler_studies::ankle::{AngleRow, StudyResult};

use super::description::{Dash, Figure, Legend, Line, Panel};

/// The six components of a row: rotations about z, y′, x″ (deg), then translations along
/// them (mm).
fn component(row: &AngleRow, k: usize) -> f64 {
    if k < 3 {
        row.angles_deg[k]
    } else {
        row.displacements_mm[k - 3]
    }
}

/// The y labels of Fig. 5, in component order: axis and unit, then the clinical name of the
/// positive direction (right leg).
const COMPONENT_LABELS: [&str; 6] = [
    "rotation about z (deg)\ndorsiflexion +",
    "rotation about y′ (deg)\ninversion +",
    "rotation about x″ (deg)\nexternal rotation +",
    "translation along z (mm)\nlateral shift +",
    "translation along y′ (mm)\nanterior drawer +",
    "translation along x″ (mm)\ndistraction +",
];

/// Trials are told apart by the stroke.
const TRIAL_DASHES: [Dash; 3] = [Dash::Solid, Dash::Dashed, Dash::Dotted];
/// Fig. 6 tells the components of a panel apart by colour (matplotlib's first three).
const COMPONENT_COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [255, 127, 14], [44, 160, 44]];
const BLACK: [u8; 3] = [0, 0, 0];

/// The x label of Fig. 6.
const ROTATION_Z: &str = "rotation about z (deg): plantarflexion − / dorsiflexion +";

fn trial_label(name: &str) -> String {
    name.replace("trial", "trial ")
}

fn dash(trial: usize) -> Dash {
    TRIAL_DASHES[trial % TRIAL_DASHES.len()]
}

/// `[lo, hi]` widened by 5 % of its width on each side (matplotlib's default margins);
/// `[−1, 1]` around a single value, `[0, 1]` without data.
fn padded([lo, hi]: [f64; 2]) -> [f64; 2] {
    if lo > hi {
        [0.0, 1.0]
    } else if lo == hi {
        [lo - 1.0, hi + 1.0]
    } else {
        let margin = 0.05 * (hi - lo);
        [lo - margin, hi + margin]
    }
}

/// The padded x and y ranges of `lines` together.
fn limits(lines: &[Line]) -> ([f64; 2], [f64; 2]) {
    let union = |axis: usize| {
        lines
            .iter()
            .map(|l| l.extent()[axis])
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], [a, b]| {
                [lo.min(a), hi.max(b)]
            })
    };
    (padded(union(0)), padded(union(1)))
}

/// Fig. 5: the six components against time in a 2 × 3 grid, rotations above, translations
/// below, the trials overlaid; the x axis is shared.
#[must_use]
pub fn fig5(result: &StudyResult) -> Figure {
    let lines = |k: usize| -> Vec<Line> {
        result
            .trials
            .iter()
            .enumerate()
            .map(|(i, t)| Line {
                label: trial_label(&t.name),
                points: t.rows.iter().map(|r| [r.time_s, component(r, k)]).collect(),
                colour: BLACK,
                dash: dash(i),
            })
            .collect()
    };
    let all: Vec<Vec<Line>> = (0..6).map(lines).collect();
    let (time, _) = limits(&all.concat());
    let panels = all
        .into_iter()
        .enumerate()
        .map(|(k, lines)| Panel {
            title: String::new(),
            xlabel: if k < 3 {
                String::new()
            } else {
                "time (s)".into()
            },
            ylabel: COMPONENT_LABELS[k].into(),
            xlim: time,
            ylim: limits(&lines).1,
            zero_line: false,
            legend: if k == 0 {
                Legend::UpperRight
            } else {
                Legend::None
            },
            lines,
        })
        .collect();
    Figure {
        title: "Fig. 5. Dual Euler angles of the foot relative to the shank during \
                dorsiflexion–plantarflexion (z, y′, x″)"
            .into(),
        width: 1320,
        height: 720,
        columns: 3,
        panels,
    }
}

/// Fig. 6: the other five components against the rotation about z, (a) the two rotations,
/// (b) the three translations; colour per component, stroke per trial, lines ordered
/// component by component, trials within.
#[must_use]
pub fn fig6(result: &StudyResult) -> Figure {
    let panel = |title: &str, ylabel: &str, series: &[(usize, &str)]| {
        let lines: Vec<Line> = series
            .iter()
            .enumerate()
            .flat_map(|(c, &(k, label))| {
                result.trials.iter().enumerate().map(move |(i, t)| Line {
                    label: format!("{label}, {}", trial_label(&t.name)),
                    points: t
                        .rows
                        .iter()
                        .map(|r| [component(r, 0), component(r, k)])
                        .collect(),
                    colour: COMPONENT_COLOURS[c],
                    dash: dash(i),
                })
            })
            .collect();
        let (xlim, ylim) = limits(&lines);
        Panel {
            title: title.into(),
            xlabel: ROTATION_Z.into(),
            ylabel: ylabel.into(),
            xlim,
            ylim,
            zero_line: true,
            legend: Legend::Below {
                columns: series.len(),
            },
            lines,
        }
    };
    Figure {
        title: "Fig. 6. Coupling with dorsiflexion–plantarflexion: the other five components \
                against the rotation about z"
            .into(),
        width: 1440,
        height: 660,
        columns: 2,
        panels: vec![
            panel(
                "(a) kinematic coupling of rotations",
                "rotation (deg)",
                &[(1, "about y′ (inversion +)"), (2, "about x″ (external +)")],
            ),
            panel(
                "(b) kinematic coupling of translations",
                "translation (mm)",
                &[
                    (3, "along z (lateral +)"),
                    (4, "along y′ (anterior +)"),
                    (5, "along x″ (distraction +)"),
                ],
            ),
        ],
    }
}
