//! The receive times of a format-2 capture's records: from the index where its blocks are
//! intact and agree with the data, estimated from the neighbouring times elsewhere.

use std::time::Duration;

use super::header::CaptureHeader;
use super::index::Index;
use super::sidecar::Chunk;
use crate::codec::Decoder;
use crate::record::Options;

/// The stream cut into one read per record (from the end of the record before to the end
/// of this one, at its receive time), ready to replay.
#[derive(Debug, Clone)]
pub(crate) struct Timeline {
    /// One chunk per record, then the bytes after the last record at its time.
    pub chunks: Vec<Chunk>,
    /// Records whose time is estimated (no intact index block covers them).
    pub estimated: u64,
    /// The index has the writer's final block and it ends with the data's last record.
    pub finished: bool,
}

impl Timeline {
    /// Time the records the decoder finds in `data` (the stream after the header block).
    pub(crate) fn new(header: &CaptureHeader, data: &[u8], index: Option<&Index>) -> Timeline {
        let ends = record_ends(header, data);
        let last = ends.last().copied().unwrap_or(0);
        let mut known: Vec<Option<Duration>> = vec![None; ends.len()];
        let mut finished = false;
        for block in index.map_or(&[][..], |i| i.blocks.as_slice()) {
            let from = ends.partition_point(|&e| e <= block.start);
            let to = ends.partition_point(|&e| e <= block.end);
            let Some(times) = block.times() else {
                continue;
            };
            // A block reaching past the data (a .bin cut after the index was written)
            // still times the records that are left.
            let agrees = if block.end > last {
                to - from <= times.len()
            } else {
                to - from == times.len()
            };
            if !agrees || known[from..to].iter().any(Option::is_some) {
                continue;
            }
            for (slot, t) in known[from..to].iter_mut().zip(times) {
                *slot = Some(t);
            }
            finished |= block.finished && block.end == last;
        }
        let estimated = known.iter().filter(|t| t.is_none()).count() as u64;
        let times = fill(&ends, &known, stream_rate(header));
        let mut chunks = Vec::with_capacity(ends.len() + 1);
        let mut offset = 0u64;
        for (&end, &time) in ends.iter().zip(&times) {
            chunks.push(Chunk {
                offset,
                len: (end - offset) as usize,
                time,
            });
            offset = end;
        }
        if (data.len() as u64) > offset {
            chunks.push(Chunk {
                offset,
                len: data.len() - offset as usize,
                time: times.last().copied().unwrap_or_default(),
            });
        }
        Timeline {
            chunks,
            estimated,
            finished,
        }
    }
}

/// The stream offset after each record the decoder finds, in order (the writer's decoder
/// found the same ones).
fn record_ends(header: &CaptureHeader, data: &[u8]) -> Vec<u64> {
    let mut d = Decoder::new(header.layout.clone(), header.options(Options::default()));
    let mut ends = Vec::new();
    let mut take = |d: &mut Decoder| {
        while let Some(item) = d.poll() {
            if item.is_ok() {
                ends.push(d.record_end());
            }
        }
    };
    // Records are taken by `poll`, where `record_end` can follow each one.
    let _ = d.push(data);
    take(&mut d);
    let _ = d.finish();
    take(&mut d);
    ends
}

/// Stream bytes a second: a cycle's bytes at the measurement rate, at most the link's
/// (10 bits a byte).
fn stream_rate(header: &CaptureHeader) -> f64 {
    let link = f64::from(header.baud) / 10.0;
    let measured = header.layout.cycle_len() as f64 * header.rate_hz;
    if measured.is_finite() && measured > 0.0 {
        measured.min(link)
    } else {
        link
    }
}

/// Every record's time: the known ones, and between two known ones the straight line
/// through them in stream offset; before the first or after the last known one (or with
/// none) the offset difference at `bytes_per_s`.
fn fill(ends: &[u64], known: &[Option<Duration>], bytes_per_s: f64) -> Vec<Duration> {
    let mut next_known = vec![None; ends.len()];
    let mut next = None;
    for k in (0..ends.len()).rev() {
        if let Some(t) = known[k] {
            next = Some((ends[k], t.as_secs_f64()));
        }
        next_known[k] = next;
    }
    let mut prev: Option<(u64, f64)> = None;
    ends.iter()
        .zip(known)
        .zip(next_known)
        .map(|((&end, &t), next)| {
            if let Some(t) = t {
                prev = Some((end, t.as_secs_f64()));
                return t;
            }
            let secs = match (prev, next) {
                (Some((e0, t0)), Some((e1, t1))) => {
                    t0 + (t1 - t0) * (end - e0) as f64 / (e1 - e0) as f64
                }
                (Some((e0, t0)), None) => t0 + (end - e0) as f64 / bytes_per_s,
                (None, Some((e1, t1))) => t1 - (e1 - end) as f64 / bytes_per_s,
                (None, None) => end as f64 / bytes_per_s,
            };
            // `max` also maps NaN to 0; beyond u64::MAX seconds saturates.
            Duration::try_from_secs_f64(secs.max(0.0)).unwrap_or(Duration::MAX)
        })
        .collect()
}
