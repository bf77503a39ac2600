//! The OpenSim/Motion Analysis TRC reader: tab-separated; line 1 `PathFileType …`, lines 2–3
//! the header's keys and values (`DataRate`, `NumMarkers`, `Units`, …; some writers pad them
//! with extra tabs), line 4 `Frame#`, `Time` and one label per marker, line 5 the axis names,
//! then one row per frame: frame number, time, x, y, z per marker (empty: missing).

use nalgebra::Vector3;

use super::{
    Trial, TrialError, check_rate, mm_per_unit, parse_value, text_records, whole_or_missing,
};

/// Reads a TRC file.
///
/// # Errors
///
/// [`TrialError::Parse`] with the line, [`TrialError::Units`], [`TrialError::Rate`].
pub fn read_trc(bytes: &[u8]) -> Result<Trial, TrialError> {
    let bad = |line: usize, message: String| TrialError::Parse {
        format: "TRC",
        line,
        message,
    };
    let records = text_records(bytes, b'\t', "TRC")?;
    let fields = |k: usize| -> Vec<&str> {
        records
            .get(k)
            .map(|(_, r)| r.iter().map(str::trim).filter(|f| !f.is_empty()).collect())
            .unwrap_or_default()
    };
    if !fields(0)
        .first()
        .is_some_and(|f| f.starts_with("PathFileType"))
        || records.len() < 5
    {
        return Err(bad(
            1,
            "not a TRC file (no PathFileType line and four more)".into(),
        ));
    }
    let (keys, values) = (fields(1), fields(2));
    let line = records[2].0;
    let field = |name: &str| {
        keys.iter()
            .position(|k| *k == name)
            .and_then(|i| values.get(i))
            .copied()
            .ok_or_else(|| bad(line, format!("no {name} field")))
    };
    let number = |name: &str| {
        field(name)?
            .parse::<f64>()
            .map_err(|_| bad(line, format!("bad {name}")))
    };
    let rate_hz = check_rate(number("DataRate")?)?;
    let mm = mm_per_unit(field("Units")?)?;
    let n_markers: usize = field("NumMarkers")?
        .parse()
        .map_err(|_| bad(line, "bad NumMarkers".into()))?;
    let labels: Vec<String> = fields(3).iter().skip(2).map(|l| l.to_string()).collect();
    if labels.len() != n_markers {
        return Err(bad(
            records[3].0,
            format!("{} labels, NumMarkers says {n_markers}", labels.len()),
        ));
    }
    let (mut points, mut times) = (Vec::new(), Vec::new());
    for (line, record) in &records[5..] {
        let line = *line;
        // a trailing tab is allowed
        if record.len() > 2 + 3 * n_markers + 1 {
            return Err(bad(line, "more fields than markers".into()));
        }
        let value = |k: usize| {
            let f = record.get(k).unwrap_or("");
            parse_value(f).ok_or_else(|| bad(line, format!("bad number {f:?}")))
        };
        times.push(value(1)?);
        for j in 0..n_markers {
            let k = 2 + 3 * j;
            let v = Vector3::new(value(k)?, value(k + 1)?, value(k + 2)?);
            points.push(whole_or_missing(v) * mm);
        }
    }
    Trial::sampled(rate_hz, labels, points, &times).map_err(|k| {
        bad(
            records[5 + k].0,
            "time not after the previous frame's".into(),
        )
    })
}
