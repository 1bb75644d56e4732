"""Assembly of the direct-BEM influence matrices of eq. 18 on the closed, mirrored surface.

At each surface node i (collocation point X_i, eq. 9 with the exact kernels of eqs. 10–11)

    4π E_i Φ_i = − Σ_e Σ_k P1_{e,k}(X_i) Ψ'_{e,k} + Σ_e Σ_k P2_{e,k}(X_i) Φ_{node(e,k)},

summed over the elements e of the half wing and of its mirror image (y → −y; symmetric flow:
the mirror element's integrals at X_i are the element's own at the mirrored point
(X_i, −Y_i, Z_i), the kernels being even in ΔY). Only elements reaching into the fore-cone of
X_i are integrated (:func:`element_p1_p2` returns at once for the others).

Outputs (per Mach and Laplace variable S):
- ``P2`` (n, n) complex: the doublet matrix, A = diag(4πE) − P2;
- ``B`` (n, n_plan) complex: −Σ P1 N_Z,e mapped to the planform node of each corner, so that
  for the motion problem (Ψ' = N_Z (i(k/b) w + ∂w/∂x), eq. 31 with the element's normal)
  the right-hand side is B @ (i(k/b) w + ∂w/∂x) at the planform nodes;
- ``r_thick`` (n,) complex: −Σ P1 Ψ'_thick,e, the steady thickness right-hand side with
  Ψ'_thick,e = −N_X,e/β, constant on each planar element (first-order tangency, eq. 4 with
  ∂Φ/∂N' = n·∇φ/U · |∇_PG|⁻¹; derivation in docs/DIRECT_BEM.md);
- ``p2_rowsum`` (n,): Σ_j P2_ij; at S = 0 the interior constant potential gives
  Σ_j P2_ij = −4π E_int = −2π at every smooth collocation point (a check, DIRECT_BEM.md §3).

Two formulation options (:mod:`.formulation`) enter here: the coefficient c of the
first-order Green term c·S·M·N_X·G·Φ (derived: 2), added to the doublet matrix, and the
implicit conormal part of the boundary condition, −(M²/β²) N_X Φ_X with Φ_X the chordwise
difference quotient of the element's nodal potentials (off by default).

Hot loop compiled with Numba (cache=True). :func:`assemble_reference` is the plain loop over
element pairs in Python, kept to test the compiled loop.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from solver_core.aero.bem.direct.element import element_p1_p2, element_p1_p2_far, gauss_legendre
from solver_core.aero.bem.direct.formulation import DEFAULT_FORMULATION
from solver_core.numba_cache import njit

__all__ = ["assemble", "assemble_reference", "RULES"]

#: Gauss orders (outer θ, inner τ) for near and mid-distance elements; for far elements
#: wholly inside the cone a plain tensor rule (first entry) in the element parameters.
RULES = {"near": (12, 12), "mid": (8, 8), "far": (4, 4)}
#: An element counts as far when its centroid is more than this many element sizes away.
FAR_RATIO = 4.0
#: A far element's corners must have R'² above this many element sizes² (clear of the cone).
CONE_MARGIN = 4.0
#: Elements closer than this many sizes use the near rule; between it and FAR_RATIO the mid.
NEAR_RATIO = 1.5


def _rules():
    g = [gauss_legendre(n) for n in (*RULES["near"], *RULES["far"], *RULES["mid"])]
    return tuple(np.ascontiguousarray(a) for pair in g for a in pair)


def _element_data(surface, beta):
    fr = surface.pg_frames(beta)
    xw = fr["xw"]
    centroid = xw.mean(axis=1)
    size = np.max(np.linalg.norm(fr["X"][surface.elements] -
                                 fr["X"][surface.elements].mean(axis=1)[:, None, :], axis=2),
                  axis=1)
    J = np.sqrt(1.0 + fr["plane"][:, 1] ** 2 + fr["plane"][:, 2] ** 2)
    n_x = -fr["sigma"] * fr["plane"][:, 1] / J
    # N_Z of the element: the H-component for wing surfaces, 0 on the tip face (H = Y)
    n_z = np.where(fr["hax"] == 2, fr["sigma"] / J, 0.0)
    psi_thick = -n_x / beta
    return fr, centroid, size, n_z, psi_thick, n_x


@njit(cache=True, parallel=True)
def _assemble_kernel(X, elements, plan_node, n_plan, xw, plane, hax, fam, sigma, size, n_z,
                     n_x, psi_thick, S, M, go, wo, gi, wi, go2, wo2, gi2, wi2, go3, wo3, gi3, wi3,
                     far_ratio, near_ratio, cone_margin, constant, conormal, green):
    n = X.shape[0]
    n_el = elements.shape[0]
    P2m = np.zeros((n, n), dtype=np.complex128)
    Bm = np.zeros((n, n_plan), dtype=np.complex128)
    rt = np.zeros(n, dtype=np.complex128)
    green_x = green * S * M
    for i in prange(n):
        P1 = np.zeros(4, dtype=np.complex128)
        P2 = np.zeros(4, dtype=np.complex128)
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
                # far and wholly inside the cone: low-order rule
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
                S_el = 0j if constant else S
                if far:
                    element_p1_p2_far(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e],
                                      fam[e], xs, ws, hs, S_el, M, go2, wo2, P1, P2)
                elif dist >= near_ratio * size[e]:
                    element_p1_p2(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e], fam[e],
                                  xs, ws, hs, S_el, M, go3, wo3, gi3, wi3, P1, P2)
                else:
                    element_p1_p2(xw[e], plane[e, 0], plane[e, 1], plane[e, 2], sigma[e], fam[e],
                                  xs, ws, hs, S_el, M, go, wo, gi, wi, P1, P2)
                if constant:
                    # eq. 12: K1, K2 frozen at the centroid, times the steady integrals
                    qc = (cx - xs) ** 2 - (cw - ws) ** 2 - (ch - hs) ** 2
                    rc = np.sqrt(complex(qc))
                    ph = np.exp(S * M * (cx - xs))
                    k1c = 2.0 * np.cosh(S * rc) * ph
                    k2c = (2.0 * np.cosh(S * rc) - 2.0 * S * rc * np.sinh(S * rc)) * ph
                    for k in range(4):
                        P1[k] *= 0.5 * k1c
                        P2[k] *= 0.5 * k2c
                for k in range(4):
                    j = elements[e, k]
                    P2m[i, j] += P2[k] + green_x * n_x[e] * P1[k]
                    if conormal != 0.0 and fam[e] == 0:
                        # Ψ' = (n·∇φ)/U|∇| − (M²/β²) N_X Φ_X: the implicit conormal part
                        a0 = 0 if k < 2 else 3
                        a1 = 1 if k < 2 else 2
                        dxe = xw[e, a1, 0] - xw[e, a0, 0]
                        if dxe > 0.0:
                            cfac = conormal * n_x[e] * P1[k] / dxe
                            P2m[i, elements[e, a1]] -= cfac
                            P2m[i, elements[e, a0]] += cfac
                    Bm[i, plan_node[j]] -= P1[k] * n_z[e]
                    rt[i] -= P1[k] * psi_thick[e]
    return P2m, Bm, rt


def assemble(surface, mach: float, S: complex, *, kernel: str = "exact",
             formulation=DEFAULT_FORMULATION):
    """(P2 (n, n), B (n, n_plan), r_thick (n,), p2_rowsum (n,)) for Mach ``mach`` and PG
    Laplace variable ``S`` (module docstring); all complex except the row sums. Row i is
    collocated at ``surface.collocation()[0][i]`` (the node, or an offset point: see
    :meth:`ClosedSurface.collocation`). ``kernel`` "exact" (K1, K2 of eqs. 10–11 inside the
    integrals) or "constant" (eq. 12: the steady integrals times K1, K2 at the element
    centroid); ``formulation`` a :class:`DirectBemFormulation` (its convective coefficient
    and conormal term are used here)."""
    beta = math.sqrt(mach * mach - 1.0)
    fr, centroid, size, n_z, psi_thick, n_x = _element_data(surface, beta)
    go, wo, gi, wi, go2, wo2, gi2, wi2, go3, wo3, gi3, wi3 = _rules()
    pts, _ = surface.collocation()
    Xc = np.column_stack([pts[:, 0] / beta, pts[:, 1], pts[:, 2]])
    P2m, Bm, rt = _assemble_kernel(
        np.ascontiguousarray(Xc), surface.elements, surface.plan_node, surface.plan.n_nodes,
        fr["xw"], np.ascontiguousarray(fr["plane"]), fr["hax"], fr["fam"],
        np.ascontiguousarray(fr["sigma"]), size, n_z, n_x, psi_thick, complex(S), float(mach),
        go, wo, gi, wi, go2, wo2, gi2, wi2, go3, wo3, gi3, wi3, FAR_RATIO, NEAR_RATIO, CONE_MARGIN,
        kernel == "constant",
        _conormal_weight(formulation, mach, beta), float(formulation.convective_coefficient))
    return P2m, Bm, rt, P2m.sum(axis=1).real


def _conormal_weight(formulation, mach: float, beta: float) -> float:
    """Factor M²/β² of the conormal term −(M²/β²) N_X Φ_X when it is kept, else 0."""
    return (1.0 if formulation.conormal_term else 0.0) * mach * mach / (beta * beta)


def assemble_reference(surface, mach: float, S: complex, *, order=RULES["near"],
                       formulation=DEFAULT_FORMULATION):
    """Plain-Python twin of :func:`assemble` (one rule for every pair, no far shortcut)."""
    beta = math.sqrt(mach * mach - 1.0)
    fr, centroid, size, n_z, psi_thick, n_x = _element_data(surface, beta)
    go, wo = gauss_legendre(order[0])
    gi, wi = gauss_legendre(order[1])
    pts, _ = surface.collocation()
    X = np.column_stack([pts[:, 0] / beta, pts[:, 1], pts[:, 2]])
    n = surface.n_nodes
    P2m = np.zeros((n, n), complex)
    Bm = np.zeros((n, surface.plan.n_nodes), complex)
    rt = np.zeros(n, complex)
    P1 = np.zeros(4, complex)
    P2 = np.zeros(4, complex)
    kernel = element_p1_p2.py_func
    green = float(formulation.convective_coefficient)
    conormal = _conormal_weight(formulation, mach, beta)
    for i in range(n):
        for ys in (X[i, 1], -X[i, 1]):
            for e in range(surface.n_elements):
                ws, hs = (ys, X[i, 2]) if fr["hax"][e] == 2 else (X[i, 2], ys)
                H0, p, q = fr["plane"][e]
                kernel(fr["xw"][e], H0, p, q, fr["sigma"][e], fr["fam"][e], X[i, 0], ws, hs,
                       complex(S), float(mach), go, wo, gi, wi, P1, P2)
                corners = surface.elements[e]
                for k, j in enumerate(corners):
                    P2m[i, j] += P2[k] + green * S * mach * n_x[e] * P1[k]
                    if conormal != 0.0 and fr["fam"][e] == 0:
                        # Φ_X of corner k's chord line: the difference quotient between the
                        # element's fore and aft corners on it (corners 0-1 and 3-2)
                        fore, aft = (0, 1) if k < 2 else (3, 2)
                        dxe = fr["xw"][e, aft, 0] - fr["xw"][e, fore, 0]
                        if dxe > 0.0:
                            cfac = conormal * n_x[e] * P1[k] / dxe
                            P2m[i, corners[aft]] -= cfac
                            P2m[i, corners[fore]] += cfac
                    Bm[i, surface.plan_node[j]] -= P1[k] * n_z[e]
                    rt[i] -= P1[k] * psi_thick[e]
    return P2m, Bm, rt, P2m.sum(axis=1).real
