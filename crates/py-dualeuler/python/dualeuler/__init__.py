"""Dual Euler angles after Ying & Kim, J. Biomech. 35 (2002) 1647-1657.

A joint's motion ``x_F = R x_M + t`` is written as three successive screw motions, a
rotation about and a translation along each axis of a sequence: three dual angles
``theta + eps d``. Sequences are scipy strings (``"ZYX"`` intrinsic, ``"zyx"`` extrinsic),
angles are radians unless ``degrees=True``, lengths are in the caller's unit. Every function
takes array-likes and returns new float64 arrays; a single frame may be passed without the
frame axis and comes back without it.

>>> import numpy as np
>>> import dualeuler
>>> R, t = dualeuler.compose("ZYX", [0.3, -0.2, 0.1], [1.0, 2.0, 3.0])
>>> result = dualeuler.extract("ZYX", R, t)
>>> np.allclose(result.translations, [1.0, 2.0, 3.0])
True
"""

from dualeuler._core import (
    DEFAULT_COLLINEARITY_TOLERANCE,
    DEFAULT_LOCK_THRESHOLD,
    ORTHOGONALITY_TOLERANCE,
    Dual,
    DualEulerError,
    Extraction,
    FitError,
    FitReport,
    FitWarning,
    GimbalLockWarning,
    NonFiniteError,
    RotationError,
    SequenceError,
    ShapeError,
    __version__,
    compose,
    dual_matrix,
    extract,
    fit,
    rigid_motion,
    screw_axis,
)

__all__ = [
    "DEFAULT_COLLINEARITY_TOLERANCE",
    "DEFAULT_LOCK_THRESHOLD",
    "ORTHOGONALITY_TOLERANCE",
    "Dual",
    "DualEulerError",
    "Extraction",
    "FitError",
    "FitReport",
    "FitWarning",
    "GimbalLockWarning",
    "NonFiniteError",
    "RotationError",
    "SequenceError",
    "ShapeError",
    "__version__",
    "compose",
    "dual_matrix",
    "extract",
    "fit",
    "rigid_motion",
    "screw_axis",
]
