//! The fit golden files (`tests/data/fit/`, written by `tools/golden_fit.py` with numpy's SVD
//! and scipy's SLSQP), read by the core's closed-form tests and the root package's SQP tests.
//!
//! Each data set is two CSV tables: one row of expected numbers per frame, and the frame's
//! marker rows (first column the frame's id, then the marker's index, its reference point,
//! its current point, and any further columns).

use nalgebra::Vector3;

/// One golden frame: its row of the expected table and its marker rows.
pub struct GoldenFrame {
    /// The row of the expected table (first column the frame's id).
    pub expected: Vec<f64>,
    /// The frame's rows of the marker table, in file order.
    pub markers: Vec<Vec<f64>>,
}

impl GoldenFrame {
    /// The reference points (columns 2–4 of the marker rows).
    pub fn reference(&self) -> Vec<Vector3<f64>> {
        self.points(2)
    }

    /// The current points (columns 5–7 of the marker rows).
    pub fn current(&self) -> Vec<Vector3<f64>> {
        self.points(5)
    }

    fn points(&self, first: usize) -> Vec<Vector3<f64>> {
        self.markers
            .iter()
            .map(|m| Vector3::from_column_slice(&m[first..first + 3]))
            .collect()
    }
}

/// The closed-form fit's frames (numpy's SVD answers).
pub fn closed_form() -> Vec<GoldenFrame> {
    frames(
        include_str!("../data/fit/closed_form_markers.csv"),
        include_str!("../data/fit/closed_form_expected.csv"),
    )
}

/// The SQP's frames (scipy's SLSQP answers).
pub fn sqp() -> Vec<GoldenFrame> {
    frames(
        include_str!("../data/fit/sqp_markers.csv"),
        include_str!("../data/fit/sqp_expected.csv"),
    )
}

fn frames(markers: &str, expected: &str) -> Vec<GoldenFrame> {
    let markers = rows(markers);
    rows(expected)
        .into_iter()
        .map(|expected| GoldenFrame {
            markers: markers
                .iter()
                .filter(|m| m[0] == expected[0])
                .cloned()
                .collect(),
            expected,
        })
        .collect()
}

/// A table's numbers, comment (`#`) and blank lines skipped.
fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|x| x.trim().parse().expect("number"))
                .collect()
        })
        .collect()
}
