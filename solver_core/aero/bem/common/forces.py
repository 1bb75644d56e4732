"""Planform force matrices of both BEM formulations (eqs. 19, 23–28).

With Φ = φ/U (m) bilinear on the planform elements (eq. 24), time dependence e^{iωt} and
ω/U = k/b, the linearized Bernoulli relation (eq. 19) gives on each surface

    C_p = −2 (i (k/b) Φ + ∂Φ/∂x),

so the lifting pressure Δp = p_lower − p_upper (docs/NOTATION.md) of a potential jump
Φ_upper − Φ_lower = 2Φ_a is

    ΔC_p = C_p,lower − C_p,upper = 4 F (i (k/b) Φ_a + ∂Φ_a/∂x),   F the eq. 23 factor (or 1).

Nodal forces (eq. 26) F_n = ∫ N_n Δp dA, assembled (eqs. 27–28) as
F/q = 4 (i (k/b) C + D) Φ_a with C_mn = ∫ N_m F N_n dA, D_mn = ∫ N_m F ∂N_n/∂x dA (m², m),
integrated by 3×3 Gauss on each planform quadrilateral (two sides of constant y, so
y is linear in η and x is linear in ξ along each row). The mean-plane BEM solves for Φ_a
itself; the direct BEM for Φ_upper and Φ_lower (its loads use 2 (i (k/b) C + D)(Φ_u − Φ_l)).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from solver_core.aero.thickness import wing_pressure_factor

__all__ = ["force_matrices", "row_lifting_pressure", "planform_gauss_points", "PlanformForces"]

_G = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_W = np.array([5.0, 8.0, 5.0]) / 9.0


def planform_gauss_points(mesh):
    """Per element and Gauss point: x, y (m), |J| w (m²), shape N (4,), ∂N/∂x (4,) (1/m)."""
    y1, y2, xf1, xa1, xf2, xa2 = (np.asarray(a, float) for a in mesh.element_geometry())
    s = 0.5 * (_G + 1.0)
    w = 0.5 * _W
    S, T = np.meshgrid(s, s, indexing="ij")
    WW = np.outer(w, w)
    S, T, WW = S.ravel(), T.ravel(), WW.ravel()
    xf = xf1[:, None] + T[None, :] * (xf2 - xf1)[:, None]
    xa = xa1[:, None] + T[None, :] * (xa2 - xa1)[:, None]
    width = xa - xf
    x = xf + S[None, :] * width
    y = y1[:, None] + T[None, :] * (y2 - y1)[:, None]
    jw = width * (y2 - y1)[:, None] * WW[None, :]
    N = np.stack([(1 - S) * (1 - T), S * (1 - T), S * T, (1 - S) * T], axis=-1)  # (9, 4)
    dNds = np.stack([-(1 - T), (1 - T), T, -T], axis=-1)
    safe = np.where(width > 0.0, width, 1.0)
    dNdx = dNds[None, :, :] / safe[:, :, None]
    return x, y, jw, N, dNdx


def force_matrices(mesh, factor=None):
    """(C, D) sparse (n_nodes, n_nodes): C = ∫ N F Nᵀ dA (m²), D = ∫ N F ∂Nᵀ/∂x dA (m).

    ``factor`` is None (F = 1) or a callable F(x, y) of arrays (the eq. 23 bracket).
    """
    x, y, jw, N, dNdx = planform_gauss_points(mesh)
    f = np.ones_like(x) if factor is None else np.asarray(factor(x, y), float)
    wf = jw * f                                            # (n_el, 9)
    c_loc = np.einsum("eg,ga,gb->eab", wf, N, N)
    d_loc = np.einsum("eg,ga,egb->eab", wf, N, dNdx)
    q = mesh.quads
    rows = np.repeat(q, 4, axis=1).ravel()
    cols = np.tile(q, (1, 4)).ravel()
    n = mesh.n_nodes
    C = sp.csr_matrix((c_loc.ravel(), (rows, cols)), shape=(n, n))
    D = sp.csr_matrix((d_loc.ravel(), (rows, cols)), shape=(n, n))
    return C, D


def row_lifting_pressure(mesh, phi, k_over_b: float, factor=None):
    """ΔC_p along each span row of the grid at the midpoints of its chord segments.

    ``phi`` (n_nodes,) complex Φ_a. Returns (y (n_rows,), x_mid (n_rows, n_chord),
    dcp (n_rows, n_chord) complex); ``factor`` as in :func:`force_matrices`.
    """
    node_of = mesh.node_of
    gx = mesh.grid_x
    p = np.asarray(phi)[node_of]
    dx = np.diff(gx, axis=1)
    safe = np.where(dx > 0.0, dx, 1.0)
    dphidx = np.diff(p, axis=1) / safe
    x_mid = 0.5 * (gx[:, 1:] + gx[:, :-1])
    p_mid = 0.5 * (p[:, 1:] + p[:, :-1])
    y = mesh.grid_y[:, 0]
    f = 1.0 if factor is None else factor(x_mid, np.broadcast_to(y[:, None], x_mid.shape))
    return y, x_mid, 4.0 * f * (1j * k_over_b * p_mid + dphidx)


class PlanformForces:
    """Mixin: eq. 23 factor and eq. 27 force matrices on the planform mesh ``force_mesh``.

    Needs ``wing``, ``thickness``, ``gamma`` and ``force_mesh`` on the model."""

    def pressure_factor(self, mach: float):
        """Callable F(x, y) of eq. 23 (normal Mach number), or None without thickness."""
        if not self.thickness:
            return None
        return wing_pressure_factor(self.wing, mach, gamma=self.gamma)

    def force_matrices(self, mach: float):
        """(C, D) of eq. 27 on ``force_mesh`` (with the eq. 23 factor at ``mach``), cached."""
        forces = self.__dict__.setdefault("_forces", {})
        key = round(float(mach), 12) if self.thickness else None
        if key not in forces:
            forces[key] = force_matrices(self.force_mesh, self.pressure_factor(mach))
        return forces[key]
