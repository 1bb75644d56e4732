"""Static divergence: the real root of the flutter equation crossing zero (s = 0).

At s = 0 the p-k equation reduces to [K − q Q^R(M, k→0)] ξ = 0, so the divergence dynamic
pressures are the real positive eigenvalues q of K ξ = q Q^R(0) ξ and V_div = sqrt(2q/ρ).
Q^R(0) is the table's Q at its lowest reduced frequency (k = 0 when the table holds it).

The pencil (K, Q^R) is solved as a generalized eigenproblem (QZ), never through K⁻¹: a
rigid-body (zero-stiffness) mode makes K singular. Such a mode coupled to the others by
Q^R just gives the root q = 0 (no divergence); one with no aerodynamic stiffness either
(its row and column of K and Q^R both zero) makes the pencil singular in that direction,
which QZ returns as α ≈ β ≈ 0 pairs — indeterminate, not divergence — and they are dropped.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from solver_core.tables.interpolate import MachSlice

__all__ = ["divergence_speeds", "divergence_pressures"]

#: Relative size (to ‖K‖, ‖Q^R‖) below which a QZ pair (α, β) counts as zero.
_PENCIL_TOL = 1e-10


def divergence_pressures(stiffness: np.ndarray, q_real: np.ndarray) -> np.ndarray:
    """Real positive eigenvalues q (Pa) of K ξ = q Q^R ξ, increasing, shape (m,).

    ``stiffness`` K (n, n) N/m; ``q_real`` Q^R (n, n) (force per dynamic pressure). Pairs of
    a singular pencil (α and β both ≈ 0, e.g. an uncoupled rigid-body mode without
    aerodynamic stiffness) and infinite q (β ≈ 0: no aerodynamic stiffness in that
    direction) are not divergence and are dropped; so is q = 0 (a rigid-body mode).
    """
    stiffness = np.asarray(stiffness, dtype=float)
    q_real = np.asarray(q_real, dtype=float)
    k_norm = max(np.linalg.norm(stiffness), np.finfo(float).tiny)
    q_norm = max(np.linalg.norm(q_real), np.finfo(float).tiny)
    alpha, beta = scipy.linalg.eig(stiffness, q_real, homogeneous_eigvals=True, right=False)
    a_zero = np.abs(alpha) <= _PENCIL_TOL * k_norm
    b_zero = np.abs(beta) <= _PENCIL_TOL * q_norm
    keep = ~a_zero & ~b_zero
    q = alpha[keep] / beta[keep]
    real = q[(np.abs(q.imag) <= 1e-6 * np.abs(q)) & (q.real > 0)].real
    return np.sort(real)


def divergence_speeds(stiffness: np.ndarray, mach_slice: MachSlice, density: float) -> np.ndarray:
    """Divergence speeds (m/s), increasing, shape (m,) (possibly empty).

    ``stiffness`` K_hh (n, n) N/m (may be singular: rigid-body modes); ``density`` kg/m³.
    Only eigenvalues q that are real (|Im q| below 1e-6 |q|) and positive count.
    """
    q_re, _ = mach_slice.parts(float(mach_slice.k_grid[0]))
    return np.sqrt(2.0 / density * divergence_pressures(stiffness, q_re))
