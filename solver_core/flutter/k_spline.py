"""The k-splines of one Mach slice evaluated inside the compiled p-k kernels.

:class:`solver_core.tables.MachSlice` holds Q^R(k) and Q^I(k)/k at one Mach number as
piecewise cubics on the table's k grid, coefficients ``c_re``, ``c_im`` (4, n_k − 1, n, n)
in powers of t = k − k_i (highest first). These are its Numba twins (``MachSlice.parts`` is
the numpy one): a k outside the grid is evaluated on the end interval (the callers check k
against the table first).
"""
from __future__ import annotations

import numpy as np

from solver_core.numba_cache import njit

__all__ = ["spline_eval", "spline_values_into"]


@njit(cache=True)
def spline_eval(k_grid, c_re, c_im, k):
    """(Q^R(k), Q^I(k)/k, dQ^R/dk, d(Q^I/k)/dk), each (n, n); k must lie in the grid."""
    n_int = k_grid.size - 1
    i = np.searchsorted(k_grid, k) - 1
    if i < 0:
        i = 0
    if i > n_int - 1:
        i = n_int - 1
    t = k - k_grid[i]
    re = ((c_re[0, i] * t + c_re[1, i]) * t + c_re[2, i]) * t + c_re[3, i]
    im = ((c_im[0, i] * t + c_im[1, i]) * t + c_im[2, i]) * t + c_im[3, i]
    dre = (3.0 * c_re[0, i] * t + 2.0 * c_re[1, i]) * t + c_re[2, i]
    dim = (3.0 * c_im[0, i] * t + 2.0 * c_im[1, i]) * t + c_im[2, i]
    return re, im, dre, dim


@njit(cache=True)
def spline_values_into(k_grid, c_re, c_im, k, out_re, out_im):
    """Q^R(k) and Q^I(k)/k into preallocated (n, n) arrays (the hot-loop form of spline_eval)."""
    n_int = k_grid.size - 1
    i = np.searchsorted(k_grid, k) - 1
    if i < 0:
        i = 0
    if i > n_int - 1:
        i = n_int - 1
    t = k - k_grid[i]
    n = out_re.shape[0]
    for a in range(n):
        for b in range(n):
            out_re[a, b] = ((c_re[0, i, a, b] * t + c_re[1, i, a, b]) * t + c_re[2, i, a, b]) * t \
                + c_re[3, i, a, b]
            out_im[a, b] = ((c_im[0, i, a, b] * t + c_im[1, i, a, b]) * t + c_im[2, i, a, b]) * t \
                + c_im[3, i, a, b]
