//! The sans-IO record codec: no `std::io`, no clocks, no serial port.
//!
//! [`Decoder::push`] takes whatever bytes a read returned and yields complete records or
//! [`DecodeError`]s; records may straddle reads. Framing follows MAN p.40–42 and p.101:
//! only the first byte of a record has bit 7 set, so after corruption the decoder
//! resynchronises on the next phasing byte and counts what it dropped.
//!
//! [`encode_record`] is the inverse, used by the emulator and the tests.

use crate::command::{RecordFormat, Scale};
use crate::error::DecodeError;
use crate::record::{Options, Record};

/// What one Bird's sub-record looks like on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BirdLayout {
    /// FBB address (0 = standalone); in group mode the address byte that ends the record.
    pub address: u8,
    /// Record format.
    pub format: RecordFormat,
    /// BUTTON MODE 1: one button byte after the words (MAN p.71).
    pub button: bool,
    /// METAL on: one METAL byte after the button byte (MAN p.80).
    pub metal: bool,
    /// Position scale.
    pub scale: Scale,
}

impl BirdLayout {
    /// A Bird with the given address and format, no button or METAL byte, 36 in scale.
    pub const fn new(address: u8, format: RecordFormat) -> BirdLayout {
        BirdLayout {
            address,
            format,
            button: false,
            metal: false,
            scale: Scale::Inches36,
        }
    }

    /// Record length on the wire.
    pub const fn record_len(&self, group: bool) -> usize {
        self.format.record_len(self.button, self.metal, group)
    }
}

/// The records the decoder expects: one Bird, or a group-mode cycle of several
/// (MAN p.129: lowest address first, each sub-record ending with its address byte).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    birds: Vec<BirdLayout>,
    group: bool,
}

impl Layout {
    /// Records from one Bird without an address byte (standalone, or a prefixed POINT).
    pub fn single(bird: BirdLayout) -> Layout {
        Layout {
            birds: vec![bird],
            group: false,
        }
    }

    /// Group mode: sorted by address; an empty list is allowed and decodes nothing.
    pub fn group(mut birds: Vec<BirdLayout>) -> Layout {
        birds.sort_by_key(|b| b.address);
        birds.dedup_by_key(|b| b.address);
        Layout { birds, group: true }
    }

    /// The Birds, in wire order.
    pub fn birds(&self) -> &[BirdLayout] {
        &self.birds
    }

    /// Whether sub-records carry address bytes.
    pub fn is_group(&self) -> bool {
        self.group
    }

    /// Bytes of one complete cycle (one record per Bird).
    pub fn cycle_len(&self) -> usize {
        self.birds.iter().map(|b| b.record_len(self.group)).sum()
    }

    /// Longest sub-record.
    pub fn max_record_len(&self) -> usize {
        self.birds
            .iter()
            .map(|b| b.record_len(self.group))
            .max()
            .unwrap_or(0)
    }
}

/// Running counts kept by a [`Decoder`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecoderStats {
    /// Bytes pushed.
    pub bytes_in: u64,
    /// Records yielded.
    pub records: u64,
    /// Bytes discarded (garbage, cut or mis-addressed records).
    pub dropped_bytes: u64,
    /// Errors yielded.
    pub errors: u64,
}

enum Check {
    Complete(usize),
    Pending,
    Cut(usize),
    WrongAddress(u8),
    /// Complete and addressed correctly, but followed by a byte without the phasing bit.
    Unconfirmed(usize),
    /// Complete and addressed correctly; the byte that would confirm it has not arrived.
    AwaitingConfirmation(usize),
}

/// Stateful sans-IO record decoder.
#[derive(Debug, Clone)]
pub struct Decoder {
    layout: Layout,
    options: Options,
    buf: Vec<u8>,
    pos: usize,
    /// Stream offset of `buf[0]`: bytes pushed before it and since drained or cleared.
    drained: u64,
    /// Stream offset just after the last record yielded.
    record_end: u64,
    /// Index of the Bird expected next in group mode (the layout order).
    next: usize,
    /// The last item was a record taken in order (no bytes dropped since).
    synced: bool,
    skipped: usize,
    /// No more input will come: accept a record without the next byte's confirmation.
    finished: bool,
    stats: DecoderStats,
}

/// Decode one 16-bit word from its LS and MS bytes (MAN p.41):
/// `w = MS << 9 | (LS & 0x7F) << 2`, two's complement.
pub const fn decode_word(ls: u8, ms: u8) -> i16 {
    ((((ms & 0x7F) as u16) << 9) | (((ls & 0x7F) as u16) << 2)) as i16
}

/// Encode one word as (LS, MS) with the phasing bit on the LS byte if `first`
/// (MAN p.41; `fob-protocol.md` §5.1).
pub const fn encode_word(w: i16, first: bool) -> [u8; 2] {
    let u = w as u16;
    let ls = ((u >> 2) & 0x7F) as u8 | if first { 0x80 } else { 0 };
    let ms = ((u >> 9) & 0x7F) as u8;
    [ls, ms]
}

/// Append one record: the words with phasing on the first byte, then the plain button,
/// METAL and group address bytes in that order (MAN p.40, p.71, p.80; the METAL byte
/// before the address byte is the `fob-protocol.md` §4.4 assumption).
pub fn encode_record(
    words: &[i16],
    button: Option<u8>,
    metal: Option<u8>,
    address: Option<u8>,
    out: &mut Vec<u8>,
) {
    for (i, &w) in words.iter().enumerate() {
        out.extend_from_slice(&encode_word(w, i == 0));
    }
    out.extend(button.into_iter().chain(metal).chain(address));
}

impl Decoder {
    /// A decoder for the given layout and options.
    pub fn new(layout: Layout, options: Options) -> Decoder {
        Decoder {
            layout,
            options,
            buf: Vec::with_capacity(256),
            pos: 0,
            drained: 0,
            record_end: 0,
            next: 0,
            synced: true,
            skipped: 0,
            finished: false,
            stats: DecoderStats::default(),
        }
    }

    /// The current layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Switch layout (after a format change); buffered bytes are kept.
    pub fn set_layout(&mut self, layout: Layout) {
        self.layout = layout;
        self.next = 0;
    }

    /// Counts so far.
    pub fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Bytes held that do not yet form a complete record.
    pub fn pending_bytes(&self) -> usize {
        self.buf.len() - self.pos
    }

    /// Stream offset (counted like [`DecoderStats::bytes_in`]) just after the last record
    /// yielded: its last byte came with the push that covers offset `record_end() - 1`,
    /// which may be the push before the one that yielded it (a record that a longer one
    /// could begin like waits for the byte after it, the next record's phasing byte).
    pub fn record_end(&self) -> u64 {
        self.record_end
    }

    /// Drop buffered bytes (after the host clears the port's input), counting them.
    pub fn clear(&mut self) {
        self.stats.dropped_bytes += self.pending_bytes() as u64;
        self.drained += self.buf.len() as u64;
        self.buf.clear();
        self.pos = 0;
        self.next = 0;
        self.skipped = 0;
    }

    /// Append bytes and iterate over what can now be decoded. Dropping the iterator early
    /// keeps the rest buffered for the next call.
    pub fn push<'a>(&'a mut self, bytes: &[u8]) -> Decoded<'a> {
        self.finished = false;
        if self.pos > 0 && (self.pos == self.buf.len() || self.pos >= 4096) {
            self.buf.drain(..self.pos);
            self.drained += self.pos as u64;
            self.pos = 0;
        }
        self.buf.extend_from_slice(bytes);
        self.stats.bytes_in += bytes.len() as u64;
        Decoded { decoder: self }
    }

    /// Signal the end of input (end of a capture file) and decode what remains: a record
    /// found while resynchronising no longer waits for the following byte. The bytes of a
    /// final incomplete record stay counted in [`Decoder::pending_bytes`].
    pub fn finish(&mut self) -> Decoded<'_> {
        self.finished = true;
        Decoded { decoder: self }
    }

    /// Decode the next item from buffered bytes, if any is complete.
    pub fn poll(&mut self) -> Option<Result<Record, DecodeError>> {
        let item = self.poll_inner();
        match item {
            Some(Ok(_)) => self.stats.records += 1,
            Some(Err(_)) => self.stats.errors += 1,
            None => {}
        }
        item
    }

    fn poll_inner(&mut self) -> Option<Result<Record, DecodeError>> {
        loop {
            let avail = &self.buf[self.pos..];
            let first = *avail.first()?;
            if first & 0x80 == 0 {
                // MAN p.101: read byte-wise until a byte with bit 7 set.
                let n = avail
                    .iter()
                    .position(|b| b & 0x80 != 0)
                    .unwrap_or(avail.len());
                self.skip(n);
                if self.pos == self.buf.len() {
                    return None;
                }
                continue;
            }
            if self.skipped > 0 {
                let skipped = std::mem::take(&mut self.skipped);
                return Some(Err(DecodeError::LostSync { skipped }));
            }
            if self.layout.birds.is_empty() {
                self.skip(1);
                continue;
            }
            if let Some(item) = self.frame() {
                return item;
            }
        }
    }

    fn skip(&mut self, n: usize) {
        self.synced = false;
        self.pos += n;
        self.skipped += n;
        self.stats.dropped_bytes += n as u64;
    }

    /// `confirm`: while searching, a complete candidate must be followed by a phasing byte
    /// (or the end of input), so a shorter Bird's layout cannot match inside a longer record.
    fn check(&self, index: usize, confirm: bool) -> Check {
        let avail = &self.buf[self.pos..];
        let bird = &self.layout.birds[index];
        let len = bird.record_len(self.layout.group);
        let seen = avail.len().min(len);
        if let Some(at) = avail[1..seen].iter().position(|b| b & 0x80 != 0) {
            return Check::Cut(at + 1);
        }
        if avail.len() < len {
            return Check::Pending;
        }
        if self.layout.group && avail[len - 1] != bird.address {
            return Check::WrongAddress(avail[len - 1]);
        }
        if confirm {
            match avail.get(len) {
                Some(b) if b & 0x80 == 0 => return Check::Unconfirmed(len),
                None if !self.finished => return Check::AwaitingConfirmation(len),
                _ => {}
            }
        }
        Check::Complete(len)
    }

    /// `None`: try again (a byte was dropped); `Some(None)`: need more input.
    ///
    /// The Bird expected next (group mode: cyclic order, MAN p.129) is tried first. In
    /// sync it needs no confirmation unless another Bird's record is longer: then, when a
    /// whole record was lost, the start of the next Bird's record can fit the expected
    /// Bird's length and address, so the byte after it must be a phasing byte. The cycle's
    /// last record is taken without waiting for that byte (the next cycle's first byte
    /// comes only with the next measurement); every other record waits at most one byte
    /// time. If the expected Bird does not fit, every other Bird's layout is tried; those
    /// must be confirmed by a following phasing byte, else the longest matching one is
    /// taken.
    fn frame(&mut self) -> Option<Option<Result<Record, DecodeError>>> {
        let n = self.layout.birds.len();
        let i = self.next % n;
        let group = self.layout.group;
        let lens = || self.layout.birds.iter().map(|b| b.record_len(group));
        let first_len = self.layout.birds[0].record_len(group);
        let confirm = lens().any(|len| len != first_len);
        let own_len = self.layout.birds[i].record_len(group);
        let a_longer_record_may_start_here = lens().any(|len| len > own_len);
        let expected = match self.check(
            i,
            confirm && (!self.synced || a_longer_record_may_start_here),
        ) {
            Check::Complete(len) => return Some(Some(Ok(self.take(i, len)))),
            Check::AwaitingConfirmation(len) if self.synced && i + 1 == n => {
                return Some(Some(Ok(self.take(i, len))));
            }
            Check::Pending | Check::AwaitingConfirmation(_) if !self.finished => {
                return Some(None);
            }
            failure => failure,
        };
        let mut pending = false;
        let mut unconfirmed = match expected {
            Check::Unconfirmed(len) => Some((i, len)),
            _ => None,
        };
        let expected_unconfirmed = unconfirmed.is_some();
        for k in (1..n).map(|d| (i + d) % n) {
            match self.check(k, confirm) {
                Check::Complete(len) => return Some(Some(Ok(self.take(k, len)))),
                Check::Pending | Check::AwaitingConfirmation(_) => pending = !self.finished,
                Check::Unconfirmed(len) => {
                    if !expected_unconfirmed && unconfirmed.is_none_or(|(_, l)| len > l) {
                        unconfirmed = Some((k, len));
                    }
                }
                Check::Cut(_) | Check::WrongAddress(_) => {}
            }
        }
        if pending {
            return Some(None);
        }
        // No candidate is confirmed by a following phasing byte (garbage follows): take
        // the expected Bird if it fits, else the longest fitting one.
        if let Some((k, len)) = unconfirmed {
            return Some(Some(Ok(self.take(k, len))));
        }
        let want = self.layout.birds[i];
        match expected {
            Check::Cut(at) => {
                // The record of Bird `i` is lost; the next one is most likely Bird `i + 1`.
                self.pos += at;
                self.stats.dropped_bytes += at as u64;
                self.next = (i + 1) % n;
                self.synced = false;
                Some(Some(Err(DecodeError::BadPhasing {
                    at,
                    expected: want.record_len(self.layout.group),
                })))
            }
            Check::WrongAddress(got) => {
                self.synced = false;
                self.pos += 1;
                self.stats.dropped_bytes += 1;
                Some(Some(Err(DecodeError::BadAddress {
                    expected: want.address,
                    got,
                })))
            }
            _ => {
                self.skip(1);
                None
            }
        }
    }

    fn take(&mut self, index: usize, len: usize) -> Record {
        let bird = self.layout.birds[index];
        let bytes = &self.buf[self.pos..self.pos + len];
        let nw = bird.format.words();
        let mut words = [0i16; 12];
        for (i, w) in words.iter_mut().take(nw).enumerate() {
            *w = decode_word(bytes[2 * i], bytes[2 * i + 1]);
        }
        let mut rec = Record::from_words(bird.format, &words[..nw], bird.scale, &self.options);
        rec.bird = bird.address;
        let mut tail = bytes[2 * nw..].iter().copied();
        if bird.button {
            rec.button = tail.next();
        }
        if bird.metal {
            rec.metal = tail.next();
        }
        if self.layout.group {
            rec.address = tail.next();
        }
        self.pos += len;
        self.record_end = self.drained + self.pos as u64;
        self.next = (index + 1) % self.layout.birds.len();
        self.synced = true;
        rec
    }
}

/// Iterator returned by [`Decoder::push`].
#[derive(Debug)]
pub struct Decoded<'a> {
    decoder: &'a mut Decoder,
}

impl Iterator for Decoded<'_> {
    type Item = Result<Record, DecodeError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.decoder.poll()
    }
}
