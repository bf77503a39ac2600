"""dual_matrix, rigid_motion (projection onto a proper dual rotation) and screw_axis."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EPS, random_rotations
from scipy.spatial.transform import Rotation

import dualeuler


def skew(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def test_dual_matrix_is_skew_t_times_r(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 20), rng.normal(size=(20, 3))
    R2, S = dualeuler.dual_matrix(R, t)
    np.testing.assert_allclose(R2, R, atol=EPS)
    for n in range(20):
        np.testing.assert_allclose(S[n], skew(t[n]) @ R[n], atol=EPS)
        # the line-vector action W' = R W + t × (R V) (conventions §3)
        v = rng.normal(size=3)
        np.testing.assert_allclose(S[n] @ v, np.cross(t[n], R[n] @ v), atol=EPS)
    # (A.8): R S^T + S R^T = 0
    np.testing.assert_allclose(R @ S.transpose(0, 2, 1) + S @ R.transpose(0, 2, 1), 0, atol=EPS)


def test_dual_matrix_single_frame() -> None:
    R, S = dualeuler.dual_matrix(np.eye(3), [1.0, 2.0, 3.0])
    assert R.shape == (3, 3) and S.shape == (3, 3)
    np.testing.assert_array_equal(S, skew(np.array([1.0, 2.0, 3.0])))


def test_dual_matrix_rejects_non_rotations(rng: np.random.Generator) -> None:
    R = random_rotations(rng, 3)
    R[1] *= -1  # a reflection
    with pytest.raises(dualeuler.RotationError, match=r"R\[1\].*reflection"):
        dualeuler.dual_matrix(R, np.zeros(3))


def test_rigid_motion_inverts_dual_matrix(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 20), rng.uniform(-100, 100, size=(20, 3))
    R2, t2 = dualeuler.rigid_motion(*dualeuler.dual_matrix(R, t))
    np.testing.assert_allclose(R2, R, atol=EPS)
    np.testing.assert_allclose(t2, t, atol=1e-11)


def test_rigid_motion_projects_onto_the_nearest_proper_dual_rotation(
    rng: np.random.Generator,
) -> None:
    R, t = random_rotations(rng, 30), rng.normal(size=(30, 3))
    _, S = dualeuler.dual_matrix(R, t)
    noisy_R = R + 1e-2 * rng.normal(size=R.shape)
    noisy_S = S + 1e-2 * rng.normal(size=S.shape)
    Rp, tp = dualeuler.rigid_motion(noisy_R, noisy_S)
    np.testing.assert_allclose(Rp @ Rp.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=EPS)
    np.testing.assert_allclose(np.linalg.det(Rp), 1.0, atol=EPS)
    for n in range(30):
        u, _, vt = np.linalg.svd(noisy_R[n])
        np.testing.assert_allclose(Rp[n], u @ vt, atol=1e-12)  # nearest rotation (det > 0 here)
        a = noisy_S[n] @ Rp[n].T
        vee = 0.5 * np.array([a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]])
        np.testing.assert_allclose(tp[n], vee, atol=1e-12)
    np.testing.assert_allclose(tp, t, atol=0.1)


def test_rigid_motion_repairs_a_reflection() -> None:
    Rp, tp = dualeuler.rigid_motion(np.diag([1.0, 1.0, -1.0]), np.zeros((3, 3)))
    assert np.linalg.det(Rp) == pytest.approx(1.0)
    np.testing.assert_allclose(tp, 0.0, atol=EPS)


def screw(u: np.ndarray, point: np.ndarray, theta: float, d: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation theta about and translation d along the line through point with direction u."""
    R = Rotation.from_rotvec(theta * u).as_matrix()
    return R, (np.eye(3) - R) @ point + d * u


def test_screw_axis_recovers_a_known_screw(rng: np.random.Generator) -> None:
    for _ in range(50):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        point = rng.uniform(-50, 50, size=3)
        theta, d = rng.uniform(0.01, np.pi - 0.01), rng.uniform(-20, 20)
        R, t = screw(u, point, theta, d)
        direction, on_axis, angle, translation, pitch = dualeuler.screw_axis(R, t)
        np.testing.assert_allclose(direction, u, atol=1e-10)
        nearest = point - (point @ u) * u  # the point of the line nearest the origin
        np.testing.assert_allclose(on_axis, nearest, atol=1e-8)
        assert float(angle) == pytest.approx(theta, abs=1e-12)
        assert float(translation) == pytest.approx(d, abs=1e-10)
        assert float(pitch) == pytest.approx(d / theta, rel=1e-9)
        # points of the axis slide along it by d
        np.testing.assert_allclose(R @ on_axis + t, on_axis + d * direction, atol=1e-8)


def test_screw_axis_batched_and_degrees(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 25), rng.normal(size=(25, 3))
    direction, point, angle, translation, pitch = dualeuler.screw_axis(R, t)
    assert direction.shape == point.shape == (25, 3)
    assert angle.shape == translation.shape == pitch.shape == (25,)
    rotvec = Rotation.from_matrix(R).as_rotvec()
    np.testing.assert_allclose(direction * angle[:, None], rotvec, atol=1e-9)
    assert np.all((angle >= 0) & (angle <= np.pi))
    _, _, angle_deg, translation_deg, pitch_deg = dualeuler.screw_axis(R, t, degrees=True)
    np.testing.assert_allclose(angle_deg, np.rad2deg(angle), atol=1e-12)
    np.testing.assert_allclose(translation_deg, translation, atol=0)
    np.testing.assert_allclose(pitch_deg, translation / np.rad2deg(angle), rtol=1e-12)


def test_screw_axis_of_a_pure_translation_has_infinite_pitch() -> None:
    direction, point, angle, translation, pitch = dualeuler.screw_axis(np.eye(3), [0.0, 3.0, 4.0])
    np.testing.assert_allclose(direction, [0.0, 0.6, 0.8], atol=EPS)
    np.testing.assert_array_equal(point, 0.0)
    assert float(angle) == 0.0
    assert float(translation) == pytest.approx(5.0)
    assert float(pitch) == np.inf


def test_screw_axis_of_no_motion() -> None:
    direction, point, angle, translation, pitch = dualeuler.screw_axis(np.eye(3), np.zeros(3))
    np.testing.assert_array_equal(direction, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(point, 0.0)
    assert float(angle) == 0.0 and float(translation) == 0.0 and float(pitch) == np.inf
