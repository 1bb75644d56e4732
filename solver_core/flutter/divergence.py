"""Static divergence: the real root of the flutter equation crossing zero (s = 0).

At s = 0 the p-k equation reduces to [K − q Q^R(M, k→0)] ξ = 0, so the divergence dynamic
pressures are the real positive eigenvalues q of K ξ = q Q^R(0) ξ and V_div = sqrt(2q/ρ).
Q^R(0) is the table's Q at its lowest reduced frequency (k = 0 when the table holds it).
"""
from __future__ import annotations

import numpy as np

from solver_core.tables.interpolate import MachSlice

__all__ = ["divergence_speeds"]


def divergence_speeds(stiffness: np.ndarray, mach_slice: MachSlice, density: float) -> np.ndarray:
    """Divergence speeds (m/s), increasing, shape (m,) (possibly empty).

    ``stiffness`` K_hh (n, n) N/m; ``density`` kg/m³. Only eigenvalues q that are real (|Im q|
    below 1e-6 |q|) and positive count.
    """
    q_re, _ = mach_slice.parts(float(mach_slice.k_grid[0]))
    # K ξ = q Q ξ  <=>  Q ξ = (1/q) K ξ: eigenvalues mu = 1/q of (Q, K), K positive definite.
    mu = np.linalg.eigvals(np.linalg.solve(stiffness, q_re))
    mu = mu[np.isfinite(mu)]
    real = mu[(np.abs(mu.imag) <= 1e-6 * np.abs(mu)) & (mu.real > 0)].real
    return np.sort(np.sqrt(2.0 / (density * real)))
