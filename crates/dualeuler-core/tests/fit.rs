//! The closed-form marker fit (conventions §7 `closed-form`): against numpy's SVD, on
//! noise-free data, and every bad input with its typed error or frame flag.

use approx::assert_relative_eq;
use dualeuler_core::{
    BatchOutput, FitError, FitInput, FitOptions, FitReference, FitReport, FrameStatus, MIN_MARKERS,
    fit_batch, fit_frame,
};
use nalgebra::{Matrix3, RealField, Rotation3, Unit, Vector3};
use proptest::prelude::*;

mod support;
use support::golden_fit;

/// Agreement with numpy's SVD answer (the 1e-10).
const EPS_GOLDEN: f64 = 1e-10;
/// Recovery of a known motion from noise-free markers (the 1e-9).
const EPS_RECOVER: f64 = 1e-9;
/// Tolerance of f32 fits of noise-free data.
const EPS_F32: f32 = 1e-4;

struct Case {
    kind: usize,
    reference: Vec<Vector3<f64>>,
    current: Vec<Vector3<f64>>,
    weights: Vec<f64>,
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
    rms: f64,
}

impl Case {
    /// The batch fitter of the case's weighted reference cluster.
    fn fitter(&self) -> FitReference<'_, f64> {
        FitReference::new(&self.reference, Some(&self.weights), &FitOptions::default()).unwrap()
    }
}

fn golden_cases() -> Vec<Case> {
    golden_fit::closed_form()
        .iter()
        .map(|frame| {
            let e = &frame.expected;
            assert_eq!(frame.markers.len(), e[2] as usize);
            Case {
                kind: e[1] as usize,
                reference: frame.reference(),
                current: frame.current(),
                weights: frame.markers.iter().map(|m| m[8]).collect(),
                rotation: Matrix3::from_row_slice(&e[3..12]),
                translation: Vector3::new(e[12], e[13], e[14]),
                rms: e[15],
            }
        })
        .collect()
}

#[test]
fn equals_numpy_svd_on_every_golden_cluster() {
    let cases = golden_cases();
    let mut kinds = [0; 8];
    for case in &cases {
        let mut residuals = vec![0.0; case.reference.len()];
        let fit = fit_frame(
            &case.reference,
            &case.current,
            Some(&case.weights),
            Some(&mut residuals),
            &FitOptions::default(),
        )
        .unwrap_or_else(|e| panic!("kind {}: {e}", case.kind));
        assert_relative_eq!(*fit.rotation.matrix(), case.rotation, epsilon = EPS_GOLDEN);
        // translations are ~100 mm: compare relative to that scale
        assert_relative_eq!(
            fit.translation,
            case.translation,
            epsilon = EPS_GOLDEN * case.translation.norm().max(1.0)
        );
        assert_relative_eq!(fit.rms, case.rms, epsilon = EPS_GOLDEN);
        let used = case.weights.iter().filter(|&&w| w > 0.0).count();
        assert_eq!(fit.markers_used, used);
        // per-marker residuals are the distances ‖r − (R r0 + t)‖
        for (i, e) in residuals.iter().enumerate() {
            let direct =
                (case.current[i] - (fit.rotation * case.reference[i] + fit.translation)).norm();
            assert_relative_eq!(*e, direct, epsilon = 1e-12);
        }
        kinds[case.kind] += 1;
    }
    // random, flat, elongated, 3 markers, 12 markers, weighted, 1 m away, near 180°
    assert!(kinds.iter().all(|&k| k >= 10), "{kinds:?}");
}

#[test]
fn batch_equals_single_frame_on_golden_clusters() {
    for case in golden_cases() {
        let fitter = case.fitter();
        // three frames: the case, the reference itself, the case again
        let mut current = case.current.clone();
        current.extend_from_slice(&case.reference);
        current.extend_from_slice(&case.current);
        let m = case.reference.len();
        let out = batch(&fitter, &current);
        assert!(out.status.iter().all(|s| s.is_valid()), "{:?}", out.status);
        for n in [0, 2] {
            assert_relative_eq!(out.rot[n], case.rotation, epsilon = EPS_GOLDEN);
            assert_relative_eq!(out.rms[n], case.rms, epsilon = EPS_GOLDEN);
        }
        assert_relative_eq!(out.rot[1], Matrix3::identity(), epsilon = EPS_GOLDEN);
        assert!(out.tr[1].norm() < EPS_GOLDEN * 100.0);
        assert_eq!(out.res[..m], out.res[2 * m..]);
    }
}

/// `fitter.fit_batch` of `current`, with residuals.
fn batch(fitter: &FitReference<'_, f64>, current: &[Vector3<f64>]) -> Outputs {
    let m = fitter.markers();
    let mut out = Outputs::new(current.len() / m, m);
    fitter.fit_batch(current, out.view()).unwrap();
    out
}

#[test]
fn batch_lanes_equal_numpy_svd_and_the_single_frame_fit() {
    for case in golden_cases() {
        let fitter = case.fitter();
        let m = case.reference.len();
        // 27 frames, three full groups of the vectorised kernel and a rest: the case, the
        // reference itself, the case with a missing marker, the case shifted, and one frame
        // whose markers coincide (degenerate)
        let mut current = Vec::new();
        for n in 0..27 {
            let mut frame = case.current.clone();
            match n % 4 {
                1 => frame.clone_from(&case.reference),
                2 => frame[0] = nan3(),
                3 => frame
                    .iter_mut()
                    .for_each(|p| *p += Vector3::new(n as f64, -1.0, 2.0)),
                _ => {}
            }
            if n == 12 {
                frame
                    .iter_mut()
                    .for_each(|p| *p = Vector3::new(1.0, 2.0, 3.0));
            }
            current.extend(frame);
        }
        let Outputs {
            rot,
            tr,
            rms,
            status,
            res,
        } = batch(&fitter, &current);
        for n in 0..27 {
            let frame = &current[n * m..(n + 1) * m];
            // alone, a frame never fills a group: the single-frame kernel
            let Outputs {
                rot: r1,
                tr: t1,
                rms: rms1,
                status: s1,
                res: res1,
            } = batch(&fitter, frame);
            assert_eq!(status[n], s1[0], "kind {} frame {n}", case.kind);
            if !s1[0].is_valid() {
                assert!(rot[n][0].is_nan() && rms[n].is_nan());
                continue;
            }
            assert_relative_eq!(rot[n], r1[0], epsilon = 1e-15);
            assert_relative_eq!(tr[n], t1[0], epsilon = 1e-13 * t1[0].norm().max(1.0));
            assert_relative_eq!(rms[n], rms1[0], epsilon = 1e-13, max_relative = 1e-12);
            for (a, b) in res[n * m..(n + 1) * m].iter().zip(&res1) {
                let same = a == b || (a.is_nan() && b.is_nan()) || (a - b).abs() < 1e-12;
                assert!(same, "residual {a} vs {b}");
            }
            if n % 4 == 0 && n != 12 {
                assert_relative_eq!(rot[n], case.rotation, epsilon = EPS_GOLDEN);
                assert_relative_eq!(rms[n], case.rms, epsilon = EPS_GOLDEN);
            }
        }
        assert_eq!(status[12], FrameStatus::Degenerate);
    }
}

fn cube() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(30.0, 0.0, 0.0),
        Vector3::new(0.0, 30.0, 0.0),
        Vector3::new(0.0, 0.0, 30.0),
    ]
}

fn moved(reference: &[Vector3<f64>], r: &Rotation3<f64>, t: Vector3<f64>) -> Vec<Vector3<f64>> {
    reference.iter().map(|p| r * p + t).collect()
}

/// The unweighted fit of one frame with the default options, without residuals.
fn fit_unweighted<T: RealField + Copy>(
    reference: &[Vector3<T>],
    current: &[Vector3<T>],
) -> Result<FitReport<T>, FitError> {
    fit_frame(reference, current, None, None, &FitOptions::default())
}

fn nan3() -> Vector3<f64> {
    Vector3::repeat(f64::NAN)
}

#[test]
fn missing_markers_are_fitted_from_the_others() {
    let reference = [cube(), vec![Vector3::new(25.0, 25.0, 5.0)]].concat();
    let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
    let t = Vector3::new(10.0, -5.0, 2.0);
    let mut current = moved(&reference, &r, t);
    current[1] = nan3();
    let mut residuals = [0.0; 5];
    let fit = fit_frame(
        &reference,
        &current,
        None,
        Some(&mut residuals),
        &FitOptions::default(),
    )
    .unwrap();
    assert_eq!(fit.markers_used, 4);
    assert_relative_eq!(fit.rotation, r, epsilon = EPS_RECOVER);
    assert_relative_eq!(fit.translation, t, epsilon = EPS_RECOVER);
    assert!(residuals[1].is_nan() && residuals[0] < EPS_RECOVER);
    // a missing reference marker is left out the same way
    let mut reference_missing = reference.clone();
    reference_missing[2] = nan3();
    let fit = fit_unweighted(&reference_missing, &moved(&reference, &r, t)).unwrap();
    assert_eq!(fit.markers_used, 4);
    assert_relative_eq!(fit.rotation, r, epsilon = EPS_RECOVER);
}

#[test]
fn reflected_clouds_still_give_a_proper_rotation() {
    // current = mirror image of the reference: the best proper rotation, never a reflection
    let reference = [cube(), vec![Vector3::new(10.0, 20.0, 5.0)]].concat();
    let current: Vec<_> = reference
        .iter()
        .map(|p| Vector3::new(-p.x, p.y, p.z))
        .collect();
    let fit = fit_unweighted(&reference, &current).unwrap();
    let m = fit.rotation.matrix();
    assert_relative_eq!(m.determinant(), 1.0, epsilon = 1e-12);
    assert_relative_eq!(m * m.transpose(), Matrix3::identity(), epsilon = 1e-12);
}

#[test]
fn too_few_markers() {
    let reference = cube();
    let r = Rotation3::identity();
    let two = &reference[..2];
    assert_eq!(
        fit_unweighted(two, two),
        Err(FitError::TooFewMarkers {
            needed: MIN_MARKERS,
            got: 2
        })
    );
    let mut current = moved(&reference, &r, Vector3::zeros());
    current[0] = nan3();
    current[3] = Vector3::new(f64::NAN, 0.0, 0.0);
    let mut residuals = [0.0; 4];
    assert_eq!(
        fit_frame(
            &reference,
            &current,
            None,
            Some(&mut residuals),
            &FitOptions::default()
        ),
        Err(FitError::TooFewMarkers { needed: 3, got: 2 })
    );
    assert!(residuals.iter().all(|e| e.is_nan()));
    // zero weights do not count
    assert_eq!(
        fit_frame(
            &reference,
            &reference,
            Some(&[1.0, 0.0, 1.0, 0.0]),
            None,
            &FitOptions::default()
        ),
        Err(FitError::TooFewMarkers { needed: 3, got: 2 })
    );
}

#[test]
fn collinear_coincident_and_collapsed_markers() {
    let line: Vec<_> = (0..4)
        .map(|k| Vector3::new(1.0, 2.0, 3.0) * k as f64)
        .collect();
    match fit_unweighted(&line, &line) {
        Err(FitError::Collinear { ratio, tolerance }) => {
            assert!(ratio < 1e-7);
            assert_eq!(tolerance, 1e-2);
        }
        other => panic!("{other:?}"),
    }
    // nearly collinear: 0.1 mm off a 100 mm line, ratio ≈ 1e-3
    let mut near = line.clone();
    near[3] = Vector3::new(300.0, 0.0, 0.0);
    near[0] = Vector3::new(0.0, 0.1, 0.0);
    near[1] = Vector3::new(100.0, 0.0, 0.0);
    near[2] = Vector3::new(200.0, -0.1, 0.0);
    assert!(matches!(
        fit_unweighted(&near, &near),
        Err(FitError::Collinear { .. })
    ));
    // ... accepted with a looser, documented tolerance
    let loose = FitOptions {
        collinearity_tolerance: 1e-4,
    };
    assert!(fit_frame(&near, &near, None, None, &loose).is_ok());
    let same = vec![Vector3::new(500.0, 20.0, 3.0); 4];
    assert_eq!(
        fit_unweighted(&same, &same),
        Err(FitError::Collinear {
            ratio: 0.0,
            tolerance: 1e-2
        })
    );
    // a frame whose remaining markers are collinear
    let mut reference = cube();
    reference.push(Vector3::new(60.0, 0.0, 0.0));
    let mut current = reference.clone();
    current[2] = nan3();
    current[3] = nan3();
    assert!(matches!(
        fit_unweighted(&reference, &current),
        Err(FitError::Collinear { .. })
    ));
    // a current cloud collapsed to one point
    let collapsed = vec![Vector3::new(1.0, 2.0, 3.0); 4];
    let degenerate = fit_unweighted(&cube(), &collapsed);
    assert!(matches!(degenerate, Err(FitError::Degenerate { .. })));
}

#[test]
fn bad_weights() {
    let reference = cube();
    let weights_and_errors: [(&[f64], FitError); 5] = [
        (
            &[1.0, -1.0, 1.0, 1.0],
            FitError::NegativeWeight { index: 1 },
        ),
        (&[0.0; 4], FitError::ZeroWeights),
        (
            &[1.0, 1.0, f64::NAN, 1.0],
            FitError::NotFinite {
                input: FitInput::Weights,
                index: 2,
            },
        ),
        (
            &[1.0, 1.0, 1.0, f64::INFINITY],
            FitError::NotFinite {
                input: FitInput::Weights,
                index: 3,
            },
        ),
        (
            &[1.0; 3],
            FitError::LengthMismatch {
                input: FitInput::Weights,
                expected: 4,
                got: 3,
            },
        ),
    ];
    for (weights, error) in weights_and_errors {
        let fit = fit_frame(
            &reference,
            &reference,
            Some(weights),
            None,
            &FitOptions::default(),
        );
        assert_eq!(fit, Err(error), "weights {weights:?}");
    }
}

#[test]
fn infinities_and_lengths() {
    let reference = cube();
    let o = FitOptions::default();
    let mut bad = reference.clone();
    bad[2].y = f64::NEG_INFINITY;
    assert_eq!(
        fit_frame(&reference, &bad, None, None, &o),
        Err(FitError::NotFinite {
            input: FitInput::Current,
            index: 2
        })
    );
    assert_eq!(
        fit_frame(&bad, &reference, None, None, &o),
        Err(FitError::NotFinite {
            input: FitInput::Reference,
            index: 2
        })
    );
    assert_eq!(
        fit_frame(&reference, &reference[..3], None, None, &o),
        Err(FitError::LengthMismatch {
            input: FitInput::Current,
            expected: 4,
            got: 3
        })
    );
    assert_eq!(
        fit_frame(&reference, &reference, None, Some(&mut [0.0; 5]), &o),
        Err(FitError::LengthMismatch {
            input: FitInput::Residuals,
            expected: 4,
            got: 5
        })
    );
}

struct Outputs {
    rot: Vec<Matrix3<f64>>,
    tr: Vec<Vector3<f64>>,
    rms: Vec<f64>,
    status: Vec<FrameStatus>,
    res: Vec<f64>,
}

impl Outputs {
    fn new(frames: usize, markers: usize) -> Self {
        Self {
            rot: vec![Matrix3::zeros(); frames],
            tr: vec![Vector3::zeros(); frames],
            rms: vec![0.0; frames],
            status: vec![FrameStatus::Valid; frames],
            res: vec![0.0; frames * markers],
        }
    }
    fn view(&mut self) -> BatchOutput<'_, f64> {
        BatchOutput {
            rotations: &mut self.rot,
            translations: &mut self.tr,
            rms: &mut self.rms,
            status: &mut self.status,
            residuals: Some(&mut self.res),
        }
    }
}

#[test]
fn batch_flags_invalid_frames_and_fits_the_rest() {
    let mut reference = cube();
    reference.push(Vector3::new(60.0, 0.0, 0.0)); // markers 0, 1, 4 are collinear
    let r = Rotation3::from_euler_angles(-0.4, 0.9, 2.5);
    let t = Vector3::new(-3.0, 8.0, 100.0);
    let frame = moved(&reference, &r, t);
    let mut current = Vec::new();
    for _ in 0..5 {
        current.extend_from_slice(&frame);
    }
    current[5 + 2] = nan3(); // frame 1: one missing, fitted
    current[10 + 2] = nan3(); // frame 2: 2 and 3 missing → 0, 1, 4 collinear
    current[10 + 3] = nan3();
    current[15] = nan3(); // frame 3: three missing
    current[16] = nan3();
    current[17] = nan3();
    let mut out = Outputs::new(5, 5);
    let summary = fit_batch(
        &reference,
        &current,
        None,
        out.view(),
        &FitOptions::default(),
    )
    .unwrap();
    assert_eq!(
        out.status,
        [
            FrameStatus::Valid,
            FrameStatus::Valid,
            FrameStatus::Collinear,
            FrameStatus::TooFewMarkers,
            FrameStatus::Valid
        ]
    );
    assert_eq!(
        (summary.valid, summary.collinear, summary.too_few_markers),
        (3, 1, 1)
    );
    for n in [0, 1, 4] {
        assert_relative_eq!(out.rot[n], *r.matrix(), epsilon = EPS_RECOVER);
        assert_relative_eq!(out.tr[n], t, epsilon = EPS_RECOVER);
    }
    for n in [2, 3] {
        assert!(out.rot[n][(0, 0)].is_nan() && out.tr[n].x.is_nan() && out.rms[n].is_nan());
        assert!(out.res[5 * n..5 * n + 5].iter().all(|e| e.is_nan()));
        assert!(!out.status[n].is_valid());
    }
    assert!(out.res[7].is_nan() && out.res[6] < EPS_RECOVER);
}

#[test]
fn batch_errors() {
    let reference = cube();
    let o = FitOptions::default();
    let fitter = FitReference::new(&reference, None, &o).unwrap();
    let mut current = [reference.clone(), reference.clone()].concat();
    let mut out = Outputs::new(2, 4);
    // wrong current length
    assert_eq!(
        fitter.fit_batch(&current[..7], out.view()),
        Err(FitError::LengthMismatch {
            input: FitInput::Current,
            expected: 8,
            got: 7
        })
    );
    // each output slice one short
    type Shorten = fn(&mut Outputs);
    let shorten: [(Shorten, FitInput); 4] = [
        (|o| o.tr.truncate(o.tr.len() - 1), FitInput::Translations),
        (|o| o.rms.truncate(o.rms.len() - 1), FitInput::Rms),
        (|o| o.status.truncate(o.status.len() - 1), FitInput::Status),
        (|o| o.res.truncate(o.res.len() - 1), FitInput::Residuals),
    ];
    for (shorten, expected) in shorten {
        let mut short = Outputs::new(2, 4);
        shorten(&mut short);
        assert!(
            matches!(
                fitter.fit_batch(&current, short.view()),
                Err(FitError::LengthMismatch { input, .. }) if input == expected
            ),
            "{expected:?}"
        );
    }
    // an infinity is an error naming the flat index
    current[6].z = f64::INFINITY;
    assert_eq!(
        fitter.fit_batch(&current, out.view()),
        Err(FitError::NotFinite {
            input: FitInput::Current,
            index: 6
        })
    );
    // a collinear reference is an error for the whole batch
    let line: Vec<_> = (0..4).map(|k| Vector3::x() * k as f64).collect();
    assert!(matches!(
        fit_batch(&line, &current, None, out.view(), &o),
        Err(FitError::Collinear { .. })
    ));
}

#[test]
fn errors_display() {
    let e = FitError::TooFewMarkers { needed: 3, got: 1 };
    assert_eq!(
        e.to_string(),
        "too few markers: 1 usable, at least 3 needed"
    );
    let e: Box<dyn std::error::Error> = Box::new(FitError::NotFinite {
        input: FitInput::Current,
        index: 4,
    });
    assert_eq!(e.to_string(), "current entry 4 is not finite");
}

#[test]
fn dual_matrix_is_r_plus_eps_t_cross_r() {
    let reference = cube();
    let r = Rotation3::from_euler_angles(0.2, 0.1, -0.3);
    let t = Vector3::new(4.0, 5.0, 6.0);
    let fit = fit_unweighted(&reference, &moved(&reference, &r, t)).unwrap();
    let m = fit.dual_matrix();
    assert_relative_eq!(m.real, *r.matrix(), epsilon = EPS_RECOVER);
    assert_relative_eq!(
        m.dual,
        t.cross_matrix() * r.matrix(),
        epsilon = EPS_RECOVER * 10.0
    );
    assert!(m.is_proper_dual_rotation(1e-12));
}

#[test]
fn f32_fit() {
    let reference: Vec<Vector3<f32>> = cube().iter().map(|p| p.cast()).collect();
    let r = Rotation3::from_euler_angles(0.5f32, -0.3, 2.0);
    let t = Vector3::new(1.0f32, 2.0, 3.0);
    let current: Vec<_> = reference.iter().map(|p| r * p + t).collect();
    let fit = fit_unweighted(&reference, &current).unwrap();
    assert_relative_eq!(fit.rotation, r, epsilon = EPS_F32);
    assert_relative_eq!(fit.translation, t, epsilon = EPS_F32 * 10.0);
}

fn unit_vector() -> impl Strategy<Value = Unit<Vector3<f64>>> {
    (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        Unit::new_normalize(Vector3::new(s * phi.cos(), s * phi.sin(), z))
    })
}

/// Any rotation, half-turns included.
fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (unit_vector(), 0.0..=std::f64::consts::PI)
        .prop_map(|(axis, angle)| Rotation3::from_axis_angle(&axis, angle))
}

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// 3–12 markers in a cluster of 10–100 mm, up to 2 m from the origin.
fn markers() -> impl Strategy<Value = Vec<Vector3<f64>>> {
    (3..=12usize, 10.0..100.0f64, vector(2000.0)).prop_flat_map(|(n, size, centre)| {
        prop::collection::vec(vector(size), n)
            .prop_map(move |v| v.into_iter().map(|p| p + centre).collect::<Vec<_>>())
    })
}

proptest! {
    #[test]
    fn noise_free_markers_recover_the_motion(
        reference in markers(), r in rotation(), t in vector(1000.0),
        weights in prop::collection::vec(0.1..10.0f64, 12),
    ) {
        let w = &weights[..reference.len()];
        let current = moved(&reference, &r, t);
        match fit_frame(&reference, &current, Some(w), None, &FitOptions::default()) {
            Ok(fit) => {
                let scale = reference.iter().map(|p| p.norm()).fold(1.0, f64::max);
                prop_assert!((fit.rotation.matrix() - r.matrix()).amax() <= EPS_RECOVER);
                prop_assert!((fit.translation - t).amax() <= EPS_RECOVER * scale);
                prop_assert!(fit.rms <= EPS_RECOVER * scale);
            }
            // random clouds may be too thin: then the documented error, nothing else
            Err(FitError::Collinear { ratio, .. }) => prop_assert!(ratio < 1e-2),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

#[test]
fn fits_at_extreme_scales_give_the_unscaled_rotation() {
    // issue 12 item 10: a good cluster scaled by 1e±100 was "degenerate" (the characteristic
    // polynomial's fourth powers of S overflowed or underflowed); the oracle is the same
    // cluster unscaled
    let reference = cube();
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5)), 0.9);
    let t = Vector3::new(5.0, -7.0, 11.0);
    let current = moved(&reference, &r, t);
    let options = FitOptions::default();
    let unscaled = fit_frame(&reference, &current, None, None, &options).unwrap();
    assert!((unscaled.rotation.matrix() - r.matrix()).abs().max() < 1e-14);
    // bound ≈ 2.5e3 scale²: 1e6 and 1e-9 inside the band [ε, 1/ε] left unnormalised, 1e7 and
    // 1e-10 just outside it
    for scale in [1e100, 1e-100, 1e150, 1e-150, 1e6, 1e7, 1e-9, 1e-10] {
        let scaled = |v: &[Vector3<f64>]| v.iter().map(|p| p * scale).collect::<Vec<_>>();
        let (r0, r1) = (scaled(&reference), scaled(&current));
        let fit = fit_frame(&r0, &r1, None, None, &options)
            .unwrap_or_else(|e| panic!("scale {scale:e}: {e}"));
        let worst = (fit.rotation.matrix() - unscaled.rotation.matrix())
            .abs()
            .max();
        assert!(worst < 1e-14, "scale {scale:e}: rotation off by {worst:e}");
        assert_relative_eq!(fit.translation, t * scale, max_relative = 1e-13);
        // the batch kernels normalise alike
        let fitter = FitReference::new(&r0, None, &options).unwrap();
        let frames: Vec<Vector3<f64>> = (0..9).flat_map(|_| r1.clone()).collect();
        let out = batch(&fitter, &frames);
        for n in 0..9 {
            assert_eq!(
                out.status[n],
                FrameStatus::Valid,
                "scale {scale:e} frame {n}"
            );
            assert_eq!(out.rot[n], *fit.rotation.matrix(), "scale {scale:e}");
        }
    }
    // squares beyond the range of f64: the real cause, as a typed error
    let huge: Vec<Vector3<f64>> = reference.iter().map(|p| p * 1e300).collect();
    assert_eq!(
        fit_frame(&huge, &huge, None, None, &options).unwrap_err(),
        FitError::Overflow
    );
    let fitter = FitReference::new(&reference, None, &options).unwrap();
    let far: Vec<Vector3<f64>> = current.iter().map(|p| p * 1e300).collect();
    assert_eq!(fitter.fit(&far, None).unwrap_err(), FitError::Overflow);
}

#[test]
fn a_group_mixing_scales_fits_every_frame_as_alone() {
    // the batch normalises a group's covariances when one lane's bound needs it: the lanes
    // that do not need it must come out as the frame kernel leaves them (the rotation of a
    // current cluster scaled by k is the unscaled one's, the bound ≈ 1.2e3 (1 + k²))
    let reference = cube();
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(-1.0, 0.5, 2.0)), 2.1);
    let current = moved(&reference, &r, Vector3::new(-3.0, 8.0, 1.0));
    let fitter = FitReference::new(&reference, None, &FitOptions::default()).unwrap();
    let scales = [1.0, 1e7, 1.0, 1e-3, 1e9, 1.0, 1e3, 1.0, 1e7];
    let frames: Vec<Vector3<f64>> = scales
        .iter()
        .flat_map(|k| current.iter().map(move |p| p * *k))
        .collect();
    let out = batch(&fitter, &frames);
    for (n, (frame, k)) in frames.chunks(reference.len()).zip(scales).enumerate() {
        let alone = fitter.fit(frame, None).unwrap();
        assert_eq!(out.status[n], FrameStatus::Valid, "frame {n}");
        assert_eq!(
            out.rot[n],
            *alone.rotation.matrix(),
            "frame {n} (scale {k:e})"
        );
        let worst = (out.rot[n] - r.matrix()).abs().max();
        assert!(
            worst < 1e-14,
            "frame {n} (scale {k:e}): rotation off by {worst:e}"
        );
    }
}
