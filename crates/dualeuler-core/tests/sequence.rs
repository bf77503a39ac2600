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
    assert_eq!(
        "ZY".parse::<Sequence>(),
        Err(SequenceError::WrongLength { len: 2 })
    );
    assert_eq!(
        "ZYXZ".parse::<Sequence>(),
        Err(SequenceError::WrongLength { len: 4 })
    );
    assert_eq!(
        "ZYW".parse::<Sequence>(),
        Err(SequenceError::UnknownAxis { found: 'W' })
    );
    assert_eq!(
        "zy1".parse::<Sequence>(),
        Err(SequenceError::UnknownAxis { found: '1' })
    );
    assert_eq!("Zyx".parse::<Sequence>(), Err(SequenceError::MixedCase));
    assert_eq!(
        "ZZX".parse::<Sequence>(),
        Err(SequenceError::RepeatedAxis { position: 0 })
    );
    assert_eq!(
        "xyy".parse::<Sequence>(),
        Err(SequenceError::RepeatedAxis { position: 1 })
    );
    assert_eq!(
        "ZYΩ".parse::<Sequence>(),
        Err(SequenceError::UnknownAxis { found: 'Ω' })
    );
    let message = SequenceError::UnknownAxis { found: 'W' }.to_string();
    assert!(
        message.contains("'W'") && message.contains("\"ZYX\""),
        "{message}"
    );
    assert!(Sequence::try_new([Axis::X, Axis::X, Axis::Y], Frame::Intrinsic).is_err());
}
