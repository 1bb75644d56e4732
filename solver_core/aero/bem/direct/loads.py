"""Pressures, nodal forces and thickness drag of the direct BEM (eqs. 19, 23–28).

Φ = φ/U (m; PG length unit ℓ = 1 m) at the upper and lower surface nodes, time dependence
e^{iωt}, ω/U = k/b. Linearized Bernoulli (eq. 19) on each surface:

    C_p = −2 (i (k/b) Φ + ∂Φ/∂x),

with ∂/∂x the streamwise derivative of the bilinear interpolation (eq. 24) on the planform.
The lifting pressure Δp = p_lower − p_upper (docs/NOTATION.md) is

    ΔC_p = 2 F (i (k/b) + ∂/∂x)(Φ_upper − Φ_lower),    F the eq. 23 bracket (or 1),

and the nodal forces (eqs. 26–28) F/q = 2 (i (k/b) C + D)(Φ_upper − Φ_lower) with the
planform matrices C = ∫N F Nᵀ dA, D = ∫N F ∂Nᵀ/∂x dA of
:func:`solver_core.aero.bem.pressure.force_matrices` (reused: the direct and the mean-plane
BEM share the planform force points). Forces are net z-forces at the planform nodes; the
x-components of the surface normals are O(t/c) and dropped, as in eq. 26.

Thickness wave drag (both surfaces, outward normals n_x = −dz_t/dx on each):
D/q = ∫ (C_p,upper + C_p,lower) dz_t/dx dA.
"""
from __future__ import annotations

import numpy as np

from solver_core.aero.bem.pressure import force_matrices, thickness_drag
from solver_core.aero.thickness import GAMMA_AIR, thickness_coefficient

__all__ = ["pressure_factor", "planform_forces", "split_surfaces", "thickness_drag_from_potential",
           "force_matrices"]


def pressure_factor(wing, mach: float, *, gamma: float = GAMMA_AIR):
    """The eq. 23 bracket as a callable F(x, y) (normal Mach number M cos Λ_LE)."""
    coef = thickness_coefficient(mach, sweep=wing.planform.leading_edge_sweep, gamma=gamma)
    slope = wing.half_thickness_slope_x
    return lambda x, y: 1.0 + coef * slope(x, y)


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


def thickness_drag_from_potential(surface, wing, phi_thickness: np.ndarray) -> float:
    """Wave drag / q (m²) of the half wing from the steady thickness potential (both surfaces)."""
    up, lo = split_surfaces(surface, np.asarray(phi_thickness).real)
    return thickness_drag(surface.plan, 0.5 * (up + lo), wing.half_thickness_slope_x)
