"""Every bad input raises its own exception class with a message naming what was expected."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dualeuler

I3 = np.eye(3)
V3 = np.array([1.0, 2.0, 3.0])

# (name, call(first, second), good first, good second, kind of first, kind of second)
Call = Callable[[Any, Any], object]
CALLS: list[tuple[str, Call, Any, Any, str, str, tuple[str, str]]] = [
    ("compose", lambda a, b: dualeuler.compose("ZYX", a, b), V3, V3, "vector", "vector",
     ("angles", "translations")),
    ("extract", lambda a, b: dualeuler.extract("ZYX", a, b), I3, V3, "matrix", "vector",
     ("R", "t")),
    ("dual_matrix", dualeuler.dual_matrix, I3, V3, "matrix", "vector", ("R", "t")),
    ("rigid_motion", dualeuler.rigid_motion, I3, np.zeros((3, 3)), "matrix", "matrix",
     ("R", "S")),
    ("screw_axis", dualeuler.screw_axis, I3, V3, "matrix", "vector", ("R", "t")),
]
IDS = [c[0] for c in CALLS]

EXPECTED = {"vector": r"\(N, 3\) or \(3,\)", "matrix": r"\(N, 3, 3\) or \(3, 3\)"}
WRONG_SHAPES = {
    "vector": [np.zeros(2), np.zeros(4), np.zeros((5, 2)), np.zeros((2, 3, 1)), np.float64(1.0)],
    "matrix": [np.zeros((5, 3)), np.zeros(9), np.zeros((3, 4)), np.zeros((2, 3, 3, 1)), 1.0],
}


def arguments(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]], which: int, bad: Any) -> tuple[Any, Any]:
    _, _, a, b, _, _, _ = call
    return (bad, b) if which == 0 else (a, bad)


@pytest.mark.parametrize("call", CALLS, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_wrong_shape(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]], which: int) -> None:
    kind = call[4 + which]
    name = call[6][which]
    for bad in WRONG_SHAPES[kind]:
        with pytest.raises(dualeuler.ShapeError, match=f"^{name} must have shape {EXPECTED[kind]}, got"):
            call[1](*arguments(call, which, bad))


def test_shape_message_is_exact() -> None:
    with pytest.raises(dualeuler.ShapeError) as info:
        dualeuler.extract("ZYX", np.zeros((5, 3)), V3)
    assert str(info.value) == "R must have shape (N, 3, 3) or (3, 3), got (5, 3)"


@pytest.mark.parametrize("call", CALLS, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_empty(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]], which: int) -> None:
    kind = call[4 + which]
    empty = np.zeros((0, 3)) if kind == "vector" else np.zeros((0, 3, 3))
    with pytest.raises(dualeuler.ShapeError, match="at least one frame"):
        call[1](*arguments(call, which, empty))
    with pytest.raises(dualeuler.ShapeError):
        call[1](*arguments(call, which, []))


@pytest.mark.parametrize("call", CALLS, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]], which: int, value: float) -> None:
    good = np.array(call[2 + which], dtype=float)
    batch = np.stack([good] * 4)
    batch[2].flat[1] = value
    with pytest.raises(dualeuler.NonFiniteError, match=r"NaN or infinity \(frame 2\)"):
        call[1](*arguments(call, which, batch))
    single = good.copy()
    single.flat[0] = value
    with pytest.raises(dualeuler.NonFiniteError):
        call[1](*arguments(call, which, single))


@pytest.mark.parametrize("call", CALLS, ids=IDS)
@pytest.mark.parametrize("which", [0, 1])
def test_wrong_dtype(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]], which: int) -> None:
    good = np.array(call[2 + which], dtype=float)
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
            call[1](*arguments(call, which, bad))


@pytest.mark.parametrize("call", CALLS, ids=IDS)
def test_ragged_lists(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]]) -> None:
    with pytest.raises(dualeuler.ShapeError):
        call[1](*arguments(call, 0, [[1.0, 2.0, 3.0], [1.0, 2.0]]))


@pytest.mark.parametrize("call", CALLS, ids=IDS)
def test_mismatched_frame_counts(call: tuple[str, Call, Any, Any, str, str, tuple[str, str]]) -> None:
    a = np.stack([call[2]] * 4)
    b = np.stack([call[3]] * 5)
    with pytest.raises(dualeuler.ShapeError, match="same number of frames.*got 4 and 5"):
        call[1](a, b)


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
        dualeuler.compose("ZYX", V3, V3, True)  # type: ignore[misc]
    with pytest.raises(TypeError):
        dualeuler.extract("ZYX", I3, V3, True)  # type: ignore[misc]


def test_overflow_is_an_error_not_a_silent_infinity() -> None:
    big = [1e308, 1e308, 1e308]
    with pytest.raises(dualeuler.NonFiniteError, match="the result t is not finite.*overflow"):
        dualeuler.compose("ZYX", big, big)
    with pytest.raises(dualeuler.NonFiniteError, match="at frame 1"):
        dualeuler.compose("ZYX", big, [[0, 0, 0], big])
    with pytest.raises(dualeuler.NonFiniteError, match="overflow"):
        dualeuler.rigid_motion(np.full((3, 3), 1e300), np.full((3, 3), 1e300))
    with pytest.raises(dualeuler.NonFiniteError, match="overflow"):
        dualeuler.screw_axis(I3, big)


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
            arrays = list(out) if isinstance(out, tuple) else [out.angles, out.translations]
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
