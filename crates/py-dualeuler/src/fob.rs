//! `dualeuler.fob`: the Flock of Birds driver (`fob-driver`) — decoding bytes, reading
//! captures, a live `Flock` and the emulator on a pseudo-terminal.
//!
//! Thin wrappers: the decoder, replay, serial driver and emulator are the crate's; this file
//! converts records into numpy arrays ([`Records`]) and driver errors into Python exceptions
//! ([`driver_error`]). Every read of a port or file runs detached from the interpreter.

use std::collections::BTreeMap;
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

use fob_driver::codec::{BirdLayout, Decoder, Layout};
use fob_driver::emulator::{
    Counter, Emulator, EmulatorConfig, Noise, Ports, PoseTable, PtyEmulator,
};
use fob_driver::transport::BAUD_RATES;
use fob_driver::{Error, Flock, Options, RecordFormat, Replay, Scale, Serial, TimedRecord};
use nalgebra::Vector3;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTimeoutError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};

use crate::convert::{internal, not_contiguous, output, put_rows};
use crate::error::guarded;
use crate::protocols::closes_on_exit;

create_exception!(
    dualeuler._core,
    FlockError,
    PyOSError,
    "A Flock of Birds port, device or capture problem (timeouts raise TimeoutError)."
);

/// The Python exception of a driver error; `context` says what was being done.
pub(crate) fn driver_error(error: &Error, context: &str) -> PyErr {
    let message = format!("{context}: {error}");
    match error {
        Error::Timeout { .. } => PyTimeoutError::new_err(message),
        // Bad arguments, not port or device problems.
        Error::BadPoseTable { .. } | Error::InvalidConfig(_) => PyValueError::new_err(message),
        Error::Io(e) if e.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        _ => FlockError::new_err(message),
    }
}

/// Birds on one port: 0 (a standalone Bird) to 14, the most normal addressing reaches
/// (MAN p.98).
const MAX_BIRDS: i128 = 14;

/// An integer argument that `valid` accepts, as `T`; else a `ValueError` naming the
/// argument, what it must be and the value.
fn int_arg<T: TryFrom<i128>>(
    value: i128,
    name: &str,
    must_be: &str,
    valid: impl Fn(i128) -> bool,
) -> PyResult<T> {
    valid(value)
        .then(|| T::try_from(value).ok())
        .flatten()
        .ok_or_else(|| PyValueError::new_err(format!("{name} must be {must_be}, got {value}")))
}

/// A `baudrate=` argument: one of the Bird's DIP-switch rates (MAN p.20).
fn baudrate_arg(baudrate: i128) -> PyResult<u32> {
    let rates: Vec<String> = BAUD_RATES.iter().map(u32::to_string).collect();
    let must_be = format!("one of {} (the DIP-switch rates)", rates.join(", "));
    int_arg(baudrate, "baudrate", &must_be, |b| {
        u32::try_from(b).is_ok_and(|b| BAUD_RATES.contains(&b))
    })
}

/// A `birds=` argument.
fn birds_arg(birds: i128) -> PyResult<u8> {
    int_arg(birds, "birds", "0 (a standalone Bird) to 14", |n| {
        (0..=MAX_BIRDS).contains(&n)
    })
}

/// The units AUTO-CONFIG counts (MAN p.131): the Birds, and with `erc` the Extended Range
/// Controller at address 1 before them (normal addressing reaches 14 units).
fn units_arg(birds: u8, erc: bool) -> PyResult<u8> {
    match (birds, erc) {
        (n, false) => Ok(n),
        (n @ 1..=13, true) => Ok(n + 1),
        (n, true) => Err(PyValueError::new_err(format!(
            "birds must be 1 to 13 with erc=True (the ERC is a unit of its own, at address 1), \
             got {n}"
        ))),
    }
}

/// The format named by a Python string: the driver's kebab-case names (`FromStr`).
fn record_format(name: &str) -> PyResult<RecordFormat> {
    name.parse()
        .map_err(|e: fob_driver::UnknownName| PyValueError::new_err(format!("format: {e}")))
}

/// The scale of a `scale_inches=` value.
fn scale(inches: f64) -> PyResult<Scale> {
    [Scale::Inches36, Scale::Inches72, Scale::Inches144]
        .into_iter()
        .find(|s| s.inches() == inches)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "scale_inches must be 36, 72 or 144 (the Bird's full scales), got {inches}"
            ))
        })
}

/// Stream-level counts shared by every Bird's [`Records`].
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
struct Counts {
    dropped_bytes: u64,
    decode_errors: u64,
    truncated: bool,
}

/// Decoded Flock of Birds records of one Bird, as numpy arrays (one row per record).
///
/// Attributes
/// ----------
/// format : str
///     The record format, e.g. ``"position-angles"``.
/// bird : ndarray of uint8, shape (N,)
///     The Bird's FBB address (0 standalone).
/// time : ndarray, shape (N,), or None
///     Receive time in seconds since the port was opened (captures and live ports; None
///     from ``decode``).
/// position : ndarray, shape (N, 3), or None
///     Position in millimetres, transmitter frame (formats with a position).
/// rotation : ndarray, shape (N, 3, 3), or None
///     The sensor's orientation ``R_s`` (sensor to transmitter), ``R_s[n, row, col]``
///     (formats with an orientation).
/// raw : ndarray of int16, shape (N, W)
///     The W 16-bit words as received, after the 7-bit unpacking.
/// button : ndarray of uint8, shape (N,), or None
///     The button byte (button mode on).
/// dropped_bytes : int
///     Bytes of the stream that were discarded (garbage, cut or mis-addressed records).
/// decode_errors : int
///     Framing problems met in the stream.
/// truncated : bool
///     Whether a capture ends inside a record or before its writer finished it.
///
/// Examples
/// --------
/// >>> from dualeuler import fob
/// >>> records = fob.decode(bytes([0xC8, 0x08, 0x51, 0x19, 0x59, 0x2A]), "position")
/// >>> records.raw.tolist()  # the manual's worked example
/// [[4384, 13124, 21860]]
/// >>> len(records), records.position.shape
/// (1, (1, 3))
#[pyclass(frozen, module = "dualeuler._core")]
#[derive(Debug)]
pub(crate) struct Records {
    /// The record format.
    #[pyo3(get)]
    format: &'static str,
    /// FBB addresses, shape (N,).
    #[pyo3(get)]
    bird: Py<PyArrayDyn<u8>>,
    /// Receive times in seconds, shape (N,), or None.
    #[pyo3(get)]
    time: Option<Py<PyArrayDyn<f64>>>,
    /// Positions in millimetres, shape (N, 3), or None.
    #[pyo3(get)]
    position: Option<Py<PyArrayDyn<f64>>>,
    /// Sensor orientations ``R_s``, shape (N, 3, 3), or None.
    #[pyo3(get)]
    rotation: Option<Py<PyArrayDyn<f64>>>,
    /// The raw words, shape (N, W).
    #[pyo3(get)]
    raw: Py<PyArrayDyn<i16>>,
    /// Button bytes, shape (N,), or None.
    #[pyo3(get)]
    button: Option<Py<PyArrayDyn<u8>>>,
    counts: Counts,
}

impl Records {
    /// The arrays of `records`, all of `bird`'s layout.
    fn new(
        py: Python<'_>,
        bird: &BirdLayout,
        records: &[&TimedRecord],
        timed: bool,
        counts: Counts,
    ) -> PyResult<Self> {
        let n = records.len();
        let format = bird.format;
        let words = format.words();
        let birds = output::<u8>(py, n, true, &[]);
        let time = output::<f64>(py, n, true, &[]);
        let position = output::<f64>(py, n, true, &[3]);
        let rotation = output::<f64>(py, n, true, &[3, 3]);
        let raw = output::<i16>(py, n, true, &[words]);
        let button = output::<u8>(py, n, true, &[]);
        {
            let (mut b, mut t, mut p) = (birds.readwrite(), time.readwrite(), position.readwrite());
            let (mut r, mut w, mut k) = (rotation.readwrite(), raw.readwrite(), button.readwrite());
            let (b, t, p) = (
                b.as_slice_mut().map_err(not_contiguous)?,
                t.as_slice_mut().map_err(not_contiguous)?,
                p.as_slice_mut().map_err(not_contiguous)?,
            );
            let (r, w, k) = (
                r.as_slice_mut().map_err(not_contiguous)?,
                w.as_slice_mut().map_err(not_contiguous)?,
                k.as_slice_mut().map_err(not_contiguous)?,
            );
            for (i, item) in records.iter().enumerate() {
                let rec = &item.record;
                b[i] = rec.bird;
                t[i] = item.time.as_secs_f64();
                let position = rec.position.unwrap_or_else(|| Vector3::repeat(f64::NAN));
                p[3 * i..3 * i + 3].copy_from_slice(position.as_slice());
                match rec.rotation() {
                    Some(m) => put_rows(m.matrix(), &mut r[9 * i..9 * i + 9]),
                    None => r[9 * i..9 * i + 9].fill(f64::NAN),
                }
                for (x, &v) in w[words * i..words * (i + 1)]
                    .iter_mut()
                    .zip(rec.raw.as_slice())
                {
                    *x = v;
                }
                k[i] = rec.button.unwrap_or(0);
            }
        }
        Ok(Self {
            format: format.name(),
            bird: birds.unbind(),
            time: timed.then(|| time.unbind()),
            position: format.has_position().then(|| position.unbind()),
            rotation: (format != RecordFormat::Position).then(|| rotation.unbind()),
            raw: raw.unbind(),
            button: bird.button.then(|| button.unbind()),
            counts,
        })
    }
}

#[pymethods]
impl Records {
    /// Bytes discarded in the stream.
    #[getter]
    fn dropped_bytes(&self) -> u64 {
        self.counts.dropped_bytes
    }

    /// Framing problems met in the stream.
    #[getter]
    fn decode_errors(&self) -> u64 {
        self.counts.decode_errors
    }

    /// Whether a capture was cut short.
    #[getter]
    fn truncated(&self) -> bool {
        self.counts.truncated
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.bird.bind(py).shape()[0]
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Records(format='{}', records={}, dropped_bytes={})",
            self.format,
            self.__len__(py),
            self.counts.dropped_bytes
        )
    }
}

/// The [`Records`] of `records` per Bird, as a dict keyed by address (`group`), or one
/// [`Records`] of them all.
fn to_python(
    py: Python<'_>,
    layout: &Layout,
    records: &[TimedRecord],
    timed: bool,
    counts: Counts,
) -> PyResult<Py<PyAny>> {
    if !layout.is_group() {
        let bird = layout
            .birds()
            .first()
            .ok_or_else(|| internal("a layout without a Bird"))?;
        let all: Vec<&TimedRecord> = records.iter().collect();
        return Ok(Py::new(py, Records::new(py, bird, &all, timed, counts)?)?.into_any());
    }
    let mut per_bird: BTreeMap<u8, Vec<&TimedRecord>> = BTreeMap::new();
    for r in records {
        per_bird.entry(r.record.bird).or_default().push(r);
    }
    let dict = PyDict::new(py);
    for bird in layout.birds() {
        if let Some(list) = per_bird.get(&bird.address) {
            dict.set_item(bird.address, Records::new(py, bird, list, timed, counts)?)?;
        }
    }
    Ok(dict.into_any().unbind())
}

/// Decodes Flock of Birds records from bytes.
///
/// Parameters
/// ----------
/// data : bytes
///     The bytes as received from the port: whole records, the first byte of each with its
///     phasing bit. Garbage between records is skipped and counted.
/// format : str
///     ``"position"``, ``"angles"``, ``"matrix"``, ``"position-angles"``,
///     ``"position-matrix"``, ``"quaternion"`` or ``"position-quaternion"``.
/// scale_inches : float, optional
///     The position full scale: 36 (default), 72 or 144 inches.
/// group : bool, optional
///     Group mode: each record ends with its Bird's address byte; the result is a dict keyed
///     by address.
/// button : bool, optional
///     Each record carries a button byte (button mode 1).
/// birds : sequence of int, optional
///     With ``group=True``, the addresses to expect (default: any of 1 to 30).
///
/// Returns
/// -------
/// Records or dict of int to Records
///
/// Raises
/// ------
/// ValueError
///     For an unknown format or scale, and for data that ends inside a record.
///
/// Examples
/// --------
/// >>> from dualeuler import fob
/// >>> data = bytes([0xC8, 0x08, 0x51, 0x19, 0x59, 0x2A, 0x01])  # + group address byte 1
/// >>> by_bird = fob.decode(data, "position", group=True)
/// >>> list(by_bird), by_bird[1].raw.tolist()
/// ([1], [[4384, 13124, 21860]])
#[pyfunction(name = "fob_decode")]
#[pyo3(signature = (data, format, *, scale_inches = 36.0, group = false, button = false, birds = None))]
pub(crate) fn decode_py(
    py: Python<'_>,
    data: &[u8],
    format: &str,
    scale_inches: f64,
    group: bool,
    button: bool,
    birds: Option<Vec<u8>>,
) -> PyResult<Py<PyAny>> {
    let format = record_format(format)?;
    let scale = scale(scale_inches)?;
    let bird = |address| BirdLayout {
        button,
        scale,
        ..BirdLayout::new(address, format)
    };
    let layout = if group {
        let addresses = birds.unwrap_or_else(|| (1..=30).collect());
        Layout::group(addresses.into_iter().map(bird).collect())
    } else {
        Layout::single(bird(0))
    };
    let decoder_layout = layout.clone();
    let (records, stats, trailing) = py.detach(|| {
        guarded(|| {
            let mut decoder = Decoder::new(decoder_layout, Options::default());
            let mut records = Vec::new();
            let first: Vec<_> = decoder.push(data).collect();
            let dropped_before = decoder.stats().dropped_bytes;
            let rest: Vec<_> = decoder.finish().collect();
            for record in first.into_iter().chain(rest).flatten() {
                records.push(TimedRecord {
                    time: Duration::ZERO,
                    record,
                });
            }
            // the bytes of a cut last record: dropped at the end of input, or still pending
            // (as the driver's replay counts them)
            let stats = decoder.stats();
            let trailing = stats.dropped_bytes - dropped_before + decoder.pending_bytes() as u64;
            (records, stats, trailing)
        })
    })?;
    if trailing > 0 {
        return Err(PyValueError::new_err(format!(
            "data ends inside a record: the last {trailing} bytes do not complete a {} record \
             ({} bytes); pass whole records",
            format.name(),
            layout.max_record_len()
        )));
    }
    let counts = Counts {
        dropped_bytes: stats.dropped_bytes,
        decode_errors: stats.errors,
        truncated: false,
    };
    to_python(py, &layout, &records, false, counts)
}

/// Reads a capture file through the driver's decoder: format 2 (``.bin`` with its layout in a
/// header block and, beside it, the ``.idx`` index of receive times) or format 1 (``.bin``
/// with its ``.meta`` sidecar).
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The ``.bin`` file. A format-2 capture without its ``.idx``, or with a damaged one,
///     still yields every record; the times the index no longer holds are estimated from
///     the neighbouring times (or the stream's rate).
///
/// Returns
/// -------
/// Records or dict of int to Records
///     A dict keyed by Bird address for a group-mode capture. ``truncated`` says whether the
///     file was cut short or not finished by its writer (it is read to its last complete
///     record).
///
/// Raises
/// ------
/// FileNotFoundError
///     If the file (or a format-1 capture's sidecar) does not exist.
/// FlockError
///     If the header block or the sidecar cannot be parsed.
///
/// Examples
/// --------
/// >>> import tempfile, pathlib
/// >>> from dualeuler import fob
/// >>> fob.read_capture(pathlib.Path(tempfile.gettempdir()) / "no-such-capture.bin")
/// Traceback (most recent call last):
/// ...
/// FileNotFoundError: cannot read capture ...
#[pyfunction(name = "fob_read_capture")]
pub(crate) fn read_capture_py(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Py<PyAny>> {
    let shown = path.display().to_string();
    let (layout, out) = py
        .detach(|| {
            guarded(|| {
                Replay::open(&path).map(|replay| {
                    let layout = replay.header().layout.clone();
                    (layout, replay.decode(Options::default()))
                })
            })
        })?
        .map_err(|e| driver_error(&e, &format!("cannot read capture {shown:?}")))?;
    let counts = Counts {
        dropped_bytes: out.summary.stats.dropped_bytes,
        decode_errors: out.summary.stats.errors,
        truncated: out.summary.truncated,
    };
    to_python(py, &layout, &out.records, true, counts)
}

/// A live Flock of Birds (or one standalone Bird) on a serial port.
///
/// Opening identifies the unit, auto-configures ``birds`` Birds (0: a standalone Bird), sets
/// every Bird's record format and, with several Birds, group mode. Use it as a context
/// manager (``close`` stops a stream and releases the port). Reads release the interpreter.
///
/// Parameters
/// ----------
/// port : str
///     The serial device, e.g. ``"/dev/ttyUSB0"`` or an ``Emulator``'s ``path``.
/// baudrate : int, optional
///     The DIP-switch rate: 2400, 4800, 9600, 19200, 38400, 57600 or 115200 (default).
/// birds : int, optional
///     Birds to auto-configure on the port, 0 to 14 (default 0: a standalone Bird).
/// erc : bool, optional
///     The Birds' transmitter is an Extended Range Controller at address 1, a unit of its
///     own: ``birds=3, erc=True`` auto-configures 4 units (default False).
/// format : str, optional
///     The record format of every Bird (default ``"position-quaternion"``).
/// timeout : float, optional
///     Seconds to wait for a reply or for the next streamed record, positive and under
///     2**64 (default 0.5).
///
/// Raises
/// ------
/// ValueError
///     If an argument is out of range (checked before the port is opened).
/// FlockError
///     If the port cannot be opened or the device reports an error.
/// TimeoutError
///     If the device does not answer in time.
///
/// Examples
/// --------
/// >>> from dualeuler import fob
/// >>> with fob.Emulator(birds=2, noise="none") as emulator:
/// ...     with fob.Flock(emulator.path, birds=2, format="position-angles") as flock:
/// ...         batch = flock.stream(4)
/// >>> sorted(batch), batch[1].position.shape
/// ([1, 2], (2, 3))
#[pyclass(frozen, module = "dualeuler._core", name = "Flock")]
#[derive(Debug)]
pub(crate) struct PyFlock {
    inner: Mutex<Option<Flock<Serial>>>,
    port: String,
}

impl PyFlock {
    /// The open driver.
    fn lock(&self) -> PyResult<MutexGuard<'_, Option<Flock<Serial>>>> {
        self.inner
            .lock()
            .map_err(|_| internal("a Flock call panicked earlier; the port state is unknown"))
    }

    /// Runs `f` on the open driver, detached.
    fn with<R: Send>(
        &self,
        py: Python<'_>,
        what: &str,
        f: impl FnOnce(&mut Flock<Serial>) -> fob_driver::Result<R> + Send,
    ) -> PyResult<R> {
        let context = format!("{what} on {}", self.port);
        py.detach(|| {
            guarded(|| {
                let mut guard = self.lock()?;
                let flock = guard.as_mut().ok_or_else(|| {
                    FlockError::new_err(format!("{context}: the Flock is closed"))
                })?;
                f(flock).map_err(|e| driver_error(&e, &context))
            })
        })?
    }

    /// The records of `records` in the driver's current layout.
    fn records(&self, py: Python<'_>, records: &[TimedRecord]) -> PyResult<Py<PyAny>> {
        let (layout, stats) = {
            let guard = self.lock()?;
            let flock = guard.as_ref().ok_or_else(|| {
                FlockError::new_err(format!("{}: the Flock is closed", self.port))
            })?;
            let birds = flock.birds().to_vec();
            let layout = if flock.group_mode() {
                Layout::group(birds)
            } else {
                Layout::single(
                    birds
                        .first()
                        .copied()
                        .ok_or_else(|| internal("the driver has no Bird in its layout"))?,
                )
            };
            (layout, flock.decoder_stats())
        };
        let counts = Counts {
            dropped_bytes: stats.dropped_bytes,
            decode_errors: stats.errors,
            truncated: false,
        };
        to_python(py, &layout, records, true, counts)
    }
}

#[pymethods]
impl PyFlock {
    #[new]
    #[pyo3(signature = (port, baudrate = 115_200, *, birds = 0, erc = false, format = "position-quaternion", timeout = 0.5))]
    fn new(
        py: Python<'_>,
        port: String,
        baudrate: i128,
        birds: i128,
        erc: bool,
        format: &str,
        timeout: f64,
    ) -> PyResult<Self> {
        let format = record_format(format)?;
        let baudrate = baudrate_arg(baudrate)?;
        let units = units_arg(birds_arg(birds)?, erc)?;
        // Positive, and short of 2**64 s, the longest Duration.
        let timeout = Duration::try_from_secs_f64(timeout)
            .ok()
            .filter(|t| !t.is_zero())
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "timeout must be a positive number of seconds under 2**64, got {}",
                    PyFloat::new(py, timeout)
                        .repr()
                        .map_or_else(|_| timeout.to_string(), |r| r.to_string())
                ))
            })?;
        let context = format!("cannot open the Flock on {port}");
        let flock = py
            .detach(|| {
                guarded(|| -> fob_driver::Result<Flock<Serial>> {
                    let mut flock = Flock::open(&port, baudrate, Options::default())?;
                    flock.set_reply_timeout(timeout);
                    flock.set_stream_timeout(timeout);
                    flock.identify()?;
                    if units > 0 {
                        flock.auto_configure(units)?;
                    }
                    let addresses: Vec<u8> = flock.birds().iter().map(|b| b.address).collect();
                    for &bird in &addresses {
                        flock.set_format(bird, format)?;
                    }
                    if addresses.len() > 1 {
                        flock.set_group_mode(true)?;
                    }
                    Ok(flock)
                })
            })?
            .map_err(|e| driver_error(&e, &context))?;
        Ok(Self {
            inner: Mutex::new(Some(flock)),
            port,
        })
    }

    /// The port's device path.
    #[getter]
    fn port(&self) -> &str {
        &self.port
    }

    /// One record per Bird (POINT): Records, or a dict keyed by address in group mode.
    fn point(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let records = self.with(py, "POINT", Flock::point)?;
        self.records(py, &records)
    }

    /// Streams ``n`` records (over all Birds) and stops: Records, or a dict keyed by address.
    fn stream(&self, py: Python<'_>, n: i128) -> PyResult<Py<PyAny>> {
        let n: usize = int_arg(n, "n", "a number of records from 0 to 2**63 - 1", |n| {
            (0..=i128::from(i64::MAX)).contains(&n)
        })?;
        let records = self.with(py, "STREAM", |flock| {
            // Grown as records arrive: `n` may be far more than will ever come.
            let mut records = Vec::new();
            let mut stream = flock.stream()?;
            while records.len() < n {
                match stream.next() {
                    Some(Ok(r)) => records.push(r),
                    Some(Err(Error::Decode(_))) => {}
                    Some(Err(e)) => return Err(e),
                    None => break,
                }
            }
            stream.stop()?;
            Ok(records)
        })?;
        self.records(py, &records)
    }

    fn __iter__(slf: Bound<'_, Self>) -> Bound<'_, Self> {
        slf
    }

    /// The next streamed record (streaming starts on the first call; ``close`` stops it).
    fn __next__(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let next = self.with(py, "STREAM", |flock| {
            loop {
                match flock.stream()?.next() {
                    Some(Ok(r)) => return Ok(Some(r)),
                    Some(Err(Error::Decode(_))) => {}
                    Some(Err(e)) => return Err(e),
                    None => return Ok(None),
                }
            }
        })?;
        next.map(|r| self.records(py, &[r])).transpose()
    }

    /// Stops a stream and closes the port (idempotent).
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        let taken = self.lock()?.take();
        if let Some(mut flock) = taken {
            let context = format!("stopping the Flock on {}", self.port);
            py.detach(|| guarded(|| flock.stop().map(drop)))?
                .map_err(|e| driver_error(&e, &context))?;
        }
        Ok(())
    }
}

closes_on_exit!(PyFlock);

/// The Flock of Birds emulator, in real time on a pseudo-terminal, for tests and demos
/// without hardware.
///
/// Parameters
/// ----------
/// birds : int, optional
///     Birds on the port, addresses 1 to ``birds`` (default 3, at most 14); 0 for one
///     standalone Bird.
/// erc : bool, optional
///     An Extended Range Controller at address 1 (the master: its Extended Range
///     Transmitter, no sensor) and the Birds at 2 to ``birds + 1``, positions at 144 in
///     full scale (default False; needs 1 to 13 Birds).
/// noise : {"manual", "resolution", "metal", "none"}, optional
///     The emulator's noise model (the same names as ``dualeuler emulate --noise``):
///     ``"manual"`` (default) the manual's static accuracy as a smooth error field of the
///     sensor's position and orientation plus the resolution noise; ``"resolution"`` the
///     static accuracy as a fixed offset per sensor plus the resolution noise; ``"metal"``
///     ``"manual"`` plus a metal object's distortion; ``"none"`` no noise (the record
///     words still quantise).
/// seed : int, optional
///     Noise seed (default 1).
/// motion : str or os.PathLike, optional
///     ``"counter"`` (numbered poses, default) or a pose-table file (lines
///     ``t_s bird x_mm y_mm z_mm qw qx qy qz``).
/// baudrate : int, optional
///     The emulated line rate, a DIP-switch rate (default 115200).
/// rate : float, optional
///     The measurement rate at power-up, 1 to 200 Hz (default the Bird's, about 103.3 Hz).
/// ports : {"single", "per-bird"}, optional
///     One port on the master (default) or the multiple RS-232 configuration: one
///     pseudo-terminal per Bird (``paths``, the master's first), each taking its Bird's
///     commands and streaming its Bird's records; a flock only.
///
/// Raises
/// ------
/// ValueError
///     If an argument is out of range (also a rate of 0, NaN or infinity) or a pose-table
///     line is no pose (the error names the line).
///
/// Examples
/// --------
/// >>> from dualeuler import fob
/// >>> with fob.Emulator(birds=0, noise="none") as emulator:
/// ...     emulator.path.startswith("/dev/")
/// True
/// >>> with fob.Emulator(birds=3, ports="per-bird", noise="none") as emulator:
/// ...     len(emulator.paths)
/// 3
#[pyclass(frozen, module = "dualeuler._core", name = "Emulator")]
#[derive(Debug)]
pub(crate) struct PyEmulator {
    inner: Mutex<Option<PtyEmulator>>,
    paths: Vec<String>,
}

#[pymethods]
impl PyEmulator {
    #[new]
    #[pyo3(signature = (birds = 3, *, erc = false, noise = "manual", seed = 1, motion = None, baudrate = 115_200, rate = None, ports = "single"))]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments
    fn new(
        birds: i128,
        erc: bool,
        noise: &str,
        seed: u64,
        motion: Option<std::path::PathBuf>,
        baudrate: i128,
        rate: Option<f64>,
        ports: &str,
    ) -> PyResult<Self> {
        let birds = birds_arg(birds)?;
        let baudrate = baudrate_arg(baudrate)?;
        let mut config = match (birds, erc) {
            (_, true) => EmulatorConfig::with_erc(birds),
            (0, false) => EmulatorConfig::standalone(),
            (n, false) => EmulatorConfig::flock(n),
        };
        config.noise = noise
            .parse::<Noise>()
            .map_err(|e: fob_driver::UnknownName| PyValueError::new_err(format!("noise: {e}")))?
            .model();
        config.seed = seed;
        config.baud = baudrate;
        config.ports = ports
            .parse::<Ports>()
            .map_err(|e| PyValueError::new_err(format!("ports: {e}")))?;
        if let Some(hz) = rate {
            config.options.measurement_rate_hz = hz;
        }
        let source: Box<dyn fob_driver::emulator::MotionSource> = match motion {
            None => Box::new(Counter),
            Some(p) if p.as_os_str() == "counter" => Box::new(Counter),
            Some(p) => Box::new(PoseTable::from_file(&p).map_err(|e| {
                driver_error(&e, &format!("cannot read the pose table {:?}", p.display()))
            })?),
        };
        let emulator = Emulator::new(config, source)
            .and_then(PtyEmulator::spawn)
            .map_err(|e| driver_error(&e, "cannot start the emulator"))?;
        Ok(Self {
            paths: emulator.paths().to_vec(),
            inner: Mutex::new(Some(emulator)),
        })
    }

    /// The pseudo-terminal to open, e.g. ``/dev/pts/3`` (the master's with
    /// ``ports="per-bird"``).
    #[getter]
    fn path(&self) -> &str {
        &self.paths[0]
    }

    /// Every port's pseudo-terminal, the master's first (one with ``ports="single"``).
    #[getter]
    fn paths(&self) -> Vec<String> {
        self.paths.clone()
    }

    /// Stops the emulator and closes its pty (idempotent).
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        let taken = self
            .inner
            .lock()
            .map_err(|_| internal("the emulator lock is poisoned"))?
            .take();
        if let Some(emulator) = taken {
            py.detach(|| guarded(|| emulator.disconnect()))?;
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Emulator(paths={:?})", self.paths)
    }
}

closes_on_exit!(PyEmulator);
