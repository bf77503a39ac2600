//! MATRIX records: the orientation is the nearest rotation to the transmitted `Mᵀ`
//! (the orthogonal polar factor, MAN p.79 gives `M = R_sᵀ`), checked against an
//! independent projection computed here from the SVD `Mᵀ = U Σ Vᵀ`:
//! `R = U diag(1, 1, det(U Vᵀ)) Vᵀ` (Kabsch), to 1e-12 — for words a Bird sends
//! (14-bit quantised rotations) and for words further from orthogonal (line noise of up
//! to ±256 LSB on each word).

mod support;

use fob_driver::record::pose_words;
use fob_driver::{Options, Record, RecordFormat, Scale};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;

/// The rotation nearest `m` in the Frobenius norm.
fn svd_projection(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (u * v_t).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t
}

fn matrix_words(axis: [f64; 3], angle: f64) -> Vec<i16> {
    let axis = nalgebra::Unit::new_normalize(Vector3::from(axis));
    let q = UnitQuaternion::from_axis_angle(&axis, angle);
    let words = pose_words(
        RecordFormat::Matrix,
        &Vector3::zeros(),
        &q,
        Scale::Inches36,
        &Options::default(),
    );
    words.as_slice().to_vec()
}

fn check(words: &[i16]) -> std::result::Result<(), TestCaseError> {
    let rec = Record::from_words(
        RecordFormat::Matrix,
        words,
        Scale::Inches36,
        &Options::default(),
    );
    let m = rec.matrix.unwrap();
    let want = svd_projection(&m.transpose());
    let got = rec.rotation().unwrap().into_inner();
    let err = (got - want).abs().max();
    prop_assert!(err < 1e-12, "|R - polar(Mᵀ)| = {err:e} for words {words:?}");
    Ok(())
}

fn axis_angle() -> impl Strategy<Value = ([f64; 3], f64)> {
    (
        prop::array::uniform3(-1.0f64..1.0)
            .prop_filter("an axis", |a| a.iter().map(|x| x * x).sum::<f64>() > 1e-2),
        -std::f64::consts::PI..std::f64::consts::PI,
    )
}

#[test]
fn quantised_rotations_give_the_nearest_rotation() {
    TestRunner::new(support::fixed_cases(2000, 0x0A71_3A7C))
        .run(&axis_angle(), |(axis, angle)| {
            check(&matrix_words(axis, angle))
        })
        .unwrap();
}

#[test]
fn noisy_words_give_the_nearest_rotation() {
    TestRunner::new(support::fixed_cases(2000, 0x0A71_3A7C))
        .run(
            &(axis_angle(), prop::array::uniform9(-64i16..=64)),
            |((axis, angle), noise)| {
                let words: Vec<i16> = matrix_words(axis, angle)
                    .iter()
                    .zip(noise)
                    .map(|(w, n)| w.saturating_add(4 * n))
                    .collect();
                check(&words)
            },
        )
        .unwrap();
}
