"""The planform grid of both BEM formulations: nodes, quadrilaterals and force points.

The planform grid of :func:`solver_core.wing.planform_grid` (rows = span stations, columns =
chord fractions, thickness kinks on grid lines, optional cosine clustering toward the edges)
carries bilinear quadrilaterals with nodal unknowns; its nodes are the force points of the
eq. 27 matrices (:mod:`.forces`). Upper and lower surfaces z = ±t(x, y)/2 are recorded at
the nodes (the direct BEM builds its closed surface on them, :mod:`..direct.surface`; the
mean-plane BEM uses them for the thickness slopes of eq. 23). At the leading and trailing
edges, where the thickness of every bundled section is zero, the two surfaces meet.

All coordinates here are physical (m); :meth:`WingSurfaceMesh.panels` gives the elements in
PG coordinates X = x/β, Y = y (:class:`~.panels.PanelSet`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.aero.bem.common.panels import PanelSet
from solver_core.errors import InputError

__all__ = ["WingSurfaceMesh", "build_surface_mesh", "BemMeshError", "merge_duplicates",
           "grid_quads"]


class BemMeshError(InputError):
    """Invalid BEM mesh request (divisions, clustering, wing shape)."""


def merge_duplicates(x: np.ndarray, y: np.ndarray, scale: float):
    """Unique node list of grid points and the map grid → node (pointed tips collapse)."""
    key = np.round(np.column_stack([x.ravel(), y.ravel()]) / (1e-9 * scale)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    node_of = rank[inverse.ravel()].reshape(x.shape)
    sel = first[order]
    return x.ravel()[sel], y.ravel()[sel], node_of


def grid_quads(node_of: np.ndarray) -> np.ndarray:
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


def build_surface_mesh(wing, n_chord: int | None = None, n_span: int | None = None, *,
                       clustering: str | None = None) -> WingSurfaceMesh:
    """The wing's BEM surface mesh; divisions default to ``wing.aero_mesh``.

    ``clustering`` ("uniform" or "cosine", chordwise toward both edges of every segment
    between thickness kinks) defaults to ``wing.aero_mesh.clustering``.
    """
    from solver_core.wing.definition import MAX_AERO_DIVISIONS, is_division_count
    from solver_core.wing.grid import planform_grid

    mesh_def = wing.aero_mesh
    nc = mesh_def.n_chord if n_chord is None else n_chord
    ns = mesh_def.n_span if n_span is None else n_span
    for name, value in (("n_chord", nc), ("n_span", ns)):
        if not is_division_count(value, MAX_AERO_DIVISIONS):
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
    x, y, node_of = merge_duplicates(gx, gy, plan.root_chord)
    t = wing.thickness_at(x, y)
    tip = np.zeros(x.size, bool)
    if plan.tip_chord > 1e-9 * plan.root_chord:
        tip[node_of[-1, :]] = True
    return WingSurfaceMesh(gx, gy, node_of, x, y, grid_quads(node_of), 0.5 * t, -0.5 * t, tip,
                           float(plan.semispan), float(plan.tip_chord))
