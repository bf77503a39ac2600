//! The C3D reader (c3d.org, "The C3D File Format User Guide"): header, parameter section,
//! 3-D point data and the `EVENT` group, every offset and size checked against the file.
//!
//! Layout used:
//! * Block 1 (512 bytes) is the header, in 16-bit words: byte 0 the parameter section's
//!   first block, byte 1 the key `0x50`; word 2 points per frame, word 3 analog values per
//!   frame, words 4–5 the first and last frame, words 7–8 the scale (`f32`, negative: float
//!   storage), word 9 the data's first block, words 11–12 the frame rate (`f32`).
//! * The parameter section's byte 2 is its length in blocks, byte 3 the processor
//!   (`0x54` Intel, `0x55` DEC, `0x56` SGI/MIPS), which fixes the byte order of every number.
//!   Then records: name length (negative: locked), group id (negative: a group), the name, a
//!   16-bit offset to the next record (0: the last), and for a parameter its type (−1 char,
//!   1 byte, 2 int16, 4 float), dimensions and data.
//! * Each frame holds, per point, x, y, z and a residual word (int16 × `|POINT:SCALE|`, or
//!   float), then the analog values. A negative residual word marks the point missing.
//!
//! Header frame numbers are 16-bit; a file whose last frame reads 65535 takes the range from
//! `TRIAL:ACTUAL_START_FIELD`/`ACTUAL_END_FIELD` (two 16-bit words each, low first) when it has
//! them.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::{Event, Trial, TrialError, check_rate, mm_per_unit};

const BLOCK: usize = 512;

/// The byte order of a file's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

/// The file's bytes with checked, processor-aware reads.
struct Bytes<'a> {
    data: &'a [u8],
    processor: Processor,
}

impl<'a> Bytes<'a> {
    fn get<const N: usize>(&self, at: usize, what: &str) -> Result<[u8; N], TrialError> {
        let s = self.slice(at, N, what)?;
        Ok(std::array::from_fn(|k| s[k]))
    }

    fn slice(&self, at: usize, n: usize, what: &str) -> Result<&'a [u8], TrialError> {
        at.checked_add(n)
            .and_then(|end| self.data.get(at..end))
            .ok_or_else(|| TrialError::Truncated {
                what: what.to_string(),
                needed: at.saturating_add(n),
                len: self.data.len(),
            })
    }

    fn byte(&self, at: usize, what: &str) -> Result<u8, TrialError> {
        self.get::<1>(at, what).map(|[b]| b)
    }

    fn u16(&self, at: usize, what: &str) -> Result<u16, TrialError> {
        let b = self.get(at, what)?;
        Ok(match self.processor {
            Processor::Intel | Processor::Dec => u16::from_le_bytes(b),
            Processor::Mips => u16::from_be_bytes(b),
        })
    }

    fn i16(&self, at: usize, what: &str) -> Result<i16, TrialError> {
        self.u16(at, what).map(|w| w as i16)
    }

    fn f32(&self, at: usize, what: &str) -> Result<f32, TrialError> {
        let b = self.get(at, what)?;
        Ok(match self.processor {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            // VAX F: the high 16-bit word first, exponent bias 129 against IEEE's 127
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        })
    }
}

/// One parameter: its type (−1, 1, 2, 4), dimensions and data bytes.
struct Parameter<'a> {
    kind: i8,
    dims: Vec<usize>,
    data: &'a [u8],
}

/// The parameters by `(GROUP, NAME)`, upper case.
struct Parameters<'a> {
    bytes: &'a Bytes<'a>,
    map: HashMap<(String, String), Parameter<'a>>,
}

fn corrupt(message: impl Into<String>) -> TrialError {
    TrialError::Corrupt(message.into())
}

fn name(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).trim().to_ascii_uppercase()
}

impl<'a> Parameters<'a> {
    /// Walks the records from `start` to the end of the section's `blocks` blocks.
    fn parse(bytes: &'a Bytes<'a>, start: usize, blocks: usize) -> Result<Self, TrialError> {
        let end = start.saturating_add(blocks.saturating_mul(BLOCK));
        if end > bytes.data.len() {
            return Err(TrialError::Truncated {
                what: "parameter section".into(),
                needed: end,
                len: bytes.data.len(),
            });
        }
        let section = Bytes {
            data: &bytes.data[..end],
            processor: bytes.processor,
        };
        let what = "parameter record";
        let (mut groups, mut records) = (HashMap::new(), Vec::new());
        let mut at = start + 4;
        while at < end {
            let length = section.byte(at, what)? as i8;
            if length == 0 {
                break;
            }
            let id = section.byte(at + 1, what)? as i8;
            let n = usize::from(length.unsigned_abs());
            let label = name(section.slice(at + 2, n, what)?);
            let link = at + 2 + n;
            let next = section.i16(link, what)?;
            let body = link + 2;
            if id < 0 {
                groups.insert(id.unsigned_abs(), label);
            } else {
                let kind = section.byte(body, what)? as i8;
                if ![-1, 1, 2, 4].contains(&kind) {
                    return Err(corrupt(format!("parameter {label}: type {kind}")));
                }
                let ndims = usize::from(section.byte(body + 1, what)?);
                let dims: Vec<usize> = section
                    .slice(body + 2, ndims, what)?
                    .iter()
                    .map(|&d| usize::from(d))
                    .collect();
                // at most 255 dimensions of at most 255: the product can overflow
                let size = dims
                    .iter()
                    .try_fold(usize::from(kind.unsigned_abs()), |n, &d| n.checked_mul(d))
                    .ok_or_else(|| corrupt(format!("parameter {label}: dimensions {dims:?}")))?;
                let data = section.slice(body + 2 + ndims, size, what)?;
                records.push((id.unsigned_abs(), label, Parameter { kind, dims, data }));
            }
            match usize::try_from(next) {
                Ok(0) => break,
                Ok(step) => at = link + step,
                Err(_) => {
                    return Err(corrupt(format!(
                        "parameter record at byte {at} links backwards"
                    )));
                }
            }
        }
        let map = records
            .into_iter()
            .filter_map(|(id, label, p)| groups.get(&id).map(|g: &String| ((g.clone(), label), p)))
            .collect();
        Ok(Self { bytes, map })
    }

    fn get(&self, group: &str, name: &str) -> Option<&Parameter<'a>> {
        self.map.get(&(group.to_string(), name.to_string()))
    }

    /// The values of a numeric parameter (int16 read unsigned: counts and frame words).
    fn numbers(&self, group: &str, name: &str) -> Result<Option<Vec<f64>>, TrialError> {
        let Some(p) = self.get(group, name) else {
            return Ok(None);
        };
        let what = format!("parameter {group}:{name}");
        let reader = Bytes {
            data: p.data,
            processor: self.bytes.processor,
        };
        let width = usize::from(p.kind.unsigned_abs());
        (0..p.data.len() / width)
            .map(|k| match p.kind {
                1 => reader.byte(k, &what).map(f64::from),
                2 => reader.u16(2 * k, &what).map(f64::from),
                4 => reader.f32(4 * k, &what).map(f64::from),
                _ => Err(corrupt(format!("{what} is text, a number was expected"))),
            })
            .collect::<Result<_, _>>()
            .map(Some)
    }

    fn number(&self, group: &str, name: &str) -> Result<Option<f64>, TrialError> {
        Ok(self.numbers(group, name)?.and_then(|v| v.first().copied()))
    }

    /// The strings of a char parameter: dims `[length, count]` (or `[length]`: one string).
    fn strings(&self, group: &str, name: &str) -> Result<Vec<String>, TrialError> {
        let Some(p) = self.get(group, name) else {
            return Ok(Vec::new());
        };
        if p.kind != -1 {
            return Err(corrupt(format!("parameter {group}:{name} is not text")));
        }
        let length = p.dims.first().copied().unwrap_or(p.data.len());
        if length == 0 {
            return Ok(Vec::new());
        }
        Ok(p.data
            .chunks(length)
            .map(|s| {
                String::from_utf8_lossy(s)
                    .trim_matches([' ', '\0'])
                    .to_string()
            })
            .collect())
    }
}

/// Where the point data lie, from the header's words (numbered from 1): 2 points per frame, 3
/// analog values per frame, 4–5 the first and last frame, 7–8 the scale (its sign: float
/// storage), 9 the data's first block.
#[derive(Debug, Clone, Copy)]
struct Layout {
    points: usize,
    analog: usize,
    first: usize,
    last: usize,
    data_start: usize,
    float: bool,
}

impl Layout {
    fn from_header(bytes: &Bytes) -> Result<Self, TrialError> {
        let word = |k: usize| bytes.u16(2 * (k - 1), "header").map(usize::from);
        let scale = bytes.f32(12, "header")?;
        if !scale.is_finite() {
            return Err(corrupt(format!("header scale {scale}")));
        }
        Ok(Self {
            points: word(2)?,
            analog: word(3)?,
            first: word(4)?,
            last: word(5)?,
            data_start: word(9)?
                .checked_sub(1)
                .ok_or_else(|| corrupt("data at block 0"))?
                * BLOCK,
            float: scale < 0.0,
        })
    }

    fn frames(&self) -> Result<usize, TrialError> {
        let (first, last) = (self.first, self.last);
        let frames = (last + 1)
            .checked_sub(first)
            .ok_or_else(|| corrupt(format!("last frame {last} before first frame {first}")))?;
        if self.frame_bytes() == 0 && frames > usize::from(u16::MAX) {
            return Err(corrupt(format!("{frames} frames without data")));
        }
        Ok(frames)
    }

    fn width(&self) -> usize {
        if self.float { 4 } else { 2 }
    }

    fn frame_bytes(&self) -> usize {
        (4 * self.points + self.analog) * self.width()
    }

    /// The file holds every frame the header announces.
    fn check(&self, len: usize) -> Result<(), TrialError> {
        let (frames, frame_bytes) = (self.frames()?, self.frame_bytes());
        let needed = self.data_start + frames * frame_bytes;
        if needed > len {
            return Err(TrialError::Truncated {
                what: format!("point data ({frames} frames of {frame_bytes} bytes)"),
                needed,
                len,
            });
        }
        Ok(())
    }
}

/// Reads a C3D file's points and events.
///
/// # Errors
///
/// [`TrialError::NotC3d`], [`TrialError::Truncated`] (the file ends before its parameter
/// section or before the last frame its header announces), [`TrialError::Corrupt`],
/// [`TrialError::Units`], [`TrialError::Rate`].
pub fn read_c3d(data: &[u8]) -> Result<Trial, TrialError> {
    let len = data.len();
    if len < BLOCK {
        return Err(TrialError::Truncated {
            what: "header".into(),
            needed: BLOCK,
            len,
        });
    }
    if data[1] != 0x50 {
        return Err(TrialError::NotC3d(format!(
            "header key {:#04x}, 0x50 expected",
            data[1]
        )));
    }
    let start = usize::from(data[0])
        .checked_sub(1)
        .ok_or_else(|| corrupt("parameter section at block 0"))?
        * BLOCK;
    let probe = Bytes {
        data,
        processor: Processor::Intel,
    };
    let processor = match probe.byte(start + 3, "parameter section")? {
        0x54 => Processor::Intel,
        0x55 => Processor::Dec,
        0x56 => Processor::Mips,
        p => return Err(TrialError::NotC3d(format!("processor type {p:#04x}"))),
    };
    let bytes = Bytes { data, processor };
    let blocks = usize::from(bytes.byte(start + 2, "parameter section")?).max(1);
    // the header alone fixes the data's size: a short file is refused before the parameters
    let mut layout = Layout::from_header(&bytes)?;
    layout.check(len)?;
    let params = Parameters::parse(&bytes, start, blocks)?;
    if layout.last == usize::from(u16::MAX) {
        let field = |n: &str| -> Result<Option<usize>, TrialError> {
            Ok(params
                .numbers("TRIAL", n)?
                .filter(|v| v.len() >= 2)
                .map(|v| v[0] as usize + 65536 * v[1] as usize))
        };
        if let (Some(a), Some(b)) = (field("ACTUAL_START_FIELD")?, field("ACTUAL_END_FIELD")?) {
            (layout.first, layout.last) = (a, b);
            layout.check(len)?;
        }
    }
    let Layout {
        points,
        first,
        data_start,
        float,
        ..
    } = layout;
    let (frames, frame_bytes, width) = (layout.frames()?, layout.frame_bytes(), layout.width());
    // the header's scale sign fixes the storage; POINT:SCALE, when present, the magnitude
    let scale = match params.number("POINT", "SCALE")? {
        Some(s) => s,
        None => f64::from(bytes.f32(12, "header")?),
    };
    if !scale.is_finite() {
        return Err(corrupt(format!("POINT:SCALE {scale}")));
    }
    let rate_hz = check_rate(f64::from(bytes.f32(20, "header")?))?;
    let units = params.strings("POINT", "UNITS")?.concat();
    let mm = mm_per_unit(&units)?;
    let mut labels: Vec<String> = ["LABELS", "LABELS2", "LABELS3", "LABELS4"]
        .iter()
        .map(|n| params.strings("POINT", n))
        .collect::<Result<Vec<_>, _>>()?
        .concat();
    labels.truncate(points);
    labels.extend((labels.len()..points).map(|j| format!("POINT{}", j + 1)));
    let what = "point data";
    let value = |at: usize| -> Result<f64, TrialError> {
        if float {
            bytes.f32(at, what).map(f64::from)
        } else {
            bytes.i16(at, what).map(|v| f64::from(v) * scale.abs())
        }
    };
    let mut coordinates = Vec::with_capacity(frames * points);
    for i in 0..frames {
        for j in 0..points {
            let at = data_start + i * frame_bytes + 4 * j * width;
            let residual = if float {
                f64::from(bytes.f32(at + 3 * width, what)?)
            } else {
                f64::from(bytes.i16(at + 3 * width, what)?)
            };
            let v = Vector3::new(value(at)?, value(at + width)?, value(at + 2 * width)?) * mm;
            coordinates.push(if residual < 0.0 {
                Vector3::repeat(f64::NAN)
            } else {
                v
            });
        }
    }
    let mut trial = Trial::uniform(rate_hz, labels, coordinates, frames);
    trial.events = events(&params, (first.max(1) - 1) as f64 / rate_hz)?;
    Ok(trial)
}

/// `EVENT:USED` events: `TIMES` holds (minutes, seconds) pairs from the capture's frame 1;
/// `offset_s` is the trial's first frame on that clock.
fn events(params: &Parameters, offset_s: f64) -> Result<Vec<Event>, TrialError> {
    let used = params.number("EVENT", "USED")?.unwrap_or(0.0) as usize;
    if used == 0 {
        return Ok(Vec::new());
    }
    let labels = params.strings("EVENT", "LABELS")?;
    let contexts = params.strings("EVENT", "CONTEXTS")?;
    let times = params.numbers("EVENT", "TIMES")?.unwrap_or_default();
    if labels.len() < used || times.len() < 2 * used {
        return Err(corrupt(format!(
            "EVENT:USED {used} with {} labels and {} times",
            labels.len(),
            times.len() / 2
        )));
    }
    Ok((0..used)
        .map(|k| Event {
            label: labels[k].clone(),
            context: contexts.get(k).cloned().unwrap_or_default(),
            time_s: 60.0 * times[2 * k] + times[2 * k + 1] - offset_s,
        })
        .collect())
}
