"""dual_euler_angles (fit + extract in one pass) and fit's method="paper", against an
independent numpy SVD fit with scipy's Rotation.as_euler for the rotation part."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import dualeuler
from conftest import SEQUENCES, Floats, random_rotations, wrap

REFERENCE = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [10, 10, 25]])


def kabsch(reference: Floats, markers: Floats) -> tuple[Floats, Floats]:
    """Independent fit: numpy SVD of the cross-covariance with the reflection guard."""
    ok = ~np.isnan(markers).any(axis=1) & ~np.isnan(reference).any(axis=1)
    x, y = reference[ok], markers[ok]
    c0, c = x.mean(axis=0), y.mean(axis=0)
    u, _, vt = np.linalg.svd((x - c0).T @ (y - c))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, c - r @ c0


def moved(reference: Floats, R: Floats, t: Floats) -> Floats:
    return np.asarray(reference @ R.transpose(0, 2, 1) + t[:, None, :], dtype=np.float64)


def noisy_frames(rng: np.random.Generator, n: int) -> Floats:
    R, t = random_rotations(rng, n), rng.uniform(-100, 100, size=(n, 3))
    return moved(REFERENCE, R, t) + rng.normal(scale=0.2, size=(n, 4, 3))


@pytest.mark.parametrize("seq", SEQUENCES)
def test_rotation_part_matches_numpy_svd_and_scipy(rng: np.random.Generator, seq: str) -> None:
    markers = noisy_frames(rng, 40)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dualeuler.GimbalLockWarning)
        result = dualeuler.dual_euler_angles(REFERENCE, markers, seq, continuous=False)
    fits = [kabsch(REFERENCE, m) for m in markers]
    R = np.stack([r for r, _ in fits])
    expected = Rotation.from_matrix(R).as_euler(seq)
    keep = result.conditioning > 1e-3  # scipy's third angle is arbitrary near the lock
    np.testing.assert_allclose(wrap(result.angles - expected)[keep], 0.0, atol=1e-9)
    assert result.valid.all()


def test_equals_extract_of_fit(rng: np.random.Generator) -> None:
    markers = noisy_frames(rng, 200)
    for seq in ["ZYX", "zxz", "XZY"]:
        for continuous in [False, True]:
            one = dualeuler.dual_euler_angles(REFERENCE, markers, seq, continuous=continuous)
            R, t = dualeuler.fit(REFERENCE, markers)
            two = dualeuler.extract(seq, R, t, continuous=continuous)
            np.testing.assert_allclose(one.angles, two.angles, atol=1e-12)
            np.testing.assert_allclose(one.translations, two.translations, atol=1e-9)
            np.testing.assert_array_equal(one.locked, two.locked)
            np.testing.assert_allclose(one.conditioning, two.conditioning, atol=1e-12)


def test_noise_free_recovers_dual_angles(rng: np.random.Generator) -> None:
    angles = np.tile([0.4, -0.3, 1.2], (10, 1)) + rng.normal(scale=0.05, size=(10, 3))
    d = rng.uniform(-20, 20, size=(10, 3))
    R, t = dualeuler.compose("ZYX", angles, d)
    result = dualeuler.dual_euler_angles(REFERENCE, moved(REFERENCE, R, t))
    np.testing.assert_allclose(result.angles, angles, atol=1e-10)
    np.testing.assert_allclose(result.translations, d, atol=1e-8)
    deg = dualeuler.dual_euler_angles(REFERENCE, moved(REFERENCE, R, t), degrees=True)
    np.testing.assert_allclose(deg.angles, np.degrees(angles), atol=1e-8)
    assert result.sequence == "ZYX"


def test_continuity_across_the_wrap() -> None:
    a = np.linspace(3.0, 3.3, 7)  # first angle crosses +pi
    angles = np.stack([a, np.full(7, 0.2), np.full(7, -0.1)], axis=1)
    R, t = dualeuler.compose("ZYX", angles, [1.0, 2.0, 3.0])
    markers = moved(REFERENCE, R, t)
    smooth = dualeuler.dual_euler_angles(REFERENCE, markers)
    np.testing.assert_allclose(smooth.angles, angles, atol=1e-9)
    plain = dualeuler.dual_euler_angles(REFERENCE, markers, continuous=False)
    assert plain.angles[:, 0].max() <= np.pi
    np.testing.assert_allclose(wrap(plain.angles - angles), 0.0, atol=1e-9)


def test_missing_markers_and_too_few(rng: np.random.Generator) -> None:
    markers = noisy_frames(rng, 6)
    markers[1, 2] = np.nan  # fitted from the other three
    markers[3, :2] = np.nan  # two present: too few
    with pytest.warns(dualeuler.FitWarning, match=r"1 of 6 frames could not be fitted"):
        result = dualeuler.dual_euler_angles(REFERENCE, markers, continuous=False)
    assert result.valid.tolist() == [True, True, True, False, True, True]
    assert np.isnan(result.angles[3]).all() and np.isnan(result.conditioning[3])
    assert not result.locked[3]
    r1, _ = kabsch(REFERENCE, markers[1])
    np.testing.assert_allclose(
        wrap(result.angles[1] - Rotation.from_matrix(r1).as_euler("ZYX")), 0.0, atol=1e-9
    )
    with pytest.raises(dualeuler.FitError, match="too few markers: 2 usable"):
        dualeuler.dual_euler_angles(REFERENCE, markers[3])


def test_continuity_skips_invalid_frames() -> None:
    a = np.linspace(3.0, 3.3, 5)
    angles = np.stack([a, np.zeros(5), np.zeros(5)], axis=1)
    R, t = dualeuler.compose("ZYX", angles, [0.0, 0.0, 0.0])
    markers = moved(REFERENCE, R, t)
    markers[2] = np.nan
    with pytest.warns(dualeuler.FitWarning):
        result = dualeuler.dual_euler_angles(REFERENCE, markers)
    np.testing.assert_allclose(result.angles[[0, 1, 3, 4]], angles[[0, 1, 3, 4]], atol=1e-9)


def test_reference_with_too_few_markers() -> None:
    with pytest.raises(dualeuler.FitError, match="too few markers"):
        dualeuler.dual_euler_angles(REFERENCE[:2], np.zeros((3, 2, 3)))


def test_shape_errors_name_the_shapes() -> None:
    with pytest.raises(
        dualeuler.ShapeError,
        match=r"markers must have shape \(N, M, 3\) with M == 4 to match reference, got \(10, 3, 3\)",
    ):
        dualeuler.dual_euler_angles(REFERENCE, np.zeros((10, 3, 3)))
    with pytest.raises(dualeuler.ShapeError, match=r"got \(4,\)"):
        dualeuler.fit(REFERENCE, np.zeros(4))
    with pytest.raises(dualeuler.ShapeError, match=r"reference must have shape \(M, 3\), got \(4, 2\)"):
        dualeuler.dual_euler_angles(np.zeros((4, 2)), np.zeros((1, 4, 2)))
    with pytest.raises(dualeuler.ShapeError, match="at least one frame"):
        dualeuler.dual_euler_angles(REFERENCE, np.zeros((0, 4, 3)))


def test_infinite_marker_names_the_frame(rng: np.random.Generator) -> None:
    markers = noisy_frames(rng, 3)
    markers[2, 1, 0] = np.inf
    with pytest.raises(dualeuler.NonFiniteError, match=r"markers contain infinity \(frame 2"):
        dualeuler.dual_euler_angles(REFERENCE, markers)


def test_bad_arguments() -> None:
    m = REFERENCE[None]
    with pytest.raises(ValueError, match=r'method must be "closed-form" or "paper", got "svd"'):
        dualeuler.dual_euler_angles(REFERENCE, m, method="svd")  # type: ignore[arg-type]
    with pytest.raises(dualeuler.SequenceError):
        dualeuler.dual_euler_angles(REFERENCE, m, "ZZX")
    with pytest.raises(ValueError, match="weights are not supported"):
        dualeuler.fit(REFERENCE, m, method="paper", weights=np.ones(4))


def test_layouts_read_in_place_or_converted(rng: np.random.Generator) -> None:
    markers = noisy_frames(rng, 8)
    base = dualeuler.dual_euler_angles(REFERENCE, markers)
    fortran = np.asfortranarray(markers)
    strided = np.repeat(markers, 2, axis=0)[::2]
    for variant in [fortran, strided, markers.astype(np.float32).astype(np.float64)]:
        other = dualeuler.dual_euler_angles(REFERENCE, variant)
        np.testing.assert_allclose(other.angles, base.angles, atol=1e-6)
    ints = dualeuler.dual_euler_angles(REFERENCE.astype(int), np.rint(markers).astype(np.int64))
    assert ints.valid.all()
    # the input is not modified
    copy = markers.copy()
    dualeuler.dual_euler_angles(REFERENCE, markers)
    np.testing.assert_array_equal(copy, markers)


def test_paper_method(rng: np.random.Generator) -> None:
    R, t = random_rotations(rng, 3), rng.uniform(-50, 50, size=(3, 3))
    markers = moved(REFERENCE, R, t) + rng.normal(scale=0.05, size=(3, 4, 3))
    paper = dualeuler.fit(REFERENCE, markers, method="paper")
    closed = dualeuler.fit(REFERENCE, markers)
    assert paper.iterations is not None and paper.constraint_violation is not None
    assert paper.iterations.dtype == np.int64 and (paper.iterations >= 0).all()
    assert (paper.constraint_violation < 1e-10).all()
    assert closed.iterations is None and closed.constraint_violation is None
    # a different estimator (the paper's objective weighs the moments too): close, not equal
    np.testing.assert_allclose(paper.rotation, closed.rotation, atol=1e-2)
    for n in range(3):
        e = markers[n] - (REFERENCE @ paper.rotation[n].T + paper.translation[n])
        np.testing.assert_allclose(paper.residuals[n], np.linalg.norm(e, axis=1), atol=1e-12)
    result = dualeuler.dual_euler_angles(REFERENCE, markers, method="paper", continuous=False)
    expected = dualeuler.extract("ZYX", paper.rotation, paper.translation)
    np.testing.assert_allclose(result.angles, expected.angles, atol=1e-12)


def paper_objective(reference: Floats, markers: Floats, R: Floats, t: Floats) -> float:
    """The paper's J (Section 2.2) in numpy: centred vectors V, moments W = c x V, S = [t]x R."""
    c0, c = reference.mean(axis=0), markers.mean(axis=0)
    v0, v = reference - c0, markers - c
    w0, w = np.cross(c0, v0), np.cross(c, v)
    tx = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    S = tx @ R
    e1 = v - v0 @ R.T
    e2 = w - w0 @ R.T - v0 @ S.T
    return float(((e1**2).sum() + (e2**2).sum()) / len(reference))


def test_paper_global_search(rng: np.random.Generator) -> None:
    # clusters 1 m from the origin, where J's moment terms make local minima likely: the global
    # search never ends higher than the local descent from the closed form (J in numpy), and
    # on some of these frames it ends lower
    reference = rng.uniform(-30, 30, size=(40, 4, 3)) + np.array([1000.0, 200.0, -300.0])
    R, t = random_rotations(rng, 40), rng.uniform(-100, 100, size=(40, 3))
    noisy = np.einsum("nij,nmj->nmi", R, reference) + t[:, None, :]
    noisy += rng.normal(scale=2.0, size=noisy.shape)
    lower = 0
    for n in range(40):
        best = dualeuler.fit(reference[n], noisy[n], method="paper")
        local = dualeuler.fit(reference[n], noisy[n], method="paper", global_search=False)
        j_best = paper_objective(reference[n], noisy[n], best.rotation, best.translation)
        j_local = paper_objective(reference[n], noisy[n], local.rotation, local.translation)
        assert j_best <= j_local * (1 + 1e-9), n
        lower += j_best < j_local * (1 - 1e-9)
    assert lower > 0
    # noise-free: both are the motion
    exact = moved(REFERENCE, R[:5], t[:5])
    for flag in (True, False):
        fit = dualeuler.fit(REFERENCE, exact, method="paper", global_search=flag)
        np.testing.assert_allclose(fit.rotation, R[:5], atol=1e-9)
        np.testing.assert_allclose(fit.translation, t[:5], atol=1e-9)
        result = dualeuler.dual_euler_angles(
            REFERENCE, exact, method="paper", continuous=False, global_search=flag
        )
        expected = dualeuler.extract("ZYX", R[:5], t[:5])
        np.testing.assert_allclose(result.angles, expected.angles, atol=1e-9)
    with pytest.raises(ValueError, match='global_search applies to method="paper" only'):
        dualeuler.fit(REFERENCE, exact, global_search=False)
    with pytest.raises(ValueError, match='global_search applies to method="paper" only'):
        dualeuler.dual_euler_angles(REFERENCE, exact, global_search=True)


@settings(max_examples=40, deadline=None)
@given(
    n=st.one_of(st.none(), st.integers(1, 6)),
    m=st.integers(3, 7),
    seed=st.integers(0, 2**32 - 1),
)
def test_shapes(n: int | None, m: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    # a right triangle of 40 mm legs, turned at random, and further points anywhere: never
    # collinear, so every draw is a valid cluster
    triangle = np.array([[0.0, 0, 0], [40, 0, 0], [0, 40, 0]]) @ random_rotations(rng, 1)[0].T
    reference = np.vstack([triangle, rng.uniform(-50, 50, size=(m - 3, 3))])
    frames = 1 if n is None else n
    R, t = random_rotations(rng, frames), rng.normal(size=(frames, 3))
    markers = moved(reference, R, t)
    arg = markers[0] if n is None else markers
    result = dualeuler.dual_euler_angles(reference, arg, "zyz")
    lead = () if n is None else (n,)
    assert result.angles.shape == lead + (3,)
    assert result.translations.shape == lead + (3,)
    assert result.unrepresented.shape == lead + (3,)
    assert result.conditioning.shape == lead and result.locked.shape == lead
    assert result.valid.shape == lead and result.valid.all()
    report = dualeuler.fit(reference, arg)
    assert report.rotation.shape == lead + (3, 3)
    assert report.residuals.shape == lead + (m,)
    R_hat, S = report.dual_matrix
    assert R_hat.shape == S.shape == lead + (3, 3)


def test_chunk_boundaries(rng: np.random.Generator) -> None:
    # the closed form runs in chunks of 256 frames: invalid frames at and around the chunk
    # edges, continuity across them, and errors indexed over the whole batch
    markers = noisy_frames(rng, 700)
    bad = [0, 255, 256, 257, 511, 512, 699]
    markers[bad, :2] = np.nan
    with pytest.warns(dualeuler.FitWarning, match=r"7 of 700 frames .*first at frame 0"):
        result = dualeuler.dual_euler_angles(REFERENCE, markers, "zxz")
    with pytest.warns(dualeuler.FitWarning):
        R, t = dualeuler.fit(REFERENCE, markers)
    good = np.setdiff1d(np.arange(700), bad)
    expected = dualeuler.extract("zxz", R[good], t[good], continuous=True)
    np.testing.assert_array_equal(result.valid, np.isin(np.arange(700), good))
    np.testing.assert_allclose(result.angles[good], expected.angles, atol=1e-12)
    np.testing.assert_allclose(result.translations[good], expected.translations, atol=1e-9)
    assert np.isnan(result.angles[bad]).all()
    markers[600, 3, 2] = -np.inf
    with pytest.raises(dualeuler.NonFiniteError, match=r"\(frame 600"):
        dualeuler.dual_euler_angles(REFERENCE, markers)
