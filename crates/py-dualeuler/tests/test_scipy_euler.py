"""scipy's Euler-angle tests, ported to ``dualeuler.compose`` and ``dualeuler.extract``.

A port of the ``from_euler``/``as_euler`` tests of scipy 1.17.1,
``scipy/spatial/transform/tests/test_rotation.py`` (BSD-3-Clause, Copyright (c) 2001-2002
Enthought, Inc. 2003, SciPy Developers), written in our own words: the same inputs (the same
seeds, the same literal poses) and the tolerances scipy asserts. ``Rotation.from_euler`` is
the rotation part of ``compose``, ``as_euler`` is ``extract``. Where scipy compares
quaternions we compare the rotation matrices, at scipy's relative tolerance with an absolute
1e-15 for the entries that are exactly zero (stricter than the quaternion check: R is
quadratic in q). Where our contract (docs/conventions.md) answers differently, the test
asserts ours and says what scipy asserts instead. Each test's docstring names its scipy test.

Beyond scipy, whose degenerate tests sit exactly at the lock: the near-lock round trip of
issue 12's "Done when" — scipy's degenerate poses moved off the lock until the conditioning
``cos(beta)`` (``sin(beta)``) is between 1e-4 and 1.1e-7 — at scipy's degenerate-pose
tolerance, for the rotation and the translations.

Not ported:
- ``test_from_euler_single_rotation``, ``test_single_intrinsic_extrinsic_rotation``,
  ``test_from_euler_scalar``: one-axis sequences ("z", "Z", "x"); ours are the 24 three-axis
  conventions (a one-axis string is a ``SequenceError``, asserted in the input-validation port).
- ``test_as_quat_scalar_first`` and ``test_past_180_degree_rotation`` (``from_euler`` only
  builds their input): quaternion and MRP outputs, which we do not have.
- The Davenport tests (``test_as_davenport*``, ``test_compare_from_davenport_from_euler``,
  ``test_compare_as_davenport_as_euler``, ``test_from_davenport_*``): arbitrary axes; ours are
  the coordinate axes.
- ``test_slerp_call_scalar_time`` (``from_euler`` builds its input): no interpolation here.
- scipy's array-API (``xp``) and float32 variants: numpy float64 only (float32 input is
  converted; its atol 1e-6 branches never apply).
"""

from __future__ import annotations

import warnings
from itertools import permutations

import numpy as np
import numpy.typing as npt
import pytest
from conftest import Floats, is_proper
from scipy.spatial.transform import Rotation

import dualeuler

#: ``xp_assert_close``'s default relative tolerance for float64: 4 sqrt(eps).
SCIPY_RTOL = 4 * float(np.finfo(np.float64).eps) ** 0.5
#: For the entries that are exactly zero where scipy compared quaternions.
ZERO_ATOL = 1e-15

ASYMMETRIC = ["".join(p) for p in permutations("xyz")]
SYMMETRIC = [p[0] + p[1] + p[0] for p in permutations("xyz")]


def cases(triples: list[str]) -> list[str]:
    """scipy's ``(seq_tuple, intrinsic)`` parameters: each triple extrinsic, then intrinsic."""
    return triples + [t.upper() for t in triples]


def rotations(seq: str, angles: npt.ArrayLike, degrees: bool = False) -> Floats:
    """The rotation part of ``compose``: our ``from_euler``."""
    R, _ = dualeuler.compose(seq, angles, np.zeros(3), degrees=degrees)
    return R


#: The rotations ``as_euler``'s ports start from: our ``compose``, and scipy's own
#: ``Rotation.from_euler(...).as_matrix()`` (its tests' ``mat_expected``). Their rounding
#: differs: near the lock, the extraction before issue 12's fix (its formula written out in
#: numpy) rebuilt scipy's matrices up to 4e-10 off, ours to rounding.
SOURCES = ["compose", "scipy"]


def rotations_from(source: str, seq: str, angles: Floats, degrees: bool = False) -> Floats:
    """The rotation matrices of ``angles`` made by ``source`` (one of ``SOURCES``)."""
    if source == "scipy":
        R = Rotation.from_euler(seq, angles, degrees=degrees).as_matrix()
        return np.asarray(R, dtype=np.float64)
    return rotations(seq, angles, degrees=degrees)


def euler(seq: str, R: Floats, degrees: bool = False) -> Floats:
    """The angles of ``extract``: our ``as_euler``."""
    return dualeuler.extract(seq, R, np.zeros(3), degrees=degrees).angles


def rotation_angle_between(A: Floats, B: Floats) -> Floats:
    """The angle of ``A^T B``, which scipy's ``approx_equal`` bounds:
    ``||A - B||_F = 2 sqrt(2) sin(theta / 2)``, accurate for small angles (unlike arccos)."""
    distance = np.linalg.norm(np.asarray(A) - np.asarray(B), axis=(-2, -1))
    return np.asarray(2 * np.arcsin(np.minimum(distance / np.sqrt(8), 1.0)), dtype=np.float64)


def assert_error_statistics(error: Floats, mean_max: float, rms_max: float) -> None:
    """scipy's ``test_stats``: per angle, |mean| and hypot(mean, std) of the errors."""
    mean, std = error.mean(axis=0), error.std(axis=0)
    assert np.all(np.abs(mean) < mean_max), mean
    assert np.all(np.hypot(mean, std) < rms_max), np.hypot(mean, std)


def uniform_angles(middle: tuple[float, float]) -> Floats:
    """scipy's 1000 random triples: RandomState(0), first and third in (-pi, pi), the middle
    in ``middle``, drawn in that order."""
    rnd = np.random.RandomState(0)
    n = 1000
    angles = np.empty((n, 3))
    angles[:, 0] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    angles[:, 1] = rnd.uniform(low=middle[0], high=middle[1], size=(n,))
    angles[:, 2] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    return angles


# ---- from_euler ---------------------------------------------------------------------------


def test_angles_of_a_wrong_length_are_refused() -> None:
    """scipy ``test_from_euler_input_validation``: ``"XYZ"`` with one angle raises
    ``ValueError``. Ours: ``ShapeError`` (a ``ValueError``) naming the argument. scipy's other
    case, ``"X"`` with two angles, is a one-axis sequence, for us a ``SequenceError``."""
    with pytest.raises(dualeuler.ShapeError, match="angles"):
        dualeuler.compose("XYZ", [90.0], np.zeros(3))
    with pytest.raises(dualeuler.SequenceError):
        dualeuler.compose("X", [0.0, 90.0], np.zeros(3))
    assert issubclass(dualeuler.ShapeError, ValueError)
    assert issubclass(dualeuler.SequenceError, ValueError)


# Rz(90°), the matrix of scipy's expected quaternion (0, 0, 1, 1) / sqrt 2
RZ90 = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])


@pytest.mark.parametrize("ndim", range(1, 4))
def test_one_frame_of_angles_in_any_number_of_axes(ndim: int) -> None:
    """scipy ``test_from_euler_nd_rotation``: ``[0, 0, 90]`` degrees, ``"xyz"``, reshaped to
    ``(1,) * (ndim - 1) + (3,)``, gives Rz(90) with that shape's leading axes. Ours takes one
    frame ``(3,)`` or ``N`` frames ``(N, 3)``: scipy's ``ndim = 3`` (batch axes) is a
    ``ShapeError``."""
    angles = np.reshape([0.0, 0.0, 90.0], (1,) * (ndim - 1) + (3,))
    if ndim == 3:
        with pytest.raises(dualeuler.ShapeError, match="angles"):
            dualeuler.compose("xyz", angles, np.zeros(3), degrees=True)
        return
    R = rotations("xyz", angles, degrees=True)
    expected = np.reshape(RZ90, (1,) * (ndim - 1) + (3, 3))
    np.testing.assert_allclose(R, expected, rtol=SCIPY_RTOL, atol=ZERO_ATOL)


def test_extrinsic_is_intrinsic_in_reverse_order() -> None:
    """scipy ``test_from_euler_rotation_order``: RandomState(0) integer degrees in [0, 180),
    ``"xyz"`` equals ``"ZYX"`` with the angles reversed. Ours also for the translations
    (conventions §4: extrinsic ``abc`` with ``(d1, d2, d3)`` is intrinsic ``CBA`` with
    ``(d3, d2, d1)``), which scipy does not have."""
    rnd = np.random.RandomState(0)
    a = rnd.randint(low=0, high=180, size=(6, 3)).astype(np.float64)
    d = np.arange(18.0).reshape(6, 3) - 7.0
    R1, t1 = dualeuler.compose("xyz", a, d, degrees=True)
    R2, t2 = dualeuler.compose("ZYX", a[:, ::-1], d[:, ::-1], degrees=True)
    np.testing.assert_allclose(R1, R2, rtol=SCIPY_RTOL, atol=ZERO_ATOL)
    np.testing.assert_allclose(t1, t2, rtol=SCIPY_RTOL, atol=ZERO_ATOL)


@pytest.mark.parametrize("seq", ["zxy", "zxz"])
def test_two_extrinsic_rotations(seq: str) -> None:
    """scipy ``test_from_euler_elementary_extrinsic_rotation``: the two-axis ``"zx"`` at
    ``[90, 90]`` degrees, atol 1e-12. Ours has three axes: ``"zx"`` is ``"zxy"`` or ``"zxz"``
    with the third angle 0, the same matrix."""
    expected = np.array([[0.0, -1, 0], [0, 0, -1], [1, 0, 0]])
    R = rotations(seq, np.array([90.0, 90.0, 0.0]), degrees=True)
    np.testing.assert_allclose(R, expected, rtol=SCIPY_RTOL, atol=1e-12)


# scipy's three poses (degrees) of the 312 and 313 tests and its expected matrices
LITERAL_POSES = np.array([[30.0, 60, 45], [30, 60, 30], [45, 30, 60]])
LITERAL_MATRICES = {
    "ZXY": [
        [[0.3061862, -0.2500000, 0.9185587],
         [0.8838835, 0.4330127, -0.1767767],
         [-0.3535534, 0.8660254, 0.3535534]],
        [[0.5334936, -0.2500000, 0.8080127],
         [0.8080127, 0.4330127, -0.3995191],
         [-0.2500000, 0.8660254, 0.4330127]],
        [[0.0473672, -0.6123725, 0.7891491],
         [0.6597396, 0.6123725, 0.4355958],
         [-0.7500000, 0.5000000, 0.4330127]],
    ],
    "ZXZ": [
        [[0.43559574, -0.78914913, 0.4330127],
         [0.65973961, -0.04736717, -0.750000],
         [0.61237244, 0.61237244, 0.500000]],
        [[0.6250000, -0.64951905, 0.4330127],
         [0.64951905, 0.1250000, -0.750000],
         [0.4330127, 0.750000, 0.500000]],
        [[-0.1767767, -0.91855865, 0.35355339],
         [0.88388348, -0.30618622, -0.35355339],
         [0.4330127, 0.25000000, 0.8660254]],
    ],
    "zxy": [
        [[0.91855865, 0.1767767, 0.35355339],
         [0.25000000, 0.4330127, -0.8660254],
         [-0.30618622, 0.88388348, 0.35355339]],
        [[0.96650635, -0.0580127, 0.2500000],
         [0.25000000, 0.4330127, -0.8660254],
         [-0.0580127, 0.89951905, 0.4330127]],
        [[0.65973961, -0.04736717, 0.7500000],
         [0.61237244, 0.61237244, -0.5000000],
         [-0.43559574, 0.78914913, 0.4330127]],
    ],
    "zxz": [
        [[0.43559574, -0.65973961, 0.61237244],
         [0.78914913, -0.04736717, -0.61237244],
         [0.4330127, 0.75000000, 0.500000]],
        [[0.62500000, -0.64951905, 0.4330127],
         [0.64951905, 0.12500000, -0.750000],
         [0.4330127, 0.75000000, 0.500000]],
        [[-0.1767767, -0.88388348, 0.4330127],
         [0.91855865, -0.30618622, -0.250000],
         [0.35355339, 0.35355339, 0.8660254]],
    ],
}
# scipy's tolerances: atol 1e-7 for the 7-digit ZXY literals, the default rtol alone otherwise
LITERAL_ATOL = {"ZXY": 1e-7, "ZXZ": 0.0, "zxy": 0.0, "zxz": 0.0}


@pytest.mark.parametrize("seq", ["ZXY", "ZXZ", "zxy", "zxz"])
def test_literal_matrices_of_the_312_and_313_sequences(seq: str) -> None:
    """scipy ``test_from_euler_intrinsic_rotation_312``, ``..._313``,
    ``test_from_euler_extrinsic_rotation_312``, ``..._313``: three poses in degrees against
    scipy's literal matrices, at scipy's tolerances."""
    R = rotations(seq, LITERAL_POSES, degrees=True)
    for k, expected in enumerate(LITERAL_MATRICES[seq]):
        np.testing.assert_allclose(
            R[k], expected, rtol=SCIPY_RTOL, atol=LITERAL_ATOL[seq], err_msg=f"pose {k}"
        )


def test_angles_as_python_lists() -> None:
    """scipy ``test_from_euler_array_like``: rotations drawn by ``Rotation.random`` with
    ``default_rng(123)`` (one, then three), their ``"xyz"`` angles as Python lists, rebuilt
    within 1e-12 rad (scipy's ``approx_equal`` atol). Ours extracts the angles too."""
    rng = np.random.default_rng(123)
    for R in [Rotation.random(rng=rng).as_matrix(), Rotation.random(3, rng=rng).as_matrix()]:
        back = rotations("xyz", euler("xyz", R).tolist())
        assert np.all(rotation_angle_between(R, back) <= 1e-12)


# ---- as_euler: round trips ----------------------------------------------------------------


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("seq", cases(ASYMMETRIC))
def test_round_trip_tait_bryan(seq: str, source: str) -> None:
    """scipy ``test_as_euler_asymmetric_axes``: 1000 RandomState(0) triples, the middle in
    (-pi/2, pi/2), back from the rotation at rtol 1e-12 (atol 0); the errors' mean below 1e-15
    and their rms below 1e-14 per angle."""
    angles = uniform_angles((-np.pi / 2, np.pi / 2))
    back = euler(seq, rotations_from(source, seq, angles))
    np.testing.assert_allclose(back, angles, rtol=1e-12, atol=0)
    assert_error_statistics(back - angles, 1e-15, 1e-14)


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("seq", cases(SYMMETRIC))
def test_round_trip_proper_euler(seq: str, source: str) -> None:
    """scipy ``test_as_euler_symmetric_axes``: the same with the middle in (0, pi), at rtol
    1.1e-13 (atol 0), mean below 1e-16 and rms below 1e-14."""
    angles = uniform_angles((0.0, np.pi))
    back = euler(seq, rotations_from(source, seq, angles))
    np.testing.assert_allclose(back, angles, rtol=1.1e-13, atol=0)
    assert_error_statistics(back - angles, 1e-16, 1e-14)


# ---- as_euler: at and near the gimbal lock ------------------------------------------------

# scipy's degenerate poses (degrees): Tait-Bryan at beta = +-90, proper Euler at 0 and +-180
DEGENERATE = {
    False: np.array([[45.0, 90, 35], [35, -90, 20], [35, 90, 25], [25, -90, 15]]),
    True: np.array([[15.0, 0, 60], [35, 0, 75], [60, 180, 35], [15, -180, 25]]),
}
# scipy's degenerate-pose tolerance on the rebuilt matrix (float64)
DEGENERATE_ATOL = 1e-12
# a translation to carry through the lock (ours; scipy has none)
T = np.array([12.0, -30.0, 7.0])


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("suppress", [False, True])
@pytest.mark.parametrize("seq", cases(ASYMMETRIC) + cases(SYMMETRIC))
def test_at_the_lock_the_rotation_is_rebuilt(seq: str, suppress: bool, source: str) -> None:
    """scipy ``test_as_euler_degenerate_asymmetric_axes`` and ``..._symmetric_axes``: at the
    lock the angles are not unique, so the rebuilt matrix is compared, atol 1e-12; without
    ``suppress_warnings`` a "Gimbal lock" ``UserWarning``, with it no warning at all.

    Ours has no ``suppress_warnings`` argument: the warning is a ``GimbalLockWarning`` (a
    ``UserWarning``, "gimbal lock" in its message) that callers filter by category, so the
    suppressed case ignores that category and makes every other warning an error. Ours also
    asserts its documented answer (conventions §6): the angle last in the user's order and
    its translation are 0, as in scipy, and the translation is rebuilt up to the reported
    ``unrepresented`` part."""
    R = rotations_from(source, seq, DEGENERATE[is_proper(seq)], degrees=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if suppress:
            warnings.simplefilter("ignore", dualeuler.GimbalLockWarning)
            result = dualeuler.extract(seq, R, T, degrees=True)
        else:
            with pytest.warns(dualeuler.GimbalLockWarning, match="gimbal lock"):
                result = dualeuler.extract(seq, R, T, degrees=True)
    assert issubclass(dualeuler.GimbalLockWarning, UserWarning)
    assert result.locked.all()
    R2, t2 = dualeuler.compose(seq, result.angles, result.translations, degrees=True)
    np.testing.assert_allclose(R2, R, rtol=SCIPY_RTOL, atol=DEGENERATE_ATOL)
    np.testing.assert_array_equal(result.angles[:, 2], 0.0)
    np.testing.assert_array_equal(result.translations[:, 2], 0.0)
    np.testing.assert_allclose(t2 + result.unrepresented, np.broadcast_to(T, t2.shape),
                               rtol=SCIPY_RTOL, atol=DEGENERATE_ATOL * np.abs(T).max())


def off_the_lock(seq: str, delta: float) -> Floats:
    """scipy's degenerate poses (radians) with the middle angle moved ``delta`` off the lock,
    towards the inside of its range: the conditioning is then ``sin(delta)``."""
    angles = np.asarray(np.deg2rad(DEGENERATE[is_proper(seq)]), dtype=np.float64)
    middle = angles[:, 1]
    if is_proper(seq):
        # 0 -> delta, 180 -> 180 - delta, -180 -> -180 + delta
        angles[:, 1] = np.where(middle == 0, delta, middle - np.sign(middle) * delta)
    else:
        # +-90 -> +-(90 - delta)
        angles[:, 1] = middle - np.sign(middle) * delta
    return angles


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("delta", [1e-4, 1e-5, 1e-6, 3e-7, 1.1e-7])
@pytest.mark.parametrize("seq", cases(ASYMMETRIC) + cases(SYMMETRIC))
def test_near_the_lock_the_rotation_and_translation_are_rebuilt(
    seq: str, delta: float, source: str
) -> None:
    """scipy ``test_as_euler_degenerate_asymmetric_axes`` and ``..._symmetric_axes`` moved off
    the lock (issue 12's "Done when"): not locked (ours and scipy: neither warns), the rebuilt
    matrix within scipy's tolerance, and the translations, amplified like 1 / conditioning,
    rebuilding ``t = A(theta) d`` within 1e-12 of their own scale (scipy has no translations).

    scipy's tolerance (default rtol 6e-8 with atol 1e-12) lets entries near 1 be 6e-8 off; the
    rotation is also held to its atol alone, which scipy's own ``as_euler`` meets on the same
    matrices (asserted here; it stays near 1e-16)."""
    R = rotations_from(source, seq, off_the_lock(seq, delta))
    result = dualeuler.extract(seq, R, T)  # a GimbalLockWarning would be an error here
    assert not result.locked.any()
    np.testing.assert_allclose(result.conditioning, np.sin(delta), rtol=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        theirs = Rotation.from_matrix(R).as_euler(seq)  # scipy too finds these off its lock
    R_scipy = Rotation.from_euler(seq, theirs).as_matrix()
    np.testing.assert_allclose(R_scipy, R, rtol=0, atol=DEGENERATE_ATOL)
    R2, t2 = dualeuler.compose(seq, result.angles, result.translations)
    np.testing.assert_allclose(R2, R, rtol=SCIPY_RTOL, atol=DEGENERATE_ATOL)
    np.testing.assert_allclose(R2, R, rtol=0, atol=DEGENERATE_ATOL)
    scale = max(float(np.abs(T).max()), float(np.abs(result.translations).max()))
    np.testing.assert_allclose(t2, np.broadcast_to(T, t2.shape), rtol=0,
                               atol=DEGENERATE_ATOL * scale)


# ---- as_euler: shapes ---------------------------------------------------------------------


@pytest.mark.parametrize("ndim", range(1, 4))
def test_angles_of_one_matrix_in_any_number_of_axes(ndim: int) -> None:
    """scipy ``test_as_euler_nd_rotation``: Rz(90) reshaped to ``(1,) * (ndim - 1) + (3, 3)``
    gives ``"xyz"`` angles ``[0, 0, 90]`` degrees, atol 1e-12. Ours takes ``(3, 3)`` or
    ``(N, 3, 3)``: scipy's ``ndim = 3`` is a ``ShapeError``."""
    R = np.reshape(RZ90, (1,) * (ndim - 1) + (3, 3))
    if ndim == 3:
        with pytest.raises(dualeuler.ShapeError, match="R"):
            dualeuler.extract("xyz", R, np.zeros(3), degrees=True)
        return
    angles = euler("xyz", R, degrees=True)
    expected = np.reshape([0.0, 0.0, 90.0], (1,) * (ndim - 1) + (3,))
    np.testing.assert_allclose(angles, expected, rtol=SCIPY_RTOL, atol=1e-12)


@pytest.mark.parametrize("seq", ["xyz", "XYZ"])
def test_results_are_c_contiguous(seq: str) -> None:
    """scipy ``test_as_euler_contiguous``: the angles of the identity, extrinsic and
    intrinsic, are C-contiguous with non-negative strides; ours also every other array."""
    result = dualeuler.extract(seq, np.eye(3), np.zeros(3))
    for name in ["angles", "translations", "conditioning", "locked", "unrepresented", "valid"]:
        array = getattr(result, name)
        assert array.flags["C_CONTIGUOUS"], name
        assert all(s >= 0 for s in array.strides), name


def test_no_frames() -> None:
    """scipy ``test_zero_rotation_construction`` and ``test_zero_rotation_representation``
    (their Euler lines): ``from_euler("xyz", zeros((0, 3)))`` has length 0 and
    ``as_euler("xyz")`` of no rotations has shape ``(0, 3)``. Ours documents a ``ShapeError``
    for inputs without frames, for compose and extract alike."""
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.compose("xyz", np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.extract("xyz", np.zeros((0, 3, 3)), np.zeros((0, 3)))
