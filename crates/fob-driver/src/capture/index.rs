//! The index of a format-2 capture (`.idx`): the receive time of every decoded record.
//!
//! After the line `fob-capture-index 2` come blocks of at most [`BLOCK_RECORDS`] records,
//! each found by its sync bytes and checked by its CRC-32, so a damaged, deleted or
//! duplicated part costs only the blocks it touches. All integers are little-endian:
//!
//! ```text
//! sync "\xFBIDX" | flags u8 (bit 0: the writer finished) | count u16 | tick_ns u32
//! | start u64 | end u64 | base_ticks u64 | payload_len u32
//! | payload: count LEB128 varints | crc32 u32 (IEEE, of everything before it)
//! ```
//!
//! The block's records are those the decoder ends after stream offset `start` and at or
//! before `end`, in order; record `k`'s receive time is
//! `(base_ticks + delta_0 + … + delta_k) · tick_ns` nanoseconds, where `tick_ns` is one
//! byte time of the link. A delta takes one byte up to 127 byte times (a record of a burst
//! follows the one before it by its length; a cycle at 103.3 Hz and 115 200 baud is 111
//! byte times), two up to 16 383.

use std::time::Duration;

/// The first line of an index file.
pub(crate) const MAGIC: &[u8] = b"fob-capture-index 2\n";
/// Records per index block: a crash loses the times (not the records) of at most this many.
pub const BLOCK_RECORDS: usize = 256;
const SYNC: [u8; 4] = [0xFB, b'I', b'D', b'X'];
/// Bytes of a block before its payload.
const FIXED: usize = 4 + 1 + 2 + 4 + 8 + 8 + 8 + 4;
const FINISHED: u8 = 1;

/// One index block.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct Block {
    /// The writer finished the capture with this block.
    pub finished: bool,
    /// One byte time in nanoseconds: the unit of the times.
    pub tick_ns: u32,
    /// The records end after this stream offset …
    pub start: u64,
    /// … and at or before this one.
    pub end: u64,
    /// The time of the record before the block, in ticks.
    pub base_ticks: u64,
    /// Tick increments, one per record.
    pub deltas: Vec<u64>,
}

impl Block {
    /// The block's bytes, sync to CRC.
    pub(crate) fn encode(&self) -> Vec<u8> {
        let mut payload = Vec::with_capacity(self.deltas.len() + 8);
        for &d in &self.deltas {
            put_varint(&mut payload, d);
        }
        let mut out = Vec::with_capacity(FIXED + payload.len() + 4);
        out.extend_from_slice(&SYNC);
        out.push(if self.finished { FINISHED } else { 0 });
        // The writer closes a block at BLOCK_RECORDS records, and payloads stay far below 4 GiB.
        out.extend_from_slice(&(self.deltas.len() as u16).to_le_bytes());
        out.extend_from_slice(&self.tick_ns.to_le_bytes());
        out.extend_from_slice(&self.start.to_le_bytes());
        out.extend_from_slice(&self.end.to_le_bytes());
        out.extend_from_slice(&self.base_ticks.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// The receive times of the block's records; `None` if a time overflows 2⁶⁴ ticks or
    /// nanoseconds (a block no writer makes).
    pub(crate) fn times(&self) -> Option<Vec<Duration>> {
        let mut ticks = self.base_ticks;
        self.deltas
            .iter()
            .map(|&d| {
                ticks = ticks.checked_add(d)?;
                ticks
                    .checked_mul(u64::from(self.tick_ns))
                    .map(Duration::from_nanos)
            })
            .collect()
    }

    /// The block starting at `bytes[0]` and its length, if it is whole, its CRC matches
    /// and its fields are consistent.
    fn parse(bytes: &[u8]) -> Option<(Block, usize)> {
        let field = |at: usize, n: usize| bytes.get(at..at + n);
        let u64_at = |at| Some(u64::from_le_bytes(field(at, 8)?.try_into().ok()?));
        if field(0, 4)? != SYNC {
            return None;
        }
        let flags = *bytes.get(4)?;
        let count = usize::from(u16::from_le_bytes(field(5, 2)?.try_into().ok()?));
        let tick_ns = u32::from_le_bytes(field(7, 4)?.try_into().ok()?);
        let (start, end, base_ticks) = (u64_at(11)?, u64_at(19)?, u64_at(27)?);
        let payload_len =
            usize::try_from(u32::from_le_bytes(field(35, 4)?.try_into().ok()?)).ok()?;
        let crc_at = FIXED.checked_add(payload_len)?;
        let crc = u32::from_le_bytes(field(crc_at, 4)?.try_into().ok()?);
        if crc32fast::hash(&bytes[..crc_at]) != crc
            || flags & !FINISHED != 0
            || tick_ns == 0
            || start > end
        {
            return None;
        }
        let mut payload = &bytes[FIXED..crc_at];
        let deltas = (0..count)
            .map(|_| take_varint(&mut payload))
            .collect::<Option<Vec<u64>>>()?;
        payload.is_empty().then_some(())?;
        let block = Block {
            finished: flags & FINISHED != 0,
            tick_ns,
            start,
            end,
            base_ticks,
            deltas,
        };
        Some((block, crc_at + 4))
    }
}

/// The blocks of an index file that are whole and intact, in file order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Index {
    /// Intact blocks.
    pub blocks: Vec<Block>,
    /// Bytes in no intact block (damage, or a block cut by a crash); the first line is
    /// not counted.
    pub damaged_bytes: usize,
}

impl Index {
    /// Scan `bytes` for intact blocks; anything else is skipped byte by byte until the next
    /// sync that starts an intact block. Never fails: a wrong first line is damage too.
    pub(crate) fn parse(bytes: &[u8]) -> Index {
        let mut at = if bytes.starts_with(MAGIC) {
            MAGIC.len()
        } else {
            0
        };
        let mut index = Index::default();
        while at < bytes.len() {
            match Block::parse(&bytes[at..]) {
                Some((block, len)) => {
                    index.blocks.push(block);
                    at += len;
                }
                None => {
                    index.damaged_bytes += 1;
                    at += 1;
                }
            }
        }
        index
    }
}

/// Unsigned LEB128: seven bits a byte, least significant first, bit 7 set on all but the last.
fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// The varint at the front of `bytes`, which is advanced past it; `None` if it is cut or
/// does not fit 64 bits.
fn take_varint(bytes: &mut &[u8]) -> Option<u64> {
    let mut v = 0u64;
    for (k, &b) in bytes.iter().enumerate().take(10) {
        let bits = u64::from(b & 0x7F);
        if k == 9 && bits > 1 {
            return None;
        }
        v |= bits << (7 * k);
        if b & 0x80 == 0 {
            *bytes = &bytes[k + 1..];
            return Some(v);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_round_trip_at_their_byte_boundaries() {
        for v in [0, 1, 127, 128, 16_383, 16_384, u64::MAX / 3, u64::MAX] {
            let mut out = Vec::new();
            put_varint(&mut out, v);
            assert_eq!(
                out.len(),
                (64 - v.leading_zeros()).max(1).div_ceil(7) as usize
            );
            let mut rest = out.as_slice();
            assert_eq!(take_varint(&mut rest), Some(v));
            assert!(rest.is_empty());
        }
        // Eleven bytes, or a tenth byte above 1, overflow 64 bits.
        assert_eq!(take_varint(&mut &[0xFF; 11][..]), None);
        assert_eq!(
            take_varint(&mut &[0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x02][..]),
            None
        );
        assert_eq!(take_varint(&mut &[0x80][..]), None);
    }
}
