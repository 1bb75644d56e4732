"""Infinite plate spline (Harder & Desmarais 1972; the paper's eqs. 29–30, METHOD.md §5).

The deflection of an infinite plate loaded by point forces F_i at the structural points
(x_i, y_i) is

    w(x, y) = a0 + a1·x + a2·y + Σ_i F_i K(r_i),   K(r) = r² ln r²,

with Σ F_i = Σ x_i F_i = Σ y_i F_i = 0 (the plate is in equilibrium). Requiring w to
take the given values w_s at the structural points fixes F and a:

    C [a; F] = [0; w_s],   C = [[0, Pᵀ], [P, K_ss]],   P = [1, x_s, y_s]   (n_s, 3).

At aerodynamic points, w_a = [P_a, K_as] C⁻¹ [0; I] w_s = G w_s (eq. 29), and the streamwise
slope ∂w/∂x = [0, 1, 0 | ∂K/∂x] C⁻¹ [0; I] w_s = G_x w_s with ∂K/∂x = 2Δx(1 + ln r²).
Forces go back with the transposes, F_s = Gᵀ F_a (eq. 30), which conserves the total
force and the moments about both axes because G reproduces 1, x and y exactly.

Coordinates are centred and divided by the larger extent of the structural points
before K is formed. This conditions C without changing the interpolant: scaling r by
1/L turns K into K/L² − (ln L²/L²)·r², and Σ F_i r_i² = Σ F_i (x_i² + y_i²) is a
constant under the three equilibrium constraints, absorbed by a0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from solver_core.errors import InputError

__all__ = ["SplineInputError", "SurfaceSpline", "infinite_plate_spline", "plate_kernel",
           "plate_kernel_dx"]


class SplineInputError(InputError):
    """Invalid spline points (too few, duplicated, collinear, non-finite)."""


def plate_kernel(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """K = r² ln r² (dimensionless, coordinates already scaled), 0 at r = 0."""
    r2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        k = r2 * np.log(r2)
    return np.where(r2 > 0.0, k, 0.0)


def plate_kernel_dx(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """∂K/∂x = 2Δx(1 + ln r²), with its limit 0 at r = 0."""
    r2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 2.0 * dx * (1.0 + np.log(r2))
    return np.where(r2 > 0.0, d, 0.0)


@dataclass(frozen=True)
class SurfaceSpline:
    """Interpolation matrices from structural to aerodynamic points.

    ``G`` (n_a, n_s): w_a = G w_s (eq. 29, m per m); ``G_x`` (n_a, n_s): ∂w/∂x at the
    aerodynamic points (1/m per m of structural deflection). Forces: F_s = Gᵀ F_a (eq. 30).
    """

    G: np.ndarray
    G_x: np.ndarray

    def deflection(self, w_structure: np.ndarray) -> np.ndarray:
        """w at the aerodynamic points (n_a, n_cases) from (n_s, n_cases)."""
        return self.G @ w_structure

    def slope_x(self, w_structure: np.ndarray) -> np.ndarray:
        """∂w/∂x at the aerodynamic points (n_a, n_cases) from (n_s, n_cases)."""
        return self.G_x @ w_structure

    def forces_to_structure(self, force_aero: np.ndarray) -> np.ndarray:
        """Equivalent structural forces Gᵀ F_a (eq. 30), (n_s, n_cases)."""
        return self.G.T @ force_aero


def _points(name: str, xy) -> np.ndarray:
    a = np.asarray(xy, dtype=float)
    if a.ndim != 2 or a.shape[1] < 2:
        raise SplineInputError(f"spline: {name} shape {a.shape}: must be (n, 2) (x, y in m)")
    a = a[:, :2]
    if not np.all(np.isfinite(a)):
        raise SplineInputError(f"spline: {name} has non-finite coordinates")
    return a


def infinite_plate_spline(structure_xy, aero_xy) -> SurfaceSpline:
    """Build G and G_x (module docstring) from structural points (n_s, 2 or 3) and
    aerodynamic points (n_a, 2 or 3), coordinates in m (z ignored: planar spline)."""
    s = _points("structure points", structure_xy)
    a = _points("aero points", aero_xy)
    n = s.shape[0]
    if n < 3:
        raise SplineInputError(f"spline: {n} structure points: need at least 3")
    centre = s.mean(axis=0)
    scale = float(np.max(np.ptp(s, axis=0)))
    if scale <= 0.0:
        raise SplineInputError("spline: structure points all coincide")
    ss = (s - centre) / scale
    aa = (a - centre) / scale
    _check_distinct(ss)
    p_s = np.column_stack([np.ones(n), ss])
    if np.linalg.matrix_rank(p_s, tol=1e-10) < 3:
        raise SplineInputError("spline: structure points are collinear; a plate spline "
                               "needs points spanning the plane")
    k_ss = plate_kernel(ss[:, None, 0] - ss[None, :, 0], ss[:, None, 1] - ss[None, :, 1])
    c = np.zeros((n + 3, n + 3))
    c[:3, 3:] = p_s.T
    c[3:, :3] = p_s
    c[3:, 3:] = k_ss
    dx = aa[:, None, 0] - ss[None, :, 0]
    dy = aa[:, None, 1] - ss[None, :, 1]
    row = np.column_stack([np.ones(len(aa)), aa, plate_kernel(dx, dy)])
    row_x = np.column_stack([np.zeros(len(aa)), np.ones(len(aa)), np.zeros(len(aa)),
                             plate_kernel_dx(dx, dy)])
    # G = row·C⁻¹·[0; I]. C is symmetric, so solve with the (fewer) evaluation rows as
    # right-hand sides: (row·C⁻¹)ᵀ = C⁻¹·rowᵀ, and G is its lower block transposed.
    # (LU rather than the symmetric-indefinite solver: measured 3× faster here)
    y = sla.lu_solve(sla.lu_factor(c), np.vstack([row, row_x]).T)    # (n+3, 2 n_a)
    n_a = len(aa)
    return SurfaceSpline(G=np.ascontiguousarray(y[3:, :n_a].T),
                         G_x=np.ascontiguousarray(y[3:, n_a:].T) / scale)


def _check_distinct(ss: np.ndarray) -> None:
    order = np.lexsort((ss[:, 1], ss[:, 0]))
    d = np.diff(ss[order], axis=0)
    dup = np.flatnonzero(np.all(np.abs(d) < 1e-12, axis=1))
    if dup.size:
        i, j = order[dup[0]], order[dup[0] + 1]
        raise SplineInputError(
            f"spline: structure points {i} and {j} coincide at {ss[i]} (scaled); "
            "merge them before splining")
