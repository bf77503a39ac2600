"""Every bad input raises its own exception class with a message naming what was expected."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dualeuler

I3 = np.eye(3)
V3 = np.array([1.0, 2.0, 3.0])


@dataclass(frozen=True)
class Case:
    """A function of two array arguments, with good values, their kinds and names."""

    name: str
    call: Callable[[Any, Any], object]
    good: tuple[Any, Any]
    kinds: tuple[str, str]
    names: tuple[str, str]

    def with_bad(self, which: int, bad: Any) -> object:
        """Calls the function with argument `which` replaced by `bad`."""
        args = list(self.good)
        args[which] = bad
        return self.call(*args)


CASES = [
    Case("compose", lambda a, b: dualeuler.compose("ZYX", a, b), (V3, V3),
         ("vector", "vector"), ("angles", "translations")),
    Case("extract", lambda a, b: dualeuler.extract("ZYX", a, b), (I3, V3),
         ("matrix", "vector"), ("R", "t")),
    Case("dual_matrix", dualeuler.dual_matrix, (I3, V3), ("matrix", "vector"), ("R", "t")),
    Case("rigid_motion", dualeuler.rigid_motion, (I3, np.zeros((3, 3))),
         ("matrix", "matrix"), ("R", "S")),
    Case("screw_axis", dualeuler.screw_axis, (I3, V3), ("matrix", "vector"), ("R", "t")),
]
IDS = [c.name for c in CASES]

EXPECTED = {"vector": r"\(N, 3\) or \(3,\)", "matrix": r"\(N, 3, 3\) or \(3, 3\)"}
WRONG_SHAPES: dict[str, list[Any]] = {
    "vector": [np.zeros(2), np.zeros(4), np.zeros((5, 2)), np.zeros((2, 3, 1)), np.float64(1.0)],
    "matrix": [np.zeros((5, 3)), np.zeros(9), np.zeros((3, 4)), np.zeros((2, 3, 3, 1)), 1.0],
}


@pytest.mark.parametrize("case", CASES, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_wrong_shape(case: Case, which: int) -> None:
    kind, name = case.kinds[which], case.names[which]
    for bad in WRONG_SHAPES[kind]:
        with pytest.raises(dualeuler.ShapeError, match=f"^{name} must have shape {EXPECTED[kind]}, got"):
            case.with_bad(which, bad)


def test_shape_message_is_exact() -> None:
    with pytest.raises(dualeuler.ShapeError) as info:
        dualeuler.extract("ZYX", np.zeros((5, 3)), V3)
    assert str(info.value) == "R must have shape (N, 3, 3) or (3, 3), got (5, 3)"


@pytest.mark.parametrize("case", CASES, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_empty(case: Case, which: int) -> None:
    empty = np.zeros((0, 3)) if case.kinds[which] == "vector" else np.zeros((0, 3, 3))
    with pytest.raises(dualeuler.ShapeError, match="at least one frame"):
        case.with_bad(which, empty)
    with pytest.raises(dualeuler.ShapeError):
        case.with_bad(which, [])


@pytest.mark.parametrize("case", CASES, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite(case: Case, which: int, value: float) -> None:
    good = np.array(case.good[which], dtype=float)
    batch = np.stack([good] * 4)
    batch[2].flat[1] = value
    with pytest.raises(dualeuler.NonFiniteError, match=r"NaN or infinity \(frame 2\)"):
        case.with_bad(which, batch)
    single = good.copy()
    single.flat[0] = value
    with pytest.raises(dualeuler.NonFiniteError):
        case.with_bad(which, single)


@pytest.mark.parametrize("case", CASES, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_wrong_dtype(case: Case, which: int) -> None:
    good = np.array(case.good[which], dtype=float)
    bads = [
        good.astype(np.complex128),
        good.astype(object),
        good.astype(bool),
        np.full(good.shape, "a"),
        np.zeros(good.shape, dtype="datetime64[s]"),
        np.zeros(good.shape, dtype="timedelta64[s]"),
    ]
    for bad in bads:
        with pytest.raises(TypeError, match="must be an array of real numbers, got dtype"):
            case.with_bad(which, bad)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_ragged_lists(case: Case) -> None:
    with pytest.raises(dualeuler.ShapeError, match="rectangular"):
        case.with_bad(0, [[1.0, 2.0, 3.0], [1.0, 2.0]])


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_mismatched_frame_counts(case: Case) -> None:
    a = np.stack([case.good[0]] * 4)
    b = np.stack([case.good[1]] * 5)
    with pytest.raises(dualeuler.ShapeError, match="same number of frames.*got 4 and 5"):
        case.call(a, b)


@pytest.mark.parametrize("seq", ["ZZX", "zxx", "ABC", "ZY", "ZYXZ", "", "ZyX", "zYx", "Z Y", "ΖΥΧ"])
def test_unknown_sequence(seq: str) -> None:
    with pytest.raises(dualeuler.SequenceError, match="invalid sequence"):
        dualeuler.compose(seq, V3, V3)
    with pytest.raises(dualeuler.SequenceError):
        dualeuler.extract(seq, I3, V3)


def test_sequence_must_be_a_string() -> None:
    with pytest.raises(TypeError):
        dualeuler.compose(123, V3, V3)  # type: ignore[arg-type]


@pytest.mark.parametrize("func", ["extract", "dual_matrix", "screw_axis"])
def test_not_a_rotation(func: str) -> None:
    f: Callable[..., object] = getattr(dualeuler, func)
    args: tuple[Any, ...] = ("ZYX",) if func == "extract" else ()
    with pytest.raises(dualeuler.RotationError, match="not a rotation") as info:
        f(*args, 2 * I3, V3)
    assert str(info.value).startswith("R: ")
    with pytest.raises(dualeuler.RotationError, match="reflection"):
        f(*args, np.diag([1.0, 1.0, -1.0]), V3)
    batch = np.stack([I3, I3, I3 + 0.1])
    with pytest.raises(dualeuler.RotationError, match=r"^R\[2\]: "):
        f(*args, batch, V3)


@pytest.mark.parametrize("bad", [-1.0, np.nan, np.inf])
def test_bad_tolerances(bad: float) -> None:
    with pytest.raises(ValueError, match="tolerance must be a finite number"):
        dualeuler.extract("ZYX", I3, V3, tolerance=bad)
    with pytest.raises(ValueError, match="lock_threshold must be a finite number"):
        dualeuler.extract("ZYX", I3, V3, lock_threshold=bad)
    with pytest.raises(ValueError, match="tolerance"):
        dualeuler.dual_matrix(I3, V3, tolerance=bad)
    with pytest.raises(ValueError, match="tolerance"):
        dualeuler.screw_axis(I3, V3, tolerance=bad)


def test_exception_hierarchy() -> None:
    for cls in [
        dualeuler.ShapeError,
        dualeuler.NonFiniteError,
        dualeuler.SequenceError,
        dualeuler.RotationError,
        dualeuler.FitError,
    ]:
        assert issubclass(cls, dualeuler.DualEulerError)
        assert cls.__module__ == "dualeuler._core"
    assert issubclass(dualeuler.DualEulerError, ValueError)
    assert issubclass(dualeuler.GimbalLockWarning, UserWarning)


def test_keyword_only_options() -> None:
    with pytest.raises(TypeError):
        dualeuler.compose("ZYX", V3, V3, True)  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        dualeuler.extract("ZYX", I3, V3, True)  # type: ignore[call-arg]


def test_overflow_is_an_error_not_a_silent_infinity() -> None:
    big = [1.7e308, 1.7e308, 1.7e308]
    turn = [0.7, 0.7, 0.7]  # mixes the three displacements: their sum overflows
    some_big: list[list[float]] = [[0.0, 0.0, 0.0], big]
    with pytest.raises(dualeuler.NonFiniteError, match="the result t is not finite.*overflow"):
        dualeuler.compose("ZYX", turn, big)
    with pytest.raises(dualeuler.NonFiniteError, match="at frame 1"):
        dualeuler.compose("ZYX", turn, some_big)
    # the core's projection and screw conversion avoid overflow where they can: then the
    # result is finite; otherwise the overflow is a NonFiniteError, never a silent infinity
    calls: list[Callable[[], tuple[np.ndarray, ...]]] = [
        lambda: dualeuler.rigid_motion(np.full((3, 3), 1e300), np.full((3, 3), 1e300)),
        lambda: dualeuler.screw_axis(I3, big),
    ]
    for call in calls:
        try:
            out = call()
        except dualeuler.NonFiniteError as e:
            assert "overflow" in str(e)
        else:
            assert all(np.isfinite(a).all() for a in out[:4])


def test_extraction_overflow_names_its_frame_and_large_finite_results_pass() -> None:
    big = [1.7e308, 1.7e308, 1.7e308]
    R, _ = dualeuler.compose("ZYX", [[0.0, 0.0, 0.0], [0.7, 0.7, 0.7]], [0.0, 0.0, 0.0])
    with pytest.raises(dualeuler.NonFiniteError, match="not finite at frame 1.*overflow"):
        dualeuler.extract("ZYX", R, [[1.0, 2.0, 3.0], big])
    # each result finite, only their sum is not: no error (the identity keeps t as it is)
    result = dualeuler.extract("ZYX", np.eye(3), [[1.0, 2.0, 3.0], big])
    np.testing.assert_array_equal(result.translations, [[3.0, 2.0, 1.0], big])


finite_floats = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=150, deadline=None)
@given(
    hnp.arrays(np.float64, (3, 3), elements=finite_floats),
    hnp.arrays(np.float64, (3,), elements=finite_floats),
    st.sampled_from(["ZYX", "zxz", "yzy"]),
)
def test_arbitrary_finite_inputs_raise_only_documented_errors(
    m: np.ndarray, v: np.ndarray, seq: str
) -> None:
    # whatever the values, a call returns finite arrays or raises a DualEulerError; never a
    # crash, a RuntimeError or a silent NaN
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dualeuler.GimbalLockWarning)
        calls: list[Callable[[], object]] = [
            lambda: dualeuler.compose(seq, v, v),
            lambda: dualeuler.extract(seq, m, v),
            lambda: dualeuler.extract(seq, m, v, tolerance=1e300),
            lambda: dualeuler.dual_matrix(m, v, tolerance=1e300),
            lambda: dualeuler.rigid_motion(m, m),
            lambda: dualeuler.screw_axis(m, v, tolerance=1e300),
        ]
        for call in calls:
            try:
                out = call()
            except dualeuler.DualEulerError:
                continue
            if isinstance(out, dualeuler.Extraction):
                arrays = [out.angles, out.translations]
            else:
                assert isinstance(out, tuple)
                arrays = list(out)
            for a in arrays[:4]:
                assert not np.isnan(a).any()


@pytest.mark.parametrize(
    "cls",
    [
        dualeuler.DualEulerError,
        dualeuler.ShapeError,
        dualeuler.NonFiniteError,
        dualeuler.SequenceError,
        dualeuler.RotationError,
        dualeuler.FitError,
    ],
)
def test_exceptions_pickle(cls: type[Exception]) -> None:
    import pickle

    back = pickle.loads(pickle.dumps(cls("message")))
    assert type(back) is cls and str(back) == "message"
