//! The plain CSV reader: a header `time_s,NAME_x,NAME_y,NAME_z,…` (the time column, `time_s`
//! or `time`, may be omitted; then the rate must be given), coordinates in mm, one row per
//! frame; empty, `NaN` or `nan` fields are missing.

use nalgebra::Vector3;

use super::{Trial, TrialError, check_rate, parse_value, text_records, whole_or_missing};

/// Reads a CSV table `time_s,NAME_x,NAME_y,NAME_z,…` (mm). Without a leading time column
/// `rate_hz` is required; with one, the rate is `1 / (mean time step)` unless given.
///
/// # Errors
///
/// [`TrialError::Parse`] with the line, [`TrialError::Rate`].
pub fn read_csv(bytes: &[u8], rate_hz: Option<f64>) -> Result<Trial, TrialError> {
    let bad = |line: usize, message: String| TrialError::Parse {
        format: "CSV",
        line,
        message,
    };
    let records = text_records(bytes, b',', "CSV")?;
    let Some((header_line, header)) = records.first() else {
        return Err(bad(1, "empty file".into()));
    };
    let columns: Vec<&str> = header.iter().map(str::trim).collect();
    let timed = columns
        .first()
        .is_some_and(|c| c.eq_ignore_ascii_case("time_s") || c.eq_ignore_ascii_case("time"));
    let coords = &columns[usize::from(timed)..];
    if coords.is_empty() || !coords.len().is_multiple_of(3) {
        return Err(bad(
            *header_line,
            "coordinate columns must come in x, y, z triplets".into(),
        ));
    }
    let mut labels = Vec::new();
    for triplet in coords.chunks(3) {
        let names: Vec<&str> = triplet
            .iter()
            .zip(["_x", "_y", "_z"])
            .map(|(c, axis)| {
                c.len()
                    .checked_sub(2)
                    .filter(|&k| c.is_char_boundary(k) && c[k..].eq_ignore_ascii_case(axis))
                    .map(|k| &c[..k])
                    .ok_or_else(|| bad(*header_line, format!("column {c:?} is not NAME{axis}")))
            })
            .collect::<Result<_, _>>()?;
        if names.iter().any(|n| *n != names[0]) {
            return Err(bad(
                *header_line,
                format!("columns {triplet:?} are not one marker"),
            ));
        }
        labels.push(names[0].to_string());
    }
    let (mut points, mut times) = (Vec::new(), Vec::new());
    for (line, record) in &records[1..] {
        let line = *line;
        if record.len() != columns.len() {
            return Err(bad(
                line,
                format!("{} fields, header has {}", record.len(), columns.len()),
            ));
        }
        let values = record
            .iter()
            .map(|f| parse_value(f).ok_or_else(|| bad(line, format!("bad number {f:?}"))))
            .collect::<Result<Vec<f64>, _>>()?;
        if timed {
            times.push(values[0]);
        }
        for c in values[usize::from(timed)..].chunks(3) {
            points.push(whole_or_missing(Vector3::new(c[0], c[1], c[2])));
        }
    }
    let frames = records.len() - 1;
    let rate_hz = match (rate_hz, times.as_slice()) {
        (Some(r), _) => r,
        (None, [first, .., last]) => (times.len() - 1) as f64 / (last - first),
        (None, _) => f64::NAN,
    };
    let rate_hz = check_rate(rate_hz)?;
    if timed {
        Trial::sampled(rate_hz, labels, points, &times)
            .map_err(|k| bad(records[1 + k].0, "time not after the previous row's".into()))
    } else {
        Ok(Trial::uniform(rate_hz, labels, points, frames))
    }
}
