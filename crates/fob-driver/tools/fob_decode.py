#!/usr/bin/env python3
"""Independent Flock of Birds record decoder for capture files (.bin + .meta).

Written from the manual's rules as collected in the project's protocol notes (shared/fob-protocol.md), without
looking at the Rust decoder's code, so the replay test compares two implementations:

* words: LS byte first; w = MS << 9 | (LS & 0x7F) << 2 as int16; bit 7 of the LS byte of the
  first word is the phasing bit (MAN p.40-42, section 5);
* button, METAL and group address bytes are plain and follow the words in that order
  (MAN p.40, p.71, p.80, p.129; METAL before address assumed, section 4.4);
* position = w * inches / 32768 * 25.4 mm; angles = w * 180 / 32768 degrees; matrix and
  quaternion components = w / 32768 (MAN p.64, p.79, p.89, p.93);
* sensor orientation R_s = Rz(A) Ry(E) Rx(R) (MAN p.63); the MATRIX record is M = R_s^T sent
  column by column (MAN p.78-79); the quaternion record is conj(q_s) under the default
  "conjugate" convention (section 7.5).

Framing: records start at a byte with bit 7 set; in group mode the Birds follow in address
order, so the expected Bird is tried first; if its record does not fit (a phasing bit inside,
or a wrong address byte) the other Birds are tried and must be followed by a phasing byte or
the end of the data; otherwise one byte is dropped.

Usage: fob_decode.py capture.bin > capture.expected.csv
"""

import math
import sys

import numpy as np

FORMATS = {
    "position": ("P", 3),
    "angles": ("A", 3),
    "matrix": ("M", 9),
    "position-angles": ("PA", 6),
    "position-matrix": ("PM", 12),
    "quaternion": ("Q", 4),
    "position-quaternion": ("PQ", 7),
}


def read_meta(path):
    meta = {"birds": [], "chunks": [], "group": False, "quaternion": "conjugate"}
    with open(path) as f:
        lines = f.read().split("\n")
    assert lines[0] == "fob-capture 1"
    for line in lines[1:]:
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        try:
            if key == "group":
                meta["group"] = parts[1] == "1"
            elif key == "quaternion":
                meta["quaternion"] = parts[1]
            elif key == "bird":
                kv = dict(p.split("=") for p in parts[3:])
                meta["birds"].append(
                    {
                        "address": int(parts[1]),
                        "format": parts[2],
                        "button": kv["button"] == "1",
                        "metal": kv["metal"] == "1",
                        "inches": float(kv["scale"]),
                    }
                )
            elif key == "chunk":
                meta["chunks"].append((int(parts[1]), int(parts[2]), float(parts[3])))
        except (IndexError, KeyError, ValueError):
            break  # a line cut by a crash ends the sidecar
    meta["birds"].sort(key=lambda b: b["address"])
    return meta


def record_length(bird, group):
    return 2 * FORMATS[bird["format"]][1] + bird["button"] + bird["metal"] + group


def word(ls, ms):
    w = (ms << 9) | ((ls & 0x7F) << 2)
    return w - 0x10000 if w >= 0x8000 else w


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def quat_matrix(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def scale(bird, words, convention):
    kind, _ = FORMATS[bird["format"]]
    mm = bird["inches"] * 25.4 / 32768.0
    pos = [float("nan")] * 3
    rot = np.full((3, 3), float("nan"))
    k = 0
    if kind in ("P", "PA", "PM", "PQ"):
        pos = [w * mm for w in words[:3]]
        k = 3
    rest = words[k:]
    if kind in ("A", "PA"):
        a, e, r = (w * math.pi / 32768.0 for w in rest)
        rot = rz(a) @ ry(e) @ rx(r)
    elif kind in ("M", "PM"):
        m = np.array(rest, dtype=float).reshape(3, 3).T / 32768.0  # column-major on the wire
        rot = m.T
    elif kind in ("Q", "PQ"):
        q0, q1, q2, q3 = (w / 32768.0 for w in rest)
        if convention == "conjugate":
            q1, q2, q3 = -q1, -q2, -q3
        rot = quat_matrix(q0, q1, q2, q3)
    return pos, rot


def decode(data, meta):
    birds = meta["birds"]
    group = meta["group"]
    times = []  # time of the chunk holding each byte offset end
    ends = []
    for off, length, t in meta["chunks"]:
        ends.append(off + length)
        times.append(t)

    def time_at(last_byte):
        for e, t in zip(ends, times):
            if last_byte < e:
                return t
        return times[-1] if times else 0.0

    out = []
    i = 0
    nxt = 0
    synced = True
    n = len(birds)
    lengths = [record_length(b, group) for b in birds]
    distinct = len(set(lengths)) > 1

    def fits(start, k, confirm):
        length = lengths[k]
        if start + length > len(data):
            return None
        if any(b & 0x80 for b in data[start + 1 : start + length]):
            return None
        if group and data[start + length - 1] != birds[k]["address"]:
            return None
        if confirm and start + length < len(data) and not data[start + length] & 0x80:
            return "unconfirmed"
        return "ok"

    while i < len(data):
        if not data[i] & 0x80:
            i += 1
            synced = False
            continue
        choice = None
        first = fits(i, nxt, distinct and not synced)
        if first == "ok" or first == "unconfirmed":
            choice = nxt
            if first == "unconfirmed":
                # a confirmed other Bird wins over an unconfirmed expected one
                for d in range(1, n):
                    k = (nxt + d) % n
                    if fits(i, k, distinct) == "ok":
                        choice = k
                        break
        else:
            best = None
            for d in range(1, n):
                k = (nxt + d) % n
                f = fits(i, k, distinct)
                if f == "ok":
                    choice = k
                    break
                if f == "unconfirmed" and (best is None or lengths[k] > lengths[best]):
                    best = k
            if choice is None:
                choice = best
        if choice is None:
            # cut record: skip to the next phasing byte
            j = i + 1
            while j < len(data) and j < i + lengths[nxt] and not data[j] & 0x80:
                j += 1
            if j < len(data) and j < i + lengths[nxt] and data[j] & 0x80:
                nxt = (nxt + 1) % n
                i = j
            else:
                i += 1
            synced = False
            continue
        bird = birds[choice]
        length = lengths[choice]
        rec = data[i : i + length]
        nw = FORMATS[bird["format"]][1]
        words = [word(rec[2 * k], rec[2 * k + 1]) for k in range(nw)]
        tail = list(rec[2 * nw :])
        button = tail.pop(0) if bird["button"] else ""
        metal = tail.pop(0) if bird["metal"] else ""
        address = tail.pop(0) if group else ""
        pos, rot = scale(bird, words, meta["quaternion"])
        out.append((time_at(i + length - 1), bird["address"], address, button, metal, words, pos, rot))
        i += length
        nxt = (choice + 1) % n
        synced = True
    return out


def main():
    bin_path = sys.argv[1]
    meta_path = bin_path.rsplit(".", 1)[0] + ".meta"
    meta = read_meta(meta_path)
    with open(bin_path, "rb") as f:
        data = f.read()
    cols = ["time_s", "bird", "address", "button", "metal"]
    cols += [f"w{k}" for k in range(12)]
    cols += ["x_mm", "y_mm", "z_mm"]
    cols += [f"r{r}{c}" for r in range(1, 4) for c in range(1, 4)]
    print(",".join(cols))
    for t, bird, address, button, metal, words, pos, rot in decode(data, meta):
        w = [str(x) for x in words] + [""] * (12 - len(words))
        p = ["" if math.isnan(x) else repr(float(x)) for x in pos]
        r = ["" if math.isnan(x) else repr(float(x)) for x in rot.reshape(-1)]
        row = [f"{t:.9f}", str(bird), str(address), str(button), str(metal)] + w + p + r
        print(",".join(row))


if __name__ == "__main__":
    main()
