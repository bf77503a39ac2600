//! Every error type's message, word for word, and which errors name a source: the
//! messages callers (the command line, Python) show and match on.

use std::error::Error as _;
use std::time::Duration;

use fob_driver::error::CommandErrorKind;
use fob_driver::{CommandError, DecodeError, DeviceError, Error, Parameter, UnknownName};

#[test]
fn decode_error_messages() {
    let cases = [
        (
            DecodeError::LostSync { skipped: 3 },
            "lost sync: skipped 3 bytes before a phasing byte",
        ),
        (
            DecodeError::BadPhasing {
                at: 4,
                expected: 13,
            },
            "phasing bit at offset 4 inside a 13-byte record; record dropped",
        ),
        (
            DecodeError::BadAddress {
                expected: 2,
                got: 3,
            },
            "group address byte 3 where address 2 was expected",
        ),
        (
            DecodeError::UnexpectedLength {
                expected: 2,
                got: 1,
            },
            "reply of 1 bytes where 2 were expected",
        ),
        (
            DecodeError::BadValue {
                what: 0x4F,
                got: 0x0A,
            },
            "undefined value 0x0A in reply to 0x4F",
        ),
    ];
    for (e, want) in cases {
        assert_eq!(e.to_string(), want);
        assert!(e.source().is_none());
    }
}

#[test]
fn command_error_messages() {
    let cases = [
        (
            CommandErrorKind::UnknownCommand { byte: 0x7E },
            "unknown command byte 0x7E (1 bytes)",
        ),
        (
            CommandErrorKind::UnknownParameter {
                command: b'O',
                number: 99,
            },
            "command 0x4F with undefined parameter 99 (1 bytes)",
        ),
        (
            CommandErrorKind::ReadOnlyParameter {
                parameter: Parameter::SoftwareRevision,
            },
            "CHANGE VALUE of read-only parameter 1 (1 bytes)",
        ),
        (
            CommandErrorKind::InvalidValue {
                command: b'P',
                what: "report rate outside 1..=127",
            },
            "command 0x50: report rate outside 1..=127 (1 bytes)",
        ),
        (
            CommandErrorKind::InvalidAddress { byte: 200 },
            "super-expanded prefix with address 200 outside 1..=126 (1 bytes)",
        ),
    ];
    for (kind, want) in cases {
        assert_eq!(CommandError { kind, len: 1 }.to_string(), want);
    }
    let name = UnknownName {
        what: "hemisphere",
        got: "up".into(),
        valid: vec!["forward", "aft"],
    };
    assert_eq!(
        name.to_string(),
        "unknown hemisphere \"up\": valid names are forward, aft"
    );
}

#[test]
fn device_error_messages() {
    assert_eq!(
        DeviceError::new(6).to_string(),
        "Bird error 6: invalid RS-232 command"
    );
    let expanded = DeviceError {
        code: 19,
        extra: Some(0x0B),
    };
    assert_eq!(
        expanded.to_string(),
        "Bird error 19: slave acknowledge error (extra 0x0B)"
    );
    assert_eq!(
        DeviceError::new(99).to_string(),
        "Bird error 99: undocumented error code"
    );
}

#[test]
fn driver_error_messages_and_sources() {
    let io = || std::io::Error::other("disk on fire");
    let cases: Vec<(Error, &str, bool)> = vec![
        (
            Error::Serial(serialport::Error::new(
                serialport::ErrorKind::NoDevice,
                "no such port",
            )),
            "serial port: no such port",
            true,
        ),
        (Error::Io(io()), "I/O: disk on fire", true),
        (
            Error::Disconnected(io()),
            "port disconnected: disk on fire",
            true,
        ),
        (
            Error::Decode(DecodeError::LostSync { skipped: 1 }),
            "decode: lost sync: skipped 1 bytes before a phasing byte",
            true,
        ),
        (
            Error::Timeout {
                waited: Duration::from_millis(500),
                got: 3,
            },
            "timed out after 500ms with 3 reply bytes",
            false,
        ),
        (
            Error::UnexpectedResponse {
                command: b'B',
                got: vec![0x80, 0x01],
            },
            "unexpected response to 0x42: [80, 01]",
            false,
        ),
        (
            Error::Device(DeviceError::new(7)),
            "Bird error 7: not an FBB master (master-only command sent to a slave)",
            false,
        ),
        (
            Error::InvalidArgument("address out of range"),
            "invalid argument: address out of range",
            false,
        ),
        (
            Error::Unsupported("a replay has no modem lines"),
            "unsupported on this port: a replay has no modem lines",
            false,
        ),
        (
            Error::BadCapture("sidecar line 3: bad number".into()),
            "bad capture: sidecar line 3: bad number",
            false,
        ),
        (
            Error::BadPoseTable {
                line: 2,
                what: "9 numbers expected, got 8".into(),
            },
            "pose table line 2: 9 numbers expected, got 8",
            false,
        ),
        (
            Error::InvalidConfig("baud 0".into()),
            "invalid emulator configuration: baud 0",
            false,
        ),
        (Error::EndOfStream, "end of byte stream", false),
    ];
    for (e, want, has_source) in cases {
        assert_eq!(e.to_string(), want);
        assert_eq!(e.source().is_some(), has_source, "source of {want:?}");
    }
    // I/O errors of a vanished port become `Disconnected`, the others `Io`.
    let broken = Error::from(std::io::Error::from(std::io::ErrorKind::BrokenPipe));
    assert!(matches!(broken, Error::Disconnected(_)));
    assert!(matches!(Error::from(io()), Error::Io(_)));
    assert!(matches!(
        Error::from(DeviceError::new(6)),
        Error::Device(DeviceError { code: 6, .. })
    ));
}
