"""Throughput of dualeuler.joint_angles on 10^6 pairs of segment frames (target: 10 M frames/s).

Not a timed test: run by hand, e.g. (from the repository root, with the wheel installed in
the venv that scripts/test-python.sh builds)

    $CARGO_TARGET_DIR/wheel-venv/bin/python crates/py-dualeuler/bench/bench_joint_angles.py

Each call converts the two (R, o) pairs from numpy, forms the relative motion R_p^T R_d,
R_p^T (o_d - o_p), decomposes it as dual Euler angles in the convention and writes angles,
translations, conditioning, lock and validity flags back into numpy arrays. numpy's own
relative motion (two einsum calls) is timed beside it as a reference for the conversion-free
part. Wall-clock figures on a shared 2-core machine are noisy: the median of several runs,
wall clock and CPU (process) time (the timer of bench_dual_euler_angles.py).
"""

from __future__ import annotations

import warnings

import numpy as np
from bench_dual_euler_angles import bench_parser, fixed_rng, median_seconds
from scipy.spatial.transform import Rotation

import dualeuler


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

    def ours(continuous: bool) -> object:
        return dualeuler.joint_angles(
            (Rp, op), (Rd, od), args.convention, side="right", continuous=continuous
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
