"""Source influence of the diaphragm elements of the mean-plane BEM (eq. 13 with the exact K1).

A diaphragm (:mod:`.diaphragms`) is meshed in columns of constant X, so its elements have a
fore side X = x1 and an aft side X = x2 > x1 (:class:`~.diaphragms.ColumnPanelSet`); the
integration is that of :mod:`.source_influence` (u = X* − X, Y − Y* = u sin θ, pieces split
where the cone crosses an edge, cosine-graded Gauss in u, Gauss in θ) with the cross-section
at X = x* − u taken between the element's lower and upper edges. PG metres, ``kappa`` =
M ω/(β U) (1/m).
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from solver_core.aero.bem.mean_plane.diaphragms import ColumnPanelSet
from solver_core.aero.bem.mean_plane.source_influence import DEFAULT_N_THETA, DEFAULT_N_U, gauss_rule
from solver_core.numba_cache import njit

__all__ = ["column_source_influence_matrix"]


@njit(cache=True)
def _column_element_source(xs, ys, x1, x2, ylo1, yhi1, ylo2, yhi2, kappa, mach, tu, wu, tt, wt,
                           res):
    """P1_k (4,) of one constant-X-sided element at (xs, ys) with the exact K1; False if outside."""
    res[:] = 0.0
    if xs <= x1:
        return False
    hx = x2 - x1
    bp = np.empty(8)
    n = 0
    bp[n] = xs - x2
    n += 1
    # The cone X* − X = ±(Y − Y*) against the lower and upper edges Y = y_a + (y_b − y_a) r.
    for ya, yb in ((ylo1, ylo2), (yhi1, yhi2)):
        for sign in (1.0, -1.0):
            den = hx + sign * (yb - ya)
            if abs(den) > 1e-300:
                r = (xs - x1 - sign * (ya - ys)) / den
                if 0.0 < r < 1.0:
                    bp[n] = xs - (x1 + hx * r)
                    n += 1
    u_lo = max(0.0, xs - x2)
    u_hi = xs - x1
    pts = np.sort(bp[:n])
    edges = np.empty(n + 2)
    m = 0
    edges[m] = u_lo
    m += 1
    for q in range(n):
        if u_lo < pts[q] < u_hi and pts[q] - edges[m - 1] > 1e-14 * (1.0 + u_hi):
            edges[m] = pts[q]
            m += 1
    edges[m] = u_hi
    m += 1
    found = False
    for piece in range(m - 1):
        a = edges[piece]
        b = edges[piece + 1]
        if b - a <= 0.0:
            continue
        for iu in range(tu.shape[0]):
            tau = tu[iu]
            u = a + 0.5 * (b - a) * (1.0 - math.cos(math.pi * tau))
            du = 0.5 * (b - a) * math.pi * math.sin(math.pi * tau) * wu[iu]
            if u <= 0.0:
                continue
            s = min(1.0, max(0.0, (xs - u - x1) / hx))
            y_lo = ylo1 + s * (ylo2 - ylo1)
            y_hi = yhi1 + s * (yhi2 - yhi1)
            lo = max(y_lo, ys - u)
            hi = min(y_hi, ys + u)
            if hi <= lo:
                continue
            found = True
            th_lo = math.asin(max(-1.0, min(1.0, (lo - ys) / u)))
            th_hi = math.asin(max(-1.0, min(1.0, (hi - ys) / u)))
            dth = th_hi - th_lo
            phase = complex(math.cos(kappa * mach * u), -math.sin(kappa * mach * u)) * du * dth
            height = y_hi - y_lo
            s0 = 0.0
            s1 = 0.0
            for it in range(tt.shape[0]):
                th = th_lo + dth * tt[it]
                yq = ys + u * math.sin(th)
                t = 0.5 if height <= 0.0 else min(1.0, max(0.0, (yq - y_lo) / height))
                kern = 2.0 * math.cos(kappa * u * math.cos(th)) * wt[it]
                s0 += (1.0 - t) * kern
                s1 += t * kern
            res[0] += phase * (1.0 - s) * s0
            res[1] += phase * s * s0
            res[2] += phase * s * s1
            res[3] += phase * (1.0 - s) * s1
    return found


@njit(cache=True, parallel=True)
def _column_kernel(col_x, col_y, x1, x2, ylo1, yhi1, ylo2, yhi2, nodes, kappa, mach,
                   tu, wu, tt, wt, out):
    for i in prange(col_x.shape[0]):
        res = np.zeros(4, dtype=np.complex128)
        for e in range(x1.shape[0]):
            if _column_element_source(col_x[i], col_y[i], x1[e], x2[e], ylo1[e], yhi1[e], ylo2[e],
                                      yhi2[e], kappa, mach, tu, wu, tt, wt, res):
                for k in range(4):
                    out[i, nodes[e, k]] += res[k]
    return 0


def column_source_influence_matrix(col_x, col_y, panels: ColumnPanelSet, n_nodes: int,
                                   kappa: float, mach: float, *, mirror: bool = True,
                                   n_u: int = DEFAULT_N_U, n_theta: int = DEFAULT_N_THETA):
    """As :func:`source_influence_matrix` (exact K1) for constant-X-sided elements."""
    col_x = np.ascontiguousarray(col_x, float)
    col_y = np.ascontiguousarray(col_y, float)
    tu, wu = gauss_rule(n_u)
    tt, wt = gauss_rule(n_theta)
    out = np.zeros((col_x.size, int(n_nodes)), complex)
    for ys in ((col_y, -col_y) if mirror else (col_y,)):
        _column_kernel(col_x, np.ascontiguousarray(ys), panels.x1, panels.x2, panels.ylo1,
                       panels.yhi1, panels.ylo2, panels.yhi2, panels.nodes, float(kappa),
                       float(mach), tu, wu, tt, wt, out)
    return out
