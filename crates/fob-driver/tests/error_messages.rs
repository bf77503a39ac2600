//! Every error type's message, word for word, and which errors name a source: the
//! messages callers (the command line, Python) show and match on.

use std::time::Duration;

use fob_driver::error::CommandErrorKind;
use fob_driver::{CommandError, DecodeError, DeviceError, Error, Parameter, UnknownName};

/// `error` as the trait object every row of the table holds.
fn boxed(error: impl std::error::Error + 'static) -> Box<dyn std::error::Error> {
    Box::new(error)
}

/// Every error type of the driver, one row each: the message, and whether it names a source.
#[test]
fn error_messages_and_sources() {
    let io = || std::io::Error::other("disk on fire");
    let cases = [
        (
            boxed(DecodeError::LostSync { skipped: 3 }),
            "lost sync: skipped 3 bytes before a phasing byte",
            false,
        ),
        (
            boxed(DecodeError::BadPhasing {
                at: 4,
                expected: 13,
            }),
            "phasing bit at offset 4 inside a 13-byte record; record dropped",
            false,
        ),
        (
            boxed(DecodeError::BadAddress {
                expected: 2,
                got: 3,
            }),
            "group address byte 3 where address 2 was expected",
            false,
        ),
        (
            boxed(DecodeError::UnexpectedLength {
                expected: 2,
                got: 1,
            }),
            "reply of 1 bytes where 2 were expected",
            false,
        ),
        (
            boxed(DecodeError::BadValue {
                what: 0x4F,
                got: 0x0A,
            }),
            "undefined value 0x0A in reply to 0x4F",
            false,
        ),
        (
            boxed(CommandError {
                kind: CommandErrorKind::UnknownCommand { byte: 0x7E },
                len: 1,
            }),
            "unknown command byte 0x7E (1 bytes)",
            false,
        ),
        (
            boxed(CommandError {
                kind: CommandErrorKind::UnknownParameter {
                    command: b'O',
                    number: 99,
                },
                len: 1,
            }),
            "command 0x4F with undefined parameter 99 (1 bytes)",
            false,
        ),
        (
            boxed(CommandError {
                kind: CommandErrorKind::ReadOnlyParameter {
                    parameter: Parameter::SoftwareRevision,
                },
                len: 1,
            }),
            "CHANGE VALUE of read-only parameter 1 (1 bytes)",
            false,
        ),
        (
            boxed(CommandError {
                kind: CommandErrorKind::InvalidValue {
                    command: b'P',
                    what: "report rate outside 1..=127",
                },
                len: 1,
            }),
            "command 0x50: report rate outside 1..=127 (1 bytes)",
            false,
        ),
        (
            boxed(CommandError {
                kind: CommandErrorKind::InvalidAddress { byte: 200 },
                len: 1,
            }),
            "super-expanded prefix with address 200 outside 1..=126 (1 bytes)",
            false,
        ),
        (
            boxed(UnknownName {
                what: "hemisphere",
                got: "up".into(),
                valid: vec!["forward", "aft"],
            }),
            "unknown hemisphere \"up\": valid names are forward, aft",
            false,
        ),
        (
            boxed(DeviceError::new(6)),
            "Bird error 6: invalid RS-232 command",
            false,
        ),
        (
            boxed(DeviceError {
                code: 19,
                extra: Some(0x0B),
            }),
            "Bird error 19: slave acknowledge error (extra 0x0B)",
            false,
        ),
        (
            boxed(DeviceError::new(99)),
            "Bird error 99: undocumented error code",
            false,
        ),
        (
            boxed(Error::Serial(serialport::Error::new(
                serialport::ErrorKind::NoDevice,
                "no such port",
            ))),
            "serial port: no such port",
            true,
        ),
        (boxed(Error::Io(io())), "I/O: disk on fire", true),
        (
            boxed(Error::Disconnected(io())),
            "port disconnected: disk on fire",
            true,
        ),
        (
            boxed(Error::Decode(DecodeError::LostSync { skipped: 1 })),
            "decode: lost sync: skipped 1 bytes before a phasing byte",
            true,
        ),
        (
            boxed(Error::Timeout {
                waited: Duration::from_millis(500),
                got: 3,
            }),
            "timed out after 500ms with 3 reply bytes",
            false,
        ),
        (
            boxed(Error::UnexpectedResponse {
                command: b'B',
                got: vec![0x80, 0x01],
            }),
            "unexpected response to 0x42: [80, 01]",
            false,
        ),
        (
            boxed(Error::Device(DeviceError::new(7))),
            "Bird error 7: not an FBB master (master-only command sent to a slave)",
            false,
        ),
        (
            boxed(Error::InvalidArgument("address out of range")),
            "invalid argument: address out of range",
            false,
        ),
        (
            boxed(Error::Unsupported("a replay has no modem lines")),
            "unsupported on this port: a replay has no modem lines",
            false,
        ),
        (
            boxed(Error::BadCapture("sidecar line 3: bad number".into())),
            "bad capture: sidecar line 3: bad number",
            false,
        ),
        (
            boxed(Error::BadPoseTable {
                line: 2,
                what: "9 numbers expected, got 8".into(),
            }),
            "pose table line 2: 9 numbers expected, got 8",
            false,
        ),
        (
            boxed(Error::InvalidConfig("baud 0".into())),
            "invalid emulator configuration: baud 0",
            false,
        ),
        (boxed(Error::EndOfStream), "end of byte stream", false),
    ];
    for (e, want, has_source) in cases {
        assert_eq!(e.to_string(), want);
        assert_eq!(e.source().is_some(), has_source, "source of {want:?}");
    }
}

#[test]
fn io_and_device_errors_convert() {
    let io = || std::io::Error::other("disk on fire");
    // I/O errors of a vanished port become `Disconnected`, the others `Io`.
    let broken = Error::from(std::io::Error::from(std::io::ErrorKind::BrokenPipe));
    assert!(matches!(broken, Error::Disconnected(_)));
    assert!(matches!(Error::from(io()), Error::Io(_)));
    assert!(matches!(
        Error::from(DeviceError::new(6)),
        Error::Device(DeviceError { code: 6, .. })
    ));
}
