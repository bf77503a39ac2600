//! Replay of a capture ([`crate::capture`]): the recorded chunks come back through the
//! same [`Decoder`] with their recorded receive times. [`Replay`] is also a
//! [`Transport`], so `Flock<Replay>` runs the production stream path; what the driver
//! writes is kept in [`Replay::written`].

use std::io::{self, Read, Write};
use std::path::Path;
use std::time::Duration;

use crate::capture::{CaptureHeader, Chunk, Sidecar, sidecar_path};
use crate::codec::{Decoder, DecoderStats};
use crate::error::{DecodeError, Error, Result};
use crate::flock::Flock;
use crate::receive_time::ReceiveTimes;
use crate::record::{Options, TimedRecord};
use crate::transport::Transport;

/// A capture loaded for replay.
#[derive(Debug, Clone)]
pub struct Replay {
    header: CaptureHeader,
    data: Vec<u8>,
    chunks: Vec<Chunk>,
    end: Option<(u64, u64)>,
    /// Next chunk to hand out and the offset inside it.
    next: usize,
    within: usize,
    tail_done: bool,
    now: Duration,
    written: Vec<u8>,
}

/// How a replay ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplaySummary {
    /// Records decoded.
    pub records: u64,
    /// The capture is incomplete: no closing line, the `.bin` is shorter than the sidecar
    /// says, or the last record is cut.
    pub truncated: bool,
    /// Bytes of a final incomplete record that could not be decoded.
    pub trailing_bytes: usize,
    /// Bytes in the `.bin` after the last listed chunk (a crash between the two writes);
    /// they are replayed with the last chunk's time.
    pub unlisted_bytes: usize,
    /// Decoder counts.
    pub stats: DecoderStats,
}

/// Everything a capture decodes to.
#[derive(Debug, Clone)]
pub struct ReplayOutput {
    /// Records with their receive times.
    pub records: Vec<TimedRecord>,
    /// Framing errors, with the index of the record they precede.
    pub errors: Vec<(usize, DecodeError)>,
    /// The summary.
    pub summary: ReplaySummary,
}

impl Replay {
    /// Load `bin` and its sidecar (`.meta` beside it).
    pub fn open(bin: impl AsRef<Path>) -> Result<Replay> {
        let bin = bin.as_ref();
        let data = std::fs::read(bin)?;
        let text = std::fs::read_to_string(sidecar_path(bin))?;
        Replay::from_parts(Sidecar::parse(&text)?, data)
    }

    /// From a parsed sidecar and the raw bytes. Chunks beyond the data are cut to it;
    /// bytes after the last chunk become one more chunk at the last chunk's time.
    pub fn from_parts(sidecar: Sidecar, data: Vec<u8>) -> Result<Replay> {
        let mut chunks = Vec::with_capacity(sidecar.chunks.len());
        let mut offset = 0u64;
        for (k, c) in sidecar.chunks.iter().enumerate() {
            let end = c
                .end_after(offset)
                .map_err(|what| Error::BadCapture(format!("chunk {k}: {what}")))?;
            let avail = (data.len() as u64).saturating_sub(offset) as usize;
            if avail == 0 {
                break;
            }
            chunks.push(Chunk {
                len: c.len.min(avail),
                ..*c
            });
            offset = end;
        }
        Ok(Replay {
            header: sidecar.header,
            data,
            chunks,
            end: sidecar.end,
            next: 0,
            within: 0,
            tail_done: false,
            now: Duration::ZERO,
            written: Vec::new(),
        })
    }

    /// The capture header.
    pub fn header(&self) -> &CaptureHeader {
        &self.header
    }

    /// Bytes the driver wrote during the replay.
    pub fn written(&self) -> &[u8] {
        &self.written
    }

    fn listed_bytes(&self) -> usize {
        self.chunks.iter().map(|c| c.len).sum()
    }

    fn sidecar_claims_more(&self) -> bool {
        match self.end {
            Some((_, bytes)) => bytes as usize > self.data.len(),
            None => true,
        }
    }

    /// Decode the whole capture with `options` (its quaternion convention is taken from
    /// the sidecar).
    pub fn decode(&self, options: Options) -> ReplayOutput {
        let mut d = Decoder::new(self.header.layout.clone(), self.header.options(options));
        let mut times = ReceiveTimes::default();
        let mut records = Vec::new();
        let mut errors = Vec::new();
        // Each chunk is one read; `None` is the end of input.
        let mut read = |d: &mut Decoder, bytes: Option<&[u8]>, time: Duration| {
            times.read(d.stats().bytes_in, time);
            match bytes {
                Some(bytes) => drop(d.push(bytes)),
                None => drop(d.finish()),
            }
            while let Some(item) = d.poll() {
                match item {
                    Ok(record) => records.push(TimedRecord {
                        time: times.of(d.record_end()),
                        record,
                    }),
                    Err(e) => errors.push((records.len(), e)),
                }
            }
        };
        let mut time = Duration::ZERO;
        for c in &self.chunks {
            time = c.time;
            let start = c.offset as usize;
            read(&mut d, Some(&self.data[start..start + c.len]), time);
        }
        let listed = self.listed_bytes();
        let unlisted = self.data.len() - listed;
        read(&mut d, Some(&self.data[listed..]), time);
        let dropped_before = d.stats().dropped_bytes;
        read(&mut d, None, time);
        // Bytes of the cut last record: dropped at the end of input, or still pending.
        let trailing_bytes =
            (d.stats().dropped_bytes - dropped_before) as usize + d.pending_bytes();
        let summary = ReplaySummary {
            records: records.len() as u64,
            truncated: trailing_bytes > 0 || unlisted > 0 || self.sidecar_claims_more(),
            trailing_bytes,
            unlisted_bytes: unlisted,
            stats: d.stats(),
        };
        ReplayOutput {
            records,
            errors,
            summary,
        }
    }

    /// A driver over this replay with the recorded layout; `stream()` then yields the
    /// recorded records through the production path.
    pub fn into_flock(self, options: Options) -> Flock<Replay> {
        let opts = self.header.options(options);
        let layout = self.header.layout.clone();
        let master = self.header.master;
        Flock::with_layout(
            self,
            opts,
            master,
            layout.birds().to_vec(),
            layout.is_group(),
        )
    }
}

impl Read for Replay {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let listed = self.listed_bytes();
        let (start, len, time) = match self.chunks.get(self.next) {
            Some(c) => (c.offset as usize, c.len, c.time),
            None if !self.tail_done && listed < self.data.len() => {
                (listed, self.data.len() - listed, self.now)
            }
            None => return Ok(0),
        };
        let from = start + self.within;
        let n = buf.len().min(len - self.within);
        buf[..n].copy_from_slice(&self.data[from..from + n]);
        self.now = time;
        self.within += n;
        if self.within == len {
            self.within = 0;
            if self.next < self.chunks.len() {
                self.next += 1;
            } else {
                // The unlisted tail has been handed out.
                self.tail_done = true;
            }
        }
        Ok(n)
    }
}

impl Write for Replay {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.written.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Transport for Replay {
    fn set_rts(&mut self, _: bool) -> Result<()> {
        Err(Error::Unsupported("a replay has no modem lines"))
    }
    fn set_dtr(&mut self, _: bool) -> Result<()> {
        Err(Error::Unsupported("a replay has no modem lines"))
    }
    fn carrier_detect(&mut self) -> Result<Option<bool>> {
        Ok(None)
    }
    fn has_modem_lines(&self) -> bool {
        false
    }
    /// The capture holds only bytes the driver kept, so nothing is discarded.
    fn clear_input(&mut self) -> Result<()> {
        Ok(())
    }
    /// Waiting costs nothing in a replay.
    fn wait(&mut self, _: Duration) {}
    fn now(&self) -> Duration {
        self.now
    }
    fn set_read_timeout(&mut self, _: Duration) -> Result<()> {
        Ok(())
    }
}
