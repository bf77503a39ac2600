"""Writes the small marker fixtures of tests/markers.rs into tests/data/markers/.

Run with the project's Python (scripts/venv.sh): python tools/make_marker_fixtures.py

* tiny.c3d / tiny.trc / tiny.csv: the same synthetic trial in three formats, written here with
  ezc3d (C3D) and by hand (TRC, CSV): a shank cluster (MM, LM, HF, TT: landmark markers) fixed and a foot cluster
  (FT1-FT4) turning by a known ZYX dual Euler motion about the shank's frame, 100 Hz, 40 frames,
  with gaps (FT2 missing in frames 10-14, FT1 and FT3 in frame 30: too few markers), in metres
  in the C3D (POINT:UNITS m) to test unit conversion. truth.csv holds the true dual Euler angles.
* golden_*.csv: marker coordinates read by ezc3d (an independent C3D reader) from real trials in
  ../shared/data (never copied here): a few markers at a few frames, NaN where ezc3d reports
  the point invalid.
"""

import math
import os
import sys

import ezc3d
import numpy as np
from scipy.spatial.transform import Rotation

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "data", "markers")
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")

RATE = 100.0
FRAMES = 40
# shank markers on the landmarks, placed so that the Section 3.3 frame of a right leg is the
# shank's local frame (origin between the malleoli, X distal, Y anterior, Z lateral)
SHANK = {"MM": (0, 0, -35), "LM": (0, 0, 35), "HF": (-370, 0, 30), "TT": (-350, 30, 0)}
FOOT = {"FT1": (40, -50, 10), "FT2": (30, 140, -30), "FT3": (45, 120, 40), "FT4": (5, 70, 0)}
# the shank frame in the lab at every frame (fixed), and the lab origin far away
SHANK_POSE_R = Rotation.from_euler("xyz", [10, -20, 35], degrees=True)
SHANK_POSE_T = np.array([400.0, 250.0, 900.0])


def truth(k):
    """ZYX dual Euler angles of the foot relative to the shank (deg, mm) at frame k; zero at
    frame 0, the reference frame where the foot frame coincides with the shank frame."""
    z = 30.0 * k / (FRAMES - 1)
    return [z, -0.2 * z, 0.25 * z], [0.04 * z, -0.05 * z, -0.001 * z * z]


def dual_euler_pose(angles_deg, d):
    """x_shank = R x_foot + t for intrinsic ZYX screws (conventions.md: t = d1 e1 + d2 R1 e2 + ...)."""
    a = [math.radians(v) for v in angles_deg]
    r1 = Rotation.from_euler("z", a[0])
    r12 = r1 * Rotation.from_euler("y", a[1])
    r = r12 * Rotation.from_euler("x", a[2])
    t = d[0] * np.array([0, 0, 1.0]) + d[1] * r1.apply([0, 1.0, 0]) + d[2] * r12.apply([1.0, 0, 0])
    return r, t


def synthetic():
    labels = list(SHANK) + list(FOOT)
    pts = np.full((FRAMES, len(labels), 3), np.nan)
    for k in range(FRAMES):
        r, t = dual_euler_pose(*truth(k))
        for j, name in enumerate(labels):
            if name in SHANK:
                local = np.array(SHANK[name], dtype=float)
            else:
                local = r.apply(np.array(FOOT[name], dtype=float)) + t
            pts[k, j] = SHANK_POSE_R.apply(local) + SHANK_POSE_T
    pts[10:15, labels.index("FT2")] = np.nan
    pts[30, labels.index("FT1")] = np.nan
    pts[30, labels.index("FT3")] = np.nan
    return labels, pts


def write_c3d(path, labels, pts_mm):
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = labels
    data = np.ones((4, len(labels), FRAMES))
    data[:3] = np.transpose(pts_mm, (2, 1, 0)) / 1000.0  # metres
    c["data"]["points"] = data
    c.add_parameter("POINT", "UNITS", ["m"])
    c.write(path)
    # read back with ezc3d: NaN marks the gaps
    back = ezc3d.c3d(path)
    assert back["parameters"]["POINT"]["UNITS"]["value"][0] == "m"
    got = back["data"]["points"][:3].transpose(2, 1, 0) * 1000.0
    assert np.allclose(np.nan_to_num(got, nan=-1), np.nan_to_num(pts_mm, nan=-1), atol=1e-3)


def write_trc(path, labels, pts):
    with open(path, "w") as f:
        f.write("PathFileType\t4\t(X/Y/Z)\ttiny.trc\n")
        f.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n")
        f.write(f"{RATE:.2f}\t{RATE:.2f}\t{FRAMES}\t{len(labels)}\tmm\t{RATE:.2f}\t1\t{FRAMES}\n")
        f.write("Frame#\tTime\t" + "".join(f"{n}\t\t\t" for n in labels).rstrip("\t") + "\n")
        f.write("\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(labels) + 1)) + "\n")
        f.write("\n")
        for k in range(FRAMES):
            vals = ["" if math.isnan(v) else f"{v:.5f}" for v in pts[k].ravel()]
            f.write(f"{k + 1}\t{k / RATE:.5f}\t" + "\t".join(vals) + "\n")


def write_csv(path, labels, pts):
    with open(path, "w") as f:
        f.write("time_s," + ",".join(f"{n}_x,{n}_y,{n}_z" for n in labels) + "\n")
        for k in range(FRAMES):
            vals = ["NaN" if math.isnan(v) else f"{v:.5f}" for v in pts[k].ravel()]
            f.write(f"{k / RATE:.5f}," + ",".join(vals) + "\n")


def write_truth(path):
    with open(path, "w") as f:
        f.write("frame,theta_z_deg,theta_y_deg,theta_x_deg,d_z_mm,d_y_mm,d_x_mm\n")
        for k in range(FRAMES):
            a, d = truth(k)
            f.write(f"{k}," + ",".join(f"{v:.12f}" for v in a + d) + "\n")


GOLDEN = [
    ("BTKData/FunctionalWalk.c3d", ["LT01", "LT03", "LT05", "LHEE", "LTOE", "LANK"]),
    ("c3d.org/Eb015pr.c3d", ["RSK1", "RSK4", "RFT1", "RFT3"]),
    ("ezc3d-testFiles/Qualisys.c3d", ["R_FAL", "R_TAM", "R_FCC", "R_FM1"]),
    ("pyCGM/Movement_trial.c3d", ["LTIB", "LANK", "LHEE", "LTOE"]),
]


def golden():
    for rel, markers in GOLDEN:
        c = ezc3d.c3d(os.path.join(SHARED, rel))
        labels = [s.strip() for s in c["parameters"]["POINT"]["LABELS"]["value"]]
        pts = c["data"]["points"]
        n = pts.shape[2]
        frames = sorted({0, 1, n // 3, n // 2, n - 1})
        name = "golden_" + os.path.splitext(os.path.basename(rel))[0] + ".csv"
        with open(os.path.join(OUT, name), "w") as f:
            f.write(f"# ezc3d {ezc3d.__version__ if hasattr(ezc3d, '__version__') else ''} reading ../shared/data/{rel}\n")
            f.write(f"# rate_hz {c['parameters']['POINT']['RATE']['value'][0]} frames {n} points {pts.shape[1]}\n")
            f.write("frame,label,x,y,z\n")
            for m in markers:
                j = labels.index(m)
                for k in frames:
                    x, y, z = pts[:3, j, k]
                    f.write(f"{k},{m},{float(x)!r},{float(y)!r},{float(z)!r}\n")


def main():
    os.makedirs(OUT, exist_ok=True)
    labels, pts = synthetic()
    write_c3d(os.path.join(OUT, "tiny.c3d"), labels, pts)
    write_trc(os.path.join(OUT, "tiny.trc"), labels, pts)
    write_csv(os.path.join(OUT, "tiny.csv"), labels, pts)
    write_truth(os.path.join(OUT, "truth.csv"))
    golden()
    return 0


if __name__ == "__main__":
    sys.exit(main())
