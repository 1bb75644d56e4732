"""Closed surface mesh of the direct BEM: the wing's upper and lower surfaces and tip face.

Built on the planform grid of :func:`solver_core.aero.bem.surface_mesh.build_surface_mesh`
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
leading and trailing edges are flagged ``edge`` (the surface is not smooth there; the free
term E is then taken from the constant-potential identity, see docs/DIRECT_BEM.md).
Outward normals: +z upper, −z lower, +y tip face (``sigma`` = ±1 in each element's frame).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver_core.aero.bem.surface_mesh import BemMeshError, WingSurfaceMesh, build_surface_mesh

__all__ = ["ClosedSurface", "build_closed_surface", "UPPER", "LOWER", "TIP"]

UPPER, LOWER, TIP = 0, 1, 2


@dataclass(frozen=True)
class ClosedSurface:
    """The closed (mirrored) wing surface. Arrays:

    ``nodes`` (n, 3) physical x, y, z (m); ``node_side`` (n,) UPPER/LOWER; ``plan_node`` (n,)
    the planform node below each surface node; ``edge`` (n,) bool (non-smooth points);
    ``elements`` (n_el, 4) node ids in local corner order; ``element_side`` (n_el,)
    UPPER/LOWER/TIP; ``plan`` the planform mesh (force points, eq. 27 matrices).
    """

    plan: WingSurfaceMesh
    nodes: np.ndarray
    node_side: np.ndarray
    plan_node: np.ndarray
    edge: np.ndarray
    elements: np.ndarray
    element_side: np.ndarray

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
        plane = np.empty((self.n_elements, 3))
        warp = np.empty(self.n_elements)
        for e in range(self.n_elements):
            A = np.column_stack([np.ones(4), xw[e, :, 0], xw[e, :, 1]])
            coef, *_ = np.linalg.lstsq(A, H[e], rcond=None)
            plane[e] = coef
            warp[e] = float(np.max(np.abs(A @ coef - H[e])))
        sigma = np.where(self.element_side == LOWER, -1.0, 1.0)
        fam = np.where(tip, 1, 0)
        return dict(xw=xw, plane=plane, hax=hax.astype(np.int64), fam=fam.astype(np.int64),
                    sigma=sigma, warp=warp, X=X)

    def collocation(self, tip_offset: bool = True):
        """Collocation points (n, 3) physical (m) and interpolation weights (n, n).

        Smooth nodes and leading-edge nodes are collocated at the node (weight row = unit
        row). A trailing-edge node (ξ1 = +1 corner of the last element of its chord line)
        is collocated at ξ1 = 0 on that element's edge line, a tip-edge node at ξ2 = 0
        (half an element inboard): there the surface is smooth (E = ½), and the potential
        there is the bilinear interpolation of the element's corner values, whose weights
        form the row. A point on the trailing edge or the tip corner has no single E (the
        upper and lower potentials differ there; see docs/DIRECT_BEM.md).
        """
        n = self.n_nodes
        pts = self.nodes.copy()
        weights = np.eye(n)
        plan = self.plan
        te = np.zeros(self.plan.n_nodes, bool)
        te[plan.node_of[:, -1]] = True
        tipe = plan.tip_edge.copy()
        s1 = np.array([-1.0, 1.0, 1.0, -1.0])
        s2 = np.array([-1.0, -1.0, 1.0, 1.0])
        done = np.zeros(n, bool)
        for e in range(self.n_elements):
            if self.element_side[e] == TIP:
                continue
            corner_nodes = self.elements[e]
            for k in range(4):
                node = int(corner_nodes[k])
                if done[node]:
                    continue
                pn = int(self.plan_node[node])
                at_te = te[pn] and s1[k] > 0
                at_tip = tip_offset and tipe[pn] and s2[k] > 0
                if not (at_te or at_tip):
                    continue
                if len(set(corner_nodes.tolist())) < 4:
                    continue
                xi1 = 0.0 if at_te else s1[k]
                xi2 = 0.0 if at_tip else s2[k]
                f = (1.0 + s1 * xi1) * (1.0 + s2 * xi2) / 4.0
                pts[node] = f @ self.nodes[corner_nodes]
                weights[node] = 0.0
                np.add.at(weights[node], corner_nodes, f)
                done[node] = True
        return pts, weights


def build_closed_surface(wing, n_chord: int | None = None, n_span: int | None = None, *,
                         clustering: str | None = None) -> ClosedSurface:
    """The closed surface of ``wing`` (divisions default to ``wing.aero_mesh``)."""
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
    return ClosedSurface(plan, nodes, node_side, plan_node, edge, elements, element_side)
