//! Captures: the raw bytes a session received, replayed later through the same decoder
//! ([`crate::replay`]). The format is written down in `docs/capture-format.md`.
//!
//! Format 2 (written by [`CaptureWriter`]) is two files:
//!
//! - `session.bin`: a self-describing header block (the line `fob-capture 2 header=<n>`
//!   and `n` bytes of TOML: baud, rate, master, group mode, quaternion convention, every
//!   Bird's format, button and METAL bytes and scale), then the raw stream bytes exactly as
//!   received. It alone replays every record.
//! - `session.idx`: the receive time of every decoded record, in CRC-checked blocks of at
//!   most [`BLOCK_RECORDS`] records (about one byte a record). A damaged or missing block
//!   costs only the times of its records, which are then estimated from their neighbours.
//!
//! Format 1 (`.bin` + a text `.meta` sidecar with one line per read, [`sidecar`]) is
//! still read; [`convert`] rewrites it as format 2.

mod header;
mod index;
pub mod sidecar;
mod timeline;
mod writer;

use std::io::Read;
use std::path::{Path, PathBuf};

pub use header::CaptureHeader;
pub use index::BLOCK_RECORDS;
pub(crate) use index::Index;
pub use sidecar::{Chunk, Sidecar, sidecar_path};
pub(crate) use timeline::Timeline;
pub use writer::CaptureWriter;

use crate::error::Result;
use crate::replay::Replay;
use crate::transport::Transport;

/// The index path of a format-2 capture: `session.bin` → `session.idx`.
pub fn index_path(bin: &Path) -> PathBuf {
    bin.with_extension("idx")
}

/// Rewrite the capture `from` (either format) as a format-2 capture `to` (and its index):
/// the same bytes, each record with the receive time it replays with. Returns the number
/// of stream bytes written.
///
/// # Errors
///
/// What [`Replay::open`] and [`CaptureWriter::create`] return; [`crate::Error::BadCapture`]
/// if `to` names the file `from` (it would be overwritten before it is read).
pub fn convert(from: &Path, to: &Path) -> Result<u64> {
    if from == to {
        return Err(crate::Error::BadCapture(format!(
            "cannot convert {} onto itself",
            from.display()
        )));
    }
    let mut replay = Replay::open(from)?;
    let mut writer = CaptureWriter::create(to, replay.header())?;
    // A replay hands out one recorded read (or the part of it that fits) per call, at
    // that read's time.
    let mut buf = [0u8; 4096];
    loop {
        let n = replay.read(&mut buf)?;
        if n == 0 {
            break;
        }
        writer.chunk(&buf[..n], replay.now())?;
    }
    let bytes = writer.bytes();
    writer.finish()?;
    Ok(bytes)
}
