//! The README's main command: the sample motion in all 24 conventions.

use dualeuler_cli::demo::{SAMPLE_ZYX, sample_motion_table};

#[test]
fn table_lists_every_convention_and_recovers_the_sample() {
    let table = sample_motion_table();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(3)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 24);
    // the paper's ZYX comes first and gives back the sample's screws
    assert_eq!(rows[0][0], "ZYX");
    let numbers: Vec<f64> = rows[0][1..7].iter().map(|x| x.parse().unwrap()).collect();
    let (degrees, mm) = SAMPLE_ZYX;
    for k in 0..3 {
        assert!((numbers[k] - degrees[k]).abs() < 1e-4);
        assert!((numbers[k + 3] - mm[k]).abs() < 1e-4);
    }
    for row in &rows {
        let round_trip: f64 = row[8].parse().unwrap();
        assert!(round_trip < 1e-12, "{row:?}");
    }
    let mut names: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 24);
}
