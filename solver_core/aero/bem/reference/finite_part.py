"""Closed-form steady doublet integrals: the corner formula (eq. 17) and the J relations.

For a bilinear element with tangents a1 = ∂X/∂ξ1, a2 = ∂X/∂ξ2 and R = X − X*, the steady
doublet kernel of eq. 14 with unit shape function is

    ∂/∂N'(1/R') dΣ = (R · a1 × a2) / R'³ dξ1 dξ2,

and, as Morino (1974) showed, it is the mixed derivative ∂²I_D/∂ξ1∂ξ2 of

    I_D(ξ1, ξ2) = arctan( −(R × a1 ⊙ R × a2) / (R' (R · a1 × a2)) ),   |arctan| ≤ π/2

with ordinary cross products and the supersonic dot a⊙b = a_x b_x − a_y b_y − a_z b_z
(checked here by quadrature; holds on the twisted bilinear surface too because the
constant-strength doublet is a closed form: its integral depends on the boundary only).
Hence, for an element wholly inside the Mach fore-cone (I_D smooth on it),

    J1 = A − B − C + D                                                      (eq. 17)

and, integrating by parts, the bilinear moments (the paper's list, which has misprints —
its L is the η2-moment K's partner and J2, J3 need no I, J, K, L — rewritten here from
the integration by parts itself and checked against quadrature):

    J2 = ∫∫ ξ1 (…) = A − B + C − D − E + F
    J3 = ∫∫ ξ2 (…) = A + B − C − D − G + H
    J4 = ∫∫ ξ1ξ2 (…) = A + B + C + D − E − F − G − H + M

with A = I_D(1,1), B = I_D(1,−1), C = I_D(−1,1), D = I_D(−1,−1), E = ∫I_D(ξ1, 1)dξ1,
F = ∫I_D(ξ1,−1)dξ1, G = ∫I_D(1,ξ2)dξ2, H = ∫I_D(−1,ξ2)dξ2, M = ∫∫I_D dξ1dξ2. These are
the paper's I1..I4 (eqs. 15–16) of the whole element. The edge and area integrals of
the bounded, smooth I_D are done by Gauss–Legendre.
"""
from __future__ import annotations

import numpy as np

from solver_core.errors import InputError
from solver_core.aero.bem.reference.quadrature import gauss_legendre

__all__ = ["corner_function", "steady_doublet_moments"]


def _sdot(a, b):
    return a[..., 0] * b[..., 0] - a[..., 1] * b[..., 1] - a[..., 2] * b[..., 2]


def corner_function(corners, collocation, xi1, xi2):
    """I_D(ξ1, ξ2) of eq. 17 at broadcastable arrays ξ1, ξ2 (radians, in [−π/2, π/2]).

    Only defined inside the fore-cone (R' > 0); raises InputError otherwise.
    """
    C = np.asarray(corners, dtype=float)
    c0 = C.sum(axis=0) / 4.0
    c1 = (-C[0] + C[1] + C[2] - C[3]) / 4.0
    c2 = (-C[0] - C[1] + C[2] + C[3]) / 4.0
    c12 = (C[0] - C[1] + C[2] - C[3]) / 4.0
    x1, x2 = np.broadcast_arrays(np.asarray(xi1, float), np.asarray(xi2, float))
    x1e, x2e = x1[..., None], x2[..., None]
    R = c0 + c1 * x1e + c2 * x2e + c12 * x1e * x2e - np.asarray(collocation, float)
    a1 = c1 + c12 * x2e
    a2 = c2 + c12 * x1e
    Q = _sdot(R, R)
    if np.any(Q <= 0.0) or np.any(R[..., 0] >= 0.0):
        raise InputError("corner_function: point outside the Mach fore-cone of the collocation "
                         "point: the corner formula needs an element wholly inside the cone")
    num = -_sdot(np.cross(R, a1), np.cross(R, a2))
    den = np.sqrt(Q) * np.einsum("...i,...i->...", R, np.cross(a1, a2))
    return np.arctan(num / den)


def steady_doublet_moments(corners, collocation, n=24):
    """(J1, J2, J3, J4) = ∫∫ (1, ξ1, ξ2, ξ1ξ2) (R·a1×a2)/R'³ dξ1dξ2 by the corner formula.

    The element must lie wholly inside the fore-cone. ``n`` Gauss points for the edge and
    area integrals of I_D. Dimensionless floats, shape (4,).
    """
    x, w = gauss_legendre(n)
    s, ws = 2.0 * x - 1.0, 2.0 * w
    ID = lambda a, b: corner_function(corners, collocation, a, b)  # noqa: E731
    A, B, C, D = ID(1.0, 1.0), ID(1.0, -1.0), ID(-1.0, 1.0), ID(-1.0, -1.0)
    E = ws @ ID(s, 1.0)
    F = ws @ ID(s, -1.0)
    G = ws @ ID(1.0, s)
    H = ws @ ID(-1.0, s)
    Mm = ws @ ID(s[:, None], s[None, :]) @ ws
    return np.array([
        A - B - C + D,
        A - B + C - D - E + F,
        A + B - C - D - G + H,
        A + B + C + D - E - F - G - H + Mm,
    ])
