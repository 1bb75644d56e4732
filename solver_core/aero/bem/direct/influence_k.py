"""One assembly pass per Mach number for all reduced frequencies: the direct-BEM influence
matrices of eq. 18 at S_j = i s_j, j = 1..nk, from one walk over the element/point pairs.

What is assembled per S is exactly what :func:`.influence.assemble` assembles (the reference
path, one S per call; its module docstring gives the matrices and the two formulation
options): the doublet matrix P2 (with the c·S·M·N_X·G term), B (the motion right-hand side
per unit N_Z at the planform nodes), r_thick and the row sums. At a fixed Mach number the
Prandtl–Glauert geometry, the fore-cone tests, the choice of quadrature tier (`RULES`), the
cone cuts and every quadrature point are the same for all reduced frequencies; here they
are done once per (point, element) pair and only the kernel factors that carry S are
evaluated for the whole vector s (:mod:`.element_k`). Harmonic motion only: S = i s,
s = (k/b) M/β (m⁻¹ with ℓ = 1 m, docs/DIRECT_BEM.md §1); s = 0 is the steady problem.

Rows (collocation points) are distributed over threads (Numba ``prange``); each row is
computed by one thread from the same operations in the same order whatever the number of
threads, so the matrices are bit-identical for any thread count (a test holds this);
``threads`` sets the count for one call (default: Numba's, i.e. ``NUMBA_NUM_THREADS`` or
the number of cores).
"""
from __future__ import annotations

import contextlib
import math

import numba
import numpy as np
from numba import prange

from solver_core.aero.bem.common.trig import MAX_ARGUMENT
from solver_core.aero.bem.direct.element_k import (POINTS_PER_CHUNK, WORK_ROWS,
                                                   element_p1_p2_far_k, element_p1_p2_k)
from solver_core.aero.bem.direct.formulation import DEFAULT_FORMULATION
from solver_core.aero.bem.direct.influence import (CONE_MARGIN, FAR_RATIO, NEAR_RATIO,
                                                   _conormal_weight, _element_data, _rules,
                                                   assemble)
from solver_core.numba_cache import njit

__all__ = ["assemble_frequencies", "harmonic_s", "bytes_per_frequency", "max_trig_argument"]


def harmonic_s(mach: float, k_over_b) -> np.ndarray:
    """s = (k/b) M/β (1/m) of S = i s for reduced frequencies per unit semichord ``k_over_b``
    (1/m), as the model forms S (docs/DIRECT_BEM.md §1)."""
    beta = math.sqrt(mach * mach - 1.0)
    return np.asarray(k_over_b, float) * mach / beta


def bytes_per_frequency(surface) -> float:
    """Memory (bytes) one reduced frequency of :func:`assemble_frequencies` holds: P2 (n, n)
    and B (n, n_plan), complex."""
    n = surface.n_nodes
    return 16.0 * n * (n + surface.plan.n_nodes)


@njit(cache=True, parallel=True)
def _assemble_kernel_k(X, elements, plan_node, n_plan, xw, plane, hax, fam, sigma, size, n_z,
                       n_x, psi_thick, s, M, go, wo, gi, wi, go2, wo2, go3, wo3, gi3, wi3,
                       far_ratio, near_ratio, cone_margin, constant, conormal, green):
    n = X.shape[0]
    n_el = elements.shape[0]
    nk = s.shape[0]
    P2m = np.zeros((nk, n, n), dtype=np.complex128)
    Bm = np.zeros((nk, n, n_plan), dtype=np.complex128)
    rt = np.zeros((nk, n), dtype=np.complex128)
    s0 = np.zeros(1)
    for i in prange(n):
        P1 = np.zeros((nk, 4), dtype=np.complex128)
        P2 = np.zeros((nk, 4), dtype=np.complex128)
        tmp1 = np.zeros((nk, 4), dtype=np.complex128)
        tmp2 = np.zeros((nk, 4), dtype=np.complex128)
        deriv = np.zeros((nk, 4), dtype=np.complex128)
        Q1 = np.zeros((1, 4), dtype=np.complex128)
        Q2 = np.zeros((1, 4), dtype=np.complex128)
        u1 = np.zeros((1, 4), dtype=np.complex128)
        u2 = np.zeros((1, 4), dtype=np.complex128)
        ud = np.zeros((1, 4), dtype=np.complex128)
        work = np.zeros((WORK_ROWS + 2 * nk, POINTS_PER_CHUNK))
        for mirror in range(2):
            xs = X[i, 0]
            ys = X[i, 1] if mirror == 0 else -X[i, 1]
            zs = X[i, 2]
            for e in range(n_el):
                if xw[e, 0, 0] >= xs and xw[e, 1, 0] >= xs and xw[e, 2, 0] >= xs \
                        and xw[e, 3, 0] >= xs:
                    continue
                if hax[e] == 2:
                    ws, hs = ys, zs
                else:
                    ws, hs = zs, ys
                # the element wholly outside the fore-cone's lateral reach |ΔW| < −ΔX: its
                # integrals are zero (the element kernels' own quick rejection, done here
                # before anything is set up for the pair)
                xmin = min(xw[e, 0, 0], xw[e, 1, 0], xw[e, 2, 0], xw[e, 3, 0])
                wlo = min(xw[e, 0, 1], xw[e, 1, 1], xw[e, 2, 1], xw[e, 3, 1])
                whi = max(xw[e, 0, 1], xw[e, 1, 1], xw[e, 2, 1], xw[e, 3, 1])
                lat = wlo - ws if ws < wlo else (ws - whi if ws > whi else 0.0)
                if xs - xmin <= lat:
                    continue
                far = True
                cx = 0.0
                cw = 0.0
                for k in range(4):
                    cx += 0.25 * xw[e, k, 0]
                    cw += 0.25 * xw[e, k, 1]
                    hk = plane[e, 0] + plane[e, 1] * xw[e, k, 0] + plane[e, 2] * xw[e, k, 1]
                    rx = xw[e, k, 0] - xs
                    rw = xw[e, k, 1] - ws
                    rh = hk - hs
                    if rx >= 0.0 or rx * rx - rw * rw - rh * rh <= cone_margin * size[e] * size[e]:
                        far = False
                ch = plane[e, 0] + plane[e, 1] * cx + plane[e, 2] * cw
                dist = math.sqrt((cx - xs) ** 2 + (cw - ws) ** 2 + (ch - hs) ** 2)
                if dist < far_ratio * size[e]:
                    far = False
                if constant:
                    # eq. 12: the steady integrals once, times K1, K2 at the centroid per S
                    if far:
                        element_p1_p2_far_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2],
                                            sigma[e], fam[e], xs, ws, hs, s0, M, go2,
                                            wo2, Q1, Q2, work)
                    elif dist >= near_ratio * size[e]:
                        element_p1_p2_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                        fam[e], xs, ws, hs, s0, M, go3, wo3, gi3, wi3,
                                        Q1, Q2, work, u1, u2, ud)
                    else:
                        element_p1_p2_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                        fam[e], xs, ws, hs, s0, M, go, wo, gi, wi,
                                        Q1, Q2, work, u1, u2, ud)
                    qc = (cx - xs) ** 2 - (cw - ws) ** 2 - (ch - hs) ** 2
                    rc = np.sqrt(complex(qc))
                    for j in range(nk):
                        S = 1j * s[j]
                        ph = np.exp(S * M * (cx - xs))
                        k1c = 2.0 * np.cosh(S * rc) * ph
                        k2c = (2.0 * np.cosh(S * rc) - 2.0 * S * rc * np.sinh(S * rc)) * ph
                        for k in range(4):
                            P1[j, k] = Q1[0, k] * (0.5 * k1c)
                            P2[j, k] = Q2[0, k] * (0.5 * k2c)
                elif far:
                    element_p1_p2_far_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                        fam[e], xs, ws, hs, s, M, go2, wo2, P1, P2, work)
                elif dist >= near_ratio * size[e]:
                    element_p1_p2_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                    fam[e], xs, ws, hs, s, M, go3, wo3, gi3, wi3, P1, P2,
                                    work, tmp1, tmp2, deriv)
                else:
                    element_p1_p2_k(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                    fam[e], xs, ws, hs, s, M, go, wo, gi, wi, P1, P2,
                                    work, tmp1, tmp2, deriv)
                for j in range(nk):
                    green_x = green * (1j * s[j]) * M
                    for k in range(4):
                        col = elements[e, k]
                        p1 = P1[j, k]
                        P2m[j, i, col] += P2[j, k] + green_x * n_x[e] * p1
                        if conormal != 0.0 and fam[e] == 0:
                            # Ψ' = (n·∇φ)/U|∇| − (M²/β²) N_X Φ_X: the implicit conormal part
                            a0 = 0 if k < 2 else 3
                            a1 = 1 if k < 2 else 2
                            dxe = xw[e, a1, 0] - xw[e, a0, 0]
                            if dxe > 0.0:
                                cfac = conormal * n_x[e] * p1 / dxe
                                P2m[j, i, elements[e, a1]] -= cfac
                                P2m[j, i, elements[e, a0]] += cfac
                        Bm[j, i, plan_node[col]] -= p1 * n_z[e]
                        rt[j, i] -= p1 * psi_thick[e]
    return P2m, Bm, rt


def max_trig_argument(surface, mach: float, s) -> float:
    """An upper bound of |s R'| and |s M ΔX| over all point/element pairs (the arguments of
    the sines and cosines): max|s| · max(1, M) · the PG diameter of surface and points."""
    beta = math.sqrt(mach * mach - 1.0)
    pts, _ = surface.collocation()
    nodes = surface.nodes
    every = np.vstack([nodes, pts, pts * [1.0, -1.0, 1.0]]) / [beta, 1.0, 1.0]
    diameter = float(np.linalg.norm(np.ptp(every, axis=0)))
    return float(np.max(np.abs(s))) * max(1.0, mach) * diameter


def assemble_frequencies(surface, mach: float, s, *, kernel: str = "exact",
                         formulation=DEFAULT_FORMULATION, threads: int | None = None):
    """(P2 (nk, n, n), B (nk, n, n_plan), r_thick (nk, n), p2_rowsum (nk, n)) at Mach ``mach``
    for S_j = i s_j, ``s`` (nk,) real (1/m; :func:`harmonic_s`), one pass over the element
    pairs; entry j is what :func:`.influence.assemble` gives for S = i s_j (``kernel``,
    ``formulation`` as there). ``threads``: Numba threads for this call (None: Numba's
    current setting); the result does not depend on it. Beyond the range of the vectorised
    sine (:data:`solver_core.aero.bem.common.trig.MAX_ARGUMENT`, far above any table's
    s·R') each s_j is assembled by the reference path instead."""
    s = np.ascontiguousarray(np.asarray(s, float).ravel())
    if s.size == 0 or not np.all(np.isfinite(s)):
        raise ValueError(f"assemble_frequencies: s = {s!r}: need finite values")
    with _threads(threads):
        if max_trig_argument(surface, mach, s) > MAX_ARGUMENT:
            parts = [assemble(surface, mach, 1j * sj, kernel=kernel, formulation=formulation)
                     for sj in s]
            return tuple(np.stack([part[m] for part in parts]) for m in range(4))
        beta = math.sqrt(mach * mach - 1.0)
        fr, centroid, size, n_z, psi_thick, n_x = _element_data(surface, beta)
        go, wo, gi, wi, go2, wo2, gi2, wi2, go3, wo3, gi3, wi3 = _rules()
        pts, _ = surface.collocation()
        Xc = np.column_stack([pts[:, 0] / beta, pts[:, 1], pts[:, 2]])
        P2m, Bm, rt = _assemble_kernel_k(
            np.ascontiguousarray(Xc), surface.elements, surface.plan_node,
            surface.plan.n_nodes, fr["xw"], np.ascontiguousarray(fr["plane"]), fr["hax"],
            fr["fam"], np.ascontiguousarray(fr["sigma"]), size, n_z, n_x, psi_thick, s,
            float(mach), go, wo, gi, wi, go2, wo2, go3, wo3, gi3, wi3, FAR_RATIO, NEAR_RATIO,
            CONE_MARGIN, kernel == "constant", _conormal_weight(formulation, mach, beta),
            float(formulation.convective_coefficient))
    return P2m, Bm, rt, P2m.sum(axis=2).real


@contextlib.contextmanager
def _threads(threads: int | None):
    """Numba's thread count set to ``threads`` for the block (None: unchanged)."""
    if threads is None:
        yield
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(int(threads))
    try:
        yield
    finally:
        numba.set_num_threads(previous)
