"""Golden values of the dual-number functions, computed independently with mpmath.

For each function f and point a (with dual part b = 1.7), writes f(a) and b*f'(a), the
derivative taken by mpmath's numerical differentiation at 40 digits (not from a formula
shared with the Rust code). Two-argument functions (atan2, hypot) are differentiated along
(y + s*yb, x + s*xb).

EXTREME rows take their own dual parts: operands at infinity, overflow and underflow, where
IEEE's 0 * inf in a derivative rule gives NaN although the limit is finite. mpmath has no
exponent range, so an infinite double operand is evaluated at +-10^400 (written "1e+400", which
a double reads as inf): the double result must be that far point's value rounded, i.e. the limit.
Operands below the double range's normal numbers are exact binary values (2^-k), so the double
reads exactly the number mpmath uses.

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
FAR = mp.mpf(10) ** 400  # stands in for a double's infinity
TWO = mp.mpf(2)
# (function, a, b, c, d): f(a + eps b) or f(a + eps b, c + eps d)
EXTREME = [
    # atan2(y, x) at x = +-inf and both infinite: the dual part's limit is 0
    ("atan2", "0.5", "1.7", FAR, D),
    ("atan2", "0.5", "1.7", -FAR, D),
    ("atan2", FAR, "1.7", FAR, D),
    # x y' overflows (5.1e400) or x^2 + y^2 underflows (10 * 2^-1080) though the derivative is
    # about 1
    ("atan2", "1e200", "1.7e200", "3e200", "-0.6e200"),
    ("atan2", TWO**-540, 17 * TWO**-540 / 10, -3 * TWO**-540, -6 * TWO**-540 / 10),
    # hypot at +-inf: the derivative along the infinite coordinate (sign included), and the
    # diagonal at both infinite
    ("hypot", "0.5", "1.7", FAR, D),
    ("hypot", "0.5", "1.7", -FAR, D),
    ("hypot", FAR, "1.7", -FAR, D),
    # x x' underflows (2^-1200) where the result is 2^-601 / sqrt 2
    ("hypot", TWO**-600, TWO**-600, TWO**-600, -(TWO**-601)),
    # division by a subnormal (1/c overflows), a quotient that overflows at a zero d, and
    # q d overflowing (1e310) where q d / c does not
    ("div", "0.5", "1.7", TWO**-1074, 0),
    ("div", "1e300", "1.7", "1e-10", 0),
    ("div", 3 * TWO**-1040, TWO**-1035, TWO**-1036, TWO**-1037),
    ("div", "1e305", 0, "1e100", "1e105"),
    ("div", "0.3", "1.7", "-0.8", D),
    # exp beyond the double range (e^800 = 2.7e347): inf + eps 0 at a zero dual part, inf + eps inf
    # otherwise
    ("exp", "800", 0, 0, 0),
    ("exp", "800", "1.7", 0, 0),
    # reciprocal and negative power of a subnormal at a zero dual part: inf + eps 0
    ("recip", TWO**-1074, 0, 0, 0),
    ("powi-2", TWO**-1074, 0, 0, 0),
]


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
    functions = {name: f for name, (f, _) in {**ONE_ARG, **TWO_ARG}.items()}
    functions["div"] = lambda a, c: a / c
    # 10^400 against 1: the far points need 1000 digits for their derivatives' last digits
    with mp.workdps(1000):
        for name, a, b, c, d in EXTREME:
            a, b, c, d = map(mp.mpf, (a, b, c, d))
            f = functions[name]
            if name in TWO_ARG or name == "div":
                real, dual = f(a, c), mp.diff(lambda s: f(a + s * b, c + s * d), 0)
            else:
                real, dual = f(a), b * mp.diff(f, a)
            rows.append([name, a, b, c, d, real, dual])
    with out.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["function", "a", "b", "c", "d", "real", "dual"])
        for name, *values in rows:
            w.writerow([name, *[mp.nstr(v, 25) for v in values]])
    print(f"wrote {len(rows)} rows to {out}")


if __name__ == "__main__":
    main()
