"""Dual: arithmetic, the lifted functions against analytic derivatives and finite
differences, singular points, equality, hashing, repr and pickling."""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable

import pytest
from hypothesis import given
from hypothesis import strategies as st

from dualeuler import Dual

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
duals = st.builds(Dual, finite, finite)


def close(a: Dual, b: Dual, tol: float = 1e-9) -> bool:
    return math.isclose(a.real, b.real, rel_tol=tol, abs_tol=tol) and math.isclose(
        a.dual, b.dual, rel_tol=tol, abs_tol=tol
    )


def test_construction_and_parts() -> None:
    d = Dual(1.5, -2.0)
    assert (d.real, d.dual) == (1.5, -2.0)
    assert Dual(3.0) == Dual(3.0, 0.0)
    assert Dual(2, 1) == Dual(2.0, 1.0)  # ints convert
    with pytest.raises(TypeError):
        Dual("a", 1.0)  # type: ignore[arg-type]


def test_repr_and_str() -> None:
    assert repr(Dual(1.0, 2.0)) == "Dual(1.0, 2.0)"
    assert repr(Dual(0.1, -1e-07)) == "Dual(0.1, -1e-07)"
    assert repr(Dual(math.inf, math.nan)) == "Dual(inf, nan)"
    assert str(Dual(1.0, 2.0)) == "1 + 2ε"
    assert str(Dual(0.5, -0.25)) == "0.5 - 0.25ε"


def test_arithmetic_with_duals_and_floats() -> None:
    a, b = Dual(2.0, 3.0), Dual(5.0, 7.0)
    assert a + b == Dual(7.0, 10.0)
    assert a - b == Dual(-3.0, -4.0)
    assert a * b == Dual(10.0, 2.0 * 7.0 + 3.0 * 5.0)  # product rule
    assert close(a / b, Dual(0.4, (3.0 * 5.0 - 2.0 * 7.0) / 25.0))  # quotient rule
    assert -a == Dual(-2.0, -3.0)
    assert +a == a
    assert abs(Dual(-2.0, 3.0)) == Dual(2.0, -3.0)
    assert a + 1 == Dual(3.0, 3.0) and 1 + a == Dual(3.0, 3.0)
    assert a - 1.5 == Dual(0.5, 3.0) and 1.5 - a == Dual(-0.5, -3.0)
    assert a * 2 == Dual(4.0, 6.0) and 2 * a == Dual(4.0, 6.0)
    assert a / 2 == Dual(1.0, 1.5)
    assert close(1 / a, Dual(0.5, -3.0 / 4.0))


def test_division_by_zero_real_part_raises() -> None:
    with pytest.raises(ZeroDivisionError):
        Dual(1.0, 1.0) / Dual(0.0, 1.0)
    with pytest.raises(ZeroDivisionError):
        Dual(1.0, 1.0) / 0
    with pytest.raises(ZeroDivisionError):
        1.0 / Dual(0.0, 2.0)


def test_unsupported_operands() -> None:
    with pytest.raises(TypeError):
        Dual(1.0) + "a"  # type: ignore[operator]
    with pytest.raises(TypeError):
        [1] * Dual(1.0)  # type: ignore[operator]
    with pytest.raises(TypeError):
        Dual(1.0) < Dual(2.0)  # type: ignore[operator]


def test_equality_and_hash() -> None:
    assert Dual(1.0, 2.0) == Dual(1.0, 2.0)
    assert Dual(1.0, 2.0) != Dual(1.0, 3.0)
    assert Dual(1.0, 0.0) != 1.0  # no implicit comparison with reals
    assert hash(Dual(1.0, 2.0)) == hash(Dual(1.0, 2.0))
    assert hash(Dual(0.0, 0.0)) == hash(Dual(-0.0, 0.0))  # equal values, equal hashes
    assert len({Dual(1.0, 2.0), Dual(1.0, 2.0), Dual(2.0, 1.0)}) == 2


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_pickle(protocol: int) -> None:
    d = Dual(0.1, -3.5)
    back = pickle.loads(pickle.dumps(d, protocol=protocol))
    assert isinstance(back, Dual) and back == d


def test_frozen() -> None:
    with pytest.raises(AttributeError):
        Dual(1.0).real = 2.0  # type: ignore[misc]


# (method, real function, its derivative, sample points inside the domain)
UNARY: list[tuple[str, Callable[[float], float], Callable[[float], float], list[float]]] = [
    ("sin", math.sin, math.cos, [-2.0, 0.0, 0.3, 3.0]),
    ("cos", math.cos, lambda x: -math.sin(x), [-2.0, 0.0, 0.3, 3.0]),
    ("tan", math.tan, lambda x: 1 / math.cos(x) ** 2, [-1.2, 0.0, 0.3, 1.0]),
    ("asin", math.asin, lambda x: 1 / math.sqrt(1 - x * x), [-0.9, 0.0, 0.5]),
    ("acos", math.acos, lambda x: -1 / math.sqrt(1 - x * x), [-0.9, 0.0, 0.5]),
    ("atan", math.atan, lambda x: 1 / (1 + x * x), [-5.0, 0.0, 0.5, 20.0]),
    ("sqrt", math.sqrt, lambda x: 0.5 / math.sqrt(x), [1e-3, 0.5, 4.0]),
    ("exp", math.exp, math.exp, [-3.0, 0.0, 2.0]),
    ("ln", math.log, lambda x: 1 / x, [1e-3, 0.5, 10.0]),
    ("abs", abs, lambda x: math.copysign(1.0, x), [-3.0, 2.0]),
    ("recip", lambda x: 1 / x, lambda x: -1 / (x * x), [-3.0, 0.5, 2.0]),
]


@pytest.mark.parametrize(("name", "f", "df", "points"), UNARY, ids=[u[0] for u in UNARY])
@pytest.mark.parametrize("b", [1.0, -2.5])
def test_unary_rule_against_analytic_and_finite_difference(
    name: str,
    f: Callable[[float], float],
    df: Callable[[float], float],
    points: list[float],
    b: float,
) -> None:
    h = 1e-6
    for x in points:
        y = getattr(Dual(x, b), name)()
        assert math.isclose(y.real, f(x), rel_tol=1e-15, abs_tol=1e-15)
        assert math.isclose(y.dual, b * df(x), rel_tol=1e-12, abs_tol=1e-12)  # chain rule
        fd = (f(x + h) - f(x - h)) / (2 * h)
        assert math.isclose(y.dual, b * fd, rel_tol=1e-6, abs_tol=1e-6)


def test_sin_cos_and_corrected_a4() -> None:
    # conventions §2: sin(θ + εs) = sin θ + ε s cos θ (the factor s printed (A.4) drops)
    theta, s = 0.7, 3.0
    sin, cos = Dual(theta, s).sin_cos()
    assert sin == Dual(theta, s).sin() and cos == Dual(theta, s).cos()
    assert close(sin, Dual(math.sin(theta), s * math.cos(theta)), 1e-15)
    assert close(cos, Dual(math.cos(theta), -s * math.sin(theta)), 1e-15)
    tan = Dual(theta, s).tan()
    assert close(tan, Dual(math.tan(theta), s / math.cos(theta) ** 2), 1e-14)


@pytest.mark.parametrize("n", [-3, -1, 0, 1, 2, 5])
def test_powi(n: int) -> None:
    x, b = 1.7, 0.5
    y = Dual(x, b).powi(n)
    assert math.isclose(y.real, x**n, rel_tol=1e-14)
    assert math.isclose(y.dual, b * n * x ** (n - 1), rel_tol=1e-14, abs_tol=1e-15)
    assert Dual(0.0, 1.0).powi(0) == Dual(1.0, 0.0)


def test_atan2_partial_derivatives() -> None:
    y, x = 0.8, -1.3
    h = 1e-6
    dy = (math.atan2(y + h, x) - math.atan2(y - h, x)) / (2 * h)
    dx = (math.atan2(y, x + h) - math.atan2(y, x - h)) / (2 * h)
    r = Dual(y, 1.0).atan2(Dual(x, 0.0))
    assert math.isclose(r.real, math.atan2(y, x), rel_tol=1e-15)
    assert math.isclose(r.dual, dy, rel_tol=1e-6)
    assert math.isclose(Dual(y, 0.0).atan2(Dual(x, 1.0)).dual, dx, rel_tol=1e-6)
    assert math.isclose(Dual(y, 0.0).atan2(x).dual, 0.0)  # float operand
    assert Dual(0.0, 1.0).atan2(Dual(0.0, 1.0)).dual == 0.0  # documented: origin


def test_hypot_partial_derivatives() -> None:
    x, y = 3.0, 4.0
    r = Dual(x, 1.0).hypot(Dual(y, 0.0))
    assert r == Dual(5.0, 3.0 / 5.0)
    assert Dual(x, 0.0).hypot(Dual(y, 1.0)) == Dual(5.0, 4.0 / 5.0)
    assert Dual(x, 1.0).hypot(4) == Dual(5.0, 0.6)
    assert Dual(0.0, 3.0).hypot(Dual(0.0, 4.0)) == Dual(0.0, 5.0)  # homogeneous at the origin


def test_singular_points_documented_values() -> None:
    assert Dual(0.0, 0.0).sqrt() == Dual(0.0, 0.0)
    assert Dual(0.0, 1.0).sqrt().dual == math.inf
    assert math.isnan(Dual(-1.0, 0.0).sqrt().real)
    assert Dual(1.0, 0.0).asin() == Dual(math.pi / 2, 0.0)
    assert Dual(1.0, 1.0).asin().dual == math.inf
    assert Dual(1.0, 1.0).acos().dual == -math.inf
    assert Dual(0.0, 2.0).abs() == Dual(0.0, 2.0)
    assert Dual(0.0, -2.0).abs() == Dual(0.0, 2.0)
    assert Dual(0.0, 1.0).recip().real == math.inf
    assert Dual(0.0, 1.0).ln().real == -math.inf


def test_try_variants() -> None:
    assert Dual(4.0, 1.0).try_sqrt() == Dual(2.0, 0.25)
    assert Dual(0.0, 1.0).try_sqrt() is None
    assert Dual(-1.0, 0.0).try_sqrt() is None
    assert Dual(0.5, 1.0).try_asin() == Dual(0.5, 1.0).asin()
    assert Dual(1.0, 0.0).try_asin() is None
    assert Dual(-1.0, 0.0).try_acos() is None
    assert Dual(2.0, 1.0).try_recip() == Dual(0.5, -0.25)
    assert Dual(0.0, 1.0).try_recip() is None


@given(duals, duals, duals)
def test_ring_laws(a: Dual, b: Dual, c: Dual) -> None:
    tol = 1e-6
    assert a + b == b + a
    assert a * b == b * a
    assert close((a + b) + c, a + (b + c), tol)
    assert close((a * b) * c, a * (b * c), tol * 1e3)
    assert close(a * (b + c), a * b + a * c, tol * 1e3)
    assert a - a == Dual(0.0, 0.0)
    assert a * 1 == a and a + 0 == a


@given(duals, st.floats(min_value=0.1, max_value=1e3))
def test_division_inverts_multiplication(a: Dual, r: float) -> None:
    b = Dual(r, 2.0)
    assert close((a * b) / b, a, 1e-9)


@given(st.floats(min_value=-3, max_value=3), st.floats(min_value=-10, max_value=10))
def test_composite_derivative(x: float, b: float) -> None:
    # d/dx exp(sin x) * x² = exp(sin x) (cos x · x² + 2x)
    y = Dual(x, b).sin().exp() * Dual(x, b).powi(2)
    expected = math.exp(math.sin(x)) * (math.cos(x) * x * x + 2 * x)
    assert math.isclose(y.dual, b * expected, rel_tol=1e-12, abs_tol=1e-12)
