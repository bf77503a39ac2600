"""Golden values of the dual-number functions, computed independently with mpmath.

For each function f and point a (with dual part b = 1.7), writes f(a) and b*f'(a), the
derivative taken by mpmath's numerical differentiation at 40 digits (not from a formula
shared with the Rust code). Two-argument functions (atan2, hypot) are differentiated along
(y + s*yb, x + s*xb).

Writes crates/dualeuler-core/tests/data/dual_golden.csv: function, a, b, (c, d), real, dual.
Run: $(scripts/venv.sh) tools/golden_dual.py
"""

import csv
import pathlib

import mpmath as mp

mp.mp.dps = 40
B = mp.mpf("1.7")
# Doubles within 2^-30 and 2^-45 of ±1 (exact binary values), where 1 - a² loses digits.
NEAR_ONE = [1 - 2.0**-30, -1 + 2.0**-45]

ONE_ARG = {
    "sin": (mp.sin, ["-2.5", "-0.3", "0.7", "3.0"]),
    "cos": (mp.cos, ["-2.5", "-0.3", "0.7", "3.0"]),
    "tan": (mp.tan, ["-1.2", "-0.3", "0.7", "1.4"]),
    "asin": (mp.asin, ["-0.9", "-0.3", "0.5", "0.99", *NEAR_ONE]),
    "acos": (mp.acos, ["-0.9", "-0.3", "0.5", "0.99", *NEAR_ONE]),
    "atan": (mp.atan, ["-20", "-0.3", "0.7", "5"]),
    "sqrt": (mp.sqrt, ["0.01", "0.5", "2", "1e4"]),
    "exp": (mp.exp, ["-5", "-0.3", "0.7", "3"]),
    "ln": (mp.log, ["0.01", "0.5", "2", "1e4"]),
    "recip": (lambda x: 1 / x, ["-3", "-0.2", "0.7", "40"]),
    "powi3": (lambda x: x**3, ["-3", "-0.2", "0.7", "4"]),
    "powi-2": (lambda x: x**-2, ["-3", "-0.2", "0.7", "4"]),
    "abs": (abs, ["-3", "-0.2", "0.7", "4"]),
}
TWO_ARG = {
    "atan2": (mp.atan2, [("0.3", "-0.8"), ("-2", "0.5"), ("1", "1"), ("-0.1", "-3")]),
    "hypot": (lambda y, x: mp.sqrt(y * y + x * x), [("0.3", "-0.8"), ("-2", "0.5"), ("1e3", "1"), ("-0.1", "-3")]),
}
D = mp.mpf("-0.6")  # dual part of the second argument


def main():
    out = pathlib.Path(__file__).resolve().parents[1] / "crates/dualeuler-core/tests/data/dual_golden.csv"
    rows = []
    for name, (f, points) in ONE_ARG.items():
        for a in map(mp.mpf, points):
            rows.append([name, a, B, 0, 0, f(a), B * mp.diff(f, a)])
    for name, (f, points) in TWO_ARG.items():
        for y, x in points:
            y, x = mp.mpf(y), mp.mpf(x)
            dual = mp.diff(lambda s: f(y + s * B, x + s * D), 0)
            rows.append([name, y, B, x, D, f(y, x), dual])
    with out.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["function", "a", "b", "c", "d", "real", "dual"])
        for name, *values in rows:
            w.writerow([name, *[mp.nstr(v, 25) for v in values]])
    print(f"wrote {len(rows)} rows to {out}")


if __name__ == "__main__":
    main()
