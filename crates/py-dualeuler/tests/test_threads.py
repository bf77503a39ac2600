"""The heavy loops release the GIL: threads run them concurrently and get the same results.

A smoke test, not a timing assertion: it checks that concurrent calls from several threads
complete and agree with the single-threaded results.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from conftest import random_rotations

import dualeuler


def test_concurrent_extract_and_compose(rng: np.random.Generator) -> None:
    R = random_rotations(rng, 20_000)
    t = rng.normal(size=(20_000, 3))
    reference = dualeuler.extract("ZYX", R, t)
    R_ref, t_ref = dualeuler.compose("ZYX", reference.angles, reference.translations)

    def work(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        e = dualeuler.extract("ZYX", R, t)
        r2, t2 = dualeuler.compose("ZYX", e.angles, e.translations)
        return e.angles, e.translations, r2, t2

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(work, range(8)))
    for angles, translations, r2, t2 in results:
        np.testing.assert_array_equal(angles, reference.angles)
        np.testing.assert_array_equal(translations, reference.translations)
        np.testing.assert_array_equal(r2, R_ref)
        np.testing.assert_array_equal(t2, t_ref)


def test_concurrent_fit(rng: np.random.Generator) -> None:
    reference = rng.uniform(-30, 30, size=(5, 3))
    R = random_rotations(rng, 5_000)
    current = np.einsum("nij,mj->nmi", R, reference)
    expected = dualeuler.fit(reference, current).rotation
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda _: dualeuler.fit(reference, current).rotation, range(6)))
    for rotations in results:
        np.testing.assert_array_equal(rotations, expected)


def test_python_thread_progresses_during_a_long_call(rng: np.random.Generator) -> None:
    # a pure-Python thread keeps counting while extract runs; with the GIL held it could only
    # run between calls. We only check that it ran and that both finished.
    R = random_rotations(rng, 200_000)
    t = np.zeros(3)
    stop = threading.Event()
    ticks = [0]

    def count() -> None:
        while not stop.is_set():
            ticks[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    try:
        result = dualeuler.extract("xyz", R, t)
    finally:
        stop.set()
        counter.join()
    assert result.angles.shape == (200_000, 3)
    assert ticks[0] > 0
