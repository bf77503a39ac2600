"""Throughput of dualeuler.dual_euler_angles against numpy's batched SVD and a scipy loop.

Not a timed test: run by hand, e.g. (from the repository root, with the wheel installed in
the venv that scripts/test-python.sh builds)

    $CARGO_TARGET_DIR/wheel-venv/bin/python crates/py-dualeuler/bench/bench_dual_euler_angles.py

The same frames (10^6 by default, 4 markers, 0.1 mm noise) go through

- ``dualeuler.dual_euler_angles(reference, markers, "ZYX")``: marker fit (closed form), the
  three dual Euler angles (rotations and translations), conditioning and lock flags, with the
  continuity option; one core;
- numpy: the cross-covariances ``(N, 3, 3)`` by one batched matmul, ``np.linalg.svd`` on
  them, the reflection guard, ``R`` and ``t`` (rotation fit only, no angles);
- scipy: ``Rotation.align_vectors`` per frame (rotation fit only), timed on a subset and
  scaled to frames per second;

and, for ``extract``, the fitted ``(R, t)`` through ``dualeuler.extract`` against scipy's
``Rotation.from_matrix(R).as_euler``. BLAS threads are pinned to one. Wall-clock figures on a
shared machine are noisy: the median of several runs is shown, with the load average.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import dualeuler  # noqa: E402

Floats = npt.NDArray[np.float64]


def median_seconds(f: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall-clock and median CPU (process) seconds of `repeats` calls. On a shared
    machine the CPU time is the fairer single-core figure: it excludes the time other
    processes hold the core."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu)


def bench_parser(doc: str | None) -> argparse.ArgumentParser:
    """The options every bench takes, ``--frames`` and ``--repeats``; the description is the
    first line of `doc` (the bench's docstring)."""
    parser = argparse.ArgumentParser(description=(doc or "").splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    return parser


def fixed_rng() -> np.random.Generator:
    """The benches' generator: a fixed seed, the same frames on every run."""
    return np.random.default_rng(2002)


def numpy_svd_fit(reference: Floats, markers: Floats) -> tuple[Floats, Floats]:
    """Kabsch by numpy's batched SVD: R maximising tr(R H), H = sum x y^T, with the guard."""
    c0 = reference.mean(axis=0)
    c = markers.mean(axis=1)
    x = reference - c0
    y = markers - c[:, None, :]
    h = x.T @ y  # (N, 3, 3): sum_i x_i y_i^T
    u, _, vt = np.linalg.svd(h)
    v = vt.transpose(0, 2, 1)
    ut = u.transpose(0, 2, 1)
    d = np.sign(np.linalg.det(v @ ut))
    v[:, :, 2] *= d[:, None]
    r = v @ ut
    t = c - r @ c0
    return r, t


def scipy_loop_fit(reference: Floats, markers: Floats) -> tuple[Floats, Floats]:
    c0 = reference.mean(axis=0)
    rs = np.empty((len(markers), 3, 3))
    ts = np.empty((len(markers), 3))
    for n, frame in enumerate(markers):
        c = frame.mean(axis=0)
        rotation, _ = Rotation.align_vectors(frame - c, reference - c0)
        rs[n] = rotation.as_matrix()
        ts[n] = c - rs[n] @ c0
    return rs, ts


def main() -> None:
    parser = bench_parser(__doc__)
    parser.add_argument("--scipy-frames", type=int, default=20_000)
    parser.add_argument("--seq", default="ZYX")
    args = parser.parse_args()
    n, seq = args.frames, args.seq

    rng = fixed_rng()
    reference = np.array([[0.0, 0, 0], [30, 0, 0], [0, 30, 0], [10, 10, 25]])
    rotation = Rotation.random(n, random_state=rng)
    t_true = rng.uniform(-100.0, 100.0, size=(n, 3))
    markers = reference @ rotation.as_matrix().transpose(0, 2, 1) + t_true[:, None, :]
    markers += rng.normal(scale=0.1, size=markers.shape)
    markers = np.ascontiguousarray(markers)

    load_before = os.getloadavg()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dualeuler.GimbalLockWarning)
        ours_s = median_seconds(
            lambda: dualeuler.dual_euler_angles(reference, markers, seq), args.repeats
        )
        ours_nc_s = median_seconds(
            lambda: dualeuler.dual_euler_angles(reference, markers, seq, continuous=False),
            args.repeats,
        )
        numpy_s = median_seconds(lambda: numpy_svd_fit(reference, markers), args.repeats)
        k = min(args.scipy_frames, n)
        scipy_subset_s = median_seconds(
            lambda: scipy_loop_fit(reference, markers[:k]), max(1, args.repeats // 2)
        )
        scipy_s = (scipy_subset_s[0] * n / k, scipy_subset_s[1] * n / k)

        r_np, t_np = numpy_svd_fit(reference, markers)
        extract_s = median_seconds(lambda: dualeuler.extract(seq, r_np, t_np), args.repeats)
        extract_cont_s = median_seconds(
            lambda: dualeuler.extract(seq, r_np, t_np, continuous=True), args.repeats
        )
        scipy_euler_s = median_seconds(
            lambda: Rotation.from_matrix(r_np).as_euler(seq), args.repeats
        )
        ours = dualeuler.dual_euler_angles(reference, markers, seq, continuous=False)
    load_after = os.getloadavg()

    # the rotation parts agree with numpy's SVD fit + scipy's as_euler (away from the lock)
    theirs = Rotation.from_matrix(r_np).as_euler(seq)
    diff = np.abs((ours.angles - theirs + np.pi) % (2 * np.pi) - np.pi).max()

    print(f"frames: {n} x {len(reference)} markers, sequence {seq}, median of {args.repeats} runs")
    rows = [
        ("dualeuler.dual_euler_angles (continuous)", ours_s),
        ("dualeuler.dual_euler_angles (continuous=False)", ours_nc_s),
        ("numpy batched SVD fit (R, t only)", numpy_s),
        (f"scipy align_vectors loop ({k} frames, scaled)", scipy_s),
        ("dualeuler.extract(seq, R, t)", extract_s),
        ("dualeuler.extract(..., continuous=True)", extract_cont_s),
        ("scipy Rotation.from_matrix(R).as_euler(seq)", scipy_euler_s),
    ]
    print(f"  {'':<50} {'wall':>10}     {'wall':>8}             {'CPU':>10}     {'CPU':>8}")
    for name, (wall, cpu) in rows:
        print(
            f"  {name:<50} {wall * 1e3:10.1f} ms  {n / wall / 1e6:8.3f} Mframes/s"
            f"  {cpu * 1e3:10.1f} ms  {n / cpu / 1e6:8.3f} Mframes/s"
        )
    for label, theirs_s, mine_s in [
        ("numpy batched SVD / dual_euler_angles", numpy_s, ours_s),
        ("scipy loop / dual_euler_angles", scipy_s, ours_s),
        ("scipy as_euler / extract", scipy_euler_s, extract_s),
    ]:
        print(
            f"ratio {label:<40} wall {theirs_s[0] / mine_s[0]:7.1f}x"
            f"   CPU {theirs_s[1] / mine_s[1]:7.1f}x"
        )
    print(f"max |angle difference| to numpy SVD + scipy as_euler: {diff:.2e} rad")
    print(
        "load average (1, 5, 15 min) before: "
        + " ".join(f"{x:.2f}" for x in load_before)
        + ", after: "
        + " ".join(f"{x:.2f}" for x in load_after)
    )


if __name__ == "__main__":
    main()
