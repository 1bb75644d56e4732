"""Surface mesh of the BEM: the wing's upper and lower surfaces and the tip diaphragm.

Wing part (Mach-independent). The planform grid of :func:`solver_core.wing.planform_grid`
(rows = span stations, columns = chord fractions, thickness kinks on grid lines, optional
cosine clustering toward the edges) carries bilinear quadrilaterals with nodal unknowns.
Upper and lower surfaces z = ±t(x, y)/2 share the planform nodes; at the leading and
trailing edges, where the thickness of every bundled section is zero, the two surfaces meet
in the same node. The boundary condition and the integral equation are collocated on the
mean plane z = 0 (thin-wing transfer, consistent with the linearized theory of eq. 3): there
the doublet kernel of eq. 9 vanishes identically and upper/lower potentials follow from
their symmetric and antisymmetric parts (docs/BEM.md). The z = ±t/2 surfaces are kept for
output, plots and the thickness slopes of eq. 23.

Diaphragm (depends on Mach). Beside a streamwise tip of chord c_t > 0 the plane z = 0 is
disturbed inside the Mach cone of the tip's leading edge, out to y = s + c_t/β; the lifting
part of the flow needs its upwash there (potential jump zero). Its mesh has columns at the
tip's chordwise stations (constant x), each from the tip edge (the wing's tip-edge node) to
the Mach line from the tip leading edge.

All coordinates here are physical (m); :meth:`DiaphragmMesh.panels` and
:meth:`WingSurfaceMesh.panels` give the elements in PG coordinates X = x/β, Y = y.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver_core.aero.bem.assembly import ColumnPanelSet, PanelSet
from solver_core.errors import InputError

__all__ = ["WingSurfaceMesh", "DiaphragmMesh", "build_surface_mesh", "build_tip_diaphragm",
           "build_leading_edge_diaphragm", "subsonic_leading_edge", "BemMeshError"]


class BemMeshError(InputError):
    """Invalid BEM mesh request (divisions, clustering, wing shape)."""


def _merge_duplicates(x: np.ndarray, y: np.ndarray, scale: float):
    """Unique node list of grid points and the map grid → node (pointed tips collapse)."""
    key = np.round(np.column_stack([x.ravel(), y.ravel()]) / (1e-9 * scale)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    node_of = rank[inverse.ravel()].reshape(x.shape)
    sel = first[order]
    return x.ravel()[sel], y.ravel()[sel], node_of


def _grid_quads(node_of: np.ndarray) -> np.ndarray:
    """(n_el, 4) corners (fore,y1), (aft,y1), (aft,y2), (fore,y2) of a rows×cols node grid."""
    r, c = node_of.shape
    i, j = np.meshgrid(np.arange(r - 1), np.arange(c - 1), indexing="ij")
    i = i.ravel()
    j = j.ravel()
    return np.stack([node_of[i, j], node_of[i, j + 1], node_of[i + 1, j + 1], node_of[i + 1, j]],
                    axis=1)


def _panels_from_grid(gx: np.ndarray, gy: np.ndarray, quads_grid_ij, quads_nodes,
                      beta: float) -> PanelSet:
    i, j = quads_grid_ij
    return PanelSet(gy[i, j], gy[i + 1, j], gx[i, j] / beta, gx[i, j + 1] / beta,
                    gx[i + 1, j] / beta, gx[i + 1, j + 1] / beta, quads_nodes)


@dataclass(frozen=True)
class WingSurfaceMesh:
    """Planform nodes and quadrilaterals of the wing (physical coordinates, m).

    ``grid_x``, ``grid_y`` (n_span+1, n_chord+1) the grid; ``node_of`` the same shape, the
    node index of each grid point; ``x``, ``y`` (n_nodes,) node positions; ``quads``
    (n_el, 4) corner nodes in local order; ``z_upper``, ``z_lower`` (n_nodes,) the surfaces
    ±t/2; ``tip_edge`` (n_nodes,) bool, nodes of a streamwise tip of nonzero chord.
    """

    grid_x: np.ndarray
    grid_y: np.ndarray
    node_of: np.ndarray
    x: np.ndarray
    y: np.ndarray
    quads: np.ndarray
    z_upper: np.ndarray
    z_lower: np.ndarray
    tip_edge: np.ndarray
    semispan: float
    tip_chord: float

    @property
    def n_nodes(self) -> int:
        return int(self.x.size)

    @property
    def n_surface_elements(self) -> int:
        """Elements of the upper plus the lower surface."""
        return 2 * int(self.quads.shape[0])

    def _grid_index(self):
        r, c = self.grid_x.shape
        i, j = np.meshgrid(np.arange(r - 1), np.arange(c - 1), indexing="ij")
        return i.ravel(), j.ravel()

    def panels(self, beta: float) -> PanelSet:
        """The wing's elements in PG coordinates for Prandtl–Glauert factor β."""
        return _panels_from_grid(self.grid_x, self.grid_y, self._grid_index(), self.quads, beta)

    def element_geometry(self):
        """Per element: y1, y2 (m), fore x at y1, aft x at y1, fore x at y2, aft x at y2 (m)."""
        i, j = self._grid_index()
        g, h = self.grid_x, self.grid_y
        return h[i, j], h[i + 1, j], g[i, j], g[i, j + 1], g[i + 1, j], g[i + 1, j + 1]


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


def build_surface_mesh(wing, n_chord: int | None = None, n_span: int | None = None, *,
                       clustering: str | None = None) -> WingSurfaceMesh:
    """The wing's BEM surface mesh; divisions default to ``wing.aero_mesh``.

    ``clustering`` ("uniform" or "cosine", chordwise toward both edges of every segment
    between thickness kinks) defaults to ``wing.aero_mesh.clustering``.
    """
    from solver_core.wing.definition import MAX_AERO_DIVISIONS
    from solver_core.wing.grid import planform_grid

    mesh_def = wing.aero_mesh
    nc = mesh_def.n_chord if n_chord is None else n_chord
    ns = mesh_def.n_span if n_span is None else n_span
    for name, value in (("n_chord", nc), ("n_span", ns)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                or not 1 <= value <= MAX_AERO_DIVISIONS:
            raise BemMeshError(f"BEM mesh: {name} = {value!r}: must be an integer in "
                               f"[1, {MAX_AERO_DIVISIONS}]")
    spacing = mesh_def.clustering if clustering is None else clustering
    if spacing not in ("uniform", "cosine"):
        raise BemMeshError(f"BEM mesh: clustering = {spacing!r}: must be 'uniform' or 'cosine'")
    plan = wing.planform
    span_spacing = getattr(mesh_def, "span_clustering", "uniform")
    # Grid lines on every thickness kink, also where a kink is not at a constant chord
    # fraction (absolute bevel widths), so that no element straddles a slope jump.
    breaks = getattr(wing, "chord_breaks_at", None) or wing.chord_breaks
    gx, gy = planform_grid(plan, int(nc), int(ns), chord_spacing=spacing,
                           chord_breaks=breaks, span_spacing=span_spacing)
    x, y, node_of = _merge_duplicates(gx, gy, plan.root_chord)
    t = wing.thickness_at(x, y)
    tip = np.zeros(x.size, bool)
    if plan.tip_chord > 1e-9 * plan.root_chord:
        tip[node_of[-1, :]] = True
    return WingSurfaceMesh(gx, gy, node_of, x, y, _grid_quads(node_of), 0.5 * t, -0.5 * t, tip,
                           float(plan.semispan), float(plan.tip_chord))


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
    x, y, node_of = _merge_duplicates(gx, gy, float(mesh.grid_x.max() - mesh.grid_x.min()) + 1.0)
    wing_node = np.full(x.size, -1, np.int64)
    wing_node[node_of[:, 0]] = mesh.node_of[:, 0]
    mach_line = np.zeros(x.size, bool)
    mach_line[node_of[:, -1]] = True
    mach_line[node_of[0, :]] = True
    return DiaphragmMesh(gx, gy, node_of, x, y, _grid_quads(node_of), wing_node, mach_line)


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
    x, y, node_of = _merge_duplicates(gx, gy, float(tip_x[-1] - x_le) + abs(x_le) + 1.0)
    wing_node = np.full(x.size, -1, np.int64)
    wing_node[node_of[:, 0]] = mesh.node_of[-1, :]
    mach_line = np.zeros(x.size, bool)
    mach_line[node_of[:, -1]] = True
    if width[0] <= 0.0:
        mach_line[node_of[0, :]] = True
    return DiaphragmMesh(gx, gy, node_of, x, y, _grid_quads(node_of), wing_node, mach_line)
