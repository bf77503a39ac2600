"""Throughput of dualeuler.extract against scipy's Rotation.as_euler on the same frames.

Not a timed test: run by hand, e.g. (from the repository root, with the wheel installed in
the venv that scripts/test-python.sh builds)

    $CARGO_TARGET_DIR/wheel-venv/bin/python crates/py-dualeuler/bench/bench_extract.py

scipy's as_euler computes the rotation angles only; dualeuler.extract computes the angles
and the three translations (dual parts), checks and re-orthonormalises every rotation, and
reports conditioning and lock flags. The comparison is therefore conservative for dualeuler.
Wall-clock figures on a shared 2-core machine are noisy: the median of several runs, wall
clock and CPU (process) time (the timer of bench_dual_euler_angles.py).
"""

from __future__ import annotations

import numpy as np
from bench_dual_euler_angles import bench_parser, fixed_rng, median_seconds
from scipy.spatial.transform import Rotation

import dualeuler


def main() -> None:
    parser = bench_parser(__doc__)
    parser.add_argument("--seq", default="ZYX")
    args = parser.parse_args()

    rng = fixed_rng()
    rotation = Rotation.random(args.frames, random_state=rng)
    R = rotation.as_matrix()
    t = rng.uniform(-100.0, 100.0, size=(args.frames, 3))

    scipy_s = median_seconds(lambda: Rotation.from_matrix(R).as_euler(args.seq), args.repeats)
    scipy_angles_only_s = median_seconds(lambda: rotation.as_euler(args.seq), args.repeats)
    ours_s = median_seconds(lambda: dualeuler.extract(args.seq, R, t), args.repeats)
    ours_cont_s = median_seconds(
        lambda: dualeuler.extract(args.seq, R, t, continuous=True), args.repeats
    )

    # the two agree on the rotation angles (away from the lock)
    ours = dualeuler.extract(args.seq, R, t).angles
    theirs = rotation.as_euler(args.seq)
    diff = np.abs((ours - theirs + np.pi) % (2 * np.pi) - np.pi).max()

    n = args.frames
    print(f"frames: {n}, sequence {args.seq}, median of {args.repeats} runs")
    rows = [
        ("dualeuler.extract(seq, R, t)", ours_s),
        ("dualeuler.extract(..., continuous=True)", ours_cont_s),
        ("scipy Rotation.from_matrix(R).as_euler(seq)", scipy_s),
        ("scipy rotation.as_euler(seq) (quaternions given)", scipy_angles_only_s),
    ]
    for name, (wall, cpu) in rows:
        print(
            f"  {name:<50} wall {wall * 1e3:9.1f} ms {n / wall / 1e6:7.2f} Mframes/s"
            f"  cpu {cpu * 1e3:9.1f} ms {n / cpu / 1e6:7.2f} Mframes/s"
        )
    for label, theirs_s in [
        ("scipy from_matrix+as_euler", scipy_s),
        ("scipy as_euler alone", scipy_angles_only_s),
    ]:
        print(
            f"ratio {label} / dualeuler.extract: wall {theirs_s[0] / ours_s[0]:.2f}"
            f"  cpu {theirs_s[1] / ours_s[1]:.2f}"
        )
    print(f"max |angle difference| to scipy: {diff:.2e} rad")


if __name__ == "__main__":
    main()
