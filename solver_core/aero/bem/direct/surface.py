"""Closed surface mesh of the direct BEM: the wing's upper and lower surfaces and tip face.

Built on the planform grid of :func:`solver_core.aero.bem.common.planform.build_surface_mesh`
(span rows × chord columns, thickness kinks on grid lines, optional cosine chordwise
clustering), which also supplies the planform force points. Physical coordinates (m):

- upper surface z = +t(x, y)/2 and lower surface z = −t(x, y)/2 over every planform
  quadrilateral (bilinear elements, corners (fore, y1), (aft, y1), (aft, y2), (fore, y2));
- a streamwise tip of nonzero chord is closed by the tip face y = s, one element high
  between the upper and lower tip-edge nodes (triangles where t = 0 at a corner,
  zero-area pieces dropped);
- the root plane y = 0 is not meshed: the half wing is mirrored (symmetric flow).

Nodes. Each planform node carries an upper and a lower surface node, also at the leading
and trailing edges where t = 0: the two coincide in space but carry their own potential,
because a lifting trailing edge has a potential jump (the circulation) that a shared node
would force to zero. These coincident pairs, the tip-edge nodes and the nodes of the
leading and trailing edges are flagged ``edge`` (the surface is not smooth there). The
integral equation of a node is collocated at a smooth point near it
(:meth:`ClosedSurface.collocation`), where the free term is E = ½ (docs/DIRECT_BEM.md §3).
Outward normals: +z upper, −z lower, +y tip face (``sigma`` = ±1 in each element's frame).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.aero.bem.common.planform import BemMeshError, WingSurfaceMesh, build_surface_mesh
from solver_core.aero.bem.direct.formulation import DEFAULT_FORMULATION, SPAN_COLLOCATIONS

__all__ = ["ClosedSurface", "build_closed_surface", "UPPER", "LOWER", "TIP"]

UPPER, LOWER, TIP = 0, 1, 2


@dataclass(frozen=True)
class ClosedSurface:
    """The closed (mirrored) wing surface. Arrays:

    ``nodes`` (n, 3) physical x, y, z (m); ``node_side`` (n,) UPPER/LOWER; ``plan_node`` (n,)
    the planform node below each surface node; ``edge`` (n,) bool (non-smooth points);
    ``elements`` (n_el, 4) node ids in local corner order; ``element_side`` (n_el,)
    UPPER/LOWER/TIP; ``plan`` the planform mesh (force points, eq. 27 matrices);
    ``span_collocation`` where the collocation points of a span row lie, "midspan" or "node"
    (:meth:`collocation`, the formulation option of the same name).
    """

    plan: WingSurfaceMesh
    nodes: np.ndarray
    node_side: np.ndarray
    plan_node: np.ndarray
    edge: np.ndarray
    elements: np.ndarray
    element_side: np.ndarray
    span_collocation: str = DEFAULT_FORMULATION.span_collocation

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.elements.shape[0])

    def pg_frames(self, beta: float):
        """Per element in Prandtl–Glauert coordinates X = x/β, Y = y, Z = z (ℓ = 1 m):

        returns dict with ``xw`` (n_el, 4, 2) corners in the element frame (X, W), ``plane``
        (n_el, 3) = (H0, p, q) of H = H0 + pX + qW (least squares through the corners),
        ``hax`` (n_el,) 2 if H = Z (wing surfaces) or 1 if H = Y (tip face), ``fam``
        (n_el,) shape-function family, ``sigma`` (n_el,), ``warp`` (n_el,) the largest
        corner distance from the fitted plane (m, zero for planar elements).
        """
        X = np.column_stack([self.nodes[:, 0] / beta, self.nodes[:, 1], self.nodes[:, 2]])
        corners = X[self.elements]                        # (n_el, 4, 3)
        tip = self.element_side == TIP
        hax = np.where(tip, 1, 2)
        wax = np.where(tip, 2, 1)
        idx = np.arange(self.n_elements)
        W = corners[idx[:, None], np.arange(4)[None, :], wax[:, None]]
        H = corners[idx[:, None], np.arange(4)[None, :], hax[:, None]]
        xw = np.ascontiguousarray(np.stack([corners[:, :, 0], W], axis=-1))
        # least squares per element, all at once: (n_el, 4, 3) design matrices
        A = np.stack([np.ones_like(xw[:, :, 0]), xw[:, :, 0], xw[:, :, 1]], axis=-1)
        plane = np.einsum("eij,ej->ei", np.linalg.pinv(A), H)
        warp = np.max(np.abs(np.einsum("eij,ej->ei", A, plane) - H), axis=1)
        sigma = np.where(self.element_side == LOWER, -1.0, 1.0)
        fam = np.where(tip, 1, 0)
        return dict(xw=xw, plane=plane, hax=hax.astype(np.int64), fam=fam.astype(np.int64),
                    sigma=sigma, warp=warp, X=X)

    def collocation(self):
        """Collocation points (n, 3) physical (m) and interpolation weights (n, n), worked
        out once per surface (the assembly and the system both need them, at every (M, k)).

        Row i of the system is the integral equation at point ``pts[i]``, where the
        potential is ``weights[i] @ Φ`` (the bilinear interpolation in the element holding
        the point; a unit row when the point is the node). Node (span row r, chord column
        j) is collocated at
        - chordwise: the node's own x, except a trailing-edge node, which goes to ξ1 = 0 of
          its last element (half an element upstream): the upper and lower potentials
          differ at the trailing edge, where E is not defined;
        - spanwise (``span_collocation`` "midspan"): ξ2 = 0 of the element inboard of the
          node (half an element inboard) for every row but the root row ("node": on the node
          lines, only the tip row offset). The lift of a thin
          body rests on the hypersingular (doublet) part of the opposite surface's integral,
          and a piecewise-linear Φ with a kink at the collocation point makes that part
          err like h·log(h/t) (measured: −3/−6.5/−9.5 % at 10/3/1 % thickness on an 8 × 8
          delta with points on the node lines; midspan points: 0.7/0.65/0.8 %). The root
          row stays on the mirror plane (the mirrored Φ is even in y there).
        Degenerate (triangular) elements at a pointed tip hold no collocation point.
        """
        cached = self.__dict__.get("_collocation_cache")
        if cached is None:
            cached = self._collocation_points()
            object.__setattr__(self, "_collocation_cache", cached)       # frozen dataclass
        return cached

    def _collocation_points(self):
        n = self.n_nodes
        pts = self.nodes.copy()
        weights = np.eye(n)
        plan = self.plan
        te = np.zeros(plan.n_nodes, bool)
        te[plan.node_of[:, -1]] = True
        if self.span_collocation not in SPAN_COLLOCATIONS:
            raise ValueError(f"span_collocation = {self.span_collocation!r}: one of "
                             f"{', '.join(SPAN_COLLOCATIONS)}")
        midspan = self.span_collocation == "midspan"
        s1 = np.array([-1.0, 1.0, 1.0, -1.0])
        s2 = np.array([-1.0, -1.0, 1.0, 1.0])
        # a node can be a corner of up to four elements: take the one that offsets it in
        # every direction it needs (score = number of offset directions)
        best = np.zeros(n, np.int64)
        for e in range(self.n_elements):
            if self.element_side[e] == TIP:
                continue
            corner_nodes = self.elements[e]
            if len(set(corner_nodes.tolist())) < 4:
                continue
            for k in range(4):
                node = int(corner_nodes[k])
                pn = int(self.plan_node[node])
                at_te = te[pn] and s1[k] > 0
                at_span = s2[k] > 0 and (midspan or plan.tip_edge[pn])
                score = int(at_te) + int(at_span)
                if score <= best[node]:
                    continue
                xi1 = 0.0 if at_te else s1[k]
                xi2 = 0.0 if at_span else s2[k]
                f = (1.0 + s1 * xi1) * (1.0 + s2 * xi2) / 4.0
                pts[node] = f @ self.nodes[corner_nodes]
                weights[node] = 0.0
                np.add.at(weights[node], corner_nodes, f)
                best[node] = score
        return pts, weights


def build_closed_surface(wing, n_chord: int | None = None, n_span: int | None = None, *,
                         clustering: str | None = None,
                         span_collocation: str = DEFAULT_FORMULATION.span_collocation
                         ) -> ClosedSurface:
    """The closed surface of ``wing`` (divisions default to ``wing.aero_mesh``), collocated
    as ``span_collocation`` says ("midspan" or "node", :meth:`ClosedSurface.collocation`)."""
    plan = build_surface_mesh(wing, n_chord, n_span, clustering=clustering)
    n_plan = plan.n_nodes
    t = plan.z_upper - plan.z_lower
    scale = float(np.max(np.abs(plan.x)) + np.max(np.abs(plan.y)) + 1e-300)
    up = np.arange(n_plan)
    lo = n_plan + np.arange(n_plan)
    nodes = np.concatenate([np.column_stack([plan.x, plan.y, plan.z_upper]),
                            np.column_stack([plan.x, plan.y, plan.z_lower])])
    node_side = np.concatenate([np.full(n_plan, UPPER), np.full(n_plan, LOWER)])
    plan_node = np.concatenate([up, up])
    thin = t <= 1e-12 * scale
    edge_plan = thin | plan.tip_edge
    # leading- and trailing-edge grid columns are edges even where the section is blunt
    edge_plan[plan.node_of[:, 0]] = True
    edge_plan[plan.node_of[:, -1]] = True
    edge = np.concatenate([edge_plan, edge_plan])
    q = plan.quads
    elements = [q, q + n_plan]
    sides = [np.full(q.shape[0], UPPER), np.full(q.shape[0], LOWER)]
    if plan.tip_edge.any():
        row = plan.node_of[-1, :]
        tips = []
        for j in range(row.size - 1):
            a, b = int(row[j]), int(row[j + 1])
            if a == b or (thin[a] and thin[b]):
                continue
            tips.append([lo[a], lo[b], up[b], up[a]])
        if tips:
            tips = np.asarray(tips, np.int64)
            elements.append(tips)
            sides.append(np.full(tips.shape[0], TIP))
    elements = np.concatenate(elements).astype(np.int64)
    element_side = np.concatenate(sides)
    if elements.shape[0] == 0:
        raise BemMeshError("direct BEM: the wing has no surface elements")
    return ClosedSurface(plan, nodes, node_side, plan_node, edge, elements, element_side,
                         span_collocation)
