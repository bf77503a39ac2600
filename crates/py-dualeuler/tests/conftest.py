"""Shared sequences, tolerances, random frames and the independent numpy oracle."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import settings

# Property tests draw the same examples on every run and every clone (no example database):
# a failure is reproducible, and a suite that passes once passes again.
settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")

Floats = npt.NDArray[np.float64]

#: The 12 axis triples, as in conventions §4.
TRIPLES = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
#: All 24 conventions: upper case intrinsic, lower case extrinsic (scipy strings).
SEQUENCES = [t.upper() for t in TRIPLES] + TRIPLES

#: Tolerance for values computed in float64 by different but exact formulas.
EPS = 1e-12
#: Tolerance for values amplified by up to 1 / conditioning (translations near the lock).
EPS_LOOSE = 1e-9


def is_proper(seq: str) -> bool:
    """Proper Euler (first axis = third) rather than Tait-Bryan."""
    return seq[0].lower() == seq[2].lower()


def random_angles(rng: np.random.Generator, seq: str, n: int, margin: float = 0.05) -> Floats:
    """Angles within the canonical ranges, the middle angle at least `margin` from the lock."""
    a = rng.uniform(-np.pi + margin, np.pi - margin, size=(n, 3))
    if is_proper(seq):
        a[:, 1] = rng.uniform(margin, np.pi - margin, size=n)
    else:
        a[:, 1] = rng.uniform(-np.pi / 2 + margin, np.pi / 2 - margin, size=n)
    return a


def elementary(axis: str, angle: float) -> Floats:
    """The rotation about coordinate axis `axis` by `angle`, written out (no scipy)."""
    c, s = np.cos(angle), np.sin(angle)
    k = "xyz".index(axis.lower())
    m = np.eye(3)
    i, j = (k + 1) % 3, (k + 2) % 3
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def screw4(axis: str, angle: float, d: float) -> Floats:
    """The 4x4 homogeneous matrix of the screw about and along coordinate axis `axis`."""
    h = np.eye(4)
    h[:3, :3] = elementary(axis, angle)
    h[:3, 3] = d * np.eye(3)["xyz".index(axis.lower())]
    return h


def oracle(seq: str, angles: Floats, translations: Floats) -> tuple[Floats, Floats]:
    """Independent composition of three 4x4 screw matrices: successive right multiplication
    for intrinsic (upper-case) sequences, successive left multiplication for extrinsic ones."""
    hs = [screw4(seq[k], angles[k], translations[k]) for k in range(3)]
    h = hs[0] @ hs[1] @ hs[2] if seq.isupper() else hs[2] @ hs[1] @ hs[0]
    return h[:3, :3], h[:3, 3]


def wrap(a: npt.ArrayLike) -> Floats:
    """Angles modulo 2 pi into [-pi, pi)."""
    return np.asarray((np.asarray(a) + np.pi) % (2 * np.pi) - np.pi, dtype=np.float64)


def random_rotations(rng: np.random.Generator, n: int) -> Floats:
    """`n` uniformly distributed rotation matrices (via unit quaternions, no scipy)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


@pytest.fixture
def rng() -> np.random.Generator:
    """A fixed-seed generator: every run draws the same frames."""
    return np.random.default_rng(20021647)
