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
//! still read; [`Replay::save_as`](crate::Replay::save_as) rewrites it as format 2.

mod header;
mod index;
pub mod sidecar;
mod timeline;
mod writer;

use std::path::{Path, PathBuf};

pub use header::CaptureHeader;
pub use index::BLOCK_RECORDS;
pub(crate) use index::Index;
pub use sidecar::{Chunk, Sidecar, sidecar_path};
pub(crate) use timeline::Timeline;
pub use writer::CaptureWriter;

/// The index path of a format-2 capture: `session.bin` → `session.idx`.
pub fn index_path(bin: &Path) -> PathBuf {
    bin.with_extension("idx")
}
