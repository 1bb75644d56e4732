"""P1, P2 (eqs. 13–14, kernels of eqs. 10–11) of one PLANAR element for a whole vector of
harmonic Laplace variables S_j = i s_j at once (all reduced frequencies of one Mach number).

The integrals are those of :mod:`.element` (the one-S kernels, kept as the reference path):
the same breakpoints in W, the same lines W = const, the same substitution u = ρ cosh τ and
the same Gauss rules, so the geometry — chords, cone cuts, ρ, the quadrature points, the
shape functions — does not depend on S and is worked out once per element and point. Only
the factors that carry S are evaluated for every s_j at each quadrature point. For
S = i s (harmonic motion, s = (k/b) M/β real, docs/DIRECT_BEM.md §1) the kernels are

    K1 = 2 cos(s R') e^{i s M ΔX},   K2 = [2 cos(s R') + 2 s R' sin(s R')] e^{i s M ΔX}

(2 cosh(SR') and 2SR' sinh(SR') of eqs. 10–11 with SR' = i sR'), and the doublet's value at
the cone of a line W = const is 2 f(X_r) e^{i s M (X_r − X*)}.

Layout. The quadrature points of all lines of an element are written once into a scratch
array ``work`` (POINTS_PER_CHUNK columns: R', ΔX, the two weights with the line's factors
folded in, the four shape functions, the line's f(X_r) and its index), one extra point per
line carrying the closed-form finite-part term g(ρ)[F(u_hi) − F(u_lo)], and per line
X_r − X* and its cone value 2 e^{i s_j M (X_r − X*)} for every s_j (:func:`_line_values`); then
:func:`_sums_cone` (or :func:`_sums_plain` for the far tensor rule) forms the sums over the
points for each s_j. Those loops hold no branch and no call (the sines and cosines are
:func:`solver_core.aero.bem.common.trig.sincos`), so the compiler vectorises them over the
points; they are compiled with ``fastmath={"reassoc"}`` so that the sums may be
reassociated into vector lanes — the same order for every thread count, and equal to the
ordered sums of the reference path to rounding (test/test_direct_bem_frequencies.py).

Arrays: ``s`` (nk,) real; ``P1``, ``P2`` (nk, 4) complex outputs.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.aero.bem.common.trig import sincos
from solver_core.aero.bem.direct.element import _apex_on_edge, _chord, _shape
from solver_core.numba_cache import njit

__all__ = ["element_p1_p2_k", "element_p1_p2_lines_k", "element_p1_p2_far_k", "work_array",
           "POINTS_PER_CHUNK", "WORK_ROWS"]

#: Quadrature points held in the scratch array before their sums are formed.
POINTS_PER_CHUNK = 256
#: Rows of the scratch array before the per-frequency rows: per point R', ΔX, weight of P1,
#: weight of P2, f (4), f(X_r) (4), the index of its line; per line X_r − X*; per outer
#: Gauss point cos θ, sin θ.
WORK_ROWS = 16


def work_array(nk: int) -> np.ndarray:
    """Scratch array (WORK_ROWS + 2 nk, POINTS_PER_CHUNK) of the kernels of this module for
    ``nk`` frequencies (rows WORK_ROWS + 2j, + 2j + 1: the cone value 2 e^{i s_j M (X_r − X*)}
    of each line); the caller allocates one per collocation point, not one per element."""
    return np.zeros((WORK_ROWS + 2 * max(int(nk), 1), POINTS_PER_CHUNK))


@njit(cache=True, fastmath={"reassoc"})
def _sums_cone(nq, work, s, M, P1, P2):
    """P1[j] += Σ_q w1_q f_q K1_j(q), P2[j] += Σ_q w2_q (f_q K2_j(q) − f_r,q g_j(q)) over the
    points q < nq of ``work`` (module docstring), g_j = 2 e^{i s_j M (X_r − X*)} of the
    point's line, read from the rows :func:`_line_values` filled."""
    for j in range(s.shape[0]):
        sj = s[j]
        smj = sj * M
        a0r = 0.0
        a1r = 0.0
        a2r = 0.0
        a3r = 0.0
        a0i = 0.0
        a1i = 0.0
        a2i = 0.0
        a3i = 0.0
        d0r = 0.0
        d1r = 0.0
        d2r = 0.0
        d3r = 0.0
        d0i = 0.0
        d1i = 0.0
        d2i = 0.0
        d3i = 0.0
        for q in range(nq):
            ar = sj * work[0, q]
            sn_a, cs_a = sincos(ar)
            sn_b, cs_b = sincos(smj * work[1, q])
            c2 = 2.0 * cs_a
            d2 = c2 + 2.0 * ar * sn_a
            wt = work[2, q]
            wd = work[3, q]
            k1r = wt * c2 * cs_b
            k1i = wt * c2 * sn_b
            k2r = d2 * cs_b
            k2i = d2 * sn_b
            line = int(work[12, q])
            gr = work[WORK_ROWS + 2 * j, line]
            gi = work[WORK_ROWS + 2 * j + 1, line]
            f0 = work[4, q]
            f1 = work[5, q]
            f2 = work[6, q]
            f3 = work[7, q]
            r0 = work[8, q]
            r1 = work[9, q]
            r2 = work[10, q]
            r3 = work[11, q]
            a0r += f0 * k1r
            a0i += f0 * k1i
            a1r += f1 * k1r
            a1i += f1 * k1i
            a2r += f2 * k1r
            a2i += f2 * k1i
            a3r += f3 * k1r
            a3i += f3 * k1i
            d0r += wd * (f0 * k2r - r0 * gr)
            d0i += wd * (f0 * k2i - r0 * gi)
            d1r += wd * (f1 * k2r - r1 * gr)
            d1i += wd * (f1 * k2i - r1 * gi)
            d2r += wd * (f2 * k2r - r2 * gr)
            d2i += wd * (f2 * k2i - r2 * gi)
            d3r += wd * (f3 * k2r - r3 * gr)
            d3i += wd * (f3 * k2i - r3 * gi)
        P1[j, 0] += complex(a0r, a0i)
        P1[j, 1] += complex(a1r, a1i)
        P1[j, 2] += complex(a2r, a2i)
        P1[j, 3] += complex(a3r, a3i)
        P2[j, 0] += complex(d0r, d0i)
        P2[j, 1] += complex(d1r, d1i)
        P2[j, 2] += complex(d2r, d2i)
        P2[j, 3] += complex(d3r, d3i)


@njit(cache=True)
def _line_values(nl, work, s, M):
    """For the lines l < nl of a chunk: 2 e^{i s_j M (X_r − X*)} (row 13 holds X_r − X*) into
    rows WORK_ROWS + 2j (real part) and WORK_ROWS + 2j + 1 (imaginary part)."""
    for j in range(s.shape[0]):
        smj = s[j] * M
        for line in range(nl):
            sn, cs = sincos(smj * work[13, line])
            work[WORK_ROWS + 2 * j, line] = 2.0 * cs
            work[WORK_ROWS + 2 * j + 1, line] = 2.0 * sn


@njit(cache=True, fastmath={"reassoc"})
def _sums_plain(nq, work, s, M, P1, P2):
    """P1[j] += Σ_q w1_q f_q K1_j(q), P2[j] += Σ_q w2_q f_q K2_j(q) over the points q < nq
    of ``work`` (no cone term: rows 8–15 unused)."""
    for j in range(s.shape[0]):
        sj = s[j]
        smj = sj * M
        a0r = 0.0
        a1r = 0.0
        a2r = 0.0
        a3r = 0.0
        a0i = 0.0
        a1i = 0.0
        a2i = 0.0
        a3i = 0.0
        d0r = 0.0
        d1r = 0.0
        d2r = 0.0
        d3r = 0.0
        d0i = 0.0
        d1i = 0.0
        d2i = 0.0
        d3i = 0.0
        for q in range(nq):
            ar = sj * work[0, q]
            sn_a, cs_a = sincos(ar)
            sn_b, cs_b = sincos(smj * work[1, q])
            c2 = 2.0 * cs_a
            d2 = c2 + 2.0 * ar * sn_a
            wt = work[2, q]
            wd = work[3, q]
            k1r = wt * c2 * cs_b
            k1i = wt * c2 * sn_b
            k2r = wd * d2 * cs_b
            k2i = wd * d2 * sn_b
            f0 = work[4, q]
            f1 = work[5, q]
            f2 = work[6, q]
            f3 = work[7, q]
            a0r += f0 * k1r
            a0i += f0 * k1i
            a1r += f1 * k1r
            a1i += f1 * k1i
            a2r += f2 * k1r
            a2i += f2 * k1i
            a3r += f3 * k1r
            a3i += f3 * k1i
            d0r += f0 * k2r
            d0i += f0 * k2i
            d1r += f1 * k2r
            d1i += f1 * k2i
            d2r += f2 * k2r
            d2i += f2 * k2i
            d3r += f3 * k2r
            d3i += f3 * k2i
        P1[j, 0] += complex(a0r, a0i)
        P1[j, 1] += complex(a1r, a1i)
        P1[j, 2] += complex(a2r, a2i)
        P1[j, 3] += complex(a3r, a3i)
        P2[j, 0] += complex(d0r, d0i)
        P2[j, 1] += complex(d1r, d1i)
        P2[j, 2] += complex(d2r, d2i)
        P2[j, 3] += complex(d3r, d3i)


@njit(cache=True)
def _sort_small(b, n):
    """Insertion sort of b[:n] in place (n ≤ 24 breakpoints)."""
    for i in range(1, n):
        v = b[i]
        j = i - 1
        while j >= 0 and b[j] > v:
            b[j + 1] = b[j]
            j -= 1
        b[j + 1] = v


@njit(cache=True)
def element_p1_p2_k(xw, H0, p, q, sigma, fam, xs, ws, hs, s, M, gx_out, gw_out, gx_in,
                    gw_in, P1, P2, work, tmp1, tmp2, deriv):
    """:func:`element_p1_p2_lines_k`, with the degenerate configuration of
    :func:`.element.element_p1_p2` (an edge tangent to the cone curve at its vertex) done by
    P2 = −N'·∇*P1 (central differences of P1, step 1e-5 of the element size; METHOD.md §3)
    for every s_j. ``tmp1``, ``tmp2``, ``deriv`` (nk, 4) complex scratch arrays."""
    if not _apex_on_edge(xw, H0, p, q, xs, ws, hs):
        element_p1_p2_lines_k(xw, H0, p, q, sigma, fam, xs, ws, hs, s, M, gx_out, gw_out,
                              gx_in, gw_in, P1, P2, work)
        return
    nk = s.shape[0]
    size = (xw[:, 0].max() - xw[:, 0].min()) + (xw[:, 1].max() - xw[:, 1].min())
    h = 1e-5 * size
    J = math.sqrt(1.0 + p * p + q * q)
    nc0 = sigma * p / J
    nc1 = -sigma * q / J
    nc2 = sigma / J
    for j in range(nk):
        for k in range(4):
            deriv[j, k] = 0.0
    for axis in range(3):
        nca = nc0 if axis == 0 else (nc1 if axis == 1 else nc2)
        for sg in (1.0, -1.0):
            x1 = xs + (sg * h if axis == 0 else 0.0)
            w1 = ws + (sg * h if axis == 1 else 0.0)
            h1 = hs + (sg * h if axis == 2 else 0.0)
            element_p1_p2_lines_k(xw, H0, p, q, sigma, fam, x1, w1, h1, s, M, gx_out,
                                  gw_out, gx_in, gw_in, tmp1, tmp2, work)
            for j in range(nk):
                for k in range(4):
                    deriv[j, k] += nca * sg * tmp1[j, k] / (2.0 * h)
    element_p1_p2_lines_k(xw, H0, p, q, sigma, fam, xs, ws, hs, s, M, gx_out, gw_out,
                          gx_in, gw_in, P1, P2, work)
    for j in range(nk):
        for k in range(4):
            P2[j, k] = -deriv[j, k]


@njit(cache=True)
def element_p1_p2_lines_k(xw, H0, p, q, sigma, fam, xs, ws, hs, s, M, gx_out, gw_out,
                          gx_in, gw_in, P1, P2, work):
    """P1 (nk, 4), P2 (nk, 4) complex of one planar element at S_j = i s_j: the integrals of
    :func:`.element.element_p1_p2_lines` (same arguments, ``s`` (nk,) in place of S), with
    the points' geometry done once for all s_j (module docstring). Zeroed first."""
    nk = s.shape[0]
    for j in range(nk):
        for k in range(4):
            P1[j, k] = 0.0
            P2[j, k] = 0.0
    if xw[:, 0].min() >= xs:
        return
    a = 1.0 - p * p
    sa = math.sqrt(a)
    J = math.sqrt(1.0 + p * p + q * q)
    D0 = H0 + p * xs + q * ws - hs
    size = (xw[:, 0].max() - xw[:, 0].min()) + (xw[:, 1].max() - xw[:, 1].min())
    if abs(D0) <= 1e-10 * size:
        # in the element's plane up to rounding: the doublet part is exactly zero (element.py)
        hs = H0 + p * xs + q * ws
        D0 = 0.0
    wlo = xw[:, 1].min()
    whi = xw[:, 1].max()
    lat = 0.0
    if ws < wlo:
        lat = wlo - ws
    elif ws > whi:
        lat = ws - whi
    if xs - xw[:, 0].min() <= lat:
        return
    # breakpoints in W (as element.element_p1_p2_lines)
    bp = np.empty(24)
    nb = 0
    for k in range(4):
        bp[nb] = xw[k, 1]
        nb += 1
    scale = abs(D0) / sa
    for off in (0.0, 1.0, -1.0, 4.0, -4.0):
        bp[nb] = ws + off * scale
        nb += 1
    for k in range(4):
        j = (k + 1) % 4
        ax = xw[k, 0] - xs
        aw = xw[k, 1] - ws
        ah = H0 + p * xw[k, 0] + q * xw[k, 1] - hs
        ex = xw[j, 0] - xw[k, 0]
        ew = xw[j, 1] - xw[k, 1]
        eh = p * ex + q * ew
        A2 = ex * ex - ew * ew - eh * eh
        B2 = ax * ex - aw * ew - ah * eh
        C2 = ax * ax - aw * aw - ah * ah
        if abs(A2) > 1e-300:
            disc = B2 * B2 - A2 * C2
            if disc >= 0.0:
                r = math.sqrt(disc)
                for sg in (-1.0, 1.0):
                    t = (-B2 + sg * r) / A2
                    if 0.0 < t < 1.0 and ax + t * ex < 0.0:
                        bp[nb] = xw[k, 1] + t * ew
                        nb += 1
        elif abs(B2) > 1e-300:
            t = -C2 / (2.0 * B2)
            if 0.0 < t < 1.0 and ax + t * ex < 0.0:
                bp[nb] = xw[k, 1] + t * ew
                nb += 1
    _sort_small(bp, nb)
    f = np.empty(4)
    fr = np.empty(4)
    n_out = gx_out.shape[0]
    n_in = gx_in.shape[0]
    cap = work.shape[1]
    nq = 0
    nl = 0
    for io in range(n_out):
        th = 0.5 * math.pi * (gx_out[io] + 1.0)
        work[14, io] = math.cos(th)
        work[15, io] = math.sin(th)
    span = whi - wlo
    prev = wlo
    for ib in range(nb):
        w1 = bp[ib]
        if w1 <= prev:
            continue
        if w1 > whi:
            w1 = whi
        w0 = prev
        prev = w1
        if w1 - w0 <= 1e-13 * span:
            continue
        half = 0.5 * (w1 - w0)
        mid = 0.5 * (w1 + w0)
        for io in range(n_out):
            W = mid - half * work[14, io]
            wW = gw_out[io] * 0.5 * math.pi * half * work[15, io]
            xf, xa, ok = _chord(xw, W)
            if not ok:
                continue
            d = H0 + p * xs + q * W - hs
            c = p * d / a
            rho2 = (W - ws) ** 2 + d * d / a
            if rho2 <= 0.0:
                continue
            rho = math.sqrt(rho2)
            u_hi = sa * (c - (xf - xs))
            if u_hi <= rho:
                continue
            u_lo = sa * (c - (xa - xs))
            cut = u_lo <= rho
            t_lo = 0.0 if cut else math.acosh(u_lo / rho)
            t_hi = math.acosh(u_hi / rho)
            x_r = xs + c - rho / sa
            _shape(fam, xw, x_r, W, fr)
            Fhi = -u_hi / (rho2 * math.sqrt(u_hi * u_hi - rho2))
            Flo = 0.0
            if not cut:
                Flo = -u_lo / (rho2 * math.sqrt(u_lo * u_lo - rho2))
            dxr = x_r - xs
            if fam == 0:
                sl = (W - xw[0, 1]) / (xw[3, 1] - xw[0, 1])
                lxf = xw[0, 0] + (xw[3, 0] - xw[0, 0]) * sl
                lxa = xw[1, 0] + (xw[2, 0] - xw[1, 0]) * sl
                e2 = 2.0 * sl - 1.0
                lwidth = lxa - lxf
                m2 = 1.0 - e2
                p2 = 1.0 + e2
            w1f = wW * J / sa
            wdf = wW / sa
            npiece = 1 + int((t_hi - t_lo) / 2.5)
            hp = 0.5 * (t_hi - t_lo) / npiece
            line = -1
            for ip in range(-1, npiece):
                if nq + n_in > cap:
                    _line_values(nl, work, s, M)
                    _sums_cone(nq, work, s, M, P1, P2)
                    nq = 0
                    nl = 0
                    line = -1
                if line < 0:
                    work[13, nl] = dxr
                    line = nl
                    nl += 1
                if ip < 0:
                    # the closed-form part at the cone: g(ρ)[F(u_hi) − F(u_lo)] as a point
                    # with f = 0 and weight −(Fhi − Flo)
                    work[0, nq] = 0.0
                    work[1, nq] = dxr
                    work[2, nq] = 0.0
                    work[3, nq] = -wdf * (Fhi - Flo)
                    for k in range(4):
                        work[4 + k, nq] = 0.0
                        work[8 + k, nq] = fr[k]
                    work[12, nq] = line
                    nq += 1
                    continue
                tm = t_lo + (2 * ip + 1) * hp
                for ii in range(n_in):
                    tau = tm + hp * gx_in[ii]
                    wt = hp * gw_in[ii]
                    u = rho * math.cosh(tau)
                    sh = math.sinh(tau)
                    X = xs + c - u / sa
                    if fam == 0:
                        # element._shape with its W-dependent part hoisted out of the line
                        e1 = 2.0 * (X - lxf) / lwidth - 1.0 if lwidth != 0.0 else 0.0
                        f[0] = 0.25 * (1.0 - e1) * m2
                        f[1] = 0.25 * (1.0 + e1) * m2
                        f[2] = 0.25 * (1.0 + e1) * p2
                        f[3] = 0.25 * (1.0 - e1) * p2
                    else:
                        _shape(fam, xw, X, W, f)
                    work[0, nq] = rho * sh
                    work[1, nq] = X - xs
                    work[2, nq] = w1f * wt
                    work[3, nq] = wdf * wt / (rho2 * sh * sh)
                    for k in range(4):
                        work[4 + k, nq] = f[k]
                        work[8 + k, nq] = fr[k]
                    work[12, nq] = line
                    nq += 1
    if nq > 0:
        _line_values(nl, work, s, M)
        _sums_cone(nq, work, s, M, P1, P2)
    n_x = -sigma * p / J
    for j in range(nk):
        smn = 1j * (s[j] * M) * n_x
        for k in range(4):
            P2[j, k] = sigma * D0 * P2[j, k] - smn * P1[j, k]


@njit(cache=True)
def element_p1_p2_far_k(xw, H0, p, q, sigma, fam, xs, ws, hs, s, M, gx, gw, P1, P2, work):
    """P1, P2 (nk, 4) of an element wholly inside the fore-cone and far from the point, at
    S_j = i s_j: the tensor Gauss rule of :func:`.element.element_p1_p2_far`, the complete
    doublet kernel f [K2 (N·R)/R'³ − S M N_X K1/R']. ``work`` as for the line kernel."""
    nk = s.shape[0]
    for j in range(nk):
        for k in range(4):
            P1[j, k] = 0.0
            P2[j, k] = 0.0
    J = math.sqrt(1.0 + p * p + q * q)
    D0 = H0 + p * xs + q * ws - hs
    nr = sigma * D0 / J
    n_x = -sigma * p / J
    f = np.empty(4)
    n = gx.shape[0]
    nq = 0
    for ia in range(n):
        u = 0.5 * (gx[ia] + 1.0)
        for ib in range(n):
            v = 0.5 * (gx[ib] + 1.0)
            wt = 0.25 * gw[ia] * gw[ib]
            if fam == 0:
                W = xw[0, 1] + v * (xw[3, 1] - xw[0, 1])
                xf = xw[0, 0] + v * (xw[3, 0] - xw[0, 0])
                xa = xw[1, 0] + v * (xw[2, 0] - xw[1, 0])
                X = xf + u * (xa - xf)
                jac = (xa - xf) * (xw[3, 1] - xw[0, 1])
            else:
                X = xw[0, 0] + u * (xw[1, 0] - xw[0, 0])
                wl = xw[0, 1] + u * (xw[1, 1] - xw[0, 1])
                wh = xw[3, 1] + u * (xw[2, 1] - xw[3, 1])
                W = wl + v * (wh - wl)
                jac = (xw[1, 0] - xw[0, 0]) * (wh - wl)
            H = H0 + p * X + q * W
            dx = X - xs
            Q = dx * dx - (W - ws) ** 2 - (H - hs) ** 2
            rp = math.sqrt(Q)
            _shape(fam, xw, X, W, f)
            w_area = wt * abs(jac) * J
            if nq == work.shape[1]:
                _sums_plain(nq, work, s, M, P1, P2)
                nq = 0
            work[0, nq] = rp
            work[1, nq] = dx
            work[2, nq] = w_area / rp
            work[3, nq] = w_area * nr / (Q * rp)
            for k in range(4):
                work[4 + k, nq] = f[k]
            nq += 1
    if nq > 0:
        _sums_plain(nq, work, s, M, P1, P2)
    # − S M N_X K1/R' of the doublet kernel: −i s M N_X times the P1 sums
    for j in range(nk):
        smn = 1j * (s[j] * M) * n_x
        for k in range(4):
            P2[j, k] -= smn * P1[j, k]
