//! The header block at the start of a format-2 capture's `.bin`: the line
//! `fob-capture 2 header=<n>` and `n` bytes of TOML describing the stream's layout, so the
//! file replays without any other file.

use serde::{Deserialize, Serialize};

use crate::codec::{BirdLayout, Layout};
use crate::command::{RecordFormat, Scale};
use crate::error::{Error, Result};
use crate::record::{Options, QuaternionConvention};

/// What a capture was recorded with.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureHeader {
    /// Baud rate of the link (also the time unit of the index: one byte time, 10 bits).
    pub baud: u32,
    /// Measurement rate in Hz (estimates the times of records without an index entry).
    pub rate_hz: f64,
    /// Address of the unit on the port (0 standalone).
    pub master: u8,
    /// The decoder layout.
    pub layout: Layout,
    /// Quaternion convention of the recording session.
    pub quaternion: QuaternionConvention,
}

/// The first bytes of a format-2 capture.
const MAGIC: &[u8] = b"fob-capture 2 header=";
/// A header longer than this is damage, not a header.
const MAX_HEADER: usize = 1 << 16;

/// The TOML form of [`CaptureHeader`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HeaderToml {
    baud: u32,
    rate_hz: f64,
    master: u8,
    group: bool,
    quaternion: String,
    bird: Vec<BirdToml>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BirdToml {
    address: u8,
    format: String,
    button: bool,
    metal: bool,
    scale_inches: u32,
}

fn bad(what: impl std::fmt::Display) -> Error {
    Error::BadCapture(format!("capture header: {what}"))
}

impl CaptureHeader {
    /// Options to decode with: the recorded quaternion convention over `base`.
    pub fn options(&self, base: Options) -> Options {
        Options {
            quaternion: self.quaternion,
            ..base
        }
    }

    /// One byte time on the link (start, 8 data and stop bits) in whole nanoseconds: the
    /// tick of the index's receive times.
    ///
    /// # Errors
    ///
    /// [`Error::BadCapture`] for a baud rate under 3 (the tick would not fit 32 bits).
    pub fn byte_time_ns(&self) -> Result<u32> {
        let baud = u64::from(self.baud);
        (baud > 0)
            .then(|| (10_000_000_000 + baud / 2) / baud)
            .and_then(|ns| u32::try_from(ns).ok())
            .ok_or_else(|| bad(format!("baud {} gives no byte time", self.baud)))
    }

    /// Whether `file` starts like a format-2 capture.
    pub fn is_format2(file: &[u8]) -> bool {
        file.starts_with(MAGIC)
    }

    /// The header block: the `fob-capture 2 header=<n>` line and the TOML.
    ///
    /// # Errors
    ///
    /// [`Error::BadCapture`] if the TOML serialiser refuses the header.
    pub fn to_block(&self) -> Result<Vec<u8>> {
        let toml = HeaderToml {
            baud: self.baud,
            rate_hz: self.rate_hz,
            master: self.master,
            group: self.layout.is_group(),
            quaternion: self.quaternion.to_string(),
            bird: self
                .layout
                .birds()
                .iter()
                .map(|b| BirdToml {
                    address: b.address,
                    format: b.format.to_string(),
                    button: b.button,
                    metal: b.metal,
                    scale_inches: b.scale.inches() as u32,
                })
                .collect(),
        };
        let text = toml::to_string(&toml).map_err(bad)?;
        let mut block = MAGIC.to_vec();
        block.extend_from_slice(format!("{}\n", text.len()).as_bytes());
        block.extend_from_slice(text.as_bytes());
        Ok(block)
    }

    /// Parse the header block at the start of `file`; returns the header and the offset of
    /// the first stream byte.
    ///
    /// # Errors
    ///
    /// [`Error::BadCapture`] naming what is wrong: no `fob-capture 2` line, a header length
    /// beyond the file, TOML that does not parse, an unknown format or scale, a non-group
    /// capture without exactly one Bird, a baud rate without byte time.
    pub fn from_block(file: &[u8]) -> Result<(CaptureHeader, usize)> {
        let rest = file
            .strip_prefix(MAGIC)
            .ok_or_else(|| bad("the file does not start with \"fob-capture 2 header=\""))?;
        let digits = rest
            .iter()
            .take(8)
            .take_while(|b| b.is_ascii_digit())
            .count();
        let len: usize = std::str::from_utf8(&rest[..digits])
            .ok()
            .and_then(|s| s.parse().ok())
            .filter(|&n| n <= MAX_HEADER)
            .ok_or_else(|| bad("no header length of at most 65536 bytes"))?;
        if rest.get(digits) != Some(&b'\n') {
            return Err(bad("the first line does not end after the header length"));
        }
        let start = MAGIC.len() + digits + 1;
        let text = file
            .get(start..start + len)
            .ok_or_else(|| bad(format!("{len} header bytes announced, the file ends first")))?;
        let text = std::str::from_utf8(text).map_err(|e| bad(format!("not UTF-8: {e}")))?;
        let t: HeaderToml = toml::from_str(text).map_err(|e| bad(e.message()))?;
        let birds = t
            .bird
            .iter()
            .map(|b| {
                Ok(BirdLayout {
                    address: b.address,
                    format: b.format.parse::<RecordFormat>().map_err(bad)?,
                    button: b.button,
                    metal: b.metal,
                    scale: Scale::from_inches(b.scale_inches)
                        .ok_or_else(|| bad(format!("no scale of {} in", b.scale_inches)))?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let layout = match (t.group, birds.as_slice()) {
            (true, [_, ..]) => Layout::group(birds),
            (false, [b]) => Layout::single(*b),
            (group, b) => {
                return Err(bad(format!(
                    "{} Birds in a {} capture",
                    b.len(),
                    if group { "group-mode" } else { "single-Bird" }
                )));
            }
        };
        let header = CaptureHeader {
            baud: t.baud,
            rate_hz: t.rate_hz,
            master: t.master,
            layout,
            quaternion: t.quaternion.parse().map_err(bad)?,
        };
        header.byte_time_ns()?;
        Ok((header, start + len))
    }
}
