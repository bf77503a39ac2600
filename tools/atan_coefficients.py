"""Coefficients of the arctangent kernel in crates/dualeuler-core/src/atan2.rs.

atan(u) = u + u z g(z), z = u^2, |u| <= tan(pi/8), with g(z) = (atan(sqrt z)/sqrt z - 1)/z
interpolated at Chebyshev points of [0, tan(pi/8)^2] in 50-digit arithmetic (mpmath) and
expanded in monomials of z (Horner form in the kernel). Prints the coefficients and the
maximal relative error of the truncated kernel, evaluated in mpmath on a dense grid.

Run: $(scripts/venv.sh) tools/atan_coefficients.py
"""

import mpmath as mp

mp.mp.dps = 50
DEGREE = 11  # coefficients of g, degree 10 in z
A = mp.tan(mp.pi / 8) ** 2


def g(z):
    if z == 0:
        return mp.mpf(-1) / 3
    s = mp.sqrt(z)
    return (mp.atan(s) / s - 1) / z


def chebyshev_monomials():
    n = DEGREE
    nodes = [A / 2 * (1 + mp.cos(mp.pi * (k + mp.mpf(1) / 2) / n)) for k in range(n)]
    # solve the Vandermonde system exactly in high precision: interpolation at Chebyshev nodes
    v = mp.matrix([[x**j for j in range(n)] for x in nodes])
    rhs = mp.matrix([g(x) for x in nodes])
    return list(mp.lu_solve(v, rhs))


def main():
    c = chebyshev_monomials()
    worst = mp.mpf(0)
    for k in range(1, 4001):
        u = mp.tan(mp.pi / 8) * k / 4000
        z = u * u
        p = mp.mpf(0)
        for coef in reversed(c):
            p = p * z + mp.mpf(float(coef))  # coefficients as stored in f64
        approx = u + u * z * p
        worst = max(worst, abs(approx / mp.atan(u) - 1))
    for coef in c:
        print(f"    {float(coef)!r},")
    print(f"max relative error of the kernel (exact arithmetic, f64 coefficients): {mp.nstr(worst, 3)}")


if __name__ == "__main__":
    main()
