//! The [`Transport`] trait: `Read + Write` plus the modem lines, input flush and clock the
//! protocol needs; implemented for serialport ports ([`Serial`]), for [`crate::Replay`]
//! and for the in-process [`crate::emulator::VirtualPort`].
//!
//! Read contract: `Ok(n > 0)` bytes, `Ok(0)` end of stream (replay reached the end),
//! `Err` of kind `TimedOut`/`WouldBlock` nothing within the read timeout.

use std::io::{self, Read, Write};
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, DataBits, FlowControl, Parity, SerialPort, StopBits};

use crate::error::{Error, Result};

/// Baud rates selectable on the Bird's DIP switches, normal addressing (MAN p.20).
pub const BAUD_RATES: [u32; 7] = [2400, 4800, 9600, 19200, 38400, 57600, 115200];

/// Line time of one byte: 1 start + 8 data + 1 stop bits (MAN p.30, 8N1).
pub fn byte_time(baud: u32) -> Duration {
    Duration::from_secs_f64(10.0 / f64::from(baud.max(1)))
}

/// A byte link to a Bird.
pub trait Transport: Read + Write {
    /// Drive RTS. Asserted holds the Bird in reset (MAN p.29–30).
    fn set_rts(&mut self, asserted: bool) -> Result<()>;
    /// Drive DTR. Low makes the Bird withhold all output (MAN p.30).
    fn set_dtr(&mut self, asserted: bool) -> Result<()>;
    /// Carrier detect (high while the Bird flies), `None` if the port cannot tell.
    fn carrier_detect(&mut self) -> Result<Option<bool>>;
    /// Whether RTS/DTR can be driven (a pseudo-terminal cannot).
    fn has_modem_lines(&self) -> bool;
    /// Discard bytes received but not yet read.
    fn clear_input(&mut self) -> Result<()>;
    /// Wait (real sleep, virtual clock advance, or nothing for a replay).
    fn wait(&mut self, d: Duration);
    /// Time since the transport was created, on its own clock.
    fn now(&self) -> Duration;
    /// Longest time one `read` blocks.
    fn set_read_timeout(&mut self, d: Duration) -> Result<()>;
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn set_rts(&mut self, asserted: bool) -> Result<()> {
        (**self).set_rts(asserted)
    }
    fn set_dtr(&mut self, asserted: bool) -> Result<()> {
        (**self).set_dtr(asserted)
    }
    fn carrier_detect(&mut self) -> Result<Option<bool>> {
        (**self).carrier_detect()
    }
    fn has_modem_lines(&self) -> bool {
        (**self).has_modem_lines()
    }
    fn clear_input(&mut self) -> Result<()> {
        (**self).clear_input()
    }
    fn wait(&mut self, d: Duration) {
        (**self).wait(d)
    }
    fn now(&self) -> Duration {
        (**self).now()
    }
    fn set_read_timeout(&mut self, d: Duration) -> Result<()> {
        (**self).set_read_timeout(d)
    }
}

/// A serialport port as a [`Transport`], on the wall clock.
pub struct Serial {
    port: Box<dyn SerialPort>,
    epoch: Instant,
    modem_lines: bool,
}

impl std::fmt::Debug for Serial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Serial")
            .field("modem_lines", &self.modem_lines)
            .finish_non_exhaustive()
    }
}

impl Serial {
    /// Open `path` raw 8N1 without flow control (MAN p.30; `fob-protocol.md` §1.1, §16
    /// item 1), then set DTR asserted and RTS deasserted explicitly: an asserted RTS holds
    /// the Bird in reset (§1.3). A port whose modem lines cannot be driven (a
    /// pseudo-terminal) is accepted; [`Transport::has_modem_lines`] then says `false`.
    pub fn open(path: &str, baud: u32) -> Result<Self> {
        if !BAUD_RATES.contains(&baud) {
            return Err(Error::InvalidArgument(
                "baud must be a DIP-switch rate: 2400 … 115200 (MAN p.20)",
            ));
        }
        let port = serialport::new(path, baud)
            .data_bits(DataBits::Eight)
            .parity(Parity::None)
            .stop_bits(StopBits::One)
            .flow_control(FlowControl::None)
            .timeout(Duration::from_millis(50))
            .open()?;
        Ok(Serial::from_port(port))
    }

    /// Wrap an already open port and put the modem lines in the flying state.
    pub fn from_port(mut port: Box<dyn SerialPort>) -> Self {
        let dtr = port.write_data_terminal_ready(true).is_ok();
        let rts = port.write_request_to_send(false).is_ok();
        Serial {
            port,
            epoch: Instant::now(),
            modem_lines: dtr && rts,
        }
    }

    /// The wrapped port.
    pub fn get_ref(&self) -> &dyn SerialPort {
        &*self.port
    }
}

impl Read for Serial {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.port.read(buf)
    }
}

impl Write for Serial {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.port.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.port.flush()
    }
}

impl Transport for Serial {
    fn set_rts(&mut self, asserted: bool) -> Result<()> {
        if !self.modem_lines {
            return Err(Error::Unsupported("RTS"));
        }
        Ok(self.port.write_request_to_send(asserted)?)
    }
    fn set_dtr(&mut self, asserted: bool) -> Result<()> {
        if !self.modem_lines {
            return Err(Error::Unsupported("DTR"));
        }
        Ok(self.port.write_data_terminal_ready(asserted)?)
    }
    fn carrier_detect(&mut self) -> Result<Option<bool>> {
        if !self.modem_lines {
            return Ok(None);
        }
        Ok(self.port.read_carrier_detect().ok())
    }
    fn has_modem_lines(&self) -> bool {
        self.modem_lines
    }
    fn clear_input(&mut self) -> Result<()> {
        Ok(self.port.clear(ClearBuffer::Input)?)
    }
    fn wait(&mut self, d: Duration) {
        std::thread::sleep(d);
    }
    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }
    fn set_read_timeout(&mut self, d: Duration) -> Result<()> {
        Ok(self.port.set_timeout(d)?)
    }
}
