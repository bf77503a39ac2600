//! The emulator on a pseudo-terminal in real time, behind the real serialport code path.

use std::io::{self, Read, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::Emulator;
use crate::error::{Error, Result};

/// The emulator on a pseudo-terminal, in real time. The driver opens [`PtyEmulator::path`]
/// like any serial port. Dropping it (or [`PtyEmulator::disconnect`]) closes the pty, which
/// the driver sees as a vanished port.
#[derive(Debug)]
pub struct PtyEmulator {
    path: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl PtyEmulator {
    /// Start the emulator on a new pty pair (unix).
    #[cfg(unix)]
    pub fn spawn(emulator: Emulator) -> Result<PtyEmulator> {
        use serialport::{SerialPort, TTYPort};
        let (mut master, slave) = TTYPort::pair()?;
        let path = slave
            .name()
            .ok_or(Error::Unsupported("pty without a name"))?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("fob-emulator".into())
            .spawn(move || {
                // Holding the slave keeps the pty alive while the driver reopens it.
                let _slave = slave;
                let mut emu = emulator;
                let epoch = Instant::now();
                let mut buf = [0u8; 256];
                let mut out = Vec::new();
                while !flag.load(Ordering::Relaxed) {
                    let now = epoch.elapsed();
                    out.clear();
                    emu.take_output(now, &mut out);
                    if !out.is_empty() && master.write_all(&out).is_err() {
                        std::thread::sleep(Duration::from_millis(1));
                    }
                    let now = epoch.elapsed();
                    let next = emu
                        .next_output()
                        .unwrap_or(emu.next_event())
                        .min(emu.next_event());
                    let wait = next
                        .saturating_sub(now)
                        .clamp(Duration::from_micros(100), Duration::from_millis(5));
                    let _ = master.set_timeout(wait);
                    match master.read(&mut buf) {
                        Ok(n) if n > 0 => emu.input(&buf[..n], epoch.elapsed()),
                        Ok(_) => {}
                        Err(e) if e.kind() == io::ErrorKind::TimedOut => {}
                        Err(_) => std::thread::sleep(wait),
                    }
                }
            })?;
        Ok(PtyEmulator {
            path,
            stop,
            thread: Some(thread),
        })
    }

    /// The device path to open (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Stop the emulator and close the pty (the port vanishes for the driver).
    pub fn disconnect(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for PtyEmulator {
    fn drop(&mut self) {
        self.shutdown();
    }
}
