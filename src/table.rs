//! What every CSV table of dual Euler angles shares (the marker trials', the ankle and gimbal
//! studies'): the table's lines, and one row's three angles and three translations, in the
//! sequence's order.

/// A CSV table: the `header` line, then one line per row.
///
/// # Examples
/// ```
/// use dualeuler::table::csv_table;
///
/// assert_eq!(csv_table("a,b", ["1,2".to_owned(), "3,4".to_owned()]), "a,b\n1,2\n3,4\n");
/// ```
#[must_use]
pub fn csv_table(header: &str, rows: impl IntoIterator<Item = String>) -> String {
    let mut table = format!("{header}\n");
    for row in rows {
        table.push_str(&row);
        table.push('\n');
    }
    table
}

/// `θ₁,θ₂,θ₃,d₁,d₂,d₃` of one row: angles in degrees, translations in mm, six decimals each
/// (`NaN` as Rust prints it), comma-separated with no trailing comma.
///
/// # Examples
/// ```
/// use dualeuler::table::dual_angle_cells;
///
/// assert_eq!(
///     dual_angle_cells([90.0, -0.5, 0.0], [1.0, 2.0, f64::NAN]),
///     "90.000000,-0.500000,0.000000,1.000000,2.000000,NaN"
/// );
/// ```
#[must_use]
pub fn dual_angle_cells(angles_deg: [f64; 3], displacements_mm: [f64; 3]) -> String {
    let [a1, a2, a3] = angles_deg;
    let [d1, d2, d3] = displacements_mm;
    format!("{a1:.6},{a2:.6},{a3:.6},{d1:.6},{d2:.6},{d3:.6}")
}
