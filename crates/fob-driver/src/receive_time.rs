//! Receive times of decoded records: the time of the read that brought a record's last
//! byte. The [`Decoder`](crate::codec::Decoder) may yield a record one read later, when
//! the byte that confirms it arrives, so the time of the read before is kept too.

use std::time::Duration;

/// The last two reads pushed into a decoder: where each starts in the stream and when it
/// arrived.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ReceiveTimes {
    previous: Duration,
    current_start: u64,
    current: Duration,
}

impl ReceiveTimes {
    /// A read whose first byte is at stream offset `start` (the decoder's `bytes_in`
    /// before the push) arrived at `time`. An empty read before it is forgotten.
    pub(crate) fn read(&mut self, start: u64, time: Duration) {
        if start > self.current_start {
            self.previous = self.current;
        }
        self.current_start = start;
        self.current = time;
    }

    /// The receive time of a record that ends at stream offset `end`
    /// ([`Decoder::record_end`](crate::codec::Decoder::record_end)).
    pub(crate) fn of(&self, end: u64) -> Duration {
        if end <= self.current_start {
            self.previous
        } else {
            self.current
        }
    }
}
