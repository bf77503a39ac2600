"""Throughput of dualeuler.joint_angles on 10^6 pairs of segment frames (target: 10 M frames/s).

Not a timed test: run by hand, e.g. (from the repository root, with the wheel installed in
the venv that scripts/test-python.sh builds)

    $CARGO_TARGET_DIR/wheel-venv/bin/python crates/py-dualeuler/bench/bench_joint_angles.py

Each call reads the two (R, o) pairs in place, forms the relative motion R_p^T R_d,
R_p^T (o_d - o_p), decomposes it as dual Euler angles in the convention and writes angles,
translations, conditioning, lock and validity flags into new numpy arrays. Two inputs: random
frames (uniform rotations: the worst case for the continuity option, whose nearest solution
then changes at random) and a smooth motion sampled at 100 Hz (a gait-like knee: flexion
0-60 deg, 1 Hz, small ab/adduction and rotation, the thigh turning about the vertical), the
case of a real trial. numpy's own relative motion (two einsum calls) is timed beside them as a
reference. Wall-clock figures on a shared 2-core machine are noisy: the median of several runs,
wall clock and CPU (process) time (the timer of bench_dual_euler_angles.py).
"""

from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt
from bench_dual_euler_angles import bench_parser, fixed_rng, median_seconds
from scipy.spatial.transform import Rotation

import dualeuler


Segment = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]


def smooth_motion(n: int) -> tuple[Segment, Segment]:
    """Thigh and shank frames of a gait-like knee over n samples at 100 Hz: the thigh turns
    slowly about the lab's vertical, the knee flexes 0-60 deg at 1 Hz with 5 deg of
    ab/adduction and rotation; the shank origin 400 mm down the thigh, plus 5 mm of drawer."""
    t = np.arange(n) / 100.0
    phase = 2 * np.pi * t
    thigh = Rotation.from_euler("z", 0.1 * t[:, None])
    knee = Rotation.from_euler(
        "ZXY",
        np.column_stack([
            np.radians(30) * (1 - np.cos(phase)),
            np.radians(5) * np.sin(phase),
            np.radians(5) * np.sin(2 * phase),
        ]),
    )
    shank = thigh * knee
    o_thigh = np.column_stack(
        [1000 * np.cos(0.01 * t), 1000 * np.sin(0.01 * t), np.full(n, 900.0)]
    )
    offset = np.column_stack([5 * np.sin(phase), np.zeros(n), np.full(n, -400.0)])
    o_shank = o_thigh + thigh.apply(offset)
    return (thigh.as_matrix(), o_thigh), (shank.as_matrix(), o_shank)


def main() -> None:
    parser = bench_parser(__doc__)
    parser.add_argument("--convention", default="plug-in-gait-knee")
    args = parser.parse_args()

    rng = fixed_rng()
    n = args.frames
    Rp = Rotation.random(n, random_state=rng).as_matrix()
    Rd = Rotation.random(n, random_state=rng).as_matrix()
    op = rng.uniform(-500.0, 500.0, size=(n, 3))
    od = rng.uniform(-500.0, 500.0, size=(n, 3))
    smooth_p, smooth_d = smooth_motion(n)

    def ours(continuous: bool, smooth: bool = False) -> object:
        proximal, distal = (smooth_p, smooth_d) if smooth else ((Rp, op), (Rd, od))
        return dualeuler.joint_angles(
            proximal, distal, args.convention, side="right", continuous=continuous
        )

    def numpy_relative() -> object:
        return (
            np.einsum("nji,njk->nik", Rp, Rd),
            np.einsum("nji,nj->ni", Rp, od - op),
        )

    with warnings.catch_warnings():
        # random frames come near the lock: the amplification warning is expected here
        warnings.simplefilter("ignore")
        rows = [
            (
                f"dualeuler.joint_angles(..., {args.convention!r})",
                median_seconds(lambda: ours(False), args.repeats),
            ),
            ("  ... continuous=True", median_seconds(lambda: ours(True), args.repeats)),
            (
                "  smooth motion, continuous=True (the default)",
                median_seconds(lambda: ours(True, smooth=True), args.repeats),
            ),
            (
                "numpy relative motion only (2 einsum)",
                median_seconds(numpy_relative, args.repeats),
            ),
        ]
    print(f"frame pairs: {n}, median of {args.repeats} runs")
    for name, (wall, cpu) in rows:
        print(
            f"  {name:<50} wall {wall * 1e3:8.1f} ms {n / wall / 1e6:6.2f} M frames/s"
            f"  cpu {cpu * 1e3:8.1f} ms {n / cpu / 1e6:6.2f} M frames/s"
        )


if __name__ == "__main__":
    main()
