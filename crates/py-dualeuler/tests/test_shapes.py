"""Hypothesis: shapes, squeezing and broadcasting of every function, and agreement of
batched calls with frame-by-frame calls."""

from __future__ import annotations

import numpy as np
from conftest import SEQUENCES
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dualeuler

angle_values = st.floats(min_value=-np.pi, max_value=np.pi, allow_nan=False)
length_values = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@st.composite
def frame_counts(draw: st.DrawFn) -> tuple[int | None, int | None]:
    """Frame counts of two arguments; None means a single frame without the frame axis."""
    n = draw(st.integers(min_value=1, max_value=12))
    choices = st.sampled_from([None, 1, n])
    a, b = draw(choices), draw(choices)
    return a, b


def vectors(count: int | None, elements: st.SearchStrategy[float]) -> st.SearchStrategy[np.ndarray]:
    shape = (3,) if count is None else (count, 3)
    return hnp.arrays(np.float64, shape, elements=elements)


def expected_count(a: int | None, b: int | None) -> int | None:
    if a is None and b is None:
        return None
    return max(a or 1, b or 1)


Case = tuple[np.ndarray, np.ndarray, int | None]
"""Angles, translations and the frame count they broadcast to (None: a single frame)."""


@st.composite
def angles_and_translations(draw: st.DrawFn) -> Case:
    """A `Case` of the frame counts `frame_counts` draws."""
    a_count, t_count = draw(frame_counts())
    angles = draw(vectors(a_count, angle_values))
    translations = draw(vectors(t_count, length_values))
    return angles, translations, expected_count(a_count, t_count)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(SEQUENCES), angles_and_translations())
def test_compose_shapes_and_broadcasting(seq: str, case: Case) -> None:
    angles, translations, n = case
    R, t = dualeuler.compose(seq, angles, translations)
    assert R.shape == ((3, 3) if n is None else (n, 3, 3))
    assert t.shape == ((3,) if n is None else (n, 3))
    assert R.dtype == t.dtype == np.float64
    a_b = np.broadcast_to(angles, (n or 1, 3))
    t_b = np.broadcast_to(translations, (n or 1, 3))
    R_b, t_bb = R.reshape(-1, 3, 3), t.reshape(-1, 3)
    for k in range(n or 1):
        r1, t1 = dualeuler.compose(seq, a_b[k], t_b[k])
        np.testing.assert_array_equal(R_b[k], r1)
        np.testing.assert_array_equal(t_bb[k], t1)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(SEQUENCES), angles_and_translations())
def test_extract_shapes_and_round_trip(seq: str, case: Case) -> None:
    angles, t, n = case
    R, _ = dualeuler.compose(seq, angles, np.zeros(3))
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dualeuler.GimbalLockWarning)
            result = dualeuler.extract(seq, R, t)
    vec = (3,) if n is None else (n, 3)
    scalar = () if n is None else (n,)
    assert result.angles.shape == result.translations.shape == result.unrepresented.shape == vec
    assert result.conditioning.shape == result.locked.shape == scalar
    R2, t2 = dualeuler.compose(seq, result.angles, result.translations)
    # at a locked frame the third angle is forced to 0, which costs O(conditioning) in the
    # rotation (conditioning < lock threshold); elsewhere the rotation is exact to rounding
    locked = np.atleast_1d(result.locked)
    error = np.abs(R2 - np.broadcast_to(R, R2.shape)).reshape(len(locked), -1).max(axis=1)
    assert np.all(error[~locked] < 1e-12)
    assert np.all(error[locked] < 4 * dualeuler.DEFAULT_LOCK_THRESHOLD)
    bound = 1e-9 * (1 + np.abs(t).max()) / max(float(result.conditioning.min()), 1e-300)
    np.testing.assert_allclose(
        t2 + result.unrepresented, np.broadcast_to(t, t2.shape), atol=min(bound, 1e-3)
    )


@settings(max_examples=40, deadline=None)
@given(angles_and_translations())
def test_motion_functions_shapes(case: Case) -> None:
    angles, t, n = case
    R, _ = dualeuler.compose("XYZ", angles, np.zeros(3))
    vec = (3,) if n is None else (n, 3)
    mat = (3, 3) if n is None else (n, 3, 3)
    scalar = () if n is None else (n,)
    R2, S = dualeuler.dual_matrix(R, t)
    assert R2.shape == S.shape == mat
    R3, t3 = dualeuler.rigid_motion(R2, S)
    assert R3.shape == mat and t3.shape == vec
    np.testing.assert_allclose(t3, np.broadcast_to(t, vec), atol=1e-9)
    direction, point, angle, translation, pitch = dualeuler.screw_axis(R, t)
    assert direction.shape == point.shape == vec
    assert angle.shape == translation.shape == pitch.shape == scalar
    assert not np.isnan(pitch).any()


@settings(max_examples=30, deadline=None)
@given(st.lists(st.lists(angle_values, min_size=3, max_size=3), min_size=1, max_size=6))
def test_nested_lists_are_array_likes(angles: list[list[float]]) -> None:
    R, t = dualeuler.compose("zyz", angles, [[0, 0, 0]] * len(angles))
    R_ref, t_ref = dualeuler.compose("zyz", np.array(angles), np.zeros((len(angles), 3)))
    np.testing.assert_array_equal(R, R_ref)
    np.testing.assert_array_equal(t, t_ref)
