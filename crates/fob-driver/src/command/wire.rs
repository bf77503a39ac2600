//! Command data on the wire: plain bytes, words LSB first in two's complement, no phasing
//! bits (MAN p.66, p.111). [`Encoded`] writes a command, [`Reader`] reads its data back.

/// Longest encoding: a two-byte prefix plus CHANGE VALUE with a 14-byte table.
pub const MAX_COMMAND_LEN: usize = 18;

/// A command's bytes in a small fixed array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encoded {
    buf: [u8; MAX_COMMAND_LEN],
    len: usize,
}

impl Encoded {
    pub(super) const fn empty() -> Self {
        Encoded {
            buf: [0; MAX_COMMAND_LEN],
            len: 0,
        }
    }

    pub(super) fn byte(&mut self, b: u8) {
        // MAX_COMMAND_LEN covers the longest command; a longer one is a bug caught in tests.
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    pub(super) fn word(&mut self, w: u16) {
        let [lo, hi] = w.to_le_bytes();
        self.byte(lo);
        self.byte(hi);
    }

    pub(super) fn signed_words(&mut self, words: &[i16]) {
        for &w in words {
            self.word(w as u16);
        }
    }

    /// The encoded bytes.
    pub fn as_slice(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

impl AsRef<[u8]> for Encoded {
    fn as_ref(&self) -> &[u8] {
        self.as_slice()
    }
}

/// The data bytes of one command, exactly as many as the command table says; every read
/// names what it found wrong.
#[derive(Debug)]
pub(super) struct Reader<'a>(&'a [u8]);

/// Reads past the data: the command table and the data reader disagree (a bug the round
/// trip tests catch).
const SHORT: &str = "fewer data bytes than the command table gives";

impl<'a> Reader<'a> {
    pub(super) fn new(data: &'a [u8]) -> Self {
        Reader(data)
    }

    pub(super) fn byte(&mut self) -> Result<u8, &'static str> {
        let (&b, rest) = self.0.split_first().ok_or(SHORT)?;
        self.0 = rest;
        Ok(b)
    }

    pub(super) fn word(&mut self) -> Result<u16, &'static str> {
        Ok(u16::from_le_bytes([self.byte()?, self.byte()?]))
    }

    pub(super) fn signed_words<const N: usize>(&mut self) -> Result<[i16; N], &'static str> {
        let mut words = [0; N];
        for w in &mut words {
            *w = self.word()? as i16;
        }
        Ok(words)
    }

    pub(super) fn words<const N: usize>(&mut self) -> Result<[u16; N], &'static str> {
        let mut words = [0; N];
        for w in &mut words {
            *w = self.word()?;
        }
        Ok(words)
    }

    /// A byte value sent as a word (MAN p.111: value in the LSB, MSB zero).
    pub(super) fn byte_word(&mut self) -> Result<u8, &'static str> {
        u8::try_from(self.word()?).map_err(|_| "word value above 255 where a byte value goes")
    }

    /// A 0/1 flag byte.
    pub(super) fn flag(&mut self) -> Result<bool, &'static str> {
        match self.byte()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err("flag byte other than 0 or 1"),
        }
    }
}
