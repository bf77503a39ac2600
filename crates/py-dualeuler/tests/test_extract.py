"""extract: angles against scipy's as_euler, round trips, continuity and the gimbal lock."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from conftest import EPS, EPS_LOOSE, SEQUENCES, is_proper, random_angles, random_rotations, wrap
from scipy.spatial.transform import Rotation

import dualeuler


@pytest.mark.parametrize("seq", SEQUENCES)
def test_angles_match_scipy_as_euler(seq: str, rng: np.random.Generator) -> None:
    R = random_rotations(rng, 200)
    t = rng.uniform(-50, 50, size=(200, 3))
    # keep away from the lock, where both libraries are free to choose
    expected = Rotation.from_matrix(R).as_euler(seq)
    far = np.abs(np.cos(expected[:, 1]) if not is_proper(seq) else np.sin(expected[:, 1])) > 1e-3
    result = dualeuler.extract(seq, R[far], t[far])
    np.testing.assert_allclose(wrap(result.angles - expected[far]), 0.0, atol=1e-10)
    assert not result.locked.any()


@pytest.mark.parametrize("seq", SEQUENCES)
def test_round_trip_extract_of_compose(seq: str, rng: np.random.Generator) -> None:
    angles = random_angles(rng, seq, 100)
    translations = rng.uniform(-100, 100, size=(100, 3))
    R, t = dualeuler.compose(seq, angles, translations)
    a, d = dualeuler.extract(seq, R, t)
    np.testing.assert_allclose(a, angles, atol=EPS)
    np.testing.assert_allclose(d, translations, atol=EPS_LOOSE)


@pytest.mark.parametrize("seq", SEQUENCES)
@pytest.mark.parametrize("continuous", [False, True])
def test_round_trip_compose_of_extract(seq: str, continuous: bool, rng: np.random.Generator) -> None:
    R = random_rotations(rng, 100)
    t = rng.uniform(-100, 100, size=(100, 3))
    result = dualeuler.extract(seq, R, t, continuous=continuous)
    R2, t2 = dualeuler.compose(seq, result.angles, result.translations)
    np.testing.assert_allclose(R2, R, atol=1e-12)
    np.testing.assert_allclose(t2, t, atol=1e-9 / result.conditioning.min())


@pytest.mark.parametrize("seq", ["ZYX", "xzx"])
def test_canonical_ranges(seq: str, rng: np.random.Generator) -> None:
    a = dualeuler.extract(seq, random_rotations(rng, 1000), np.zeros(3)).angles
    assert np.all((a[:, [0, 2]] > -np.pi) & (a[:, [0, 2]] <= np.pi))
    if is_proper(seq):
        assert np.all((a[:, 1] >= 0) & (a[:, 1] <= np.pi))
    else:
        assert np.all(np.abs(a[:, 1]) <= np.pi / 2)


def test_degrees(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 20), rng.normal(size=(20, 3))
    rad = dualeuler.extract("zyx", R, t)
    deg = dualeuler.extract("zyx", R, t, degrees=True)
    np.testing.assert_allclose(deg.angles, np.rad2deg(rad.angles), atol=1e-12)
    np.testing.assert_array_equal(deg.translations, rad.translations)
    np.testing.assert_array_equal(deg.conditioning, rad.conditioning)


def test_single_frame_is_squeezed() -> None:
    R, t = dualeuler.compose("ZYX", [0.3, -0.2, 0.1], [1.0, 2.0, 3.0])
    r = dualeuler.extract("ZYX", R, t)
    assert r.angles.shape == (3,) and r.translations.shape == (3,)
    assert r.unrepresented.shape == (3,)
    assert r.conditioning.shape == () and r.locked.shape == ()
    assert r.locked.dtype == np.bool_ and not r.locked
    np.testing.assert_allclose(float(r.conditioning), np.cos(-0.2), atol=EPS)
    r1 = dualeuler.extract("ZYX", R[None], t[None])
    assert r1.angles.shape == (1, 3) and r1.conditioning.shape == (1,)


def test_single_rotation_broadcasts_against_translations(rng: np.random.Generator) -> None:
    R = random_rotations(rng, 1)[0]
    t = rng.normal(size=(5, 3))
    r = dualeuler.extract("ZYX", R, t)
    assert r.angles.shape == (5, 3)
    np.testing.assert_allclose(r.angles, np.broadcast_to(r.angles[0], (5, 3)), atol=0)


def test_result_unpacks_and_pickles(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 4), rng.normal(size=(4, 3))
    result = dualeuler.extract("YXZ", R, t)
    angles, translations = result
    assert angles is not None
    np.testing.assert_array_equal(angles, result.angles)
    np.testing.assert_array_equal(translations, result.translations)
    back = pickle.loads(pickle.dumps(result))
    assert isinstance(back, dualeuler.Extraction)
    assert back.sequence == "YXZ"
    for name in ["angles", "translations", "conditioning", "locked", "unrepresented", "valid"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert result.valid.all() and result.valid.shape == (4,)
    assert repr(result) == "Extraction(sequence='YXZ', frames=4, locked=0)"


def test_result_constructor_checks_shapes() -> None:
    z3, z = np.zeros((2, 3)), np.zeros(2)
    ok = dualeuler.Extraction("ZYX", z3, z3, z, np.zeros(2, bool), z3)
    assert repr(ok) == "Extraction(sequence='ZYX', frames=2, locked=0)"
    assert ok.valid.tolist() == [True, True]
    flagged = dualeuler.Extraction("ZYX", z3, z3, z, np.zeros(2, bool), z3, np.array([True, False]))
    assert flagged.valid.tolist() == [True, False]
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.Extraction("ZYX", z3, z3, z, np.zeros(2, bool), z3, np.zeros(3, bool))
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.Extraction("ZYX", z3, z3, np.zeros(3), np.zeros(2, bool), z3)
    with pytest.raises(dualeuler.SequenceError):
        dualeuler.Extraction("ZZZ", z3, z3, z, np.zeros(2, bool), z3)
    with pytest.raises(TypeError):
        dualeuler.Extraction("ZYX", z3, z3, z, z, z3)  # type: ignore[arg-type]  # locked: bool


def test_continuous_removes_wraps(rng: np.random.Generator) -> None:
    # a slow spin about z through ±π with small wobble: angles wrap without continuity
    n = 400
    angles = np.stack(
        [np.linspace(0, 4 * np.pi, n), 0.2 * np.sin(np.linspace(0, 7, n)), 0.1 * np.ones(n)], -1
    )
    translations = rng.normal(size=(n, 3))
    R, t = dualeuler.compose("ZYX", angles, translations)
    plain = dualeuler.extract("ZYX", R, t)
    smooth = dualeuler.extract("ZYX", R, t, continuous=True)
    assert np.abs(np.diff(plain.angles, axis=0)).max() > np.pi
    assert np.abs(np.diff(smooth.angles, axis=0)).max() < 0.1
    np.testing.assert_allclose(smooth.angles, angles, atol=1e-9)
    np.testing.assert_allclose(smooth.translations, translations, atol=1e-9)


def test_continuous_picks_the_equivalent_solution_and_flips_d2() -> None:
    # the middle angle crosses π/2: beyond it the canonical solution is the equivalent
    # (a + π, π - b, c + π) with the second translation reversed
    path = np.array([[0.1, 1.5, 0.2], [0.1, 1.6, 0.2]])
    d = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    R, t = dualeuler.compose("ZYX", path, d)
    plain = dualeuler.extract("ZYX", R, t)
    np.testing.assert_allclose(
        plain.angles[1], [0.1 - np.pi, np.pi - 1.6, 0.2 - np.pi], atol=1e-12
    )
    np.testing.assert_allclose(plain.translations[1], [1.0, -2.0, 3.0], atol=1e-9)
    smooth = dualeuler.extract("ZYX", R, t, continuous=True)
    np.testing.assert_allclose(smooth.angles, path, atol=1e-12)
    np.testing.assert_allclose(smooth.translations, d, atol=1e-9)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_gimbal_lock_warns_once_and_reports(seq: str, rng: np.random.Generator) -> None:
    n = 10
    angles = random_angles(rng, seq, n)
    locked_rows = [2, 5, 7]
    angles[locked_rows, 1] = 0.0 if is_proper(seq) else np.pi / 2
    translations = rng.uniform(-10, 10, size=(n, 3))
    R, t = dualeuler.compose(seq, angles, translations)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = dualeuler.extract(seq, R, t)
    assert len(caught) == 1
    assert issubclass(caught[0].category, dualeuler.GimbalLockWarning)
    assert issubclass(dualeuler.GimbalLockWarning, UserWarning)
    assert "3 of 10 frames" in str(caught[0].message)
    assert "first at frame 2" in str(caught[0].message)
    np.testing.assert_array_equal(np.flatnonzero(result.locked), locked_rows)
    assert np.all(result.conditioning[locked_rows] < dualeuler.DEFAULT_LOCK_THRESHOLD)
    free = np.setdiff1d(np.arange(n), locked_rows)
    np.testing.assert_array_equal(result.unrepresented[free], 0.0)
    # the third angle and translation in the user's order are zero, as scipy does
    np.testing.assert_array_equal(result.angles[locked_rows, 2], 0.0)
    np.testing.assert_array_equal(result.translations[locked_rows, 2], 0.0)
    assert np.all(np.isfinite(result.angles)) and np.all(np.isfinite(result.translations))
    # the rotation is still reproduced; the translation up to the unrepresentable part
    R2, t2 = dualeuler.compose(seq, result.angles, result.translations)
    np.testing.assert_allclose(R2, R, atol=1e-12)
    np.testing.assert_allclose(t2 + result.unrepresented, t, atol=1e-9)
    # the rotation angles agree with scipy's locked choice
    with pytest.warns(UserWarning, match="Gimbal lock"):
        expected = Rotation.from_matrix(R[locked_rows]).as_euler(seq)
    R3 = Rotation.from_euler(seq, expected).as_matrix()
    np.testing.assert_allclose(R3, R[locked_rows], atol=1e-12)
    np.testing.assert_allclose(wrap(result.angles[locked_rows] - expected), 0.0, atol=1e-7)


def test_gimbal_lock_warning_is_an_error_under_the_test_config() -> None:
    R, t = dualeuler.compose("ZYX", [0.1, np.pi / 2, 0.0], [0, 0, 0])
    with pytest.raises(dualeuler.GimbalLockWarning):
        dualeuler.extract("ZYX", R, t)


def test_unrepresented_part_at_the_lock() -> None:
    # ZYX at β = π/2: first and third screw axes are both z; the fixed-frame direction
    # axis1 × axis2 = e_z × e_y = -e_x cannot be produced by the screws
    R, _ = dualeuler.compose("ZYX", [0.0, np.pi / 2, 0.0], [0, 0, 0])
    with pytest.warns(dualeuler.GimbalLockWarning):
        r = dualeuler.extract("ZYX", R, [5.0, 0.0, 0.0])
    np.testing.assert_allclose(r.unrepresented, [5.0, 0.0, 0.0], atol=EPS)
    np.testing.assert_allclose(r.translations, 0.0, atol=EPS)


def test_lock_threshold_is_settable() -> None:
    R, t = dualeuler.compose("ZYX", [0.1, np.pi / 2 - 1e-3, 0.2], [1, 2, 3])
    free = dualeuler.extract("ZYX", R, t)
    assert not free.locked
    np.testing.assert_allclose(free.translations, [1, 2, 3], atol=1e-9)
    with pytest.warns(dualeuler.GimbalLockWarning):
        locked = dualeuler.extract("ZYX", R, t, lock_threshold=1e-2)
    assert locked.locked
    assert not dualeuler.extract("ZYX", R, t, lock_threshold=0.0).locked


def test_near_the_lock_translations_amplify_but_stay_finite() -> None:
    beta = np.pi / 2 - 1e-6
    R, t = dualeuler.compose("ZYX", [0.3, beta, -0.2], [1.0, 2.0, 3.0])
    r = dualeuler.extract("ZYX", R, t)
    assert not r.locked
    np.testing.assert_allclose(float(r.conditioning), np.cos(beta), rtol=1e-6)
    R2, t2 = dualeuler.compose("ZYX", r.angles, r.translations)
    np.testing.assert_allclose(t2, t, atol=1e-6)


def test_measured_rotations_are_reorthonormalised(rng: np.random.Generator) -> None:
    R = random_rotations(rng, 10)
    noisy = R + 1e-6 * rng.normal(size=R.shape)
    exact = dualeuler.extract("ZYX", R, np.zeros(3))
    measured = dualeuler.extract("ZYX", noisy.astype(np.float32), np.zeros(3))
    np.testing.assert_allclose(measured.angles, exact.angles, atol=1e-5)
    with pytest.raises(dualeuler.RotationError):
        dualeuler.extract("ZYX", R + 1e-2, np.zeros(3))
    assert dualeuler.extract("ZYX", R + 1e-2, np.zeros(3), tolerance=1.0).angles.shape == (10, 3)


def test_storage_order_is_numpy_row_major() -> None:
    # R[row, col] with column vectors: a +0.5 rad rotation about z has R[1, 0] = +sin 0.5.
    # Reading numpy's C order as nalgebra's column-major storage would give -0.5.
    c, s = np.cos(0.5), np.sin(0.5)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    r = dualeuler.extract("ZYX", Rz, np.zeros(3))
    np.testing.assert_allclose(r.angles, [0.5, 0.0, 0.0], atol=EPS)
    r_f = dualeuler.extract("ZYX", np.asfortranarray(Rz), np.zeros(3))
    np.testing.assert_array_equal(r_f.angles, r.angles)
    R, _ = dualeuler.compose("ZYX", [0.5, 0.0, 0.0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(R, Rz, atol=EPS)


def test_result_attributes_are_stable(rng: np.random.Generator) -> None:
    r = dualeuler.extract("ZYX", random_rotations(rng, 3), np.zeros(3))
    assert r.angles is r.angles
    assert r.angles.flags.writeable and r.angles.flags.c_contiguous
    assert r.angles.dtype == np.float64 and r.locked.dtype == np.bool_
