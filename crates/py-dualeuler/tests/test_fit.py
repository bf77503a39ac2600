"""fit: the closed-form marker fit against an independent numpy Kabsch solution, missing
markers, invalid frames, weights and every bad input."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from conftest import random_rotations
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import dualeuler


def kabsch(r0: np.ndarray, r: np.ndarray, w: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least-squares rotation and translation r ~ R r0 + t (SVD, reflection guard)."""
    w = np.ones(len(r0)) if w is None else w
    c0 = (w[:, None] * r0).sum(0) / w.sum()
    c = (w[:, None] * r).sum(0) / w.sum()
    h = ((r0 - c0) * w[:, None]).T @ (r - c)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    R = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return R, c - R @ c0


def markers(rng: np.random.Generator, m: int = 5) -> np.ndarray:
    return rng.uniform(-30.0, 30.0, size=(m, 3))


def moved(reference: np.ndarray, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Markers under the motions (R, t): shape (N, M, 3) for R (N, 3, 3)."""
    out: np.ndarray = np.einsum("nij,mj->nmi", R, reference) + t[:, None, :]
    return out


def test_noise_free_motions_are_recovered(rng: np.random.Generator) -> None:
    reference = markers(rng, 6)
    R, t = random_rotations(rng, 50), rng.uniform(-100, 100, size=(50, 3))
    report = dualeuler.fit(reference, moved(reference, R, t))
    np.testing.assert_allclose(report.rotation, R, atol=1e-12)
    np.testing.assert_allclose(report.translation, t, atol=1e-10)
    np.testing.assert_allclose(report.rms, 0.0, atol=1e-10)
    np.testing.assert_allclose(report.residuals, 0.0, atol=1e-10)
    assert report.residuals.shape == (50, 6)
    assert report.valid.all() and (report.status == "valid").all()
    _, S = dualeuler.dual_matrix(R, t)
    np.testing.assert_allclose(report.dual_matrix[1], S, atol=1e-9)
    R2, t2 = report  # unpacks
    np.testing.assert_array_equal(R2, report.rotation)
    np.testing.assert_array_equal(t2, report.translation)


def test_noisy_fit_matches_independent_kabsch(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    R, t = random_rotations(rng, 30), rng.normal(size=(30, 3))
    current = moved(reference, R, t) + rng.normal(scale=0.5, size=(30, 4, 3))
    report = dualeuler.fit(reference, current)
    for n in range(30):
        R_ref, t_ref = kabsch(reference, current[n])
        np.testing.assert_allclose(report.rotation[n], R_ref, atol=1e-9)
        np.testing.assert_allclose(report.translation[n], t_ref, atol=1e-9)
        e = current[n] - (reference @ R_ref.T + t_ref)
        np.testing.assert_allclose(report.residuals[n], np.linalg.norm(e, axis=1), atol=1e-9)
        np.testing.assert_allclose(report.rms[n], np.sqrt((e**2).sum(1).mean()), atol=1e-9)


def test_weights(rng: np.random.Generator) -> None:
    reference = markers(rng, 5)
    R, t = random_rotations(rng, 10), rng.normal(size=(10, 3))
    current = moved(reference, R, t) + rng.normal(scale=0.3, size=(10, 5, 3))
    w = np.array([1.0, 2.0, 0.5, 3.0, 1.0])
    report = dualeuler.fit(reference, current, weights=w)
    for n in range(10):
        R_ref, t_ref = kabsch(reference, current[n], w)
        np.testing.assert_allclose(report.rotation[n], R_ref, atol=1e-9)
        np.testing.assert_allclose(report.translation[n], t_ref, atol=1e-9)
    # a marker of weight zero does not influence the fit
    w0 = np.array([1.0, 1.0, 1.0, 1.0, 0.0])
    shaken = current.copy()
    shaken[:, 4] += 50.0
    a = dualeuler.fit(reference, current, weights=w0)
    b = dualeuler.fit(reference, shaken, weights=w0)
    np.testing.assert_allclose(a.rotation, b.rotation, atol=1e-12)
    np.testing.assert_allclose(a.translation, b.translation, atol=1e-10)


def test_single_frame_is_squeezed(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    R, t = random_rotations(rng, 1), rng.normal(size=(1, 3))
    report = dualeuler.fit(reference, moved(reference, R, t)[0])
    assert report.rotation.shape == (3, 3) and report.dual_matrix[1].shape == (3, 3)
    assert report.translation.shape == (3,)
    assert report.rms.shape == () and report.valid.shape == () and report.status.shape == ()
    assert report.residuals.shape == (4,)
    assert bool(report.valid) and str(report.status) == "valid"
    np.testing.assert_allclose(report.rotation, R[0], atol=1e-12)
    assert repr(report) == "FitReport(single frame)"


def test_reflection_guard(rng: np.random.Generator) -> None:
    reference = markers(rng, 6)
    mirrored = reference * [1.0, 1.0, -1.0]
    report = dualeuler.fit(reference, mirrored)
    assert np.linalg.det(report.rotation) == pytest.approx(1.0)
    R_ref, _ = kabsch(reference, mirrored)
    np.testing.assert_allclose(report.rotation, R_ref, atol=1e-9)


def test_missing_markers_and_invalid_frames(rng: np.random.Generator) -> None:
    reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [0, 0, 30], [20, 20, 0]])
    R, t = random_rotations(rng, 5), rng.normal(size=(5, 3))
    current = moved(reference, R, t)
    current[1, 2] = np.nan  # one marker missing: fitted from the other four
    current[2, :3] = np.nan  # two present: too few
    # frame 3: only markers 0, 1 and 4 present... keep it valid; frame 4: present markers
    # collinear in the reference (0, 1 and a point on the x axis)
    current[4, [2, 3]] = np.nan
    reference_collinear = reference.copy()
    reference_collinear[4] = [15.0, 0.0, 0.0]
    current_collinear = moved(reference_collinear, R, t)
    current_collinear[4, [2, 3]] = np.nan
    current_collinear[1, 2] = np.nan
    current_collinear[2, :3] = np.nan
    with pytest.warns(dualeuler.FitWarning, match=r"2 of 5 frames could not be fitted") as w:
        report = dualeuler.fit(reference_collinear, current_collinear)
    assert len(w) == 1
    assert "too few markers: 1, collinear: 1" in str(w[0].message)
    assert "first at frame 2" in str(w[0].message)
    assert report.status.tolist() == ["valid", "valid", "too_few_markers", "valid", "collinear"]
    np.testing.assert_array_equal(report.valid, [True, True, False, True, False])
    good = report.valid
    np.testing.assert_allclose(report.rotation[good], R[good], atol=1e-12)
    np.testing.assert_allclose(report.translation[good], t[good], atol=1e-10)
    assert np.isnan(report.rotation[~good]).all() and np.isnan(report.rms[~good]).all()
    assert np.isnan(report.residuals[~good]).all()
    assert np.isnan(report.residuals[1, 2]) and np.isfinite(report.residuals[1, [0, 1, 3, 4]]).all()
    assert repr(report) == "FitReport(frames=5, valid=3)"


def test_degenerate_current_frame(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    current = np.stack([reference, np.outer(np.arange(4.0), [1.0, 2.0, 3.0])])
    with pytest.warns(dualeuler.FitWarning, match="degenerate: 1"):
        report = dualeuler.fit(reference, current)
    assert report.status.tolist() == ["valid", "degenerate"]
    with pytest.raises(dualeuler.FitError, match="unique rotation"):
        dualeuler.fit(reference, current[1])


def test_single_invalid_frame_raises(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    current = reference.copy()
    current[:2] = np.nan
    with pytest.raises(dualeuler.FitError, match="too few markers: 2 usable, at least 3 needed"):
        dualeuler.fit(reference, current)


def test_reference_errors(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    with pytest.raises(dualeuler.FitError, match="too few markers"):
        dualeuler.fit(reference[:2], reference[:2])
    line = np.outer(np.arange(4.0), [1.0, 0.0, 0.0])
    with pytest.raises(dualeuler.FitError, match="collinear"):
        dualeuler.fit(line, line)
    with pytest.raises(dualeuler.FitError, match="weight 1 is negative"):
        dualeuler.fit(reference, reference, weights=[1.0, -1.0, 1.0, 1.0])
    with pytest.raises(dualeuler.FitError, match="all weights are zero"):
        dualeuler.fit(reference, reference, weights=np.zeros(4))
    with pytest.raises(dualeuler.FitError, match="collinear"):
        dualeuler.fit(reference, reference, collinearity_tolerance=2.0)
    assert issubclass(dualeuler.FitError, dualeuler.DualEulerError)
    assert issubclass(dualeuler.FitWarning, UserWarning)


def test_bad_inputs(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    with pytest.raises(dualeuler.ShapeError, match=r"^reference must have shape \(M, 3\), got \(4, 2\)$"):
        dualeuler.fit(reference[:, :2], reference)
    with pytest.raises(dualeuler.ShapeError, match=r"^reference must have shape \(M, 3\), got \(2, 4, 3\)$"):
        dualeuler.fit(np.stack([reference] * 2), reference)
    with pytest.raises(
        dualeuler.ShapeError,
        match=r"^markers must have shape \(N, M, 3\) with M == 4 to match reference, got \(5, 3\)",
    ):
        dualeuler.fit(reference, np.zeros((5, 3)))
    with pytest.raises(dualeuler.ShapeError, match="at least one frame"):
        dualeuler.fit(reference, np.zeros((0, 4, 3)))
    with pytest.raises(dualeuler.ShapeError, match=r"^weights must have shape \(4,\), got \(3,\)$"):
        dualeuler.fit(reference, reference, weights=[1.0, 1.0, 1.0])
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.fit(reference, reference, weights=np.ones((2, 4)))
    inf = reference.copy()
    inf[1, 1] = np.inf
    with pytest.raises(dualeuler.NonFiniteError, match="infinity"):
        dualeuler.fit(reference, inf)
    with pytest.raises(dualeuler.NonFiniteError, match=r"markers contain infinity.*\(frame 1"):
        dualeuler.fit(reference, np.stack([reference, inf]))
    with pytest.raises(dualeuler.NonFiniteError):
        dualeuler.fit(inf, reference)
    with pytest.raises(dualeuler.NonFiniteError):
        dualeuler.fit(reference, reference, weights=[1.0, np.nan, 1.0, 1.0])
    with pytest.raises(TypeError, match="real numbers"):
        dualeuler.fit(reference.astype(complex), reference)
    with pytest.raises(TypeError, match="real numbers"):
        dualeuler.fit(reference, reference.astype(object))
    with pytest.raises(TypeError, match="real numbers"):
        dualeuler.fit(reference, reference, weights=["a"] * 4)
    with pytest.raises(ValueError, match="collinearity_tolerance"):
        dualeuler.fit(reference, reference, collinearity_tolerance=-1.0)


def test_pickle(rng: np.random.Generator) -> None:
    reference = markers(rng, 4)
    current = np.stack([reference, reference + 1.0])
    report = dualeuler.fit(reference, current)
    back = pickle.loads(pickle.dumps(report))
    assert isinstance(back, dualeuler.FitReport)
    for name in ["rotation", "translation", "rms", "residuals", "valid", "status"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(report, name))
    np.testing.assert_array_equal(back.dual_matrix[1], report.dual_matrix[1])
    assert back.iterations is None and back.constraint_violation is None
    paper = dualeuler.fit(reference, current, method="paper")
    again = pickle.loads(pickle.dumps(paper))
    assert again.iterations is not None and paper.iterations is not None
    np.testing.assert_array_equal(again.iterations, paper.iterations)
    with pytest.raises(dualeuler.ShapeError):
        dualeuler.FitReport(
            report.rotation, report.translation, report.dual_matrix[1], report.rms[:1],
            report.residuals, report.valid, report.status,
        )


@pytest.mark.parametrize("seq", ["ZYX", "zxz"])
def test_markers_to_dual_euler_angles(seq: str, rng: np.random.Generator) -> None:
    # the measurement chain of the paper: markers -> fit -> dual Euler angles
    reference = markers(rng, 5)
    angles = np.stack([rng.uniform(-1, 1, 40), rng.uniform(0.2, 1.2, 40), rng.uniform(-1, 1, 40)], -1)
    d = rng.uniform(-5, 5, size=(40, 3))
    R, t = dualeuler.compose(seq, angles, d)
    report = dualeuler.fit(reference, moved(reference, R, t))
    result = dualeuler.extract(seq, *report)
    np.testing.assert_allclose(result.angles, angles, atol=1e-10)
    np.testing.assert_allclose(result.translations, d, atol=1e-8)


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 9), st.one_of(st.none(), st.integers(1, 6)), st.integers(0, 2**32 - 1))
def test_shapes(m: int, n: int | None, seed: int) -> None:
    rng = np.random.default_rng(seed)
    reference = rng.uniform(-30, 30, size=(m, 3))
    sigma = np.linalg.svd(reference - reference.mean(0), compute_uv=False)
    assume(sigma[1] / sigma[0] > 0.05)  # well away from the collinearity threshold
    R = random_rotations(rng, n or 1)
    t = rng.normal(size=(n or 1, 3))
    current = moved(reference, R, t)
    if n is None:
        current = current[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dualeuler.FitWarning)
        report = dualeuler.fit(reference, current)
    lead = () if n is None else (n,)
    assert report.rotation.shape == report.dual_matrix[1].shape == (*lead, 3, 3)
    assert report.translation.shape == (*lead, 3)
    assert report.rms.shape == report.valid.shape == report.status.shape == lead
    assert report.residuals.shape == (*lead, m)
    assert report.valid.all()
    np.testing.assert_allclose(report.rotation.reshape(-1, 3, 3), R, atol=1e-9)
    np.testing.assert_allclose(report.translation.reshape(-1, 3), t, atol=1e-9)
