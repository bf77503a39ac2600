//! Format 1 captures (read, no longer written): the raw bytes as a `.bin` file plus a text
//! sidecar (`.meta`) with the layout (Birds, formats, scaling, group mode), the options, the
//! baud and measurement rates, and one line per received chunk (offset, length, receive
//! time). [`Replay::save_as`](crate::Replay::save_as) rewrites them as format 2. The sidecar is line-oriented text:
//!
//! ```text
//! fob-capture 1
//! baud 115200
//! rate_hz 103.3
//! master 1
//! group 1
//! quaternion conjugate
//! bird 1 position-angles button=0 metal=0 scale=36
//! chunk 0 39 0.012345678
//! end records=1 bytes=39
//! ```
//!
//! Each chunk starts where the one before it ended (the first at 0) and its time is a
//! non-negative, finite number of seconds; [`Sidecar::parse`] refuses any other line with
//! [`Error::BadCapture`] naming the line (counted from 1).

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::header::CaptureHeader;
use crate::codec::{BirdLayout, Layout};
use crate::command::{RecordFormat, Scale};
use crate::error::{Error, Result};
use crate::record::QuaternionConvention;

/// One received chunk as listed in the sidecar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chunk {
    /// Byte offset in the `.bin` file.
    pub offset: u64,
    /// Length in bytes.
    pub len: usize,
    /// Receive time since the session start.
    pub time: Duration,
}

impl Chunk {
    /// The offset after this chunk, if it starts at `expected` (chunks follow each other
    /// without gap or overlap) and ends within the 2⁶⁴ bytes an offset can name.
    pub(crate) fn end_after(&self, expected: u64) -> std::result::Result<u64, String> {
        if self.offset != expected {
            return Err(format!(
                "chunk at offset {} where {expected} was expected",
                self.offset
            ));
        }
        u64::try_from(self.len)
            .ok()
            .and_then(|len| self.offset.checked_add(len))
            .ok_or_else(|| {
                format!(
                    "chunk at offset {} of {} bytes ends beyond 2^64",
                    self.offset, self.len
                )
            })
    }
}

/// The sidecar path for a capture: `session.bin` → `session.meta`.
pub fn sidecar_path(bin: &Path) -> PathBuf {
    bin.with_extension("meta")
}

/// A parsed sidecar.
#[derive(Debug, Clone, PartialEq)]
pub struct Sidecar {
    /// The header.
    pub header: CaptureHeader,
    /// Chunks in order.
    pub chunks: Vec<Chunk>,
    /// `(records, bytes)` from the closing line, if the session ended cleanly.
    pub end: Option<(u64, u64)>,
}

/// A malformed sidecar line; `line` counts from 1 (the `fob-capture 1` line).
fn bad(line: usize, what: impl std::fmt::Display) -> Error {
    Error::BadCapture(format!("sidecar line {line}: {what}"))
}

impl Sidecar {
    /// Parse sidecar text. A last line cut by a crash is ignored.
    pub fn parse(text: &str) -> Result<Sidecar> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, "fob-capture 1")) => {}
            _ => return Err(Error::BadCapture("not a fob-capture 1 sidecar".into())),
        }
        let complete_last = text.ends_with('\n');
        let n_lines = text.lines().count();
        let mut baud = 0;
        let mut rate_hz = 0.0;
        let mut master = 0;
        let mut group = false;
        let mut quaternion = QuaternionConvention::Conjugate;
        let mut birds = Vec::new();
        let mut chunks = Vec::new();
        let mut end = None;
        let mut next_offset = 0;
        for (index, line) in lines {
            let i = index + 1;
            let is_last = i == n_lines;
            let mut f = line.split_whitespace();
            let key = f.next().unwrap_or("");
            let rest: Vec<&str> = f.collect();
            let parsed: Result<()> = (|| {
                match key {
                    "baud" => baud = num(&rest, 0, i)?,
                    "rate_hz" => rate_hz = num(&rest, 0, i)?,
                    "master" => master = num(&rest, 0, i)?,
                    "group" => group = num::<u8>(&rest, 0, i)? == 1,
                    "quaternion" => {
                        quaternion = rest
                            .first()
                            .and_then(|s| s.parse().ok())
                            .ok_or_else(|| bad(i, "quaternion"))?
                    }
                    "bird" => birds.push(parse_bird(&rest, i)?),
                    "chunk" => {
                        let c = parse_chunk(&rest, i)?;
                        next_offset = c.end_after(next_offset).map_err(|what| bad(i, what))?;
                        chunks.push(c);
                    }
                    "end" => {
                        let kv = |k: &str| {
                            rest.iter()
                                .find_map(|x| x.strip_prefix(k))
                                .and_then(|v| v.parse::<u64>().ok())
                        };
                        end = kv("records=").zip(kv("bytes="));
                    }
                    "" => {}
                    _ => return Err(bad(i, "unknown key")),
                }
                Ok(())
            })();
            match parsed {
                Ok(()) => {}
                // A crash may cut the final line in half; everything before it is good.
                Err(_) if is_last && !complete_last => break,
                Err(e) => return Err(e),
            }
        }
        let layout = if group {
            Layout::group(birds)
        } else {
            match birds.as_slice() {
                [b] => Layout::single(*b),
                _ => return Err(Error::BadCapture("non-group capture needs one bird".into())),
            }
        };
        Ok(Sidecar {
            header: CaptureHeader {
                baud,
                rate_hz,
                master,
                layout,
                quaternion,
            },
            chunks,
            end,
        })
    }
}

fn num<T: std::str::FromStr>(rest: &[&str], k: usize, line: usize) -> Result<T> {
    rest.get(k)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| bad(line, "bad number"))
}

fn parse_chunk(rest: &[&str], line: usize) -> Result<Chunk> {
    let time = rest.get(2).copied().unwrap_or("");
    Ok(Chunk {
        offset: num(rest, 0, line)?,
        len: num(rest, 1, line)?,
        // Negative, NaN, infinite or beyond u64::MAX seconds are no receive time.
        time: Duration::try_from_secs_f64(num(rest, 2, line)?).map_err(|_| {
            bad(
                line,
                format!("chunk time {time:?} is not a time in seconds"),
            )
        })?,
    })
}

fn parse_bird(rest: &[&str], line: usize) -> Result<BirdLayout> {
    let address = num(rest, 0, line)?;
    let format = rest
        .get(1)
        .and_then(|s| s.parse::<RecordFormat>().ok())
        .ok_or_else(|| bad(line, "bad format"))?;
    let flag = |k: &str| rest.iter().any(|x| *x == format!("{k}=1"));
    let scale = rest
        .iter()
        .find_map(|x| x.strip_prefix("scale="))
        .and_then(|v| v.parse::<f64>().ok())
        .and_then(|v| Scale::from_inches(v as u32))
        .ok_or_else(|| bad(line, "bad scale"))?;
    Ok(BirdLayout {
        address,
        format,
        button: flag("button"),
        metal: flag("metal"),
        scale,
    })
}
