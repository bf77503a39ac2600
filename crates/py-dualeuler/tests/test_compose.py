"""compose: rotation parts against scipy, translations against 4x4 screw products."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EPS, SEQUENCES, oracle, random_angles
from scipy.spatial.transform import Rotation

import dualeuler


@pytest.mark.parametrize("seq", SEQUENCES)
def test_rotation_matches_scipy_from_euler(seq: str, rng: np.random.Generator) -> None:
    angles = random_angles(rng, seq, 50)
    translations = rng.uniform(-100, 100, size=(50, 3))
    R, _ = dualeuler.compose(seq, angles, translations)
    np.testing.assert_allclose(R, Rotation.from_euler(seq, angles).as_matrix(), atol=EPS)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_translation_matches_homogeneous_screw_product(seq: str, rng: np.random.Generator) -> None:
    angles = random_angles(rng, seq, 50)
    translations = rng.uniform(-100, 100, size=(50, 3))
    R, t = dualeuler.compose(seq, angles, translations)
    for n in range(50):
        r_ref, t_ref = oracle(seq, angles[n], translations[n])
        np.testing.assert_allclose(R[n], r_ref, atol=EPS)
        np.testing.assert_allclose(t[n], t_ref, atol=1e-11)


def test_paper_zyx_translation_formula() -> None:
    # conventions §4: t = c e_z + b R_z e_y + a R_z R_y e_x for (γ+εc, β+εb, α+εa)
    g, b, a = 0.4, -0.3, 0.2
    c_, b_, a_ = 5.0, -2.0, 7.0
    _, t = dualeuler.compose("ZYX", [g, b, a], [c_, b_, a_])
    rz = Rotation.from_euler("z", g).as_matrix()
    ry = Rotation.from_euler("y", b).as_matrix()
    expected = c_ * np.array([0, 0, 1]) + b_ * rz @ [0, 1, 0] + a_ * rz @ ry @ [1, 0, 0]
    np.testing.assert_allclose(t, expected, atol=EPS)


@pytest.mark.parametrize("seq", ["ZYX", "zxz"])
def test_degrees(seq: str, rng: np.random.Generator) -> None:
    angles = random_angles(rng, seq, 10)
    translations = rng.normal(size=(10, 3))
    R, t = dualeuler.compose(seq, angles, translations)
    R_deg, t_deg = dualeuler.compose(seq, np.rad2deg(angles), translations, degrees=True)
    np.testing.assert_allclose(R_deg, R, atol=EPS)
    np.testing.assert_allclose(t_deg, t, atol=EPS)


def test_single_frame_is_squeezed() -> None:
    R, t = dualeuler.compose("XYZ", [0.1, 0.2, 0.3], [1, 2, 3])
    assert R.shape == (3, 3) and t.shape == (3,)
    assert R.dtype == np.float64 and t.dtype == np.float64
    R1, t1 = dualeuler.compose("XYZ", [[0.1, 0.2, 0.3]], [[1, 2, 3]])
    assert R1.shape == (1, 3, 3) and t1.shape == (1, 3)
    np.testing.assert_array_equal(R1[0], R)
    np.testing.assert_array_equal(t1[0], t)


def test_single_frame_broadcasts_against_many(rng: np.random.Generator) -> None:
    angles = random_angles(rng, "ZYX", 7)
    R, t = dualeuler.compose("ZYX", angles, [1.0, 2.0, 3.0])
    assert R.shape == (7, 3, 3) and t.shape == (7, 3)
    for n in range(7):
        r1, t1 = dualeuler.compose("ZYX", angles[n], [1.0, 2.0, 3.0])
        np.testing.assert_array_equal(R[n], r1)
        np.testing.assert_array_equal(t[n], t1)
    R2, t2 = dualeuler.compose("ZYX", [0.0, 0.0, 0.0], np.ones((4, 3)))
    assert R2.shape == (4, 3, 3) and t2.shape == (4, 3)


@pytest.mark.parametrize(
    "dtype", [np.float16, np.float32, np.float64, np.longdouble, np.int32, np.int64, np.uint8]
)
def test_any_real_dtype_is_accepted(dtype: type) -> None:
    angles: np.ndarray = np.array([1, 0, 2]).astype(dtype)
    R, t = dualeuler.compose("ZYX", angles, np.array([3, 4, 5]).astype(dtype))
    R_ref, t_ref = dualeuler.compose("ZYX", [1.0, 0.0, 2.0], [3.0, 4.0, 5.0])
    assert R.dtype == np.float64 and t.dtype == np.float64
    np.testing.assert_allclose(R, R_ref, atol=EPS)
    np.testing.assert_allclose(t, t_ref, atol=EPS)


def test_non_contiguous_and_fortran_inputs(rng: np.random.Generator) -> None:
    angles = random_angles(rng, "ZYX", 8)
    translations = rng.normal(size=(8, 3))
    R, t = dualeuler.compose("ZYX", angles, translations)
    strided = np.zeros((16, 3))
    strided[::2] = angles
    R2, t2 = dualeuler.compose("ZYX", strided[::2], np.asfortranarray(translations))
    np.testing.assert_array_equal(R2, R)
    np.testing.assert_array_equal(t2, t)


def test_outputs_are_new_arrays() -> None:
    angles = np.array([0.1, 0.2, 0.3])
    translations = np.array([1.0, 2.0, 3.0])
    R, t = dualeuler.compose("ZYX", angles, translations)
    assert not np.shares_memory(t, translations)
    assert R.flags.c_contiguous and R.flags.writeable
    t[:] = 0
    np.testing.assert_array_equal(translations, [1.0, 2.0, 3.0])


def test_zero_angles_give_pure_translation_along_fixed_axes() -> None:
    R, t = dualeuler.compose("ZYX", [0, 0, 0], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(R, np.eye(3))
    np.testing.assert_allclose(t, [3.0, 2.0, 1.0], atol=EPS)  # x gets the third, z the first
