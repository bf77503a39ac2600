//! Shared helpers for the fob-driver integration tests.
#![allow(dead_code)]

use std::path::Path;

use fob_driver::codec::encode_record;
use fob_driver::emulator::{Emulator, EmulatorConfig, MotionSource, VirtualPort};
use fob_driver::{
    BirdLayout, DecodeError, Decoder, Error, Flock, Layout, Options, Record, RecordFormat,
    TimedRecord, Transport,
};
use proptest::test_runner::{Config, RngSeed};

/// Cases of a fuzz run: `cases`, or for a long run `PROPTEST_CASES` if it is set.
pub fn fuzz_cases(cases: u32, long: bool) -> u32 {
    let env = || std::env::var("PROPTEST_CASES").ok()?.parse().ok();
    if long { env().unwrap_or(cases) } else { cases }
}

/// A committed file of `tests/data`.
pub fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// `capture.bin` in a fresh scratch directory of this test process named after `name`.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fob-driver-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join("capture.bin")
}

/// Tolerance for values that went through 14-bit quantisation (radians or fractions).
pub const EPS_WORD: f64 = 1e-3;

/// A proptest configuration of `cases` cases from a fixed seed, without persistence: the
/// same cases on every run.
pub fn fixed_cases(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// The first `n` records `f` streams (the stream left running), or the first error.
pub fn stream_records<T: Transport>(f: &mut Flock<T>, n: usize) -> Result<Vec<TimedRecord>, Error> {
    f.stream()?.take(n).collect()
}

/// A finished live capture at `bin` of two Birds in group mode on the virtual clock, Bird
/// `bird` in `format`: the `count` records streamed and those of the stop reply, as the driver
/// received them.
pub fn live_capture(
    bin: &Path,
    motion: Box<dyn MotionSource>,
    (bird, format): (u8, RecordFormat),
    count: usize,
) -> Vec<TimedRecord> {
    let port = VirtualPort::new(Emulator::new(EmulatorConfig::flock(2), motion).unwrap());
    let mut f = Flock::new(port, Options::default());
    f.identify().unwrap();
    f.auto_configure(2).unwrap();
    f.set_format(bird, format).unwrap();
    f.set_group_mode(true).unwrap();
    f.start_capture(bin, 115_200, 103.3).unwrap();
    let mut live = stream_records(&mut f, count).unwrap();
    live.extend(f.stop().unwrap());
    f.finish_capture().unwrap();
    live
}

/// Parse a hex string like "C8 08 51".
pub fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).expect("hex byte"))
        .collect()
}

/// Push `bytes` into `decoder` in pieces of the sizes `chunks` gives in turn (clamped to what
/// is left, at least 1 byte; 1 when `chunks` is empty), then finish it: each decoded item goes to
/// `item`.
pub fn push_chunked(
    decoder: &mut Decoder,
    bytes: &[u8],
    chunks: &[usize],
    mut item: impl FnMut(Result<Record, DecodeError>),
) {
    let mut rest = bytes;
    let mut sizes = chunks.iter().cycle();
    while !rest.is_empty() {
        let n = (*sizes.next().unwrap_or(&1)).clamp(1, rest.len());
        let (now, later) = rest.split_at(n);
        rest = later;
        decoder.push(now).for_each(&mut item);
    }
    decoder.finish().for_each(item);
}

/// Decode all of `bytes` in one push and split records from errors.
pub fn decode_all(layout: Layout, bytes: &[u8]) -> (Vec<Record>, Vec<DecodeError>) {
    let mut d = Decoder::new(layout, Options::default());
    let mut recs = Vec::new();
    let mut errs = Vec::new();
    for item in d.push(bytes) {
        match item {
            Ok(r) => recs.push(r),
            Err(e) => errs.push(e),
        }
    }
    (recs, errs)
}

/// Words of a record with the low two bits cleared (what survives the link, MAN p.41).
pub fn quantise(words: &[i16]) -> Vec<i16> {
    words.iter().map(|w| w & !3).collect()
}

/// Encode one record for a layout entry.
pub fn encode_for(bird: &BirdLayout, group: bool, words: &[i16], button: u8, metal: u8) -> Vec<u8> {
    let mut out = Vec::new();
    encode_record(
        words,
        bird.button.then_some(button),
        bird.metal.then_some(metal),
        group.then_some(bird.address),
        &mut out,
    );
    out
}

/// A standalone POSITION/ANGLES layout.
pub fn standalone(format: RecordFormat) -> Layout {
    Layout::single(BirdLayout::new(0, format))
}

/// One step of a scripted conversation: the exact bytes the driver must write, and the
/// bytes the "Bird" answers with.
pub struct Step {
    pub expect: Vec<u8>,
    pub reply: Vec<u8>,
}

/// `Step` from hex strings.
pub fn step(expect: &str, reply: &str) -> Step {
    Step {
        expect: hex(expect),
        reply: hex(reply),
    }
}

/// A scripted transport on a virtual clock (eldruin/lsm303agr-rs style): writes are
/// checked byte for byte against the script; replies become readable; after the script's
/// last reply is read, reads time out, or fail with `BrokenPipe` if `vanish` is set.
pub struct Script {
    steps: std::collections::VecDeque<Step>,
    written: Vec<u8>,
    pub log: Vec<u8>,
    input: std::collections::VecDeque<u8>,
    now: std::time::Duration,
    timeout: std::time::Duration,
    pub vanish: bool,
    /// Bytes handed out per read (to exercise records straddling reads).
    pub chunk: usize,
}

impl Script {
    pub fn new(steps: Vec<Step>) -> Script {
        Script {
            steps: steps.into(),
            written: Vec::new(),
            log: Vec::new(),
            input: Default::default(),
            now: std::time::Duration::ZERO,
            timeout: std::time::Duration::from_millis(50),
            vanish: false,
            chunk: 5,
        }
    }

    pub fn done(&self) -> bool {
        self.steps.is_empty() && self.written.is_empty()
    }
}

impl std::io::Write for Script {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.written.extend_from_slice(buf);
        self.log.extend_from_slice(buf);
        while let Some(s) = self.steps.front() {
            let n = s.expect.len();
            if self.written.len() < n {
                assert_eq!(
                    &s.expect[..self.written.len()],
                    &self.written[..],
                    "driver wrote"
                );
                break;
            }
            assert_eq!(&self.written[..n], &s.expect[..], "driver wrote");
            self.written.drain(..n);
            let s = self.steps.pop_front().expect("step");
            self.input.extend(s.reply);
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl std::io::Read for Script {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.input.is_empty() {
            if self.vanish && self.steps.is_empty() {
                return Err(std::io::ErrorKind::BrokenPipe.into());
            }
            self.now += self.timeout;
            return Err(std::io::ErrorKind::TimedOut.into());
        }
        let n = buf.len().min(self.chunk).min(self.input.len());
        for b in buf.iter_mut().take(n) {
            *b = self.input.pop_front().expect("byte");
        }
        self.now += std::time::Duration::from_micros(100);
        Ok(n)
    }
}

impl fob_driver::Transport for Script {
    fn set_rts(&mut self, _: bool) -> fob_driver::Result<()> {
        Ok(())
    }
    fn set_dtr(&mut self, _: bool) -> fob_driver::Result<()> {
        Ok(())
    }
    fn carrier_detect(&mut self) -> fob_driver::Result<Option<bool>> {
        Ok(Some(true))
    }
    fn has_modem_lines(&self) -> bool {
        true
    }
    fn clear_input(&mut self) -> fob_driver::Result<()> {
        self.input.clear();
        Ok(())
    }
    fn wait(&mut self, d: std::time::Duration) {
        self.now += d;
    }
    fn now(&self) -> std::time::Duration {
        self.now
    }
    fn set_read_timeout(&mut self, d: std::time::Duration) -> fob_driver::Result<()> {
        self.timeout = d;
        Ok(())
    }
}
