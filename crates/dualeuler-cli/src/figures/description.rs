//! What a figure shows, as plain data: panels with their labels, limits and lines. The paper's
//! figures are built as this description ([`super::paper`]) and drawn from it
//! ([`super::render`]), so tests check what is plotted without reading pixels.

/// A figure: a title above panels laid out row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The title above the panels.
    pub title: String,
    /// Width of the PNG, pixels.
    pub width: u32,
    /// Height of the PNG, pixels.
    pub height: u32,
    /// Panels per row.
    pub columns: usize,
    /// The panels, row-major.
    pub panels: Vec<Panel>,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The title above the axes (may be empty).
    pub title: String,
    /// The x-axis label (empty for the upper rows of a shared x axis).
    pub xlabel: String,
    /// The y-axis label; lines separated by `\n`.
    pub ylabel: String,
    /// The x range shown.
    pub xlim: [f64; 2],
    /// The y range shown.
    pub ylim: [f64; 2],
    /// A thin horizontal line at y = 0.
    pub zero_line: bool,
    /// Where the lines' legend goes.
    pub legend: Legend,
    /// The data.
    pub lines: Vec<Line>,
}

/// Placement of a panel's legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// No legend.
    None,
    /// Inside the axes, in the upper right corner.
    UpperRight,
    /// Below the axes, in this many columns filled column by column.
    Below {
        /// Number of columns.
        columns: usize,
    },
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// Continuous.
    Solid,
    /// Long dashes.
    Dashed,
    /// Dots.
    Dotted,
}

/// One polyline with its legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Its legend label.
    pub label: String,
    /// The points `[x, y]`, in drawing order; non-finite points break the line.
    pub points: Vec<[f64; 2]>,
    /// Colour, RGB.
    pub colour: [u8; 3],
    /// Stroke.
    pub dash: Dash,
}

impl Line {
    /// The smallest and largest finite x and y, `[[x_min, x_max], [y_min, y_max]]`
    /// (`[[∞, −∞], [∞, −∞]]` without finite points).
    #[must_use]
    pub fn extent(&self) -> [[f64; 2]; 2] {
        let mut extent = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
        for p in self
            .points
            .iter()
            .filter(|p| p.iter().all(|v| v.is_finite()))
        {
            for (range, v) in extent.iter_mut().zip(p) {
                *range = [range[0].min(*v), range[1].max(*v)];
            }
        }
        extent
    }
}
