"""Source influence coefficients of the mean-surface BEM (eqs. 9, 10, 13; Prandtl–Glauert plane).

On the mean plane Z = 0 of a thin wing the doublet kernel ∂/∂N'(H/R') vanishes (R·N = 0), so
eq. 9 with E = ½ reduces, for a collocation point on the plane, to

    π Φ(X*) = − Σ_j ∫_Σj K1(S, R') Ψ' H/R' dΣ_j,           K1 = 2 cosh(S R') e^{−S M (X* − X)}   (eq. 10)

(the two retarded exponentials of eq. 7 with Θ± = M(X* − X) ± R'). With Ψ' bilinear over a
quadrilateral element, Ψ' = Σ_k f_k Ψ'_k, the influence of corner k on point i is

    P1_ik = ∫_Σj f_k K1 H/R' dΣ                                                         (eq. 13)

evaluated here without any singularity: in the coordinates u = X* − X > 0, Y − Y* = u sin θ,
dX dY / R' = du dθ, so the integrand is the bounded, smooth f_k K1 and the part of the element
inside the fore-cone is the θ-interval [arcsin(max(−1, (Y_lo − Y*)/u)), arcsin(min(1, (Y_hi − Y*)/u))]
of each cross-section. The u-axis is split where a corner or the cone/edge intersection lies
(kinks of the θ-limits) and each piece is integrated by Gauss–Legendre in a cosine-graded
variable that smooths the square-root behaviour of arcsin at the cone.

Elements: convex quadrilaterals with two sides of constant Y (the planform grid lines),
described by Y1 < Y2 and the fore/aft X at each side; corners in the local order
(−1,−1) = (Xf1, Y1), (+1,−1) = (Xa1, Y1), (+1,+1) = (Xa2, Y2), (−1,+1) = (Xf2, Y2), ξ chordwise.
Elements wholly outside the fore-cone are rejected by a corner/ridge test and never integrated.

Lengths are in PG metres (X = x/β, Y = y, l = 1 m); ``kappa`` = M ω /(β U) (1/m) so that
S R' = i κ R'. :func:`source_influence_matrix` is the Numba kernel; :func:`element_source_reference`
the plain Python path for one element (same formulas), kept for the tests.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from solver_core.aero.bem.common.panels import PanelSet
from solver_core.numba_cache import njit

__all__ = ["source_influence_matrix", "element_source_reference", "gauss_rule",
           "DEFAULT_N_U", "DEFAULT_N_THETA"]

#: Gauss points per u-piece and per θ-interval (checked against adaptive quadrature in the tests).
DEFAULT_N_U = 6
DEFAULT_N_THETA = 6
#: Far-field switch (corner depth inside the cone / element size) and its Gauss order.
DEFAULT_FAR_FACTOR = 1.0
DEFAULT_N_FAR = 4


def gauss_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1]."""
    t, w = np.polynomial.legendre.leggauss(int(n))
    return 0.5 * (t + 1.0), 0.5 * w



@njit(cache=True)
def _edge_cone_u(xs, ys, x_a, y_a, x_b, y_b, out, n):
    """Append to ``out`` the u = X* − X where the edge (a → b) meets the cone X* − X = |Y − Y*|."""
    dy = y_b - y_a
    dx = x_b - x_a
    for sign in (1.0, -1.0):
        # X* − (x_a + dx·r) = sign·(y_a + dy·r − Y*)  →  r
        den = dx + sign * dy
        if abs(den) < 1e-300:
            continue
        r = (xs - x_a - sign * (y_a - ys)) / den
        if 0.0 < r < 1.0:
            out[n] = xs - (x_a + dx * r)
            n += 1
    return n


@njit(cache=True)
def _element_source(xs, ys, y1, y2, xf1, xa1, xf2, xa2, kappa, mach, tu, wu, tt, wt, res,
                    constant_kernel, far_factor, tf, wf):
    """Fill ``res`` (4,) complex with P1_k of one element at point (xs, ys); False if outside the cone.

    ``constant_kernel``: K1 frozen at the element centroid (the paper's eq. 12), else exact.
    ``far_factor`` > 0: elements whose corners all lie deeper than far_factor × their size
    inside the cone use the tensor Gauss rule ``tf``, ``wf`` (on [0, 1]) instead.
    """
    res[:] = 0.0
    # Quick rejection: max of X* − X − |Y − Y*| over the quad is at a corner or where Y = Y*.
    best = max(xs - xf1 - abs(y1 - ys), xs - xf2 - abs(y2 - ys))
    if y1 < ys < y2:
        r = (ys - y1) / (y2 - y1)
        best = max(best, xs - (xf1 + r * (xf2 - xf1)))
    if best <= 0.0:
        return False
    hy = y2 - y1
    # Far field: every corner well inside the cone (the hyperbolic distance X* − X − |Y − Y*|
    # is concave, so its minimum over the quad is at a corner); 1/R' is smooth there and a
    # tensor Gauss rule in the element's own coordinates is enough.
    near = min(min(xs - xf1 - abs(y1 - ys), xs - xa1 - abs(y1 - ys)),
               min(xs - xf2 - abs(y2 - ys), xs - xa2 - abs(y2 - ys)))
    size = max(hy, max(xa1 - xf1, xa2 - xf2))
    if far_factor > 0.0 and near > far_factor * size:
        for ia in range(tf.shape[0]):
            t = tf[ia]
            x_f = xf1 + t * (xf2 - xf1)
            width = (xa1 + t * (xa2 - xa1)) - x_f
            yq = y1 + t * hy
            for ib in range(tf.shape[0]):
                s = tf[ib]
                xq = x_f + s * width
                u = xs - xq
                rr = math.sqrt(u * u - (yq - ys) ** 2)
                w = wf[ia] * wf[ib] * width * hy / rr
                if constant_kernel or kappa == 0.0:
                    kern = 2.0 * w + 0.0j
                else:
                    kern = 2.0 * math.cos(kappa * rr) * w * complex(math.cos(kappa * mach * u),
                                                                   -math.sin(kappa * mach * u))
                res[0] += (1.0 - s) * (1.0 - t) * kern
                res[1] += s * (1.0 - t) * kern
                res[2] += s * t * kern
                res[3] += (1.0 - s) * t * kern
        if constant_kernel:
            uc = xs - 0.25 * (xf1 + xa1 + xf2 + xa2)
            rc = math.sqrt(max(0.0, uc * uc - (0.5 * (y1 + y2) - ys) ** 2))
            cf = math.cos(kappa * rc) * complex(math.cos(kappa * mach * uc),
                                                -math.sin(kappa * mach * uc))
            for k in range(4):
                res[k] *= cf
        return True
    mf = (xf2 - xf1) / hy
    ma = (xa2 - xa1) / hy
    bp = np.empty(12)
    n = 0
    for xc in (xf1, xa1, xf2, xa2):
        bp[n] = xs - xc
        n += 1
    bp[n] = abs(y1 - ys)
    n += 1
    bp[n] = abs(y2 - ys)
    n += 1
    n = _edge_cone_u(xs, ys, xf1, y1, xf2, y2, bp, n)
    n = _edge_cone_u(xs, ys, xa1, y1, xa2, y2, bp, n)
    u_lo = max(0.0, xs - max(max(xa1, xa2), max(xf1, xf2)))
    u_hi = xs - min(xf1, xf2)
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
    acc = np.zeros(4, dtype=np.complex128)
    k_eff = kappa
    const_factor = 1.0 + 0.0j
    if constant_kernel:
        uc = xs - 0.25 * (xf1 + xa1 + xf2 + xa2)
        rc = math.sqrt(max(0.0, uc * uc - (0.5 * (y1 + y2) - ys) ** 2))
        const_factor = math.cos(kappa * rc) * complex(math.cos(kappa * mach * uc),
                                                      -math.sin(kappa * mach * uc))
        k_eff = 0.0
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
            x = xs - u
            # Y-range of the element on the line X = x: y1 ≤ Y ≤ y2, fore edge ≤ x ≤ aft edge.
            lo = y1
            hi = y2
            if mf > 0.0:
                hi = min(hi, y1 + (x - xf1) / mf)
            elif mf < 0.0:
                lo = max(lo, y1 + (x - xf1) / mf)
            elif x < xf1:
                continue
            if ma > 0.0:
                lo = max(lo, y1 + (x - xa1) / ma)
            elif ma < 0.0:
                hi = min(hi, y1 + (x - xa1) / ma)
            elif x > xa1:
                continue
            lo = max(lo, ys - u)
            hi = min(hi, ys + u)
            if hi <= lo:
                continue
            th_lo = math.asin(max(-1.0, min(1.0, (lo - ys) / u)))
            th_hi = math.asin(max(-1.0, min(1.0, (hi - ys) / u)))
            dth = th_hi - th_lo
            phase = complex(math.cos(k_eff * mach * u), -math.sin(k_eff * mach * u)) * du * dth
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            s3 = 0.0
            for it in range(tt.shape[0]):
                th = th_lo + dth * tt[it]
                yq = ys + u * math.sin(th)
                t = min(1.0, max(0.0, (yq - y1) / hy))
                x_f = xf1 + t * (xf2 - xf1)
                x_a = xa1 + t * (xa2 - xa1)
                width = x_a - x_f
                s = 0.5 if width <= 0.0 else min(1.0, max(0.0, (x - x_f) / width))
                kern = 2.0 * math.cos(k_eff * u * math.cos(th)) * wt[it]
                s0 += (1.0 - s) * (1.0 - t) * kern
                s1 += s * (1.0 - t) * kern
                s2 += s * t * kern
                s3 += (1.0 - s) * t * kern
            acc[0] += phase * s0
            acc[1] += phase * s1
            acc[2] += phase * s2
            acc[3] += phase * s3
    for k in range(4):
        res[k] = acc[k] * const_factor
    return True


@njit(cache=True, parallel=True)
def _influence_kernel(col_x, col_y, y1, y2, xf1, xa1, xf2, xa2, nodes, n_nodes, kappa, mach,
                      tu, wu, tt, wt, corner_strength, constant_kernel, far_factor, tf, wf,
                      out, rhs):
    n_col = col_x.shape[0]
    n_el = y1.shape[0]
    for i in prange(n_col):
        res = np.zeros(4, dtype=np.complex128)
        acc = 0.0 + 0.0j
        for e in range(n_el):
            if _element_source(col_x[i], col_y[i], y1[e], y2[e], xf1[e], xa1[e], xf2[e], xa2[e],
                               kappa, mach, tu, wu, tt, wt, res, constant_kernel, far_factor,
                               tf, wf):
                for k in range(4):
                    out[i, nodes[e, k]] += res[k]
                    acc += res[k] * corner_strength[e, k]
        rhs[i] += acc
    return 0


def source_influence_matrix(col_x, col_y, panels: PanelSet, n_nodes: int, kappa: float, mach: float,
                            *, corner_strength=None, mirror: bool = True, kernel: str = "exact",
                            n_u: int = DEFAULT_N_U, n_theta: int = DEFAULT_N_THETA,
                            far_factor: float = DEFAULT_FAR_FACTOR, n_far: int = DEFAULT_N_FAR):
    """Nodal source influence matrix G (n_col, n_nodes) complex and, optionally, G_e·q.

    G[i, n] = Σ_elements Σ_corners→n P1 (eq. 13 with the kernel K1 of eq. 10) at collocation
    point i (PG coordinates ``col_x``, ``col_y``, shape (n_col,), m). With ``mirror`` the image
    wing y → −y (symmetric flow about the root plane) is added by reflecting the points.
    ``corner_strength`` (n_el, 4) complex, a source strength given per element corner (e.g. a
    thickness slope that jumps at a ridge), returns also r_i = Σ_e Σ_k P1_eik q_ek (n_col,).
    Returns (G, r) with r zeros if no strength is given. ``kernel`` "exact" integrates K1
    with the element; "constant" freezes it at the element centroid (eq. 12).
    """
    col_x = np.ascontiguousarray(col_x, float)
    col_y = np.ascontiguousarray(col_y, float)
    tu, wu = gauss_rule(n_u)
    tt, wt = gauss_rule(n_theta)
    tf, wf = gauss_rule(n_far)
    n_el = len(panels)
    q = (np.zeros((n_el, 4), complex) if corner_strength is None
         else np.ascontiguousarray(corner_strength, complex))
    out = np.zeros((col_x.size, int(n_nodes)), complex)
    rhs = np.zeros(col_x.size, complex)
    images = (col_y, -col_y) if mirror else (col_y,)
    for ys in images:
        _influence_kernel(col_x, np.ascontiguousarray(ys), panels.y1, panels.y2, panels.xf1,
                          panels.xa1, panels.xf2, panels.xa2, panels.nodes, int(n_nodes),
                          float(kappa), float(mach), tu, wu, tt, wt, q, kernel == "constant",
                          float(far_factor), tf, wf, out, rhs)
    return out, rhs


def element_source_reference(xs: float, ys: float, element, kappa: float, mach: float,
                             n_u: int = DEFAULT_N_U, n_theta: int = DEFAULT_N_THETA) -> np.ndarray:
    """Plain-Python P1_k (4,) complex of one element (y1, y2, xf1, xa1, xf2, xa2) at (xs, ys).

    The same quadrature as the Numba kernel, written for reading and for the kernel test.
    """
    y1, y2, xf1, xa1, xf2, xa2 = (float(v) for v in element)
    out = np.zeros(4, complex)
    corners = [(xf1, y1), (xa1, y1), (xa2, y2), (xf2, y2)]
    if max(xs - x - abs(y - ys) for x, y in corners) <= 0.0 and not (
            y1 < ys < y2 and xs > xf1 + (ys - y1) / (y2 - y1) * (xf2 - xf1)):
        return out
    breaks = [xs - x for x, _ in corners] + [abs(y1 - ys), abs(y2 - ys)]
    for (xa_, ya_), (xb_, yb_) in (((xf1, y1), (xf2, y2)), ((xa1, y1), (xa2, y2))):
        for sign in (1.0, -1.0):
            den = (xb_ - xa_) + sign * (yb_ - ya_)
            if den != 0.0:
                r = (xs - xa_ - sign * (ya_ - ys)) / den
                if 0.0 < r < 1.0:
                    breaks.append(xs - (xa_ + (xb_ - xa_) * r))
    u_lo = max(0.0, xs - max(xf1, xf2, xa1, xa2))
    u_hi = xs - min(xf1, xf2)
    edges = [u_lo] + sorted(b for b in breaks if u_lo < b < u_hi) + [u_hi]
    tu, wu = gauss_rule(n_u)
    tt, wt = gauss_rule(n_theta)
    for a, b in zip(edges[:-1], edges[1:]):
        for tau, w_u in zip(tu, wu):
            u = a + 0.5 * (b - a) * (1.0 - math.cos(math.pi * tau))
            du = 0.5 * (b - a) * math.pi * math.sin(math.pi * tau) * w_u
            x = xs - u
            # Cross-section of the element at X = x, clipped by the cone |Y − Y*| < u.
            lo, hi = y1, y2
            for x0, x1, is_fore in ((xf1, xf2, True), (xa1, xa2, False)):
                slope = (x1 - x0) / (y2 - y1)
                if slope == 0.0:
                    if (is_fore and x < x0) or (not is_fore and x > x0):
                        lo, hi = 1.0, 0.0
                    continue
                y_cut = y1 + (x - x0) / slope
                if (slope > 0.0) == is_fore:
                    hi = min(hi, y_cut)
                else:
                    lo = max(lo, y_cut)
            lo, hi = max(lo, ys - u), min(hi, ys + u)
            if hi <= lo or u <= 0.0:
                continue
            th_lo = math.asin(max(-1.0, min(1.0, (lo - ys) / u)))
            th_hi = math.asin(max(-1.0, min(1.0, (hi - ys) / u)))
            for tq, w_t in zip(tt, wt):
                th = th_lo + (th_hi - th_lo) * tq
                y = ys + u * math.sin(th)
                t = min(1.0, max(0.0, (y - y1) / (y2 - y1)))
                x_f = xf1 + t * (xf2 - xf1)
                x_a = xa1 + t * (xa2 - xa1)
                s = 0.5 if x_a <= x_f else min(1.0, max(0.0, (x - x_f) / (x_a - x_f)))
                kern = (2.0 * math.cos(kappa * u * math.cos(th))
                        * complex(math.cos(kappa * mach * u), -math.sin(kappa * mach * u)))
                weight = kern * du * (th_hi - th_lo) * w_t
                out += weight * np.array([(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t])
    return out
