#!/usr/bin/env python3
"""Golden values for `src/smooth.rs`, computed with scipy (an independent implementation).

Run from the repository root with the project's Python:

    $(scripts/venv.sh) tools/golden_smooth.py

Writes CSV files into tests/data/smooth/ (all numbers printed with 17 significant digits):

* butter_<order>.csv         -- scipy.signal.butter(order, fc, fs=fs, output="sos") sections
                                (one row per section: b0,b1,b2,a0,a1,a2).
* filtfilt_<order>.csv       -- columns t, x, filtfilt(b, a, x), sosfiltfilt(sos, x), default
                                odd padding (padlen = 3*(order+1)) and steady-state initial
                                conditions, exactly scipy's defaults.
* response_<order>.csv       -- columns f_hz, re, im, abs of sosfreqz(sos, worN=f, fs=fs).
* spline_<case>_data.csv     -- columns x, y, y_true (the known signal and seeded noise).
* spline_<case>_fit.csv      -- columns x, fit_fixed, fit_gcv: make_smoothing_spline(lam=LAM_FIXED)
                                and make_smoothing_spline(lam=None) (scipy's GCV) evaluated at x.
* spline_<case>_gcv.csv      -- columns lam, edf, gcv: the GCV function of make_smoothing_spline's
                                own parametrisation, tr H computed by brute force (n fits on unit
                                vectors), GCV = n*RSS/(n - tr H)^2; the tightly converged minimiser
                                of that curve is the row with lam = lam_ref in spline_<case>_meta.csv.
* spline_uniform_gaps.csv    -- columns x, present (1/0), fit: make_smoothing_spline(lam=LAM_FIXED) on
                                the present samples only, evaluated at every x (fills the gaps).
* spline_nonuniform_edf_mp.csv -- columns lam, edf: tr H at three lam of the GCV grid from a 30-digit
                                mpmath dense computation, tr H = 2 + tr((R + lam Q^T Q)^{-1} R) (Green
                                & Silverman's Q and R), to grade both double-precision traces.
* spline_<case>_meta.csv     -- key,value: lam_fixed, lam_scipy (scipy's bounded search, which
                                only resolves lam to an absolute 1e-5 inside (0, n)), lam_ref
                                (minimum of the brute-force GCV over log lam, xatol 1e-10),
                                edf_ref, gcv_ref, sigma.
"""
from pathlib import Path

import numpy as np
import mpmath as mp
from scipy import optimize, signal
from scipy.interpolate import make_smoothing_spline

OUT = Path(__file__).resolve().parent.parent / "tests" / "data" / "smooth"
FS = 100.0
FC = 6.0


def write(name, header, rows):
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / name, "w") as fh:
        fh.write(",".join(header) + "\n")
        for row in rows:
            fh.write(",".join(f"{v:.17g}" for v in row) + "\n")


def butterworth():
    rng = np.random.default_rng(20020717)
    n = 250
    t = np.arange(n) / FS
    x = (3.0 + 0.8 * t + np.sin(2 * np.pi * 1.5 * t) + 0.5 * np.sin(2 * np.pi * 12.0 * t)
         + 0.2 * rng.standard_normal(n))
    freqs = np.array([0.0, 1.0, 3.0, 5.0, 6.0, 8.0, 12.0, 25.0, 49.0])
    for order in (2, 3, 4):
        b, a = signal.butter(order, FC, fs=FS)
        sos = signal.butter(order, FC, fs=FS, output="sos")
        write(f"butter_{order}.csv", ["b0", "b1", "b2", "a0", "a1", "a2"], sos)
        y_ba = signal.filtfilt(b, a, x)
        y_sos = signal.sosfiltfilt(sos, x)
        write(f"filtfilt_{order}.csv", ["t", "x", "filtfilt", "sosfiltfilt"],
              zip(t, x, y_ba, y_sos))
        _, h = signal.sosfreqz(sos, worN=freqs, fs=FS)
        write(f"response_{order}.csv", ["f_hz", "re", "im", "abs"],
              zip(freqs, h.real, h.imag, np.abs(h)))


def brute_gcv(x, y, lam):
    n = len(x)
    fit = make_smoothing_spline(x, y, lam=lam)(x)
    rss = float(np.sum((y - fit) ** 2))
    eye = np.eye(n)
    # tr H = sum_i (H e_i)_i, one linear fit per unit vector: independent of any band trick
    edf = float(sum(make_smoothing_spline(x, eye[i], lam=lam)(x)[i] for i in range(n)))
    return n * rss / (n - edf) ** 2, edf


def spline_case(name, x, y_true, sigma, lam_fixed, seed):
    rng = np.random.default_rng(seed)
    y = y_true + sigma * rng.standard_normal(len(x))
    write(f"spline_{name}_data.csv", ["x", "y", "y_true"], zip(x, y, y_true))
    spl_gcv = make_smoothing_spline(x, y)
    # scipy >= 1.15 does not expose the chosen lam; recover it by its own optimiser call
    from scipy.interpolate import _bsplines as bs  # noqa: PLC0415
    lam_scipy = _scipy_lam(bs, x, y)
    fixed = make_smoothing_spline(x, y, lam=lam_fixed)(x)
    write(f"spline_{name}_fit.csv", ["x", "fit_fixed", "fit_gcv"], zip(x, fixed, spl_gcv(x)))
    # tight minimiser of the brute-force GCV in log lam
    res = optimize.minimize_scalar(lambda u: brute_gcv(x, y, np.exp(u))[0],
                                   bracket=(np.log(lam_scipy) - 1, np.log(lam_scipy) + 1),
                                   method="brent", options={"xtol": 1e-10})
    lam_ref = float(np.exp(res.x))
    gcv_ref, edf_ref = brute_gcv(x, y, lam_ref)
    lams = lam_ref * np.logspace(-3, 3, 13)
    rows = []
    for lam in lams:
        g, e = brute_gcv(x, y, lam)
        rows.append((lam, e, g))
    write(f"spline_{name}_gcv.csv", ["lam", "edf", "gcv"], rows)
    write(f"spline_{name}_meta.csv", ["key", "value"], [])
    with open(OUT / f"spline_{name}_meta.csv", "a") as fh:
        for k, v in (("lam_fixed", lam_fixed), ("lam_scipy", lam_scipy), ("lam_ref", lam_ref),
                     ("edf_ref", edf_ref), ("gcv_ref", gcv_ref), ("sigma", sigma)):
            fh.write(f"{k},{v:.17g}\n")
    if name == "uniform":
        missing = [10, 11, 12, 40, 77]
        keep = np.ones(len(x), dtype=bool)
        keep[missing] = False
        gap_fit = make_smoothing_spline(x[keep], y[keep], lam=lam_fixed)(x)
        write("spline_uniform_gaps.csv", ["x", "present", "fit"],
              zip(x, keep.astype(float), gap_fit))
    rms_true = np.sqrt(np.mean((spl_gcv(x) - y_true) ** 2))
    print(f"{name}: lam_scipy={lam_scipy:.6g} lam_ref={lam_ref:.10g} edf={edf_ref:.6g} "
          f"rms(fit-true)={rms_true:.4g} sigma={sigma}"
          + ("  (scipy's lam is capped at n by its bounded search)" if lam_scipy > 0.999 * len(x) else ""))


def _scipy_lam(bs, x, y):
    """The lam make_smoothing_spline(lam=None) uses, from the same private routine it calls."""
    captured = {}
    orig = bs._compute_optimal_gcv_parameter

    def spy(*args):
        captured["lam"] = orig(*args)
        return captured["lam"]

    bs._compute_optimal_gcv_parameter = spy
    try:
        bs.make_smoothing_spline(x, y)
    finally:
        bs._compute_optimal_gcv_parameter = orig
    return float(captured["lam"])


def edf_mp(xs, lam):
    """tr H for the smoothing spline at lam, in 30-digit arithmetic (dense, Reinsch's Q, R)."""
    mp.mp.dps = 30
    x = [mp.mpf(float(v)) for v in xs]
    n = len(x)
    m = n - 2
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    q = mp.zeros(n, m)
    r = mp.zeros(m, m)
    for j in range(m):
        q[j, j] = 1 / h[j]
        q[j + 1, j] = -1 / h[j] - 1 / h[j + 1]
        q[j + 2, j] = 1 / h[j + 1]
        r[j, j] = (h[j] + h[j + 1]) / 3
        if j + 1 < m:
            r[j, j + 1] = r[j + 1, j] = h[j + 1] / 6
    b = r + mp.mpf(float(lam)) * (q.T * q)
    binv = mp.inverse(b)
    # tr(B^{-1} R) over the tridiagonal band of R
    tr = sum(binv[i, j] * r[j, i] for i in range(m) for j in range(max(0, i - 1), min(m, i + 2)))
    return float(2 + tr)


def splines():
    # equally spaced, x in "samples" so that the optimum lies well inside scipy's (0, n) bracket
    x = np.arange(101, dtype=float)
    spline_case("uniform", x, np.sin(2 * np.pi * x / 50.0) + 0.5 * np.cos(2 * np.pi * x / 23.0),
                0.1, 5.0, 1647)
    rng = np.random.default_rng(1657)
    xu = np.sort(rng.uniform(0.0, 120.0, 90))
    spline_case("nonuniform", xu, np.exp(-((xu - 60.0) / 25.0) ** 2) + 0.01 * xu, 0.05, 20.0, 35)
    lams = np.loadtxt(OUT / "spline_nonuniform_gcv.csv", delimiter=",", skiprows=1)[[0, 6, 9, 12], 0]
    write("spline_nonuniform_edf_mp.csv", ["lam", "edf"], [(lam, edf_mp(xu, lam)) for lam in lams])


if __name__ == "__main__":
    butterworth()
    splines()
