#!/usr/bin/env python3
"""Golden values for the marker fits (conventions.md §7), from sources independent of the Rust code.

* closed form: weighted Kabsch with numpy's SVD, for random, flat, elongated, 3-marker,
  12-marker, weighted, far-from-origin and near-180° clusters;
* the paper's estimator: scipy.optimize.minimize(method="SLSQP") on the paper's J over the 18
  entries of (R, S) subject to the 12 constraints of (A.8), from several starts (the closed form,
  the identity, random rotations); the best J over all starts is the bar the Rust SQP must meet.

Run:  $(scripts/venv.sh) tools/golden_fit.py
Writes crates/dualeuler-core/tests/data/fit/{closed_form_markers,closed_form_expected,
sqp_markers,sqp_expected}.csv. Fixed seeds, so reruns reproduce the files.
"""

from __future__ import annotations

import pathlib

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "crates" / "dualeuler-core" / "tests" / "data" / "fit"


def kabsch(r0: np.ndarray, r: np.ndarray, w: np.ndarray):
    """Weighted least squares r ≈ R r0 + t over proper rotations, by numpy's SVD."""
    c0 = (w[:, None] * r0).sum(0) / w.sum()
    c = (w[:, None] * r).sum(0) / w.sum()
    x, y = r0 - c0, r - c
    h = (w[:, None, None] * x[:, :, None] * y[:, None, :]).sum(0)  # Σ w x yᵀ
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    t = c - rot @ c0
    e = r - (r0 @ rot.T + t)
    rms = np.sqrt((w * (e**2).sum(1)).sum() / w.sum())
    return rot, t, rms


def cluster(rng, kind: str):
    """Reference markers, weights, rotation angle override for one case kind."""
    w = None
    if kind == "random":
        m = int(rng.integers(4, 9))
        r0 = rng.normal(scale=30.0, size=(m, 3))
    elif kind == "flat":
        m = int(rng.integers(4, 7))
        r0 = np.c_[rng.normal(scale=40.0, size=(m, 2)), np.zeros(m)]
        r0 = r0 @ Rotation.random(random_state=rng).as_matrix().T
    elif kind == "elongated":
        m = int(rng.integers(4, 7))
        r0 = rng.normal(size=(m, 3)) * np.array([100.0, 8.0, 5.0])
    elif kind == "three":
        r0 = rng.normal(scale=30.0, size=(3, 3))
    elif kind == "twelve":
        r0 = rng.normal(scale=50.0, size=(12, 3))
    elif kind == "weighted":
        m = int(rng.integers(4, 9))
        r0 = rng.normal(scale=30.0, size=(m, 3))
        w = rng.uniform(0.1, 3.0, size=m)
        w[0] = 0.0  # a zero weight: present but ignored
    elif kind == "far":
        m = int(rng.integers(4, 7))
        r0 = rng.normal(scale=30.0, size=(m, 3)) + np.array([1000.0, -400.0, 300.0])
    elif kind == "near180":
        m = int(rng.integers(3, 7))
        r0 = rng.normal(scale=30.0, size=(m, 3))
    else:
        raise ValueError(kind)
    if w is None:
        w = np.ones(len(r0))
    return r0 + rng.normal(scale=20.0, size=3), w


def closed_form_cases():
    rng = np.random.default_rng(20020101)
    kinds = ["random", "flat", "elongated", "three", "twelve", "weighted", "far", "near180"]
    markers, expected = [], []
    case = 0
    for kind in kinds:
        for k in range(12):
            r0, w = cluster(rng, kind)
            if kind == "near180":
                axis = rng.normal(size=3)
                axis /= np.linalg.norm(axis)
                angle = np.pi - [0.0, 1e-9, 1e-6, 1e-3][k % 4]
                rot = Rotation.from_rotvec(axis * angle).as_matrix()
            else:
                rot = Rotation.random(random_state=rng).as_matrix()
            t = rng.normal(scale=100.0, size=3)
            noise = 0.0 if k % 3 == 0 else 0.5
            r = r0 @ rot.T + t + rng.normal(scale=noise, size=r0.shape) * (noise > 0)
            fr, ft, rms = kabsch(r0, r, w)
            for i in range(len(r0)):
                markers.append([case, i, *r0[i], *r[i], w[i]])
            expected.append([case, kinds.index(kind), len(r0), *fr.ravel(), *ft, rms])
            case += 1
    return markers, expected


def paper_problem(r0: np.ndarray, r: np.ndarray):
    """The paper's J (Section 2.2) as a quadratic in x = (R row-major, S row-major)."""
    c0, c = r0.mean(0), r.mean(0)
    v0, v = r0 - c0, r - c
    w0, w = np.cross(c0, v0), np.cross(c, v)
    n = len(r0)

    def split(x):
        return x[:9].reshape(3, 3), x[9:].reshape(3, 3)

    def j(x):
        rot, s = split(x)
        e1 = v - v0 @ rot.T
        e2 = w - w0 @ rot.T - v0 @ s.T
        return ((e1**2).sum() + (e2**2).sum()) / n

    def grad(x):
        rot, s = split(x)
        e1 = v - v0 @ rot.T
        e2 = w - w0 @ rot.T - v0 @ s.T
        g_r = -2.0 / n * (e1.T @ v0 + e2.T @ w0)
        g_s = -2.0 / n * (e2.T @ v0)
        return np.r_[g_r.ravel(), g_s.ravel()]

    iu = np.triu_indices(3)

    def cons(x):
        rot, s = split(x)
        a = rot @ rot.T - np.eye(3)
        b = rot @ s.T + s @ rot.T
        return np.r_[a[iu], b[iu]]

    def cons_jac(x):
        rot, s = split(x)
        out = np.zeros((12, 18))
        for k, (p, q) in enumerate(zip(*iu)):
            # d(R_p·R_q)/dR
            out[k, 3 * p : 3 * p + 3] += rot[q]
            out[k, 3 * q : 3 * q + 3] += rot[p]
            # d(R_p·S_q + S_p·R_q)
            out[6 + k, 3 * p : 3 * p + 3] += s[q]
            out[6 + k, 9 + 3 * q : 9 + 3 * q + 3] += rot[p]
            out[6 + k, 9 + 3 * p : 9 + 3 * p + 3] += rot[q]
            out[6 + k, 3 * q : 3 * q + 3] += s[p]
        return out

    return j, grad, cons, cons_jac


def start_point(rot: np.ndarray, t: np.ndarray) -> np.ndarray:
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    return np.r_[rot.ravel(), (tx @ rot).ravel()]


def sqp_cases():
    rng = np.random.default_rng(1647)
    markers, expected = [], []
    n_frames = 48
    base = np.array([[0.0, 0.0, 0.0], [30.0, 0.0, 0.0], [0.0, 30.0, 0.0], [10.0, 10.0, 25.0]])
    for case in range(n_frames):
        far = case % 2 == 1
        r0 = base + rng.normal(scale=3.0, size=base.shape)
        r0 += np.array([1000.0, 0.0, 0.0]) if far else rng.normal(scale=10.0, size=3)
        rot = Rotation.random(random_state=rng).as_matrix()
        t = rng.normal(scale=50.0, size=3)
        noise = 0.5 if case % 4 < 3 else 2.0
        r = r0 @ rot.T + t + rng.normal(scale=noise, size=r0.shape)
        j, grad, cons, cons_jac = paper_problem(r0, r)
        cf_rot, cf_t, _ = kabsch(r0, r, np.ones(len(r0)))
        starts = {"closed": start_point(cf_rot, cf_t), "identity": start_point(np.eye(3), np.zeros(3))}
        for k in range(4):
            starts[f"random{k}"] = start_point(Rotation.random(random_state=rng).as_matrix(), np.zeros(3))
        results = {}
        for name, x0 in starts.items():
            res = minimize(
                j,
                x0,
                jac=grad,
                method="SLSQP",
                constraints=[{"type": "eq", "fun": cons, "jac": cons_jac}],
                options={"ftol": 1e-14, "maxiter": 500},
            )
            viol = np.abs(cons(res.x)).max()
            results[name] = (res.fun if viol < 1e-6 else np.inf, bool(res.success), res.x)
        best = min(v[0] for v in results.values())

        def reached(name):
            jv = results[name][0]
            return int(np.isfinite(jv) and jv <= best + 1e-9 * max(1.0, abs(best)))

        def angle_to_truth(name):
            x = results[name][2]
            u, _, vt = np.linalg.svd(x[:9].reshape(3, 3))
            rr = u @ vt
            return np.degrees(np.arccos(np.clip((np.trace(rr.T @ rot) - 1) / 2, -1, 1)))

        for i in range(len(r0)):
            markers.append([case, i, *r0[i], *r[i]])
        expected.append(
            [
                case,
                int(far),
                noise,
                best,
                results["closed"][0],
                results["identity"][0],
                reached("closed"),
                reached("identity"),
                angle_to_truth("identity"),
                sum(reached(f"random{k}") for k in range(4)),
                *rot.ravel(),
                *t,
            ]
        )
    return markers, expected


def write(name: str, header: str, rows):
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / name, "w") as f:
        f.write("# " + header + "\n")
        for row in rows:
            f.write(",".join(repr(float(x)) if isinstance(x, float) else str(x) for x in row) + "\n")


def main():
    m, e = closed_form_cases()
    write("closed_form_markers.csv", "case,marker,r0x,r0y,r0z,rx,ry,rz,weight", m)
    kinds = "random=0,flat=1,elongated=2,three=3,twelve=4,weighted=5,far=6,near180=7"
    write(
        "closed_form_expected.csv",
        f"case,kind({kinds}),markers,R00,R01,R02,R10,R11,R12,R20,R21,R22,tx,ty,tz,rms  (numpy SVD)",
        e,
    )
    m, e = sqp_cases()
    write("sqp_markers.csv", "case,marker,r0x,r0y,r0z,rx,ry,rz  (mm)", m)
    write(
        "sqp_expected.csv",
        "case,far,noise_mm,J_best,J_closed_start,J_identity_start,closed_reached,identity_reached,"
        "identity_angle_to_truth_deg,random_starts_reached_of_4,Rtrue00..22,ttrue  (scipy SLSQP)",
        e,
    )
    e = np.array(e, dtype=float)
    print(f"SLSQP reached the best J: warm {e[:, 6].mean():.0%}, cold (identity) {e[:, 7].mean():.0%}, "
          f"random starts {e[:, 9].sum() / (4 * len(e)):.0%}")
    bad = e[e[:, 7] == 0]
    if len(bad):
        print(f"cold failures: median angle to truth {np.median(bad[:, 8]):.1f} deg")


if __name__ == "__main__":
    main()
