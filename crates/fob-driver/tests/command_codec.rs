//! Host commands both ways through the one command table: every command decodes to itself
//! after encoding (with and without prefixes), a command stream cut into random chunks
//! decodes to the same commands, and invalid bytes give typed errors spanning the right
//! number of bytes. The manual's own bytes are in `golden_manual.rs`.

mod support;

use fob_driver::command::{Change, Decoded, ReportRate};
use fob_driver::error::CommandErrorKind;
use fob_driver::{
    Address, AddressingMode, Command, CommandError, Hemisphere, Parameter, RecordFormat, Scale,
};
use proptest::prelude::*;

fn hemisphere() -> impl Strategy<Value = Hemisphere> {
    prop::sample::select(Hemisphere::ALL.to_vec())
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        prop::sample::select(vec![Scale::Inches36, Scale::Inches72])
            .prop_map(Change::PositionScaling),
        any::<u8>().prop_map(Change::FilterOnOff),
        any::<[i16; 7]>().prop_map(Change::DcAlphaMin),
        any::<u16>().prop_map(Change::MeasurementRateCount),
        // The wire carries rate × 256: rates on that grid round-trip exactly (MAN p.117).
        (256u16..=65280).prop_map(|k| Change::MeasurementRate(f64::from(k) / 256.0)),
        any::<bool>().prop_map(Change::DataReadyEnable),
        any::<u8>().prop_map(Change::DataReadyChar),
        any::<u8>().prop_map(Change::ErrorDetectMask),
        any::<[u16; 7]>().prop_map(Change::DcVm),
        any::<[i16; 7]>().prop_map(Change::AlphaMax),
        any::<bool>().prop_map(Change::SuddenOutputChangeLock),
        any::<bool>().prop_map(Change::XyzReferenceFrame),
        any::<u8>().prop_map(Change::TransmitterMode),
        any::<u8>().prop_map(Change::LineFrequency),
        hemisphere().prop_map(Change::Hemisphere),
        any::<[i16; 3]>().prop_map(Change::AngleAlign2),
        any::<[i16; 3]>().prop_map(Change::ReferenceFrame2),
        any::<[u8; 5]>().prop_map(Change::Metal),
        (1u8..=127).prop_map(Change::ReportRate),
        any::<u16>().prop_map(Change::HostResponseDelay),
        any::<bool>().prop_map(Change::GroupMode),
        (1u8..=126).prop_map(Change::AutoConfig),
    ]
}

fn command() -> impl Strategy<Value = Command> {
    let rate = prop::sample::select(vec![
        ReportRate::Every1,
        ReportRate::Every2,
        ReportRate::Every8,
        ReportRate::Every32,
    ]);
    prop_oneof![
        prop::sample::select(RecordFormat::ALL.to_vec()).prop_map(Command::SetFormat),
        Just(Command::Point),
        Just(Command::Stream),
        Just(Command::StreamStop),
        rate.prop_map(Command::ReportRate),
        change().prop_map(Command::Change),
        prop::sample::select(Parameter::ALL.to_vec()).prop_map(Command::Examine),
        hemisphere().prop_map(Command::Hemisphere),
        any::<bool>().prop_map(Command::ButtonMode),
        Just(Command::ButtonRead),
        any::<[i16; 6]>().prop_map(Command::AngleAlign1),
        any::<[i16; 3]>().prop_map(Command::AngleAlign2),
        any::<[i16; 6]>().prop_map(Command::ReferenceFrame1),
        any::<[i16; 3]>().prop_map(Command::ReferenceFrame2),
        Just(Command::Boresight),
        Just(Command::BoresightRemove),
        any::<[i16; 3]>().prop_map(Command::Offset),
        (0u8..=5, any::<u8>()).prop_map(|(flag, data)| Command::Metal { flag, data }),
        Just(Command::MetalError),
        (1u8..=14, 0u8..=3)
            .prop_map(|(address, number)| Command::NextTransmitter { address, number }),
        Just(Command::Run),
        Just(Command::Sleep),
        any::<u8>().prop_map(Command::Sync),
        Just(Command::FbbReset),
        Just(Command::Xoff),
        Just(Command::Xon),
    ]
}

fn mode() -> impl Strategy<Value = AddressingMode> {
    prop::sample::select(vec![
        AddressingMode::Normal,
        AddressingMode::Expanded,
        AddressingMode::SuperExpanded,
    ])
}

/// A command with an optional prefix valid in `mode`.
fn addressed(mode: AddressingMode) -> impl Strategy<Value = (Option<Address>, Command)> {
    let to = prop::option::of(
        (1..=mode.max_address()).prop_map(move |a| Address::new(mode, a).unwrap()),
    );
    (to, command())
}

/// Decode every complete command in `buf` (prefixes in `mode`), dropping what it took.
fn drain(
    buf: &mut Vec<u8>,
    mode: AddressingMode,
    out: &mut Vec<(Option<Address>, Command)>,
) -> Result<(), TestCaseError> {
    loop {
        let (to, skip) = match Address::decode_prefix(buf, mode, true) {
            Ok(Decoded::NeedMore) => return Ok(()),
            Ok(Decoded::Complete { value, len }) => (value, len),
            Err(e) => return Err(TestCaseError::fail(format!("prefix {e}"))),
        };
        match Command::decode(&buf[skip..]) {
            Ok(Decoded::NeedMore) => return Ok(()),
            Ok(Decoded::Complete { value, len }) => {
                out.push((to, value));
                buf.drain(..skip + len);
            }
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        }
    }
}

proptest! {
    #![proptest_config(support::fixed_cases(500, 0x00F0_B0DE))]

    /// decode(encode(c)) == c, taking exactly the encoded bytes; every shorter prefix of the
    /// bytes asks for more.
    #[test]
    fn decode_inverts_encode(c in command()) {
        let bytes = c.encode().unwrap();
        let bytes = bytes.as_slice();
        prop_assert_eq!(Command::decode(bytes), Ok(Decoded::Complete { value: c, len: bytes.len() }));
        for n in 0..bytes.len() {
            prop_assert_eq!(Command::decode(&bytes[..n]), Ok(Decoded::NeedMore));
        }
        // Trailing bytes of the next command are left alone.
        let mut longer = bytes.to_vec();
        longer.extend_from_slice(b"B@");
        prop_assert_eq!(Command::decode(&longer), Ok(Decoded::Complete { value: c, len: bytes.len() }));
    }

    /// A stream of prefixed commands cut into random chunks decodes to the same commands.
    #[test]
    fn random_chunks_decode_to_the_commands(
        (mode, commands) in mode().prop_flat_map(|m| (Just(m), prop::collection::vec(addressed(m), 1..40))),
        cuts in prop::collection::vec(1usize..24, 1..60),
    ) {
        let mut stream = Vec::new();
        for (to, c) in &commands {
            stream.extend_from_slice(c.encode_to(*to).unwrap().as_slice());
        }
        let (mut buf, mut got, mut at) = (Vec::new(), Vec::new(), 0);
        for n in cuts.iter().cycle() {
            if at == stream.len() {
                break;
            }
            let end = (at + n).min(stream.len());
            buf.extend_from_slice(&stream[at..end]);
            at = end;
            drain(&mut buf, mode, &mut got)?;
        }
        prop_assert!(buf.is_empty(), "{} bytes left", buf.len());
        prop_assert_eq!(got, commands);
    }

    /// No input panics the decoder; an error spans at least one byte and at most the buffer.
    #[test]
    fn any_bytes_decode_or_fail_typed(bytes in prop::collection::vec(any::<u8>(), 0..24)) {
        match Command::decode(&bytes) {
            Ok(Decoded::NeedMore) => {}
            Ok(Decoded::Complete { value, len }) => {
                prop_assert!(len >= 1 && len <= bytes.len());
                // What decodes re-encodes to the same bytes.
                match value.encode() {
                    Ok(again) => prop_assert_eq!(again.as_slice(), &bytes[..len]),
                    // Only NEXT TRANSMITTER decodes values the host may not send.
                    Err(_) => prop_assert!(
                        matches!(value, Command::NextTransmitter { .. }),
                        "{value:?} does not encode"
                    ),
                }
            }
            Err(e) => prop_assert!(e.len >= 1 && e.len <= bytes.len(), "{e}"),
        }
    }
}

fn error(bytes: &[u8]) -> CommandError {
    match Command::decode(bytes) {
        Err(e) => e,
        other => panic!("{bytes:02X?} decoded as {other:?}"),
    }
}

#[test]
fn invalid_commands_are_typed_errors() {
    use CommandErrorKind::*;
    let e = |kind, len| CommandError { kind, len };
    // 0x55 is no format (status code 0), 'C' no command (MAN p.63–109).
    assert_eq!(error(&[0x55]), e(UnknownCommand { byte: 0x55 }, 1));
    assert_eq!(error(&[0x5B]), e(UnknownCommand { byte: 0x5B }, 1)); // code 6: factory use
    assert_eq!(error(b"C"), e(UnknownCommand { byte: b'C' }, 1));
    // Parameter 30 is undefined; status (0) and model ID (15) can only be examined.
    assert_eq!(
        error(&[b'O', 30]),
        e(
            UnknownParameter {
                command: b'O',
                number: 30
            },
            2
        )
    );
    assert_eq!(
        error(&[b'P', 30, 0]),
        e(
            UnknownParameter {
                command: b'P',
                number: 30
            },
            2
        )
    );
    assert_eq!(
        error(&[b'P', 0]),
        e(
            ReadOnlyParameter {
                parameter: Parameter::Status
            },
            2
        )
    );
    assert_eq!(
        error(&[b'P', 15]),
        e(
            ReadOnlyParameter {
                parameter: Parameter::ModelId
            },
            2
        )
    );
    // Values outside the manual's ranges take the whole command.
    let invalid = |bytes: &[u8]| {
        let err = error(bytes);
        assert!(
            matches!(err.kind, InvalidValue { .. }),
            "{bytes:02X?}: {err}"
        );
        assert_eq!(err.len, bytes.len(), "{bytes:02X?}");
    };
    invalid(&[b'L', 0x01, 0x00]); // no hemisphere axis 1 (MAN p.76)
    invalid(&[b'L', 0x00, 0x02]);
    invalid(&[b'M', 2]); // button mode is 0 or 1
    invalid(&[b's', 6, 0]); // METAL flag 0..=5
    invalid(&[b'P', 3, 2, 0]); // scaling 0 or 1 (MAN p.114)
    invalid(&[b'P', 7, 0xFF, 0x00]); // 255/256 Hz, below 1 Hz
    invalid(&[b'P', 29, 0]); // report rate 1..=127
    invalid(&[b'P', 29, 128]);
    invalid(&[b'P', 35, 2]); // group mode flag
    invalid(&[b'P', 50, 0]); // auto-config of no units
    invalid(&[b'P', 50, 127]);
    invalid(&[b'P', 4, 0x00, 0x01]); // a byte value in a word with MSB set
    invalid(&[b'P', 22, 0x0C, 0x02]);
    // A super-expanded prefix names 1..=126.
    let prefix = |b: &[u8]| Address::decode_prefix(b, AddressingMode::SuperExpanded, true);
    assert_eq!(prefix(&[0xA0]), Ok(Decoded::NeedMore));
    assert_eq!(prefix(&[0xA0, 0]), Err(e(InvalidAddress { byte: 0 }, 2)));
    assert_eq!(
        prefix(&[0xA0, 127]),
        Err(e(InvalidAddress { byte: 127 }, 2))
    );
    // A normal-mode byte F0 or FF is no prefix, and no command either.
    assert_eq!(
        Address::decode_prefix(&[0xF0], AddressingMode::Normal, true),
        Ok(Decoded::Complete {
            value: None,
            len: 0
        })
    );
    assert_eq!(error(&[0xFF]), e(UnknownCommand { byte: 0xFF }, 1));
}

#[test]
fn next_transmitter_decodes_any_nibbles() {
    // The wire format allows any nibble; the device answers an absent transmitter with
    // error 29 (MAN p.139), so the decoder does not reject it.
    assert_eq!(
        Command::decode(&[b'0', 0xF7]),
        Ok(Decoded::Complete {
            value: Command::NextTransmitter {
                address: 15,
                number: 7
            },
            len: 2
        })
    );
}

#[test]
fn master_only_commands_follow_the_tables() {
    // MAN p.137 error 7 and `fob-protocol.md` §18: the master-only commands and parameters.
    for c in [
        Command::Stream,
        Command::StreamStop,
        Command::Run,
        Command::Sleep,
        Command::Sync(0),
        Command::FbbReset,
        Command::ReportRate(ReportRate::Every2),
    ] {
        assert!(c.master_only(), "{c:?}");
    }
    for c in [
        Command::Point,
        Command::SetFormat(RecordFormat::Angles),
        Command::Examine(Parameter::Status),
        Command::Hemisphere(Hemisphere::Aft),
    ] {
        assert!(!c.master_only(), "{c:?}");
    }
    assert!(Command::Change(Change::GroupMode(true)).master_only());
    assert!(Command::Change(Change::MeasurementRate(100.0)).master_only());
    assert!(!Command::Change(Change::LineFrequency(50)).master_only());
}
