//! Sequence strings (scipy style) and their errors.

use dualeuler_core::{Axis, Frame, Sequence, SequenceError};

#[test]
fn all_24_sequences_parse_and_display_as_scipy() {
    let all = Sequence::all();
    let names: Vec<String> = all.iter().map(ToString::to_string).collect();
    for base in [
        "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ",
    ] {
        assert!(names.contains(&base.to_string()));
        assert!(names.contains(&base.to_lowercase()));
        let s: Sequence = base.parse().unwrap();
        assert_eq!(s.frame(), Frame::Intrinsic);
        assert_eq!(s.to_string(), base);
        let e: Sequence = base.to_lowercase().parse().unwrap();
        assert_eq!(e.frame(), Frame::Extrinsic);
        assert_eq!(
            e.is_proper_euler(),
            base.as_bytes()[0] == base.as_bytes()[2]
        );
    }
    assert_eq!(Sequence::ZYX.axes(), [Axis::Z, Axis::Y, Axis::X]);
}

#[test]
fn bad_strings_give_typed_errors() {
    let cases = [
        ("ZY", SequenceError::WrongLength { len: 2 }),
        ("ZYXZ", SequenceError::WrongLength { len: 4 }),
        ("ZYW", SequenceError::UnknownAxis { found: 'W' }),
        ("zy1", SequenceError::UnknownAxis { found: '1' }),
        ("Zyx", SequenceError::MixedCase),
        ("ZZX", SequenceError::RepeatedAxis { position: 0 }),
        ("xyy", SequenceError::RepeatedAxis { position: 1 }),
        ("ZYΩ", SequenceError::UnknownAxis { found: 'Ω' }),
    ];
    for (text, error) in cases {
        assert_eq!(text.parse::<Sequence>(), Err(error), "{text}");
    }
    let message = SequenceError::UnknownAxis { found: 'W' }.to_string();
    assert!(
        message.contains("'W'") && message.contains("\"ZYX\""),
        "{message}"
    );
    assert!(Sequence::try_new([Axis::X, Axis::X, Axis::Y], Frame::Intrinsic).is_err());
}
