"""Joints: segment_frame against numpy written from kineticstoolkit's create_frames definition,
the ISB presets against numpy written from Wu et al. (2002), jcs against Grood & Suntay's (1983)
formulas in numpy, the conditioning warning, track against the rigid motion it was built from."""

from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt
import pytest
from scipy.spatial.transform import Rotation

import dualeuler

Floats = npt.NDArray[np.float64]

PAIRS = [("x", "xy"), ("x", "xz"), ("y", "xy"), ("y", "yz"), ("z", "xz"), ("z", "yz")]


def unit(v: Floats) -> Floats:
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True), dtype=np.float64)


def dot(a: Floats, b: Floats) -> Floats:
    return np.asarray(np.einsum("ni,ni->n", a, b), dtype=np.float64)


def create_frames_numpy(exact: str, plane: str, a: Floats, v: Floats) -> Floats:
    """kineticstoolkit's create_frames: the exact axis, the normal of the plane, the third."""
    e = {exact: unit(a)}
    other = plane.replace(exact, "")
    third = ({"x", "y", "z"} - {exact, other}).pop()
    # the plane normal completes (exact, other, third) right-handedly
    cyclic = exact + other in ("xy", "yz", "zx")
    e[third] = unit(np.cross(e[exact], v) if cyclic else np.cross(v, e[exact]))
    e[other] = np.cross(e[third], e[exact]) if cyclic else np.cross(e[exact], e[third])
    return np.stack([e["x"], e["y"], e["z"]], axis=-1)


@pytest.mark.parametrize(("exact", "plane"), PAIRS)
def test_segment_frame_matches_the_definition(exact: str, plane: str) -> None:
    rng = np.random.default_rng(11)
    origin = rng.normal(size=(50, 3)) * 100
    a, v = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    frames = dualeuler.segment_frame(origin, **{exact: a, plane: v})
    R, o = frames
    want = create_frames_numpy(exact, plane, a, v)
    np.testing.assert_allclose(R, want, atol=1e-12)
    np.testing.assert_array_equal(o, origin)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    # the exact axis is exact; the plane vector lies on the positive side of its own axis
    axes = "xyz"
    np.testing.assert_allclose(R[:, :, axes.index(exact)], unit(a), atol=1e-12)
    other = axes.index(plane.replace(exact, ""))
    assert np.all(np.einsum("ni,ni->n", R[:, :, other], v) > 0)
    assert frames.valid.all() and frames.rms is None


def test_segment_frame_flags_nan_and_parallel_inputs() -> None:
    x = np.array([[1.0, 0, 0], [np.nan, 0, 0], [1, 0, 0], [1, 0, 0]])
    xy = np.array([[0.0, 1, 0], [0, 1, 0], [1, 0.01, 0], [2, 0, 0]])
    with pytest.warns(dualeuler.NearlyParallelWarning, match="1 of 4 frames"):
        f = dualeuler.segment_frame(np.zeros(3), x=x, xy=xy)
    np.testing.assert_array_equal(f.valid, [True, False, True, False])
    np.testing.assert_array_equal(f.nearly_parallel, [False, False, True, False])
    assert np.isnan(f.rotation[[1, 3]]).all() and np.isnan(f.origin[[1, 3]]).all()
    assert len(f) == 4


@pytest.mark.parametrize(
    "kwargs",
    [{"x": [1, 0, 0]}, {"x": [1, 0, 0], "y": [0, 1, 0], "xy": [0, 1, 0]}, {"x": [1, 0, 0], "yz": [0, 1, 0]}],
)
def test_segment_frame_needs_one_axis_and_a_plane_containing_it(kwargs: dict[str, list[float]]) -> None:
    with pytest.raises(dualeuler.FrameError):
        dualeuler.segment_frame(np.zeros(3), **kwargs)


def random_frames(rng: np.random.Generator, n: int, spread: float) -> tuple[Floats, Floats]:
    R = Rotation.from_rotvec(rng.normal(size=(n, 3)) * spread).as_matrix()
    return R, rng.normal(size=(n, 3)) * 100


def wu_jcs(Rp: Floats, op: Floats, Rd: Floats, od: Floats) -> tuple[Floats, Floats]:
    """Wu et al. (2002) hip/ankle JCS, right side, in numpy: e1 the proximal z, e3 the distal
    y, e2 = e3 x e1 the floating axis; angles from the geometry, translations of the distal
    origin along e1, e2, e3."""
    e1, e3 = Rp[:, :, 2], Rd[:, :, 1]
    e2 = unit(np.cross(e3, e1))
    xp, xd = Rp[:, :, 0], Rd[:, :, 0]
    flexion = np.arctan2(dot(np.cross(xp, e2), e1), dot(xp, e2))
    adduction = np.arcsin(np.clip(dot(e1, e3), -1, 1))
    rotation = np.arctan2(dot(np.cross(e2, xd), e3), dot(e2, xd))
    q = np.linalg.solve(np.stack([e1, e2, e3], axis=-1), (od - op)[..., None])[..., 0]
    return np.asarray(np.stack([flexion, adduction, rotation], axis=-1), dtype=np.float64), np.asarray(q, dtype=np.float64)


@pytest.mark.parametrize("preset", ["isb-hip", "isb-ankle"])
def test_isb_presets_match_wu_2002(preset: str) -> None:
    rng = np.random.default_rng(5)
    Rp, op = random_frames(rng, 200, 0.4)
    Rd, od = random_frames(rng, 200, 0.4)
    result = dualeuler.joint_angles((Rp, op), (Rd, od), preset, continuous=False)
    angles, q = wu_jcs(Rp, op, Rd, od)
    np.testing.assert_allclose(result.angles, angles, atol=1e-10)
    np.testing.assert_allclose(result.translations, q, atol=1e-8)
    assert result.names[1] in ("adduction", "inversion") and result.valid.all()
    # left: Wu's axes point the same way on both sides; the mirror image through the sagittal
    # plane (z -> -z) of a right joint gives the same clinical angles and translations
    M = np.diag([1.0, 1.0, -1.0])
    left = dualeuler.joint_angles(
        (M @ Rp @ M, op @ M), (M @ Rd @ M, od @ M), preset, side="left", continuous=False
    )
    np.testing.assert_allclose(left.angles, angles, atol=1e-10)
    np.testing.assert_allclose(left.translations, q, atol=1e-8)


def test_joint_angles_broadcasts_one_frame_and_flags_invalid_frames() -> None:
    rng = np.random.default_rng(6)
    Rd, od = random_frames(rng, 20, 0.5)
    od[3] = np.nan
    result = dualeuler.joint_angles((np.eye(3), np.zeros(3)), (Rd, od), "ZYX", degrees=True, continuous=False)
    want = Rotation.from_matrix(Rd).as_euler("ZYX", degrees=True)
    ok = np.arange(20) != 3
    np.testing.assert_allclose(result.angles[ok], want[ok], atol=1e-9)
    assert not result.valid[3] and np.isnan(result.angles[3]).all()
    np.testing.assert_allclose(result.conditioning[ok], np.cos(np.radians(want[ok, 1])), atol=1e-12)


def test_translation_amplified_warning_names_the_frames() -> None:
    # middle angle 86.5 deg: conditioning cos(86.5 deg) = 0.061 < 1 / AMPLIFICATION_LIMIT
    beta = np.radians([0.0, 86.5, 30.0])
    R = Rotation.from_euler("ZYX", np.stack([np.zeros(3), beta, np.zeros(3)], axis=-1)).as_matrix()
    with pytest.warns(dualeuler.TranslationAmplifiedWarning, match="1 of 3 frames"):
        result = dualeuler.joint_angles((np.eye(3), np.zeros(3)), (R, np.ones((3, 3))), "ZYX")
    np.testing.assert_allclose(result.conditioning, np.cos(beta), atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dualeuler.joint_angles((np.eye(3), np.zeros(3)), (R[[0, 2]], np.ones((2, 3))), "ZYX")


def test_bad_conventions_and_sides_are_typed_errors() -> None:
    one = (np.eye(3), np.zeros(3))
    with pytest.raises(dualeuler.ConventionError, match="isb-hip"):
        dualeuler.joint_angles(one, one, "isb-knee")
    with pytest.raises(dualeuler.ConventionError, match="side"):
        dualeuler.joint_angles(one, one, "ZXY", side="middle")  # type: ignore[arg-type]
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.joint_angles((np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3))), (np.tile(np.eye(3), (3, 1, 1)), np.zeros((3, 3))), "ZXY")
    with pytest.raises(dualeuler.RotationError):
        dualeuler.joint_angles(one, (2 * np.eye(3), np.zeros(3)), "ZXY")


def grood_suntay(Rp: Floats, op: Floats, Rd: Floats, od: Floats, e1: Floats, e3: Floats) -> tuple[Floats, Floats]:
    """Grood & Suntay (1983) in numpy: body-fixed e1 (proximal) and e3 (distal), floating
    e2 = e3 x e1; the reference directions are the neutral floating axis in each segment;
    beta the angle between e1 and e3 (90 deg - arccos); H = S1 e1 + S2 e2 + S3 e3."""
    a1, a3 = Rp @ unit(e1), Rd @ unit(e3)
    a2 = unit(np.cross(a3, a1))
    ref = unit(np.cross(unit(e3), unit(e1)))
    rp, rd = Rp @ ref, Rd @ ref
    alpha = np.arctan2(dot(np.cross(rp, a2), a1), dot(rp, a2))
    beta = np.pi / 2 - np.arccos(np.clip(dot(a1, a3), -1, 1))
    gamma = np.arctan2(dot(np.cross(a2, rd), a3), dot(a2, rd))
    S = np.linalg.solve(np.stack([a1, a2, a3], axis=-1), (od - op)[..., None])[..., 0]
    return np.asarray(np.stack([alpha, beta, gamma], axis=-1), dtype=np.float64), np.asarray(S, dtype=np.float64)


def test_jcs_matches_grood_suntay_and_equals_zxy_for_orthonormal_axes() -> None:
    rng = np.random.default_rng(7)
    Rp, op = random_frames(rng, 100, 0.5)
    Rd, od = random_frames(rng, 100, 0.5)
    ez, ey = np.array([0.0, 0, 1]), np.array([0.0, 1, 0])
    angles, S = dualeuler.jcs((Rp, op), (Rd, od), e1=ez, e3=ey)
    want_a, want_s = grood_suntay(Rp, op, Rd, od, ez, ey)
    np.testing.assert_allclose(angles, want_a, atol=1e-10)
    np.testing.assert_allclose(S, want_s, atol=1e-8)
    # the same numbers as the dual Euler angles of the matching intrinsic sequence
    de = dualeuler.joint_angles((Rp, op), (Rd, od), "ZXY", continuous=False)
    np.testing.assert_allclose(angles, de.angles, atol=1e-10)
    np.testing.assert_allclose(S, de.translations, atol=1e-8)


def test_jcs_with_non_orthogonal_axes_differs_from_dual_euler_by_the_neutral_tilt() -> None:
    rng = np.random.default_rng(8)
    Rp, op = random_frames(rng, 100, 0.3)
    Rd, od = random_frames(rng, 100, 0.3)
    tilt = np.radians(10.0)
    e1, e3 = np.array([0.0, 0, 1]), np.array([0.0, np.cos(tilt), np.sin(tilt)])
    result = dualeuler.jcs((Rp, op), (Rd, od), e1=e1, e3=e3)
    want_a, want_s = grood_suntay(Rp, op, Rd, od, e1, e3)
    np.testing.assert_allclose(result.angles, want_a, atol=1e-10)
    np.testing.assert_allclose(result.translations, want_s, atol=1e-8)
    # at neutral the JCS reads the axes' tilt as ab/adduction, where dual Euler reads zero
    neutral = dualeuler.jcs((np.eye(3), np.zeros(3)), (np.eye(3), np.zeros(3)), e1=e1, e3=e3)
    np.testing.assert_allclose(neutral.angles, [0.0, tilt, 0.0], atol=1e-12)
    with warnings.catch_warnings():
        # one of the random frames comes within 5.7 deg of the lock: warned, not the point here
        warnings.simplefilter("ignore", dualeuler.TranslationAmplifiedWarning)
        de = dualeuler.joint_angles((Rp, op), (Rd, od), "ZXY", continuous=False)
    assert np.abs(result.angles - de.angles).max() > np.radians(1.0)


def test_jcs_rejects_parallel_axes() -> None:
    one = (np.eye(3), np.zeros(3))
    with pytest.raises(dualeuler.FrameError):
        dualeuler.jcs(one, one, e1=[0, 0, 1], e3=[0, 0, 2])


def test_track_carries_the_anatomical_frame() -> None:
    rng = np.random.default_rng(9)
    cluster = rng.normal(size=(5, 3)) * 40
    R, t = random_frames(rng, 30, 0.6)
    markers = np.einsum("nij,mj->nmi", R, cluster) + t[:, None, :]
    markers[4, :3] = np.nan  # two markers left: no fit
    A = Rotation.from_rotvec([0.1, -0.2, 0.3]).as_matrix()
    a = np.array([10.0, 20.0, 30.0])
    frames = dualeuler.track(cluster, markers, anatomical=(A, a))
    ok = np.arange(30) != 4
    np.testing.assert_allclose(frames.rotation[ok], (R @ A)[ok], atol=1e-9)
    np.testing.assert_allclose(frames.origin[ok], (np.einsum("nij,j->ni", R, a) + t)[ok], atol=1e-8)
    assert frames.rms is not None and np.nanmax(frames.rms[ok]) < 1e-9
    assert not frames.valid[4] and np.isnan(frames.rotation[4]).all()
