"""Batched element integrals for the assembly of eq. 18 (Numba kernel + reference path).

A benchmark helper, not part of the product: the Numba port of the reference element
integrals that bench_bem_element_integrals.py times against them (the direct BEM assembles
with its own planar-element kernel, solver_core/aero/bem/direct/element.py). Its agreement
with the reference path is tested by the suite (test_bench_influence_rows.py).

For collocation points X*_i and bilinear elements with nodal unknowns, eq. 9 reads

    4πE_i Φ_i = − Σ_j source[i, j] Ψ'_j + Σ_j doublet[i, j] Φ_j ,

where source[i, :] scatters each element's P1_k (eq. 13 with K1) to the element's node k
and doublet[i, :] scatters P2_k (eq. 14, complete conormal derivative). With nodal
unknowns Φ and Ψ' this is eq. 18, A Φ = B Ψ' with A = 4πE·I − doublet and
B = −source. Only elements with some part in the fore-cone of X*_i are integrated (a
bounding-ball test rejects the others).

The Numba kernel implements the same iterated rule as the reference
:func:`solver_core.aero.bem.reference.element_integrals.element_influence` (outer ξ2 pieces at the
cone/edge breakpoints with root substitutions, inner lines with root substitutions and
finite parts, tangency residues). The rare configurations it does not treat — lines
through or near the cone apex (the collocation point on or next to the element) and
exact edge tangencies — are flagged by the kernel and recomputed by the reference path.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.numba_cache import njit
from solver_core.errors import InputError
from solver_core.aero.bem.reference.element_integrals import check_element, element_influence
from solver_core.aero.bem.reference.quadrature import gauss_legendre

__all__ = ["InfluenceRows", "influence_matrix_rows", "element_influence_numba"]

_MAXB = 16          # breakpoints per element
_NEAR = 1.0         # NEAR_ROOT_RATIO of the reference path
_S1 = np.array([-1.0, 1.0, 1.0, -1.0])
_S2 = np.array([-1.0, -1.0, 1.0, 1.0])


@dataclass(frozen=True)
class InfluenceRows:
    """Scattered influence rows: ``source`` (p, n) of P1, ``doublet`` (p, n) of P2, complex;
    ``evaluated``/``fallback``: counts of element integrals done by the kernel / reference."""

    source: np.ndarray
    doublet: np.ndarray
    evaluated: int
    fallback: int


@njit(cache=True)
def _sd(a0, a1, a2, b0, b1, b2):
    return a0 * b0 - a1 * b1 - a2 * b2


@njit(cache=True)
def _qroots(A, B, C, out):
    """Real roots of A t² + 2Bt + C into out (sorted); returns their number."""
    scale = max(abs(A), abs(B), abs(C))
    if scale == 0.0:
        return 0
    if abs(A) <= 1e-14 * scale:
        if abs(B) <= 1e-14 * scale:
            return 0
        out[0] = -C / (2.0 * B)
        return 1
    disc = B * B - A * C
    if disc < 0.0:
        if disc > -1e-15 * scale * scale:
            out[0] = -B / A
            out[1] = -B / A
            return 2
        return 0
    sq = np.sqrt(disc)
    qq = -(B + np.copysign(sq, B))
    if qq == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        return 2
    r1 = qq / A
    r2 = C / qq
    out[0] = min(r1, r2)
    out[1] = max(r1, r2)
    return 2


@njit(cache=True)
def _unit_interval_cuts(points, n):
    """(cuts, count): −1, the first ``n`` of ``points`` that lie strictly inside (−1, 1) in
    their given order, then +1 — the ends of the pieces an integral over [−1, 1] is split
    into."""
    cuts = np.empty(n + 2)
    count = 1
    cuts[0] = -1.0
    for i in range(n):
        if -1.0 < points[i] < 1.0:
            cuts[count] = points[i]
            count += 1
    cuts[count] = 1.0
    return cuts, count + 1


@njit(cache=True)
def _node(t, v, w1, w3, P, D, c2, c12, S, mach, exact, acc):
    """Add one line node (weights w1 of Q^-1/2, w3 of Q^-3/2) to acc[0:4] (P1), acc[4:8] (P2)."""
    R0 = P[0] + D[0] * t
    R1 = P[1] + D[1] * t
    R2 = P[2] + D[2] * t
    b0 = c2[0] + c12[0] * t
    b1 = c2[1] + c12[1] * t
    b2 = c2[2] + c12[2] * t
    n0 = D[1] * b2 - D[2] * b1
    n1 = D[2] * b0 - D[0] * b2
    n2 = D[0] * b1 - D[1] * b0
    area = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    Rn = R0 * n0 + R1 * n1 + R2 * n2
    if exact:
        Q = R0 * R0 - R1 * R1 - R2 * R2
        r = np.sqrt(complex(Q))
        sr = S * r
        ch = np.cosh(sr)
        ph = np.exp(S * mach * R0)
        K1 = 2.0 * ch * ph
        K2 = (2.0 * ch - 2.0 * sr * np.sinh(sr)) * ph
        g1 = w1 * K1 * area
        g3 = w3 * K2 * Rn - S * mach * w1 * K1 * n0
    else:
        g1 = complex(w1 * area)
        g3 = complex(w3 * Rn)
    for k in range(4):
        f = (1.0 + _S1[k] * t) * (1.0 + _S2[k] * v) * 0.25
        acc[k] += f * g1
        acc[4 + k] += f * g3


@njit(cache=True)
def _subst_piece(A, B, r, a, b, below, roots, nr, xg, wg, v, wv, P, D, c2, c12, S, mach,
                 exact, acc):
    slope = 2.0 * (A * r + B)
    if below:
        u0 = np.sqrt(max(a - r, 0.0))
        U = np.sqrt(b - r)
        qr = slope
    else:
        u0 = np.sqrt(max(r - b, 0.0))
        U = np.sqrt(r - a)
        qr = -slope
    for i in range(nr):   # another root just beyond r: the apex is near (reference path)
        o = roots[i]
        if (o < r if below else o > r) and np.sqrt(abs(r - o)) < 0.5 * (U - u0):
            return False
    ssum = 0.0
    for i in range(xg.size):
        u = u0 + (U - u0) * xg[i]
        om = (U - u0) * wg[i]
        if below:
            t = r + u * u
            q = A * u * u + slope
        else:
            t = r - u * u
            q = A * u * u - slope
        q = max(q, 1e-300)
        _node(t, v, wv * 2.0 * om / np.sqrt(q), wv * 2.0 * om / (q * np.sqrt(q) * u * u),
              P, D, c2, c12, S, mach, exact, acc)
        ssum += 2.0 * om / (u * u)
    if qr > 0.0:
        tail = -2.0 / U
        if u0 > 0.0:
            tail += 2.0 / u0
        _node(r, v, 0.0, wv * (tail - ssum) / (qr * np.sqrt(qr)), P, D, c2, c12, S, mach,
              exact, acc)
    return True


@njit(cache=True)
def _line(v, wv, p0, c1, c2, c12, xg, wg, S, mach, exact, acc):
    P = p0 + c2 * v
    D = c1 + c12 * v
    A = _sd(D[0], D[1], D[2], D[0], D[1], D[2])
    B = _sd(P[0], P[1], P[2], D[0], D[1], D[2])
    C = _sd(P[0], P[1], P[2], P[0], P[1], P[2])
    roots = np.empty(2)
    nr = _qroots(A, B, C, roots)
    cuts, nc = _unit_interval_cuts(roots, nr)
    for j in range(nc - 1):
        a = cuts[j]
        b = cuts[j + 1]
        if b <= a:
            continue
        m = 0.5 * (a + b)
        if not ((A * m + 2.0 * B) * m + C > 0.0 and P[0] + D[0] * m < 0.0):
            continue
        L = b - a
        rlo = -np.inf
        rhi = np.inf
        for i in range(nr):
            if roots[i] <= a:
                rlo = max(rlo, roots[i])
            if roots[i] >= b:
                rhi = min(rhi, roots[i])
        use_lo = a - rlo <= _NEAR * L
        use_hi = rhi - b <= _NEAR * L
        ok = True
        if use_lo and use_hi:
            ok = _subst_piece(A, B, rlo, a, m, True, roots, nr, xg, wg, v, wv, P, D, c2, c12,
                              S, mach, exact, acc)
            ok = ok and _subst_piece(A, B, rhi, m, b, False, roots, nr, xg, wg, v, wv, P, D,
                                     c2, c12, S, mach, exact, acc)
        elif use_lo:
            ok = _subst_piece(A, B, rlo, a, b, True, roots, nr, xg, wg, v, wv, P, D, c2, c12,
                              S, mach, exact, acc)
        elif use_hi:
            ok = _subst_piece(A, B, rhi, a, b, False, roots, nr, xg, wg, v, wv, P, D, c2, c12,
                              S, mach, exact, acc)
        else:
            for i in range(xg.size):
                t = a + L * xg[i]
                om = L * wg[i]
                Q = max((A * t + 2.0 * B) * t + C, 1e-300)
                _node(t, v, wv * om / np.sqrt(Q), wv * om / (Q * np.sqrt(Q)), P, D, c2, c12,
                      S, mach, exact, acc)
        if not ok:
            return False
    return True


@njit(cache=True)
def _polymul2(a, b):
    out = np.zeros(5)
    for i in range(3):
        for j in range(3):
            out[i + j] += a[i] * b[j]
    return out


@njit(cache=True)
def _element(C, X, S, mach, exact, xg, wg, xo, wo, acc):
    """P1, P2 of one element into acc (8,) complex. Status: 0 outside, 1 done, 2 fallback."""
    c0 = (C[0] + C[1] + C[2] + C[3]) * 0.25
    c1 = (-C[0] + C[1] + C[2] - C[3]) * 0.25
    c2 = (-C[0] - C[1] + C[2] + C[3]) * 0.25
    c12 = (C[0] - C[1] + C[2] - C[3]) * 0.25
    p0 = c0 - X
    radius = np.sqrt((c1 ** 2).sum()) + np.sqrt((c2 ** 2).sum()) + np.sqrt((c12 ** 2).sum())
    axial = -p0[0]
    radial = np.hypot(p0[1], p0[2])
    if radial > axial:
        dist = (radial - axial) / np.sqrt(2.0) if axial + radial >= 0.0 else np.hypot(axial, radial)
        if dist > radius * (1.0 + 1e-12):
            return 0
    # breakpoints: cone meets edges ξ1 = ±1; tangencies (discriminant quartic)
    bps = np.empty(_MAXB)
    nb = 0
    tmp = np.empty(2)
    for sgn in (-1.0, 1.0):
        e0 = p0 + sgn * c1
        e1 = c2 + sgn * c12
        k = _qroots(_sd(e1[0], e1[1], e1[2], e1[0], e1[1], e1[2]),
                    _sd(e0[0], e0[1], e0[2], e1[0], e1[1], e1[2]),
                    _sd(e0[0], e0[1], e0[2], e0[0], e0[1], e0[2]), tmp)
        for i in range(k):
            bps[nb] = tmp[i]
            nb += 1
    Ap = np.array([_sd(c12[0], c12[1], c12[2], c12[0], c12[1], c12[2]),
                   2.0 * _sd(c1[0], c1[1], c1[2], c12[0], c12[1], c12[2]),
                   _sd(c1[0], c1[1], c1[2], c1[0], c1[1], c1[2])])
    Bp = np.array([_sd(c2[0], c2[1], c2[2], c12[0], c12[1], c12[2]),
                   _sd(p0[0], p0[1], p0[2], c12[0], c12[1], c12[2])
                   + _sd(c2[0], c2[1], c2[2], c1[0], c1[1], c1[2]),
                   _sd(p0[0], p0[1], p0[2], c1[0], c1[1], c1[2])])
    Cp = np.array([_sd(c2[0], c2[1], c2[2], c2[0], c2[1], c2[2]),
                   2.0 * _sd(p0[0], p0[1], p0[2], c2[0], c2[1], c2[2]),
                   _sd(p0[0], p0[1], p0[2], p0[0], p0[1], p0[2])])
    disc = _polymul2(Bp, Bp) - _polymul2(Ap, Cp)
    scale = np.abs(disc).max()
    first = 0
    while first < 5 and abs(disc[first]) <= 1e-13 * scale:
        first += 1
    ntang = 0
    tang_v = np.empty(4)
    if scale > 0.0 and first < 4:
        zs = np.roots(disc[first:].astype(np.complex128))
        for z in zs:
            vr = z.real
            vi = abs(z.imag)
            Av = (Ap[0] * vr + Ap[1]) * vr + Ap[2]
            if Av > 0.0 and vi <= 0.5 and -1.5 <= vr <= 1.5:
                Bv = (Bp[0] * vr + Bp[1]) * vr + Bp[2]
                if abs(Bv / Av) <= 2.0:
                    return 2      # a line through or near the apex, on the element: reference
            if vi <= 1e-9 * (1.0 + abs(vr)):
                bps[nb] = vr
                nb += 1
                tang_v[ntang] = vr
                ntang += 1
    # exact edge tangency (double root along an edge inside it): reference path decides
    for sgn in (-1.0, 1.0):
        e0 = p0 + sgn * c1
        e1 = c2 + sgn * c12
        A_ = _sd(e1[0], e1[1], e1[2], e1[0], e1[1], e1[2])
        B_ = _sd(e0[0], e0[1], e0[2], e1[0], e1[1], e1[2])
        C_ = _sd(e0[0], e0[1], e0[2], e0[0], e0[1], e0[2])
        if A_ != 0.0 and abs(B_ * B_ - A_ * C_) <= 1e-12 * (B_ * B_ + abs(A_ * C_)):
            if -1.0 <= -B_ / A_ <= 1.0:
                return 2
    bps_sorted = np.sort(bps[:nb])
    # outer pieces
    cuts, ncut = _unit_interval_cuts(bps_sorted, nb)
    for j in range(ncut - 1):
        a = cuts[j]
        b = cuts[j + 1]
        if b - a <= 1e-15:
            continue
        L = b - a
        rlo = -np.inf
        rhi = np.inf
        for i in range(nb):
            if bps_sorted[i] <= a + 1e-15 * L:
                rlo = max(rlo, bps_sorted[i])
            if bps_sorted[i] >= b - 1e-15 * L:
                rhi = min(rhi, bps_sorted[i])
        use_lo = a - rlo <= _NEAR * L
        use_hi = rhi - b <= _NEAR * L
        nseg = 0
        seg_a = np.empty(2)
        seg_b = np.empty(2)
        seg_r = np.empty(2)
        seg_below = np.empty(2, dtype=np.bool_)
        if use_lo and use_hi:
            m = 0.5 * (a + b)
            seg_a[0], seg_b[0], seg_r[0], seg_below[0] = a, m, rlo, True
            seg_a[1], seg_b[1], seg_r[1], seg_below[1] = m, b, rhi, False
            nseg = 2
        elif use_lo:
            seg_a[0], seg_b[0], seg_r[0], seg_below[0] = a, b, rlo, True
            nseg = 1
        elif use_hi:
            seg_a[0], seg_b[0], seg_r[0], seg_below[0] = a, b, rhi, False
            nseg = 1
        else:
            for i in range(xo.size):
                if not _line(a + L * xo[i], L * wo[i], p0, c1, c2, c12, xg, wg, S, mach, exact, acc):
                    return 2
        for s in range(nseg):
            sa, sb, r = seg_a[s], seg_b[s], seg_r[s]
            if seg_below[s]:
                u0 = np.sqrt(max(sa - r, 0.0))
                U = np.sqrt(sb - r)
            else:
                u0 = np.sqrt(max(r - sb, 0.0))
                U = np.sqrt(r - sa)
            for i in range(xo.size):
                u = u0 + (U - u0) * xo[i]
                vv = r + u * u if seg_below[s] else r - u * u
                if not _line(vv, 2.0 * u * (U - u0) * wo[i], p0, c1, c2, c12, xg, wg, S, mach,
                             exact, acc):
                    return 2
    # tangency residues of the iterated finite part
    dd = np.array([4.0 * disc[0], 3.0 * disc[1], 2.0 * disc[2], disc[3]])
    for i in range(ntang):
        vc = tang_v[i]
        for _ in range(2):
            d1 = ((dd[0] * vc + dd[1]) * vc + dd[2]) * vc + dd[3]
            if d1 != 0.0:
                vc -= ((((disc[0] * vc + disc[1]) * vc + disc[2]) * vc + disc[3]) * vc
                       + disc[4]) / d1
        if not (-1.0 - 1e-12 <= vc <= 1.0 + 1e-12):
            continue
        A = (Ap[0] * vc + Ap[1]) * vc + Ap[2]
        B = (Bp[0] * vc + Bp[1]) * vc + Bp[2]
        d1 = ((dd[0] * vc + dd[1]) * vc + dd[2]) * vc + dd[3]
        if not A < 0.0 or d1 == 0.0:
            continue
        tm = -B / A
        if not (-1.0 < tm < 1.0):
            continue
        Rx = p0[0] + c1[0] * tm + c2[0] * vc + c12[0] * tm * vc
        if Rx >= 0.0:
            continue
        if (vc <= -1.0 + 1e-12 and d1 < 0.0) or (vc >= 1.0 - 1e-12 and d1 > 0.0):
            continue
        vcc = min(max(vc, -1.0), 1.0)
        _node(tm, vcc, 0.0, -2.0 * np.pi * np.sqrt(-A) / abs(d1), p0 + c2 * vcc,
              c1 + c12 * vcc, c2, c12, S, mach, exact, acc)
    return 1


@njit(cache=True)
def _rows_kernel(nodes, quads, points, S, mach, exact, xg, wg, xo, wo, src, dbl, flags):
    C = np.empty((4, 3))
    acc = np.zeros(8, dtype=np.complex128)
    count = 0
    for i in range(points.shape[0]):
        X = points[i]
        for e in range(quads.shape[0]):
            for k in range(4):
                C[k] = nodes[quads[e, k]]
            acc[:] = 0.0
            status = _element(C, X, S, mach, exact, xg, wg, xo, wo, acc)
            if status == 2:
                flags[i, e] = True
                continue
            if status == 1:
                count += 1
                for k in range(4):
                    src[i, quads[e, k]] += acc[k]
                    dbl[i, quads[e, k]] += acc[4 + k]
    return count


def _constant_factors(C, X, S, mach):
    from solver_core.aero.bem.common.kernels import kernel_k1_k2
    c = C.mean(axis=0) - X
    return kernel_k1_k2(c[0] ** 2 - c[1] ** 2 - c[2] ** 2, c[0], S, mach)


def element_influence_numba(corners, collocation, *, S=0j, mach=None, kernel="exact",
                            order=(8, 8)):
    """One element through the Numba kernel: (P1 (4,), P2 (4,), status) with status
    0 outside, 1 computed, 2 handed to the reference path (not computed)."""
    C, X = check_element(corners, collocation)
    xg, wg = gauss_legendre(order[0])
    xo, wo = gauss_legendre(order[1])
    acc = np.zeros(8, dtype=np.complex128)
    status = _element(C, X, complex(S), float(mach or 0.0), kernel == "exact",
                      np.asarray(xg), np.asarray(wg), np.asarray(xo), np.asarray(wo), acc)
    P1, P2 = acc[:4].copy(), acc[4:].copy()
    if kernel == "constant" and status == 1:
        K1, K2 = _constant_factors(C, X, complex(S), float(mach or 0.0))
        P1, P2 = complex(K1) * P1, complex(K2) * P2
    return P1, P2, status


def influence_matrix_rows(nodes, quads, collocation_points, *, S=0j, mach=None,
                          kernel="exact", order=(8, 8)) -> InfluenceRows:
    """Scattered P1 (source) and P2 (doublet) rows of eq. 18 (module docstring).

    nodes (n, 3) PG coordinates; quads (m, 4) int node indices in the corner order of
    :mod:`.element_integrals` (normal a1 × a2 into the fluid is the caller's choice);
    collocation_points (p, 3). ``order`` Gauss points per piece (inner, outer): 8 gives
    about 1e-7 relative on elements cut by the cone, 16 about 1e-12.
    """
    nodes = np.ascontiguousarray(nodes, dtype=float)
    quads = np.ascontiguousarray(quads, dtype=np.int64)
    pts = np.ascontiguousarray(collocation_points, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise InputError(f"nodes: shape {nodes.shape}: must be (n, 3)")
    if quads.ndim != 2 or quads.shape[1] != 4:
        raise InputError(f"quads: shape {quads.shape}: must be (m, 4)")
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"collocation_points: shape {pts.shape}: must be (p, 3)")
    if quads.size and (quads.min() < 0 or quads.max() >= len(nodes)):
        raise InputError(f"quads: node index out of range 0..{len(nodes) - 1}")
    if kernel not in ("exact", "constant"):
        raise InputError(f"kernel = {kernel!r}: must be 'exact' or 'constant'")
    S = complex(S)
    if S != 0 and (mach is None or not np.isfinite(mach) or mach <= 1.0):
        raise InputError(f"mach = {mach!r}: an M > 1 is needed when S = {S} != 0")
    for e in range(len(quads)):  # geometry checks once per element (Mach-inclined etc.)
        check_element(nodes[quads[e]], pts[0] if len(pts) else np.zeros(3), name=f"element {e}")
    M = float(mach or 0.0)
    n = len(nodes)
    src = np.zeros((len(pts), n), dtype=np.complex128)
    dbl = np.zeros((len(pts), n), dtype=np.complex128)
    flags = np.zeros((len(pts), len(quads)), dtype=np.bool_)
    xg, wg = gauss_legendre(order[0])
    xo, wo = gauss_legendre(order[1])
    if kernel == "constant":
        # eq. 12: per-element constant factors; the kernel integrates the steady parts
        count = 0
        for e in range(len(quads)):
            sub_s = np.zeros((len(pts), n), dtype=np.complex128)
            sub_d = np.zeros((len(pts), n), dtype=np.complex128)
            fl = np.zeros((len(pts), 1), dtype=np.bool_)
            count += _rows_kernel(nodes, quads[e:e + 1], pts, 0j, 0.0, False, np.asarray(xg),
                                  np.asarray(wg), np.asarray(xo), np.asarray(wo), sub_s, sub_d, fl)
            flags[:, e] = fl[:, 0]
            for i in range(len(pts)):
                K1, K2 = _constant_factors(nodes[quads[e]], pts[i], S, M)
                src[i] += complex(K1) * sub_s[i]
                dbl[i] += complex(K2) * sub_d[i]
    else:
        count = _rows_kernel(nodes, quads, pts, S, M, True, np.asarray(xg), np.asarray(wg),
                             np.asarray(xo), np.asarray(wo), src, dbl, flags)
    fallback = 0
    for i, e in zip(*np.nonzero(flags)):
        res = element_influence(nodes[quads[e]], pts[i], S=S, mach=mach, kernel=kernel,
                                order=(max(order[0], 12), max(order[1], 12)))
        src[i, quads[e]] += res.P1
        dbl[i, quads[e]] += res.P2
        fallback += 1
    return InfluenceRows(src, dbl, int(count), fallback)
