//! Hardware tier: a real Bird or Flock on `FOB_TEST_PORT` (baud `FOB_TEST_BAUD`, default
//! 115200; `FOB_TEST_UNITS` units to auto-configure, default 0 = standalone).
//! Run with `cargo test -p fob-driver --features hardware-tests --test hardware`.

use fob_driver::{Flock, Options, RecordFormat};

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

#[test]
#[cfg_attr(
    not(feature = "hardware-tests"),
    ignore = "needs a Flock on FOB_TEST_PORT"
)]
fn identify_point_and_stream_on_hardware() {
    let port = env("FOB_TEST_PORT").expect("set FOB_TEST_PORT");
    let baud = env("FOB_TEST_BAUD")
        .and_then(|b| b.parse().ok())
        .unwrap_or(115_200);
    let units: u8 = env("FOB_TEST_UNITS")
        .and_then(|b| b.parse().ok())
        .unwrap_or(0);
    let mut f = Flock::open(&port, baud, Options::default()).expect("open");
    if fob_driver::Transport::has_modem_lines(f.transport()) {
        f.reset().expect("RTS reset");
    }
    let info = f.identify().expect("identify");
    eprintln!("{info:?}");
    if units > 0 {
        f.auto_configure(units).expect("auto-config");
    }
    let birds: Vec<u8> = f.birds().iter().map(|b| b.address).collect();
    for &b in &birds {
        f.set_format(b, RecordFormat::PositionQuaternion).unwrap();
    }
    if birds.len() > 1 {
        f.set_group_mode(true).unwrap();
    }
    assert_eq!(f.point().unwrap().len(), birds.len());
    let recs: Vec<_> = f
        .stream()
        .unwrap()
        .take(200 * birds.len())
        .collect::<Result<_, _>>()
        .unwrap();
    f.stop().unwrap();
    let span = recs.last().unwrap().time - recs[0].time;
    eprintln!("{} records in {span:?}", recs.len());
    f.check_error(0).expect("no device error");
}
