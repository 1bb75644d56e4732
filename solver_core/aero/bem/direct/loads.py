"""Pressures, nodal forces and thickness drag of the direct BEM (eqs. 19, 23–28).

Φ = φ/U (m; PG length unit ℓ = 1 m) at the upper and lower surface nodes, time dependence
e^{iωt}, ω/U = k/b. Linearized Bernoulli (eq. 19) on each surface:

    C_p = −2 (i (k/b) Φ + ∂Φ/∂x),

with ∂/∂x the streamwise derivative of the bilinear interpolation (eq. 24) on the planform.
The lifting pressure Δp = p_lower − p_upper (docs/NOTATION.md) is

    ΔC_p = 2 F (i (k/b) + ∂/∂x)(Φ_upper − Φ_lower),    F the eq. 23 bracket (or 1),

and the nodal forces (eqs. 26–28) F/q = 2 (i (k/b) C + D)(Φ_upper − Φ_lower) with the
planform matrices C = ∫N F Nᵀ dA, D = ∫N F ∂Nᵀ/∂x dA of
:func:`solver_core.aero.bem.common.forces.force_matrices` (reused: the direct and the mean-plane
BEM share the planform force points). Forces are net z-forces at the planform nodes; the
x-components of the surface normals are O(t/c) and dropped, as in eq. 26.

Thickness wave drag (both surfaces, outward normals n_x = −dz_t/dx on each):
D/q = ∫ (C_p,upper + C_p,lower) dz_t/dx dA.
"""
from __future__ import annotations

import numpy as np

from solver_core.aero.bem.common.forces import force_matrices

__all__ = ["planform_forces", "split_surfaces", "thickness_drag_from_potential",
           "force_matrices"]


def split_surfaces(surface, phi: np.ndarray):
    """(Φ_upper, Φ_lower) at the planform nodes, each (n_plan, ...) from surface values."""
    n_plan = surface.plan.n_nodes
    phi = np.asarray(phi)
    return phi[:n_plan], phi[n_plan:2 * n_plan]


def planform_forces(surface, phi: np.ndarray, k_over_b: float, matrices) -> np.ndarray:
    """Net z-force / q (m²) at the planform nodes, shape of ``phi`` minus the surface doubling.

    ``phi`` (n_surface_nodes, m) complex; ``matrices`` = (C, D) from :func:`force_matrices`.
    """
    C, D = matrices
    up, lo = split_surfaces(surface, phi)
    jump = up - lo
    return 2.0 * (1j * k_over_b * (C @ jump) + D @ jump)


def thickness_drag_from_potential(surface, wing, phi_thickness: np.ndarray, n_gauss: int = 4) -> float:
    """Wave drag / q (m²) of the half wing from the steady thickness potential (both surfaces).

    D/q = ∫ (C_p,u + C_p,l) dz_t/dx dA, C_p = −2 ∂Φ/∂x of the bilinear nodal potential on
    each planform quadrilateral (x linear in the chordwise parameter at fixed y), Gauss
    n_gauss × n_gauss per element, the slope sampled inside the element (a ridge on a grid
    line is seen from each side).
    """
    up, lo = split_surfaces(surface, np.asarray(phi_thickness).real)
    phi = (up + lo)[surface.plan.quads]                          # (n_el, 4), sum of both
    y1, y2, xf1, xa1, xf2, xa2 = (np.asarray(a, float) for a in surface.plan.element_geometry())
    g, w = np.polynomial.legendre.leggauss(n_gauss)
    g, w = 0.5 * (g + 1.0), 0.5 * w
    s, t = np.meshgrid(g, g, indexing="ij")
    ww = np.outer(w, w).ravel()
    s, t = s.ravel(), t.ravel()
    xf = xf1[:, None] + t * (xf2 - xf1)[:, None]
    xa = xa1[:, None] + t * (xa2 - xa1)[:, None]
    width = xa - xf
    x = xf + s * width
    y = y1[:, None] + t * (y2 - y1)[:, None]
    # ∂N/∂s of (1−s)(1−t), s(1−t), s t, (1−s) t; ∂/∂x = ∂/∂s / width at fixed y
    dphids = (-(1 - t) * phi[:, [0]] + (1 - t) * phi[:, [1]] + t * phi[:, [2]] - t * phi[:, [3]])
    safe = np.where(width > 0.0, width, 1.0)
    cp_sum = -2.0 * dphids / safe
    slope = np.asarray(wing.half_thickness_slope_x(x, y), float)
    return float(np.sum(cp_sum * slope * width * (y2 - y1)[:, None] * ww))
