//! The sample motion of the README's main command: one posture in all 24 conventions.

use std::fmt::Write as _;

use dualeuler_core::{ExtractOptions, Sequence, compose, extract};

/// The sample motion: the paper's z-y′-x″ screws of 15° / 2 mm (dorsiflexion, medial-lateral
/// shift), −8° / −1.5 mm (eversion, drawer), 5° / 0.8 mm (external rotation, distraction).
pub const SAMPLE_ZYX: ([f64; 3], [f64; 3]) = ([15.0, -8.0, 5.0], [2.0, -1.5, 0.8]);

/// A table of the dual Euler angles of the sample motion in all 24 conventions, each checked by
/// composing it back; the first row is the paper's `ZYX`.
#[must_use]
pub fn sample_motion_table() -> String {
    let (degrees, displacements) = SAMPLE_ZYX;
    let motion = compose(Sequence::ZYX, degrees.map(f64::to_radians), displacements);
    let options = ExtractOptions::default();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Sample motion x_F = R x_M + t, from ZYX screws {degrees:?} deg / {displacements:?} mm\n"
    );
    let _ = writeln!(
        out,
        "{:<5} {:>9} {:>9} {:>9}   {:>8} {:>8} {:>8}   {:>6}  {:>9}",
        "seq", "θ1 °", "θ2 °", "θ3 °", "d1 mm", "d2 mm", "d3 mm", "cond", "round trip"
    );
    let mut sequences = Sequence::all().to_vec();
    sequences.sort_by_key(|s| *s != Sequence::ZYX);
    for seq in sequences {
        let e = extract(seq, &motion, &options);
        let back = e.angles.to_dual_matrix();
        let error =
            (back.real - motion.real).norm() + (back.translation() - motion.translation()).norm();
        let [a, b, c] = e.angles.angles().map(f64::to_degrees);
        let [d1, d2, d3] = e.angles.displacements();
        let _ = writeln!(
            out,
            "{seq:<5} {a:>9.4} {b:>9.4} {c:>9.4}   {d1:>8.4} {d2:>8.4} {d3:>8.4}   {:>6.3}  {error:>9.1e}",
            e.conditioning
        );
    }
    out
}
