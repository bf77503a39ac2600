"""Golden vectors for dual Euler angles, computed independently of the Rust code.

Rotations: scipy.spatial.transform.Rotation (from_euler / as_euler).
Translations: 4x4 homogeneous matrices of the three screws, multiplied in numpy
(intrinsic: right multiplication, extrinsic: left), no dual numbers involved. The
translations of a given motion are recovered by solving t = A d, where the columns of A
are obtained by composing with unit translations (t is linear in d).

Writes crates/dualeuler-core/tests/data/euler_golden.csv:
seq, angle1..3 (rad), d1..3 (mm), R00..R22 (row-major), t0..t2
The angles are scipy's as_euler of the composed rotation, so each row is both a
composition case (angles -> R, t) and an extraction case (R, t -> angles, d).

Run: $(scripts/venv.sh) tools/golden_euler.py
"""

import csv
import pathlib

import numpy as np
from scipy.spatial.transform import Rotation

SEQUENCES = [s for base in ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
                            "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"]
             for s in (base, base.lower())]
AXIS = {"x": 0, "y": 1, "z": 2}


def screw(axis, angle, displacement):
    """Homogeneous matrix of a rotation about and translation along a coordinate axis."""
    h = np.eye(4)
    h[:3, :3] = Rotation.from_euler(axis, angle).as_matrix()
    h[AXIS[axis], 3] = displacement
    return h


def compose(seq, angles, displacements):
    hs = [screw(a.lower(), th, d) for a, th, d in zip(seq, angles, displacements)]
    if seq.isupper():  # moving axes: successive right multiplication
        return hs[0] @ hs[1] @ hs[2]
    return hs[2] @ hs[1] @ hs[0]  # fixed axes: successive left multiplication


def translations_of(seq, angles, t):
    a = np.column_stack([compose(seq, angles, np.eye(3)[k])[:3, 3] for k in range(3)])
    return np.linalg.solve(a, t)


def main():
    rng = np.random.default_rng(20021647)
    out = pathlib.Path(__file__).resolve().parents[1] / "crates/dualeuler-core/tests/data/euler_golden.csv"
    rows = []
    for seq in SEQUENCES:
        proper = seq[0].lower() == seq[2].lower()
        for _ in range(40):
            angles = rng.uniform(-np.pi, np.pi, 3)
            angles[1] = rng.uniform(0.05, np.pi - 0.05) if proper else rng.uniform(-1.5, 1.5)
            d = rng.uniform(-50.0, 50.0, 3)
            h = compose(seq, angles, d)
            r, t = h[:3, :3], h[:3, 3]
            canonical = Rotation.from_matrix(r).as_euler(seq)
            d_canonical = translations_of(seq, canonical, t)
            assert np.allclose(compose(seq, canonical, d_canonical), h, atol=1e-9)
            rows.append([seq, *canonical, *d_canonical, *r.ravel(), *t])
    with out.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seq", "a1", "a2", "a3", "d1", "d2", "d3",
                    *[f"r{i}{j}" for i in range(3) for j in range(3)], "t0", "t1", "t2"])
        for row in rows:
            w.writerow([row[0], *[repr(float(x)) for x in row[1:]]])
    print(f"wrote {len(rows)} rows to {out}")


if __name__ == "__main__":
    main()
