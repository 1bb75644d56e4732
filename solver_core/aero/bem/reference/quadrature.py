"""Quadrature rules for the supersonic element integrals (plain NumPy reference path).

Every element integral is computed as an iterated integral along the straight lines
ξ2 = const of the bilinear element (see :mod:`solver_core.aero.bem.reference.element_integrals`).
On such a line the hyperbolic distance squared R'² = Q(t) is a quadratic in t = ξ1,

    Q(t) = A t² + 2 B t + C,

and the inner integrals are of the two kinds

    ∫ h(t) Q(t)^(-1/2) dt            (source; weakly singular where Q has a simple root)
    FP ∫ h(t) Q(t)^(-3/2) dt         (doublet; Hadamard finite part at a simple root)

with h smooth. At an interval end that is a root r of Q, or close to one, the
substitution t = r ± u² (a change of variables that removes the inverse square root,
the role the paper gives to Telles' transformation) makes the source integrand
analytic in u, and the finite part becomes, with G(u) = h(t) q(t)^(-3/2),
Q = (t − r)·q(t) (eq. 14 finite part)::

    FP ∫ h Q^(-3/2) dt = 2 ∫_{u0}^{U} (G(u) − G(0)) / u² du + 2 G(0) (1/u0 − 1/U)

(the last bracket is −1/U when the root is the interval end, u0 = 0). The exponent
−3/2 is not an integer, so this finite part is the analytic continuation in the exponent,
which does not depend on the parametrisation and equals the derivative of the convergent
source integral with respect to the collocation point (METHOD.md §3).

A line rule is returned as nodes t with two weight vectors W1, W3 such that
``∫ h Q^(-1/2) ≈ Σ W1 h(t)`` and ``FP ∫ h Q^(-3/2) ≈ Σ W3 h(t)``: the factor Q^(-m/2) is
absorbed in the weights, h is evaluated by the caller.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = [
    "gauss_legendre",
    "quadratic_roots",
    "line_rule",
    "outer_rule",
    "real_breakpoints",
]

#: An interval end within this many interval lengths of a root is treated with the
#: root-centred substitution (beyond it plain Gauss–Legendre converges like 5.8^(-2n)).
NEAR_ROOT_RATIO = 1.0


@lru_cache(maxsize=64)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1], shape (n,) each (read-only)."""
    x, w = np.polynomial.legendre.leggauss(int(n))
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def quadratic_roots(A: float, B: float, C: float) -> list[float]:
    """Real roots of A t² + 2 B t + C, sorted (a double root listed twice).

    Degenerate leading coefficient (a line along a Mach line: A = 0) gives the single
    root of the linear equation; an identically zero quadratic gives no roots.
    """
    scale = max(abs(A), abs(B), abs(C))
    if scale == 0.0:
        return []
    if abs(A) <= 1e-14 * scale:
        if abs(B) <= 1e-14 * scale:
            return []
        return [-C / (2.0 * B)]
    disc = B * B - A * C
    if disc < 0.0:
        if disc > -1e-15 * scale * scale:
            return [-B / A, -B / A]
        return []
    sq = np.sqrt(disc)
    qq = -(B + np.copysign(sq, B))
    if qq == 0.0:
        return [0.0, 0.0]
    r1, r2 = qq / A, C / qq
    return sorted([float(r1), float(r2)])


def _substituted_piece(A, B, r, a, b, from_below, n, roots=()):
    """Nodes and W1, W3 for [a, b] with t = r + u² (root r ≤ a) or t = r − u² (r ≥ b).

    When the other root of Q lies just beyond r (gap ≪ b − a: the line passes close to
    the cone apex), q varies on the scale √gap in u and the u-interval is graded
    geometrically towards its start down to that scale.
    """
    x, w = gauss_legendre(n)
    slope = 2.0 * (A * r + B)          # Q'(r) / 1: Q = (t − r)·(A (t − r) + slope)
    if from_below:
        u0, U = np.sqrt(max(a - r, 0.0)), np.sqrt(b - r)
    else:
        u0, U = np.sqrt(max(r - b, 0.0)), np.sqrt(r - a)
    gaps = [abs(r - o) for o in roots if (o < r if from_below else o > r)]
    gap = min(gaps) if gaps else np.inf
    if np.sqrt(gap) < 0.5 * (U - u0):
        u, om = _graded(u0, U, True, 0.25 * np.sqrt(gap), x, w)
    else:
        u = u0 + (U - u0) * x
        om = (U - u0) * w
    if from_below:
        t = r + u * u
        q = A * u * u + slope
        q_r = slope
    else:
        t = r - u * u
        q = A * u * u - slope
        q_r = -slope
    # q > 0 on the inside side of the root; tiny negative values are round-off.
    q = np.maximum(q, 1e-300)
    W1 = 2.0 * om / np.sqrt(q)
    W3 = 2.0 * om / (q * np.sqrt(q) * u * u)
    tail = -2.0 / U + (2.0 / u0 if u0 > 0.0 else 0.0)
    c3 = (tail - np.sum(2.0 * om / (u * u))) / (q_r * np.sqrt(q_r)) if q_r > 0.0 else 0.0
    t_all = np.append(t, r)
    W1_all = np.append(W1, 0.0)
    W3_all = np.append(W3, c3)
    return t_all, W1_all, W3_all


def _plain_piece(Qf, a, b, n):
    x, w = gauss_legendre(n)
    t = a + (b - a) * x
    om = (b - a) * w
    Q = Qf(t)
    Q = np.maximum(Q, 1e-300)
    return t, om / np.sqrt(Q), om / (Q * np.sqrt(Q))


def line_rule(A, B, C, rx0, rx1, n, lo=-1.0, hi=1.0, extra_cuts=(), keep=None, Qc=None):
    """Rule for the part of the line t ∈ [lo, hi] inside the Mach fore-cone.

    ``Q(t) = A t² + 2B t + C`` is R'² along the line and ``R_X(t) = rx0 + rx1 t`` the
    streamwise offset X − X* (the fore-cone is Q > 0 and R_X < 0). ``n`` Gauss points per
    piece. ``extra_cuts`` and ``keep(t) -> bool`` restrict the line further to a
    sub-region whose boundary is regular for the integrand (used by the error study).
    ``Qc`` = Q(t_c) at the parabola's vertex t_c = −B/A, computed by the caller from the
    point itself: near the cone apex the coefficient form loses the small roots' accuracy
    (C − B²/A cancels), the vertex form Q = A (t − t_c)² + Qc does not.
    Returns (t, W1, W3) as described in the module docstring; empty arrays when the
    line misses the cone.
    """
    if Qc is not None and A != 0.0:
        tc = -B / A
        B = -A * tc
        h2 = -Qc / A
        roots = [] if h2 < 0.0 else sorted([tc - np.sqrt(h2), tc + np.sqrt(h2)])

        def Qf(t):
            return A * (t - tc) ** 2 + Qc
    else:
        roots = quadratic_roots(A, B, C)

        def Qf(t):
            return (A * t + 2.0 * B) * t + C
    cuts = sorted([lo] + [r for r in roots if lo < r < hi]
                  + [c for c in extra_cuts if lo < c < hi] + [hi])
    ts, w1s, w3s = [], [], []
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b <= a:
            continue
        m = 0.5 * (a + b)
        if not (Qf(m) > 0.0 and rx0 + rx1 * m < 0.0):
            continue
        if keep is not None and not keep(m):
            continue
        L = b - a
        below = [r for r in roots if r <= a]
        above = [r for r in roots if r >= b]
        r_lo = max(below) if below and a - max(below) <= NEAR_ROOT_RATIO * L else None
        r_hi = min(above) if above and min(above) - b <= NEAR_ROOT_RATIO * L else None
        if r_lo is not None and r_hi is not None:
            pieces = [_substituted_piece(A, B, r_lo, a, m, True, n, roots),
                      _substituted_piece(A, B, r_hi, m, b, False, n, roots)]
        elif r_lo is not None:
            pieces = [_substituted_piece(A, B, r_lo, a, b, True, n, roots)]
        elif r_hi is not None:
            pieces = [_substituted_piece(A, B, r_hi, a, b, False, n, roots)]
        else:
            pieces = [_plain_piece(Qf, a, b, n)]
        for t, W1, W3 in pieces:
            ts.append(t)
            w1s.append(W1)
            w3s.append(W3)
    if not ts:
        empty = np.empty(0)
        return empty, empty, empty
    return np.concatenate(ts), np.concatenate(w1s), np.concatenate(w3s)


def real_breakpoints(polys) -> list[float]:
    """Real roots (any location) of the polynomials ``polys`` (highest power first)."""
    out = []
    for p in polys:
        p = np.trim_zeros(np.asarray(p, dtype=float), "f")
        if p.size < 2 or not np.any(p):
            continue
        scale = np.max(np.abs(p))
        if abs(p[0]) <= 1e-13 * scale:
            p = p[1:]
            p = np.trim_zeros(p, "f")
            if p.size < 2:
                continue
        for z in np.roots(p):
            if abs(z.imag) <= 1e-9 * (1.0 + abs(z.real)):
                out.append(float(z.real))
    return sorted(out)


#: Ratio of the geometric grading towards an apex line and its depth (relative to the piece).
GRADING_RATIO = 0.15
GRADING_DEPTH = 1e-13


def _graded(a, b, toward_a, depth, x, w):
    """Composite Gauss on [a, b] geometrically graded towards one end down to ``depth``."""
    L = b - a
    edges = [1.0]
    while edges[-1] * GRADING_RATIO * L > depth and len(edges) < 40:
        edges.append(edges[-1] * GRADING_RATIO)
    edges.append(0.0)
    vs, ws = [], []
    for e_hi, e_lo in zip(edges[:-1], edges[1:]):
        h = (e_hi - e_lo) * L
        if toward_a:
            vs.append(a + e_lo * L + h * x)
        else:
            vs.append(b - e_hi * L + h * x)
        ws.append(h * w)
    return np.concatenate(vs), np.concatenate(ws)


def outer_rule(breakpoints, n, lo=-1.0, hi=1.0, apex_lines=()):
    """Nodes and weights on [lo, hi] for an integrand with algebraic singularities.

    The integrand (the inner line integral as a function of ξ2) behaves like
    analytic + analytic·|v − v_b|^(±1/2) at each breakpoint v_b (edge crossings of the
    cone, tangencies of the cone curve with the lines). [lo, hi] is split at the
    breakpoints inside it; each piece end within one piece length of a breakpoint gets
    the substitution v = v_b ± u², which makes both behaviours analytic in u.
    ``apex_lines`` = (v, d) pairs: lines ξ2 = v passing at (complex) distance d from the
    cone apex; there the integrand has a logarithmic (or stronger, integrable) peak, and
    the pieces next to it are graded geometrically down to the scale d.
    """
    apex_real = [v for v, d in apex_lines]
    inner = sorted(set(b for b in list(breakpoints) + apex_real if lo < b < hi))
    cuts = [lo] + inner + [hi]
    x, w = gauss_legendre(n)
    vs, ws = [], []
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a <= 1e-15:
            continue
        L = b - a
        near_apex = [(v, d) for v, d in apex_lines
                     if (v <= a + 1e-15 * L or v >= b - 1e-15 * L)
                     and min(abs(v - a), abs(v - b)) + d <= NEAR_ROOT_RATIO * L]
        if near_apex:
            # grade towards the nearest apex line; depth = its distance from the piece
            v0, d0 = min(near_apex, key=lambda p: min(abs(p[0] - a), abs(p[0] - b)) + p[1])
            toward_a = abs(v0 - a) <= abs(v0 - b)
            depth = max(min(abs(v0 - a), abs(v0 - b)) + d0, GRADING_DEPTH * L) * 0.5
            gv, gw = _graded(a, b, toward_a, depth, x, w)
            vs.append(gv)
            ws.append(gw)
            continue
        below = [p for p in breakpoints if p <= a + 1e-15 * L]
        above = [p for p in breakpoints if p >= b - 1e-15 * L]
        r_lo = max(below) if below and a - max(below) <= NEAR_ROOT_RATIO * L else None
        r_hi = min(above) if above and min(above) - b <= NEAR_ROOT_RATIO * L else None
        segs = []
        if r_lo is not None and r_hi is not None:
            m = 0.5 * (a + b)
            segs = [(a, m, r_lo, True), (m, b, r_hi, False)]
        elif r_lo is not None:
            segs = [(a, b, r_lo, True)]
        elif r_hi is not None:
            segs = [(a, b, r_hi, False)]
        else:
            vs.append(a + L * x)
            ws.append(L * w)
        for sa, sb, r, from_below in segs:
            if from_below:
                u0, U = np.sqrt(max(sa - r, 0.0)), np.sqrt(sb - r)
                u = u0 + (U - u0) * x
                vs.append(r + u * u)
            else:
                u0, U = np.sqrt(max(r - sb, 0.0)), np.sqrt(r - sa)
                u = u0 + (U - u0) * x
                vs.append(r - u * u)
            ws.append(2.0 * u * (U - u0) * w)
    return np.concatenate(vs), np.concatenate(ws)
