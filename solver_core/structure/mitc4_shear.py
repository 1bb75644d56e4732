"""Transverse shear stiffness of a quadrilateral plate by MITC4 assumed strains.

Why this is hand-written: pyfe3d's ``Quad4`` integrates the transverse shear at one
point (Hughes et al. 1977), which leaves the global hourglass mode w = ±1 on a
checkerboard with zero energy unless w is fixed along a line. The HA145 Nastran
decks support the root at two grids only, and there that mode appears at 0 Hz
(measured); ``Quad4R``'s artificial hourglass control instead softens the torsion
mode of that deck by ~60 %, and splitting into ``Tria3DSG`` triangles stiffens it by
9-23 %. Nastran's CQUAD4 uses assumed transverse shear strains (MacNeal), for which
the standard published form is Bathe & Dvorkin's MITC4 (Int. J. Numer. Meth. Eng.
21, 367-383, 1985). So the element is pyfe3d's ``Quad4`` for membrane, bending and
drilling (its shear set to zero) plus this MITC4 shear term.

Kinematics as pyfe3d (element axes): γ_xz = w,x + r_y, γ_yz = w,y − r_x. The
covariant strains γ_ξ = w,ξ + r_y x,ξ − r_x y,ξ and γ_η = w,η + r_y x,η − r_x y,η are
sampled at the edge mid-points A (0, −1), C (0, 1) resp. D (−1, 0), B (1, 0) and
interpolated γ_ξ = ½(1−η)γ_ξ^A + ½(1+η)γ_ξ^C, γ_η = ½(1−ξ)γ_η^D + ½(1+ξ)γ_η^B;
[γ_xz, γ_yz] = J⁻¹ [γ_ξ, γ_η] with J = [[x,ξ, y,ξ], [x,η, y,η]]; 2×2 Gauss.

Element DOF order (12): node-major (w, r_x, r_y) in element axes.
A numba kernel (:func:`shear_stiffness`) and a plain reference
(:func:`shear_stiffness_reference`) are kept; a test compares them.
"""
from __future__ import annotations

import numpy as np

from solver_core.numba_cache import njit

__all__ = ["shear_stiffness", "shear_stiffness_reference"]

_SIGN_XI = np.array([-1.0, 1.0, 1.0, -1.0])
_SIGN_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
_GAUSS = 1.0 / np.sqrt(3.0)


def _covariant_rows(xy: np.ndarray, xi: float, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (12,) giving γ_ξ and γ_η at (ξ, η) from the element DOF."""
    n = 0.25 * (1 + _SIGN_XI * xi) * (1 + _SIGN_ETA * eta)
    n_xi = 0.25 * _SIGN_XI * (1 + _SIGN_ETA * eta)
    n_eta = 0.25 * _SIGN_ETA * (1 + _SIGN_XI * xi)
    x_xi, y_xi = n_xi @ xy[:, 0], n_xi @ xy[:, 1]
    x_eta, y_eta = n_eta @ xy[:, 0], n_eta @ xy[:, 1]
    row_xi, row_eta = np.zeros(12), np.zeros(12)
    row_xi[0::3], row_xi[1::3], row_xi[2::3] = n_xi, -n * y_xi, n * x_xi
    row_eta[0::3], row_eta[1::3], row_eta[2::3] = n_eta, -n * y_eta, n * x_eta
    return row_xi, row_eta


def shear_stiffness_reference(xy: np.ndarray, shear_rigidity: float) -> np.ndarray:
    """(12, 12) MITC4 shear stiffness; ``xy`` (4, 2) corners (m) in element axes,
    counter-clockwise; ``shear_rigidity`` k·G·⟨t⟩ (N/m). Readable reference path."""
    xy = np.asarray(xy, dtype=float)
    g_xi_a, _ = _covariant_rows(xy, 0.0, -1.0)
    g_xi_c, _ = _covariant_rows(xy, 0.0, 1.0)
    _, g_eta_d = _covariant_rows(xy, -1.0, 0.0)
    _, g_eta_b = _covariant_rows(xy, 1.0, 0.0)
    k = np.zeros((12, 12))
    for xi in (-_GAUSS, _GAUSS):
        for eta in (-_GAUSS, _GAUSS):
            n_xi = 0.25 * _SIGN_XI * (1 + _SIGN_ETA * eta)
            n_eta = 0.25 * _SIGN_ETA * (1 + _SIGN_XI * xi)
            jac = np.array([[n_xi @ xy[:, 0], n_xi @ xy[:, 1]],
                            [n_eta @ xy[:, 0], n_eta @ xy[:, 1]]])
            covariant = np.vstack([0.5 * (1 - eta) * g_xi_a + 0.5 * (1 + eta) * g_xi_c,
                                   0.5 * (1 - xi) * g_eta_d + 0.5 * (1 + xi) * g_eta_b])
            cartesian = np.linalg.solve(jac, covariant)
            k += shear_rigidity * abs(np.linalg.det(jac)) * cartesian.T @ cartesian
    return k


@njit(cache=True)
def _shear_kernel(xy, shear_rigidity, sign_xi, sign_eta, gauss, out):
    # tying rows: 0 γ_ξ at A (0,-1), 1 γ_ξ at C (0,1), 2 γ_η at D (-1,0), 3 γ_η at B (1,0)
    tying = np.zeros((4, 12))
    points = ((0.0, -1.0, 0), (0.0, 1.0, 0), (-1.0, 0.0, 1), (1.0, 0.0, 1))
    for p in range(4):
        xi, eta, direction = points[p]
        dxs = 0.0
        dys = 0.0
        for i in range(4):
            if direction == 0:
                d = 0.25 * sign_xi[i] * (1 + sign_eta[i] * eta)
            else:
                d = 0.25 * sign_eta[i] * (1 + sign_xi[i] * xi)
            dxs += d * xy[i, 0]
            dys += d * xy[i, 1]
        for i in range(4):
            n = 0.25 * (1 + sign_xi[i] * xi) * (1 + sign_eta[i] * eta)
            if direction == 0:
                d = 0.25 * sign_xi[i] * (1 + sign_eta[i] * eta)
            else:
                d = 0.25 * sign_eta[i] * (1 + sign_xi[i] * xi)
            tying[p, 3 * i] = d
            tying[p, 3 * i + 1] = -n * dys
            tying[p, 3 * i + 2] = n * dxs
    out[:, :] = 0.0
    for a in range(2):
        for b in range(2):
            xi = -gauss if a == 0 else gauss
            eta = -gauss if b == 0 else gauss
            j11 = j12 = j21 = j22 = 0.0
            for i in range(4):
                n_xi = 0.25 * sign_xi[i] * (1 + sign_eta[i] * eta)
                n_eta = 0.25 * sign_eta[i] * (1 + sign_xi[i] * xi)
                j11 += n_xi * xy[i, 0]
                j12 += n_xi * xy[i, 1]
                j21 += n_eta * xy[i, 0]
                j22 += n_eta * xy[i, 1]
            det = j11 * j22 - j12 * j21
            weight = shear_rigidity * abs(det)
            bxz = np.zeros(12)
            byz = np.zeros(12)
            for c in range(12):
                g_xi = 0.5 * (1 - eta) * tying[0, c] + 0.5 * (1 + eta) * tying[1, c]
                g_eta = 0.5 * (1 - xi) * tying[2, c] + 0.5 * (1 + xi) * tying[3, c]
                bxz[c] = (j22 * g_xi - j12 * g_eta) / det
                byz[c] = (-j21 * g_xi + j11 * g_eta) / det
            for r in range(12):
                for c in range(12):
                    out[r, c] += weight * (bxz[r] * bxz[c] + byz[r] * byz[c])
    return 0


def shear_stiffness(xy: np.ndarray, shear_rigidity: float) -> np.ndarray:
    """(12, 12) MITC4 shear stiffness (numba kernel); arguments as the reference."""
    xy = np.ascontiguousarray(xy, dtype=float)
    if xy.shape != (4, 2):
        raise ValueError(f"corner coordinates shape {xy.shape}: expected (4, 2)")
    out = np.zeros((12, 12))
    _shear_kernel(xy, float(shear_rigidity), _SIGN_XI, _SIGN_ETA, _GAUSS, out)
    return out
