//! Dual numbers: ring laws, derivative rules and singular points (conventions §2).

mod support;

use approx::{assert_relative_eq, relative_eq};
use dualeuler_core::{Dual64, DualNum};
use proptest::prelude::*;
use support::dual;

/// Central finite difference of `f` at `a`, the independent check of each dual part.
fn derivative(f: impl Fn(f64) -> f64, a: f64) -> f64 {
    let h = 1e-6 * a.abs().max(1.0);
    (f(a + h) - f(a - h)) / (2.0 * h)
}

/// Checks `f(a + εb) = f(a) + ε b f′(a)` against the finite difference of the real function.
fn check_rule(f: impl Fn(Dual64) -> Dual64, g: impl Fn(f64) -> f64, x: Dual64) {
    let y = f(x);
    assert_relative_eq!(y.real, g(x.real), max_relative = 1e-14, epsilon = 1e-14);
    assert_relative_eq!(
        y.dual,
        x.dual * derivative(&g, x.real),
        max_relative = 1e-6,
        epsilon = 1e-6
    );
}

proptest! {
    #[test]
    fn ring_laws(a in dual(), b in dual(), c in dual()) {
        prop_assert_eq!(a + b, b + a);
        prop_assert_eq!(a * b, b * a);
        let lhs = a * (b + c);
        let rhs = a * b + a * c;
        prop_assert!((lhs.real - rhs.real).abs() < 1e-12 && (lhs.dual - rhs.dual).abs() < 1e-11);
        prop_assert_eq!(a - a, Dual64::ZERO);
        prop_assert_eq!(a * Dual64::ONE, a);
        // ε² = 0
        prop_assert_eq!(Dual64::EPSILON * Dual64::EPSILON, Dual64::ZERO);
        if a.real.abs() > 1e-3 {
            let q = (b / a) * a;
            prop_assert!((q.real - b.real).abs() < 1e-9 && (q.dual - b.dual).abs() < 1e-6);
        }
    }

    #[test]
    fn derivative_rules_match_finite_differences(x in dual()) {
        check_rule(Dual64::sin, f64::sin, x);
        check_rule(Dual64::cos, f64::cos, x);
        check_rule(Dual64::atan, f64::atan, x);
        check_rule(Dual64::exp, f64::exp, Dual64::new(x.real / 4.0, x.dual));
        check_rule(|d| d.powi(3), |a| a.powi(3), x);
        check_rule(|d| d.powi(-2), |a| a.powi(-2), Dual64::new(x.real.abs() + 0.5, x.dual));
        let positive = Dual64::new(x.real.abs() + 0.1, x.dual);
        check_rule(Dual64::sqrt, f64::sqrt, positive);
        check_rule(Dual64::ln, f64::ln, positive);
        check_rule(Dual64::recip, f64::recip, positive);
        let inside = Dual64::new((x.real / 11.0).clamp(-0.95, 0.95), x.dual);
        check_rule(Dual64::asin, f64::asin, inside);
        check_rule(Dual64::acos, f64::acos, inside);
        let away = Dual64::new(x.real.clamp(-1.4, 1.4), x.dual);
        check_rule(Dual64::tan, f64::tan, away);
        if x.real.abs() > 1e-3 {
            check_rule(Dual64::abs, f64::abs, x);
        }
    }

    #[test]
    fn two_argument_rules(y in dual(), x in dual()) {
        prop_assume!(x.real.hypot(y.real) > 1e-2);
        let a = y.atan2(x);
        let expected = (x.real * y.dual - y.real * x.dual) / (x.real * x.real + y.real * y.real);
        prop_assert!((a.real - y.real.atan2(x.real)).abs() < 1e-15);
        prop_assert!((a.dual - expected).abs() < 1e-12 * expected.abs().max(1.0));
        // hypot along the line (x + εx′, y + εy′): derivative by finite difference in ε
        let h = y.hypot(x);
        let fd = derivative(|s| (y.real + s * y.dual).hypot(x.real + s * x.dual), 0.0);
        prop_assert!((h.dual - fd).abs() < 1e-6 * fd.abs().max(1.0));
        // sin_cos shares one evaluation and equals the separate functions
        let (s, c) = y.sin_cos();
        prop_assert_eq!(s, y.sin());
        prop_assert_eq!(c, y.cos());
    }

    #[test]
    fn scalar_trait_is_the_same_maths_for_reals(a in -3.0..3.0f64) {
        prop_assert_eq!(DualNum::<f64>::sin(a), a.sin());
        prop_assert_eq!(DualNum::<f64>::sin(Dual64::from_real(a)).real, a.sin());
        prop_assert_eq!(DualNum::<f64>::sin(Dual64::from_real(a)).dual, 0.0);
    }
}

#[test]
fn corrected_a4_rules_keep_the_factor_s() {
    // printed (A.4) drops s; conventions §2 gives sin(θ + εs) = sin θ + ε s cos θ, etc.
    let (theta, s) = (0.7, 3.0);
    let x = Dual64::new(theta, s);
    assert_eq!(x.sin(), Dual64::new(theta.sin(), s * theta.cos()));
    assert_eq!(x.cos(), Dual64::new(theta.cos(), -s * theta.sin()));
    let sec2 = 1.0 / theta.cos().powi(2);
    assert_relative_eq!(x.tan().dual, s * sec2, max_relative = 1e-15);
}

#[test]
fn documented_values_at_singular_points() {
    // sqrt at 0
    assert_eq!(Dual64::new(0.0, 0.0).sqrt(), Dual64::new(0.0, 0.0));
    assert_eq!(Dual64::new(0.0, 1.0).sqrt().dual, f64::INFINITY);
    assert_eq!(Dual64::new(0.0, 1.0).try_sqrt(), None);
    assert!(Dual64::new(4.0, 1.0).try_sqrt().is_some());
    // asin / acos at ±1
    assert_eq!(
        Dual64::new(1.0, 0.0).asin(),
        Dual64::new(std::f64::consts::FRAC_PI_2, 0.0)
    );
    assert_eq!(Dual64::new(1.0, 2.0).asin().dual, f64::INFINITY);
    assert_eq!(Dual64::new(-1.0, 2.0).acos().dual, f64::NEG_INFINITY);
    assert_eq!(Dual64::new(1.0, 2.0).try_asin(), None);
    assert_eq!(Dual64::new(-1.0, 2.0).try_acos(), None);
    // division by a zero real part
    assert_eq!(Dual64::new(0.0, 1.0).try_recip(), None);
    assert_eq!(
        Dual64::new(2.0, 1.0).try_recip(),
        Some(Dual64::new(0.5, -0.25))
    );
    // abs at 0 keeps the value non-negative
    assert_eq!(Dual64::new(0.0, -3.0).abs(), Dual64::new(0.0, 3.0));
    // hypot at the origin is exact: positively homogeneous
    assert_eq!(
        Dual64::new(0.0, 3.0).hypot(Dual64::new(0.0, 4.0)),
        Dual64::new(0.0, 5.0)
    );
    // atan2 at the origin: IEEE real part, zero dual part
    assert_eq!(Dual64::new(0.0, 1.0).atan2(Dual64::new(0.0, 1.0)).dual, 0.0);
    // powi(0) is one, also at 0
    assert_eq!(Dual64::new(0.0, 5.0).powi(0), Dual64::ONE);
    // ln at 0
    assert_eq!(Dual64::new(0.0, 0.0).ln().real, f64::NEG_INFINITY);
    assert!(!Dual64::new(f64::NAN, 0.0).is_finite());
}

#[test]
fn negative_powers_follow_ieee_at_zero_and_extreme_magnitudes() {
    // Exact values: (a + εb)⁻¹ = 1/a − ε b/a², (a + εb)⁻³ = a⁻³ − ε 3b a⁻⁴, with powers of
    // ten exact to the last rounding of the literal.
    let cases = [
        (Dual64::new(1e200, 1e200), -1, Dual64::new(1e-200, -1e-200)),
        (Dual64::new(1e-200, 1e-200), -1, Dual64::new(1e200, -1e200)),
        (Dual64::new(1e-100, 0.0), -3, Dual64::new(1e300, 0.0)),
        (
            Dual64::new(-1e100, 1e-100),
            -3,
            Dual64::new(-1e-300, -3e-500),
        ),
    ];
    for (x, n, want) in cases {
        let got = x.powi(n);
        assert_relative_eq!(got.real, want.real, max_relative = 1e-14, epsilon = 0.0);
        assert_relative_eq!(got.dual, want.dual, max_relative = 1e-14, epsilon = 0.0);
    }
    // At a zero real part IEEE gives 1/0 = ∞ (and 1/−0 = −∞).
    assert_eq!(Dual64::new(0.0, 1.0).powi(-1).real, f64::INFINITY);
    assert_eq!(Dual64::new(-0.0, 1.0).powi(-1).real, f64::NEG_INFINITY);
    assert_eq!(Dual64::new(0.0, 1.0).powi(-1).dual, f64::NEG_INFINITY);
}

#[test]
fn display_is_a_plus_b_epsilon() {
    assert_eq!(Dual64::new(1.0, 2.0).to_string(), "1 + 2ε");
    assert_eq!(Dual64::new(1.0, -2.5).to_string(), "1 - 2.5ε");
    assert_eq!(format!("{:.2}", Dual64::new(0.5, 0.25)), "0.50 + 0.25ε");
    let sum: Dual64 = [Dual64::ONE, Dual64::EPSILON].into_iter().sum();
    assert_eq!(sum, Dual64::new(1.0, 1.0));
}

#[test]
fn every_function_matches_mpmath_golden_values() {
    let text = include_str!("data/dual_golden.csv");
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let v: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
        let (x, other) = (Dual64::new(v[0], v[1]), Dual64::new(v[2], v[3]));
        let got = match f[0] {
            "sin" => x.sin(),
            "cos" => x.cos(),
            "tan" => x.tan(),
            "asin" => x.asin(),
            "acos" => x.acos(),
            "atan" => x.atan(),
            "sqrt" => x.sqrt(),
            "exp" => x.exp(),
            "ln" => x.ln(),
            "recip" => x.recip(),
            "powi3" => x.powi(3),
            "powi-2" => x.powi(-2),
            "abs" => x.abs(),
            "atan2" => x.atan2(other),
            "hypot" => x.hypot(other),
            "div" => x / other,
            name => panic!("unknown function {name} in the golden file"),
        };
        // relative only: the rows at overflow and underflow have parts like 5.7e-201, which
        // an absolute tolerance would let be 0 (a value read as ±inf compares equal to itself)
        let row = format!("{line}: got {:e}, {:e}", got.real, got.dual);
        assert!(
            relative_eq!(got.real, v[4], max_relative = 1e-14, epsilon = 0.0),
            "{row}"
        );
        assert!(
            relative_eq!(got.dual, v[5], max_relative = 1e-13, epsilon = 0.0),
            "{row}"
        );
        rows += 1;
    }
    assert_eq!(rows, 82);
}

#[test]
fn infinite_and_subnormal_operands_give_the_limits_not_nan() {
    // The bad-input catalogue's cases (test_bad_input.py), by hand: atan2(y, ±∞) has dual part
    // lim (x y′ − y x′)/(x² + y²) = lim y′/x = 0; hypot(x, ±∞) = ∞ with dual part
    // lim (x x′ + y y′)/hypot = ±y′ (here 0); 0.5 / 5e-324 overflows to ∞, and its dual part
    // b/c = 1/5e-324 too, where (b c − a d)/c² gave 0 · ∞ = NaN.
    let y = Dual64::new(0.5, 1.0);
    for x in [f64::INFINITY, f64::NEG_INFINITY] {
        let a = y.atan2(Dual64::from_real(x));
        assert_eq!(a.real, 0.5f64.atan2(x));
        assert_eq!(a.dual, 0.0);
        let h = y.hypot(Dual64::from_real(x));
        assert_eq!((h.real, h.dual), (f64::INFINITY, 0.0));
        assert_eq!(y.hypot(Dual64::new(x, 2.0)).dual, 2.0 * x.signum());
    }
    let q = y / Dual64::from_real(5e-324);
    assert_eq!((q.real, q.dual), (f64::INFINITY, f64::INFINITY));
    // a zero dual part is no perturbation, also where the real part overflows
    assert_eq!(
        Dual64::from_real(5e-324).recip(),
        Dual64::new(f64::INFINITY, 0.0)
    );
    assert_eq!(
        Dual64::from_real(5e-324).powi(-1),
        Dual64::new(f64::INFINITY, 0.0)
    );
    // 1/(0 + εb) keeps its documented IEEE parts: ∞ and −b·∞
    assert_eq!(
        Dual64::new(0.0, 1.0).recip(),
        Dual64::new(f64::INFINITY, f64::NEG_INFINITY)
    );
    assert_eq!(
        Dual64::new(0.0, -1.0).recip(),
        Dual64::new(f64::INFINITY, f64::INFINITY)
    );
}
