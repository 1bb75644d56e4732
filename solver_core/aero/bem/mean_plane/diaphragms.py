"""Diaphragms of the mean-plane BEM: the plane z = 0 off the wing where the upwash is unknown.

Beside a streamwise tip of chord c_t > 0 the plane z = 0 is disturbed inside the Mach cone of
the tip's leading edge, out to y = s + c_t/β; ahead of a subsonic leading edge, between the
edge and the apex Mach line. The lifting part of the flow needs its upwash there (potential
jump zero). The mesh depends on the Mach number: columns at the tip's (or the leading
edge's) chordwise stations (constant x), each from the wing edge (the wing's edge node) to
the Mach line, rows clustered toward the edge. Physical coordinates (m);
:meth:`DiaphragmMesh.panels` gives the elements in PG coordinates X = x/β, Y = y.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver_core.aero.bem.common.planform import WingSurfaceMesh, grid_quads, merge_duplicates

__all__ = ["DiaphragmMesh", "ColumnPanelSet", "build_tip_diaphragm",
           "build_leading_edge_diaphragm", "subsonic_leading_edge"]


class ColumnPanelSet:
    """Quadrilaterals with a fore side at X = x1 and an aft side at X = x2 > x1 (PG, m).

    Lower edge from (x1, ylo1) to (x2, ylo2), upper edge from (x1, yhi1) to (x2, yhi2);
    corners in local order (x1, ylo1), (x2, ylo2), (x2, yhi2), (x1, yhi1); ``nodes`` (n_el, 4).
    """

    def __init__(self, x1, x2, ylo1, yhi1, ylo2, yhi2, nodes):
        self.x1 = np.ascontiguousarray(x1, float)
        self.x2 = np.ascontiguousarray(x2, float)
        self.ylo1 = np.ascontiguousarray(ylo1, float)
        self.yhi1 = np.ascontiguousarray(yhi1, float)
        self.ylo2 = np.ascontiguousarray(ylo2, float)
        self.yhi2 = np.ascontiguousarray(yhi2, float)
        self.nodes = np.ascontiguousarray(nodes, np.int64)

    def __len__(self) -> int:
        return len(self.x1)


@dataclass(frozen=True)
class DiaphragmMesh:
    """Tip diaphragm nodes (physical, m) and elements; node numbers are local to it.

    ``wing_node`` (n_nodes,) the wing node at the same place (row 0) or −1; ``mach_line``
    (n_nodes,) bool, nodes on the tip's Mach line, where the upwash is zero.
    """

    grid_x: np.ndarray
    grid_y: np.ndarray
    node_of: np.ndarray
    x: np.ndarray
    y: np.ndarray
    quads: np.ndarray
    wing_node: np.ndarray
    mach_line: np.ndarray

    @property
    def n_nodes(self) -> int:
        return int(self.x.size)

    def panels(self, beta: float) -> ColumnPanelSet:
        """Elements in PG coordinates: columns of constant X (grid axis 0), rows along y."""
        c, r = self.grid_x.shape
        i, j = np.meshgrid(np.arange(c - 1), np.arange(r - 1), indexing="ij")
        i, j = i.ravel(), j.ravel()
        g, h = self.grid_x, self.grid_y
        return ColumnPanelSet(g[i, j] / beta, g[i + 1, j] / beta, h[i, j], h[i, j + 1],
                              h[i + 1, j], h[i + 1, j + 1], self.quads)


def subsonic_leading_edge(mesh: WingSurfaceMesh, beta: float) -> bool:
    """True if the leading edge lies inside the apex Mach cone (tan Λ_LE > β)."""
    x_le, y_le = mesh.grid_x[:, 0], mesh.grid_y[:, 0]
    return bool(x_le[-1] > beta * y_le[-1] * (1.0 + 1e-12))


def _edge_rows(n_rows: int) -> np.ndarray:
    """Row fractions clustered toward the wing edge (inverse-square-root upwash there)."""
    eta = 1.0 - np.cos(0.5 * math.pi * np.arange(n_rows + 1) / n_rows)
    eta[-1] = 1.0
    return eta


def build_leading_edge_diaphragm(mesh: WingSurfaceMesh, beta: float, *,
                                 n_rows: int | None = None) -> DiaphragmMesh | None:
    """The diaphragm ahead of a subsonic leading edge (None if the edge is supersonic or sonic).

    Between the leading edge and the Mach line y = x/β of the apex (the root leading edge at
    the origin), in columns at the leading-edge x of the wing's span stations.
    """
    if not subsonic_leading_edge(mesh, beta):
        return None
    x_le, y_le = mesh.grid_x[:, 0], mesh.grid_y[:, 0]
    if n_rows is None:
        n_rows = max(4, int(math.ceil(0.5 * (mesh.grid_x.shape[1] - 1))))
    eta = _edge_rows(n_rows)
    gx = np.broadcast_to(x_le[:, None], (x_le.size, n_rows + 1)).copy()
    gy = y_le[:, None] + (x_le / beta - y_le)[:, None] * eta[None, :]
    x, y, node_of = merge_duplicates(gx, gy, float(mesh.grid_x.max() - mesh.grid_x.min()) + 1.0)
    wing_node = np.full(x.size, -1, np.int64)
    wing_node[node_of[:, 0]] = mesh.node_of[:, 0]
    mach_line = np.zeros(x.size, bool)
    mach_line[node_of[:, -1]] = True
    mach_line[node_of[0, :]] = True
    return DiaphragmMesh(gx, gy, node_of, x, y, grid_quads(node_of), wing_node, mach_line)


def build_tip_diaphragm(mesh: WingSurfaceMesh, beta: float, *,
                        n_rows: int | None = None) -> DiaphragmMesh | None:
    """The diaphragm beside the streamwise tip for Prandtl–Glauert factor β (None if pointed).

    Columns at the tip's chordwise stations x_j (constant x, so that the diaphragm system is
    block lower triangular column by column), each from the tip edge y = s to the Mach line
    y = s + (x_j − x_le,tip)/β, with ``n_rows`` intervals clustered toward the tip edge
    (η = 1 − cos(π r / 2 n), where the upwash has its inverse-square-root edge singularity).
    """
    if not mesh.tip_edge.any():
        return None
    tip_x = mesh.grid_x[-1, :]
    x_le = float(tip_x[0])
    if n_rows is None:
        n_rows = max(4, int(math.ceil(0.5 * (mesh.grid_x.shape[0] - 1))))
    eta = _edge_rows(n_rows)
    gx = np.broadcast_to(tip_x[:, None], (tip_x.size, n_rows + 1)).copy()   # (columns, rows)
    if subsonic_leading_edge(mesh, beta):
        width = tip_x / beta - mesh.semispan
    else:
        width = (tip_x - x_le) / beta
    gy = mesh.semispan + width[:, None] * eta[None, :]
    x, y, node_of = merge_duplicates(gx, gy, float(tip_x[-1] - x_le) + abs(x_le) + 1.0)
    wing_node = np.full(x.size, -1, np.int64)
    wing_node[node_of[:, 0]] = mesh.node_of[-1, :]
    mach_line = np.zeros(x.size, bool)
    mach_line[node_of[:, -1]] = True
    if width[0] <= 0.0:
        mach_line[node_of[0, :]] = True
    return DiaphragmMesh(gx, gy, node_of, x, y, grid_quads(node_of), wing_node, mach_line)
