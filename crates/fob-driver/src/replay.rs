//! Replay of a capture ([`crate::capture`], either format): the recorded bytes come back
//! through the same [`Decoder`] with their recorded receive times (format 2: one read per
//! record, at the record's time; format 1: the recorded reads). [`Replay`] is also a
//! [`Transport`], so `Flock<Replay>` runs the production stream path; what the driver
//! writes is kept in [`Replay::written`].

use std::io::{self, Read, Write};
use std::path::Path;
use std::time::Duration;

use crate::capture::{
    CaptureHeader, CaptureWriter, Chunk, Index, Sidecar, Timeline, index_path, sidecar_path,
};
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
    /// The writer finished the capture (format 1: the closing line; format 2: the final
    /// index block) and the data is as long as it said.
    finished: bool,
    /// Records whose receive time is estimated (format 2 without intact index blocks).
    estimated_times: u64,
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
    /// The capture is incomplete: the writer did not finish it (no closing line or final
    /// index block, or a missing index), the `.bin` is shorter than its index or sidecar
    /// says, or the last record is cut.
    pub truncated: bool,
    /// Bytes of a final incomplete record that could not be decoded.
    pub trailing_bytes: usize,
    /// Bytes in the `.bin` after the last listed chunk (format 1: a crash between the two
    /// writes); they are replayed with the last chunk's time.
    pub unlisted_bytes: usize,
    /// Records whose receive time is estimated rather than recorded: format 2 records that
    /// no intact index block covers (a damaged, cut or missing `.idx`), timed by the straight
    /// line through the recorded times around them, or at the stream's rate.
    pub estimated_times: u64,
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
    /// Load the capture `bin`: format 2 with its index (`.idx` beside it; without one
    /// every record still replays, at estimated times), or format 1 with its sidecar
    /// (`.meta` beside it, required).
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if `bin` (or a format-1 sidecar) cannot be read,
    /// [`Error::BadCapture`] for a damaged header or sidecar.
    pub fn open(bin: impl AsRef<Path>) -> Result<Replay> {
        let bin = bin.as_ref();
        let data = std::fs::read(bin)?;
        if CaptureHeader::is_format2(&data) {
            let index = match std::fs::read(index_path(bin)) {
                Ok(index) => Some(index),
                Err(e) if e.kind() == io::ErrorKind::NotFound => None,
                Err(e) => return Err(e.into()),
            };
            return Replay::from_capture(data, index.as_deref());
        }
        let text = std::fs::read_to_string(sidecar_path(bin))?;
        Replay::from_parts(Sidecar::parse(&text)?, data)
    }

    /// A format-2 capture from the bytes of its `.bin` (header block and stream) and of its
    /// `.idx`, if there is one. Damage in the index costs only the times it covers.
    ///
    /// # Errors
    ///
    /// [`Error::BadCapture`] for a damaged header block.
    pub fn from_capture(file: Vec<u8>, index: Option<&[u8]>) -> Result<Replay> {
        let (header, start) = CaptureHeader::from_block(&file)?;
        let mut data = file;
        data.drain(..start);
        let index = index.map(Index::parse);
        let timeline = Timeline::new(&header, &data, index.as_ref());
        Ok(Replay {
            header,
            data,
            chunks: timeline.chunks,
            finished: timeline.finished,
            estimated_times: timeline.estimated,
            next: 0,
            within: 0,
            tail_done: false,
            now: Duration::ZERO,
            written: Vec::new(),
        })
    }

    /// A format-1 capture from its parsed sidecar and raw bytes. Chunks beyond the data are
    /// cut to it; bytes after the last chunk become one more chunk at the last chunk's time.
    ///
    /// # Errors
    ///
    /// [`Error::BadCapture`] for chunks that do not follow each other.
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
        let finished = sidecar
            .end
            .is_some_and(|(_, bytes)| bytes <= data.len() as u64);
        Ok(Replay {
            header: sidecar.header,
            data,
            chunks,
            finished,
            estimated_times: 0,
            next: 0,
            within: 0,
            tail_done: false,
            now: Duration::ZERO,
            written: Vec::new(),
        })
    }

    /// Write this capture (either format) as the format-2 capture `to` and its index: the
    /// same bytes, each record at the receive time it replays with (to a byte time). This
    /// is the converter of format-1 captures. Returns the stream bytes written.
    ///
    /// # Errors
    ///
    /// What [`CaptureWriter::create`] and [`CaptureWriter::chunk`] return.
    pub fn save_as(mut self, to: impl AsRef<Path>) -> Result<u64> {
        let mut writer = CaptureWriter::create(to, &self.header)?;
        self.next = 0;
        self.within = 0;
        self.tail_done = false;
        // Each call hands out one recorded read (or the part that fits) at that read's time.
        let mut buf = [0u8; 4096];
        loop {
            let n = self.read(&mut buf)?;
            if n == 0 {
                break;
            }
            writer.chunk(&buf[..n], self.now)?;
        }
        let bytes = writer.bytes();
        writer.finish()?;
        Ok(bytes)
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

    /// Decode the whole capture with `options` (its quaternion convention is taken from
    /// the capture's header).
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
            truncated: trailing_bytes > 0 || unlisted > 0 || !self.finished,
            trailing_bytes,
            unlisted_bytes: unlisted,
            estimated_times: self.estimated_times,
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
