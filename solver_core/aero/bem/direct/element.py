"""P1, P2 (eqs. 13–14 with the kernels of eqs. 10–11) of one PLANAR element, fast path.

The element integrals of :mod:`solver_core.aero.bem.reference.element_integrals` are a reference path
(≈10–40 ms per element); the direct BEM evaluates ~10⁶ element/point pairs, so this module
integrates the same quantities in a form specialised to planar quadrilaterals, compiled with
Numba. It is checked against that independent reference and against the finite-difference
identity P2 = −N'·∇* P1 in test/test_direct_bem_element.py.

Frame. PG coordinates (docs/NOTATION.md) relabelled (X, W, H): the element lies in the plane
H = H0 + p X + q W (H = Z, W = Y for the wing surfaces; H = Y, W = Z for a tip face). The
supersonic metric R⊙R = ΔX² − ΔW² − ΔH² is symmetric in W, H, so nothing else changes.
With R = X − X* and, on a line W = const, ΔH = d + pΔX (d = H0 + pX* + qW − H*),

    R'² = a (c − ΔX)² − ρ²,   a = 1 − p²,  c = p d / a,  ρ² = (W − W*)² + d²/a,

so with u = √a (c − ΔX) (u > 0 upstream) the fore-cone is u > ρ and R' = √(u² − ρ²).
The substitution u = ρ cosh τ removes the inverse square root of P1 exactly. The doublet
numerator is constant on a plane: N·R = σ D0 / J, D0 = H0 + pX* + qW* − H*, J = √(1+p²+q²),
N = σ(−p, −q, 1)/J the outward unit normal (σ = ±1). The complete doublet kernel of eq. 7
(see element_integrals) is f [K2 (N·R)/R'³ − S M N_X K1/R']; its first part is a Hadamard
finite part on the cone, done along each line in closed form for the value at the cone and by
the τ rule for the remainder:

    FP∫_{u_lo}^{u_hi} g (u² − ρ²)^{−3/2} du = g(ρ)[F(u_hi) − F(u_lo)] + ∫ (g − g(ρ)) ρ⁻² sinh⁻²τ dτ,
    F(u) = −u / (ρ² √(u² − ρ²)),  F(ρ) ≡ 0 in the finite-part sense (no constant term at u = ρ).

The outer integral over W is split at the corners, at W*, at W* ± |d|-scaled points (the
near-field peak of width ~|D0| when the point is close above another surface, e.g. the
opposite wing surface at distance t) and where the cone crosses an edge; each piece uses the
substitution W = mid − half·cos θ (Gauss in θ), which integrates the √ and 1/√ end behaviours
of the chords smoothly. Lines W = const are never tangent to the cone curve on a planar element
(it is a graph X(W)), so the iterated finite part has no tangency residue.

Shape functions: family 0 (edges 0–1 and 3–2 at constant W; wing surfaces) ξ2 linear in W,
ξ1 linear in X along the line; family 1 (edges 0–3 and 1–2 at constant X; tip faces) ξ1
linear in X, ξ2 linear in W at fixed X. Corner order (−1,−1), (+1,−1), (+1,+1), (−1,+1).
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.numba_cache import njit

__all__ = ["element_p1_p2", "gauss_legendre"]


def gauss_legendre(n: int):
    """Gauss–Legendre nodes and weights on [−1, 1]."""
    return np.polynomial.legendre.leggauss(int(n))


@njit(cache=True)
def _shape(fam, xw, X, W, f):
    """Bilinear shape functions f (4,) at (X, W) for element corners xw (4, 2)."""
    if fam == 0:
        w1 = xw[0, 1]
        w2 = xw[3, 1]
        s = (W - w1) / (w2 - w1)
        xf = xw[0, 0] + (xw[3, 0] - xw[0, 0]) * s
        xa = xw[1, 0] + (xw[2, 0] - xw[1, 0]) * s
        e2 = 2.0 * s - 1.0
        width = xa - xf
        e1 = 2.0 * (X - xf) / width - 1.0 if width != 0.0 else 0.0
    else:
        x1 = xw[0, 0]
        x2 = xw[1, 0]
        r = (X - x1) / (x2 - x1)
        e1 = 2.0 * r - 1.0
        wlo = xw[0, 1] + (xw[1, 1] - xw[0, 1]) * r
        whi = xw[3, 1] + (xw[2, 1] - xw[3, 1]) * r
        height = whi - wlo
        e2 = 2.0 * (W - wlo) / height - 1.0 if height != 0.0 else 0.0
    f[0] = 0.25 * (1.0 - e1) * (1.0 - e2)
    f[1] = 0.25 * (1.0 + e1) * (1.0 - e2)
    f[2] = 0.25 * (1.0 + e1) * (1.0 + e2)
    f[3] = 0.25 * (1.0 - e1) * (1.0 + e2)


@njit(cache=True)
def _chord(xw, W):
    """(X_fore, X_aft, ok) of the line W = const across the convex quadrilateral."""
    xmin = 1e300
    xmax = -1e300
    hits = 0
    for k in range(4):
        j = (k + 1) % 4
        wa = xw[k, 1]
        wb = xw[j, 1]
        if wa == wb:
            continue
        s = (W - wa) / (wb - wa)
        if s < 0.0 or s > 1.0:
            continue
        x = xw[k, 0] + s * (xw[j, 0] - xw[k, 0])
        hits += 1
        if x < xmin:
            xmin = x
        if x > xmax:
            xmax = x
    return xmin, xmax, hits >= 2 and xmax > xmin


@njit(cache=True)
def _kernels(S, M, rp, dx):
    """K1, K2 (eqs. 10–11) at R' = rp ≥ 0 and ΔX = dx."""
    sr = S * rp
    ch = np.cosh(sr)
    ph = np.exp(S * M * dx)
    return 2.0 * ch * ph, (2.0 * ch - 2.0 * sr * np.sinh(sr)) * ph


@njit(cache=True)
def _apex_on_edge(xw, H0, p, q, xs, ws, hs):
    """True when the vertex of the cone curve on the element's plane (the point of the line
    W = W* nearest to the collocation point in the hyperbolic sense) lies on the element's
    boundary with W* strictly inside its W-range: then a boundary edge is tangent to the
    cone curve and the iterated finite part along W = const is not integrable in W."""
    wlo = xw[:, 1].min()
    whi = xw[:, 1].max()
    span = whi - wlo
    if not (wlo + 1e-9 * span < ws < whi - 1e-9 * span):
        return False
    xf, xa, ok = _chord(xw, ws)
    if not ok:
        return False
    a = 1.0 - p * p
    sa = math.sqrt(a)
    d = H0 + p * xs + q * ws - hs
    c = p * d / a
    rho = abs(d) / sa
    tol = 1e-7 * (span + xa - xf)
    if rho <= 1e3 * tol:
        return False          # (nearly) in the element's plane: no doublet, nothing to fix
    u_hi = sa * (c - (xf - xs))
    u_lo = sa * (c - (xa - xs))
    return abs(u_hi - rho) < tol or abs(u_lo - rho) < tol


@njit(cache=True)
def element_p1_p2(xw, H0, p, q, sigma, fam, xs, ws, hs, S, M, gx_out, gw_out, gx_in, gw_in,
                  P1, P2):
    """P1, P2 of :func:`element_p1_p2_lines`, with the one degenerate configuration (an
    element edge tangent to the cone curve at its vertex, :func:`_apex_on_edge`) done by the
    identity P2 = −N'·∇*P1 (central differences of the convergent source integral, step
    1e-5 of the element size; METHOD.md §3) instead of the iterated finite part."""
    if not _apex_on_edge(xw, H0, p, q, xs, ws, hs):
        element_p1_p2_lines(xw, H0, p, q, sigma, fam, xs, ws, hs, S, M, gx_out, gw_out, gx_in,
                            gw_in, P1, P2)
        return
    size = (xw[:, 0].max() - xw[:, 0].min()) + (xw[:, 1].max() - xw[:, 1].min())
    h = 1e-5 * size
    J = math.sqrt(1.0 + p * p + q * q)
    # conormal N' = (−N_X, N_W, N_H) of N = σ(−p, −q, 1)/J
    nc = np.array([sigma * p / J, -sigma * q / J, sigma / J])
    tmp1 = np.zeros(4, dtype=np.complex128)
    tmp2 = np.zeros(4, dtype=np.complex128)
    deriv = np.zeros(4, dtype=np.complex128)
    for axis in range(3):
        for sg in (1.0, -1.0):
            x1 = xs + (sg * h if axis == 0 else 0.0)
            w1 = ws + (sg * h if axis == 1 else 0.0)
            h1 = hs + (sg * h if axis == 2 else 0.0)
            element_p1_p2_lines(xw, H0, p, q, sigma, fam, x1, w1, h1, S, M, gx_out, gw_out,
                                gx_in, gw_in, tmp1, tmp2)
            for k in range(4):
                deriv[k] += nc[axis] * sg * tmp1[k] / (2.0 * h)
    element_p1_p2_lines(xw, H0, p, q, sigma, fam, xs, ws, hs, S, M, gx_out, gw_out, gx_in,
                        gw_in, P1, P2)
    for k in range(4):
        P2[k] = -deriv[k]


@njit(cache=True)
def element_p1_p2_lines(xw, H0, p, q, sigma, fam, xs, ws, hs, S, M, gx_out, gw_out, gx_in,
                        gw_in, P1, P2):
    """Accumulate P1 (4,), P2 (4,) complex (eqs. 13–14, exact kernels) of one planar element.

    xw (4, 2): corners (X, W); plane H = H0 + pX + qW; sigma = ±1 orients the unit normal
    N = σ(−p, −q, 1)/J; fam 0/1 the shape-function family (module docstring); (xs, ws, hs)
    the collocation point; S the PG Laplace variable, M the Mach number; Gauss rules on
    [−1, 1] for the outer (θ) and inner (τ) integrals. P1, P2 are zeroed first.
    """
    for k in range(4):
        P1[k] = 0.0
        P2[k] = 0.0
    if xw[:, 0].min() >= xs:
        return
    a = 1.0 - p * p
    sa = math.sqrt(a)
    J = math.sqrt(1.0 + p * p + q * q)
    D0 = H0 + p * xs + q * ws - hs
    size = (xw[:, 0].max() - xw[:, 0].min()) + (xw[:, 1].max() - xw[:, 1].min())
    if abs(D0) <= 1e-10 * size:
        # the point lies in the element's plane up to rounding: there N·R = σD0/J vanishes
        # and the doublet part is exactly zero; a residual D0 ~ 1e-17 would multiply
        # finite parts ~ 1/ρ² at W → W* (measured: a point on an element's edge got P2
        # 0.0013 with 12 Gauss points, 0.018 with 24)
        hs = H0 + p * xs + q * ws
        D0 = 0.0
    # quick rejection: the whole element outside the fore-cone's W-reach
    wlo = xw[:, 1].min()
    whi = xw[:, 1].max()
    lat = 0.0
    if ws < wlo:
        lat = wlo - ws
    elif ws > whi:
        lat = ws - whi
    if xs - xw[:, 0].min() <= lat:
        return
    # breakpoints in W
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
        # edge point R(s) = A + s (B − A) − X*, quadratic Q(s)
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
                    s = (-B2 + sg * r) / A2
                    if 0.0 < s < 1.0 and ax + s * ex < 0.0:
                        bp[nb] = xw[k, 1] + s * ew
                        nb += 1
        elif abs(B2) > 1e-300:
            s = -C2 / (2.0 * B2)
            if 0.0 < s < 1.0 and ax + s * ex < 0.0:
                bp[nb] = xw[k, 1] + s * ew
                nb += 1
    b = np.sort(bp[:nb])
    f = np.empty(4)
    fr = np.empty(4)
    acc1 = np.zeros(4, dtype=np.complex128)
    accd = np.zeros(4, dtype=np.complex128)
    n_out = gx_out.shape[0]
    n_in = gx_in.shape[0]
    span = whi - wlo
    prev = wlo
    for ib in range(nb):
        w1 = b[ib]
        if w1 <= prev:
            continue
        if w1 > whi:
            w1 = whi
        w0 = prev
        prev = w1
        if w1 - w0 <= 1e-13 * span:
            continue
        # skip pieces wholly outside the cone's lateral reach
        half = 0.5 * (w1 - w0)
        mid = 0.5 * (w1 + w0)
        for io in range(n_out):
            th = 0.5 * math.pi * (gx_out[io] + 1.0)
            W = mid - half * math.cos(th)
            wW = gw_out[io] * 0.5 * math.pi * half * math.sin(th)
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
            # value at the cone on this line (doublet finite part)
            x_r = xs + c - rho / sa
            _shape(fam, xw, x_r, W, fr)
            g_r_phase = 2.0 * np.exp(S * M * (x_r - xs))
            Fhi = -u_hi / (rho2 * math.sqrt(u_hi * u_hi - rho2))
            Flo = 0.0
            if not cut:
                Flo = -u_lo / (rho2 * math.sqrt(u_lo * u_lo - rho2))
            for k in range(4):
                acc1[k] = 0.0
                accd[k] = fr[k] * g_r_phase * (Fhi - Flo)
            npiece = 1 + int((t_hi - t_lo) / 2.5)
            hp = 0.5 * (t_hi - t_lo) / npiece
            for ip in range(npiece):
                tm = t_lo + (2 * ip + 1) * hp
                for ii in range(n_in):
                    tau = tm + hp * gx_in[ii]
                    wt = hp * gw_in[ii]
                    u = rho * math.cosh(tau)
                    sh = math.sinh(tau)
                    X = xs + c - u / sa
                    rp = rho * sh
                    K1, K2 = _kernels(S, M, rp, X - xs)
                    _shape(fam, xw, X, W, f)
                    den = rho2 * sh * sh
                    for k in range(4):
                        acc1[k] += wt * f[k] * K1
                        accd[k] += wt * (f[k] * K2 - fr[k] * g_r_phase) / den
            for k in range(4):
                P1[k] += wW * J / sa * acc1[k]
                P2[k] += wW / sa * accd[k]
    n_x = -sigma * p / J
    for k in range(4):
        P2[k] = sigma * D0 * P2[k] - S * M * n_x * P1[k]


@njit(cache=True)
def element_p1_p2_far(xw, H0, p, q, sigma, fam, xs, ws, hs, S, M, gx, gw, P1, P2):
    """P1, P2 of an element wholly inside the fore-cone and far from the point (no cone
    cut, smooth integrand): tensor Gauss rule gx, gw in the element's (s, t) parameters.

    Family 0: W = w1 + t (w2 − w1), X between the fore and aft edges at that W; family 1:
    X = x1 + s (x2 − x1), W between the lower and upper edges at that X. The complete doublet
    kernel f [K2 (N·R)/R'³ − S M N_X K1/R'] as in :func:`element_p1_p2`.
    """
    for k in range(4):
        P1[k] = 0.0
        P2[k] = 0.0
    J = math.sqrt(1.0 + p * p + q * q)
    D0 = H0 + p * xs + q * ws - hs
    nr = sigma * D0 / J
    n_x = -sigma * p / J
    f = np.empty(4)
    n = gx.shape[0]
    for a in range(n):
        u = 0.5 * (gx[a] + 1.0)
        for b in range(n):
            v = 0.5 * (gx[b] + 1.0)
            wt = 0.25 * gw[a] * gw[b]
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
            K1, K2 = _kernels(S, M, rp, dx)
            _shape(fam, xw, X, W, f)
            w_area = wt * abs(jac) * J
            for k in range(4):
                P1[k] += w_area * f[k] * K1 / rp
                P2[k] += w_area * f[k] * (K2 * nr / (Q * rp) - S * M * n_x * K1 / rp)
