"""sin and cos of one real argument, branch-free, so that a compiled loop over many arguments
(the quadrature points of an element, for each reduced frequency) is vectorised.

The kernels K1, K2 of eqs. 10–11 for harmonic motion (S = i s, s real) are
K1 = 2 cos(s R') e^{i s M ΔX} and K2 = [2 cos(s R') + 2 s R' sin(s R')] e^{i s M ΔX}: sines
and cosines at every quadrature point and reduced frequency. The C library's sin and cos are
scalar calls the compiler cannot vectorise; :func:`sincos` is the FreeBSD msun algorithm
written without branches: the argument reduced to x = n·π/2 + (y0 + y1), |y0 + y1| ≤ π/4,
with π/2 in three parts of 33, 33 and 53 bits (e_rem_pio2.c, exact products for |n| < 2^20),
the reduced argument kept as a head y0 and a tail y1, and the kernels __kernel_sin and
__kernel_cos (k_sin.c, k_cos.c: degree-13 and degree-14 minimax polynomials, the tail and the
1 − x²/2 step carried with their rounding errors), the quadrant chosen by arithmetic selects.
The BEM's matrices are sensitive to the last bit of the kernels (the thin-body balance,
docs/DIRECT_BEM.md §8a): against the one-S reference path, a sine of one unit in the last
place (Cephes' reduction with π/4 in three parts) moved Q entries of a table by up to
1.5e-12 of themselves, this one by 5.6e-13 (the C library's own sin and cos in the same
loops: 4.8e-13). It equals the C library's result for ~93 % of arguments and is within one
unit in the last place of it for |x| ≤ MAX_ARGUMENT (test/test_direct_bem_frequencies.py);
callers use it below :data:`MAX_ARGUMENT` only.
"""
from __future__ import annotations

from solver_core.numba_cache import njit

__all__ = ["sincos", "MAX_ARGUMENT"]

#: Largest |x| for which :func:`sincos` is used: n·(33-bit part of π/2) is exact for
#: |n| < 2^20, i.e. |x| < 1.6e6.
MAX_ARGUMENT = 1.0e6

_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00       # first 33 bits of π/2
_PIO2_1T = 6.07710050650619224932e-11      # π/2 − _PIO2_1
_PIO2_2 = 6.07710050630396597660e-11       # second 33 bits
_PIO2_2T = 2.02226624879595063154e-21      # π/2 − (_PIO2_1 + _PIO2_2)
_ROUND = 6755399441055744.0                # 1.5·2^52: x + _ROUND − _ROUND rounds to integer

_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(cache=True)
def sincos(x):
    """(sin x, cos x) of a float x, |x| ≤ :data:`MAX_ARGUMENT` (module docstring)."""
    fn = (x * _INV_PIO2 + _ROUND) - _ROUND
    r = x - fn * _PIO2_1
    # second step (e_rem_pio2.c): 33 more bits of π/2, the rounding of r − w carried along
    t = r
    w = fn * _PIO2_2
    r = t - w
    w = fn * _PIO2_2T - ((t - r) - w)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    v = z * y0
    rs = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    sn = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * _S1)
    rc = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    wc = 1.0 - hz
    cs = wc + (((1.0 - wc) - hz) + (z * rc - y0 * y1))
    q = fn - 4.0 * ((fn * 0.25 + _ROUND) - _ROUND)   # n mod 4 in −2..2 (rounded quotient)
    q = q + 4.0 if q < 0.0 else q                    # 0..3
    swap = (q == 1.0) | (q == 3.0)
    s_out = cs if swap else sn
    c_out = sn if swap else cs
    sign_s = -1.0 if (q == 2.0) | (q == 3.0) else 1.0
    sign_c = -1.0 if (q == 1.0) | (q == 2.0) else 1.0
    return sign_s * s_out, sign_c * c_out
