"""Locate planform points in a shell mesh and interpolate nodal fields there.

Used by :meth:`solver_core.structure.modal.ModalModel.sample`: the aerodynamic
coupling needs the mode shapes (deflection and slopes) at arbitrary points of the
planform (x, y). Points are located in the mesh projected on the x-y plane:
quadrilaterals by inverting the bilinear map (Newton), triangles by barycentric
coordinates; the field is then the element's own shape-function interpolation of
the nodal values, the interpolation the finite elements themselves use.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from solver_core.structure.errors import SamplingError

__all__ = ["locate_points", "interpolate"]

_SIGN_XI = np.array([-1.0, 1.0, 1.0, -1.0])
_SIGN_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
_NEWTON_ITERATIONS = 12


def _bilinear_inverse(corners: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Natural coordinates (m, 2) of ``points`` (m, 2) in quads ``corners`` (m, 4, 2)."""
    nat = np.zeros((points.shape[0], 2))
    for _ in range(_NEWTON_ITERATIONS):
        xi, eta = nat[:, :1], nat[:, 1:]
        shape = 0.25 * (1 + _SIGN_XI * xi) * (1 + _SIGN_ETA * eta)          # (m, 4)
        d_xi = 0.25 * _SIGN_XI * (1 + _SIGN_ETA * eta)
        d_eta = 0.25 * _SIGN_ETA * (1 + _SIGN_XI * xi)
        residual = np.einsum("mi,mik->mk", shape, corners) - points
        jac = np.stack([np.einsum("mi,mik->mk", d_xi, corners),
                        np.einsum("mi,mik->mk", d_eta, corners)], axis=2)  # (m, 2, 2)
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        det = np.where(np.abs(det) > 0, det, np.inf)
        step_xi = (jac[:, 1, 1] * residual[:, 0] - jac[:, 0, 1] * residual[:, 1]) / det
        step_eta = (-jac[:, 1, 0] * residual[:, 0] + jac[:, 0, 0] * residual[:, 1]) / det
        nat -= np.stack([step_xi, step_eta], axis=1)
        # points far outside a candidate may run away; keep them finite and outside
        nat = np.clip(nat, -10.0, 10.0)
    return nat


def locate_points(node_xy: np.ndarray, elements: np.ndarray, points: np.ndarray,
                  *, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Containing element and shape-function weights of each point.

    ``node_xy`` (n_nodes, 2) m; ``elements`` (e, 4) node indices, -1 in column 3 for
    triangles; ``points`` (p, 2) m. ``tol`` is the allowed excursion in natural
    (quad) or barycentric (triangle) coordinates, so points on an edge are found.
    Returns ``(element_index (p,), weights (p, 4))`` with Σ weights = 1 and
    weights[:, 3] = 0 in triangles. Raises :class:`SamplingError` naming the first
    point outside the structure.
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    corners_idx = np.where(elements < 0, elements[:, :1], elements)
    corners = node_xy[corners_idx]                                       # (e, 4, 2)
    is_tri = elements[:, 3] < 0
    centroid = np.where(is_tri[:, None], corners[:, :3].mean(axis=1), corners.mean(axis=1))
    radius = np.linalg.norm(corners - centroid[:, None, :], axis=2).max() * (1 + 1e-9)
    candidates = cKDTree(centroid).query_ball_point(points, r=radius)
    pairs_p = np.repeat(np.arange(len(points)), [len(c) for c in candidates])
    pairs_e = np.fromiter((e for c in candidates for e in c), dtype=int, count=len(pairs_p))

    weights = np.zeros((len(pairs_p), 4))
    excursion = np.full(len(pairs_p), np.inf)
    quad = ~is_tri[pairs_e]
    if quad.any():
        nat = _bilinear_inverse(corners[pairs_e[quad]], points[pairs_p[quad]])
        weights[quad] = 0.25 * (1 + _SIGN_XI * nat[:, :1]) * (1 + _SIGN_ETA * nat[:, 1:])
        excursion[quad] = np.abs(nat).max(axis=1) - 1.0
    tri = ~quad
    if tri.any():
        c = corners[pairs_e[tri], :3]
        p = points[pairs_p[tri]]
        v1, v2, vp = c[:, 1] - c[:, 0], c[:, 2] - c[:, 0], p - c[:, 0]
        det = v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0]
        l2 = (vp[:, 0] * v2[:, 1] - vp[:, 1] * v2[:, 0]) / det
        l3 = (v1[:, 0] * vp[:, 1] - v1[:, 1] * vp[:, 0]) / det
        bary = np.stack([1 - l2 - l3, l2, l3], axis=1)
        weights[tri, :3] = bary
        excursion[tri] = -bary.min(axis=1)

    # for each point, the candidate with the smallest excursion outside its element
    order = np.lexsort((excursion, pairs_p))
    first = np.ones(len(order), dtype=bool)
    first[1:] = pairs_p[order][1:] != pairs_p[order][:-1]
    chosen_pairs = order[first]
    best = np.full(len(points), np.inf)
    chosen = np.zeros(len(points), dtype=int)
    best[pairs_p[chosen_pairs]] = excursion[chosen_pairs]
    chosen[pairs_p[chosen_pairs]] = chosen_pairs
    outside = np.flatnonzero(~(best <= tol))
    if outside.size:
        i = int(outside[0])
        raise SamplingError(
            f"point {i} (x = {points[i, 0]!r} m, y = {points[i, 1]!r} m) lies outside the "
            f"structure ({outside.size} of {len(points)} points outside)")
    element_index = pairs_e[chosen]
    return element_index, weights[chosen]


def interpolate(elements: np.ndarray, element_index: np.ndarray, weights: np.ndarray,
                nodal: np.ndarray) -> np.ndarray:
    """Σ_i N_i f_i: ``nodal`` (n_nodes, n) → (p, n) at located points."""
    nodes = elements[element_index]
    nodes = np.where(nodes < 0, nodes[:, :1], nodes)
    return np.einsum("pi,pin->pn", weights, nodal[nodes])
