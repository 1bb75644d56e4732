"""The direct-BEM system A Φ = B Ψ' (eq. 18) ordered downstream and solved block by block.

A = 4πE·W − P2 (eq. 9 moved to one side; P2 includes the first-order Green term, see
:mod:`.influence`), E = ½ (the formulation's ``free_term``) at every collocation point, each
a smooth point of the surface, where W holds the bilinear interpolation weights of the potential
(:meth:`ClosedSurface.collocation`: half an element inboard of the node line, and half an
element upstream for trailing-edge nodes). A node whose fore-cone meets no surface (a
supersonic leading edge) gets Φ = 0 from its equation. At a streamwise tip the pair of
equations of each tip-edge node is replaced by their sum and Φ_u = Φ_l
(:func:`tip_edge_rows`; the formulation's ``tip_edge_closure``).

Unknowns are sorted by chordwise grid column (:func:`downstream_order`); the matrix is then
block lower triangular (a point sees nothing downstream of its fore-cone; blocks group the
nodes that share elements straddling them),
and :class:`solver_core.aero.bem.common.linear_solver.BlockTriangularOperator` factorises the diagonal
blocks and solves by forward substitution: O(N²) plus Σ n_b³.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.aero.bem.common.linear_solver import BlockTriangularOperator
from solver_core.aero.bem.direct.formulation import DEFAULT_FORMULATION

__all__ = ["DirectSystem", "downstream_order", "tip_edge_rows"]


def downstream_order(surface) -> np.ndarray:
    """Node order for the block forward substitution: by planform grid column (chordwise
    station along the swept chord lines), then surface, then span.

    A node's fore-cone meets the elements on both sides of its column, so the nodes of one
    column (both surfaces, the whole span) couple through the shape functions of the
    elements that straddle it; ordering by x alone would chain these couplings along a
    swept column into one block as large as the system. With Mach lines steeper than the
    grid columns (β cot Λ > 1 for a column of sweep Λ), no node reaches a later column, and
    the diagonal blocks are the columns: 2(n_span + 1) nodes each.
    """
    plan = surface.plan
    col_of_plan = np.full(plan.n_nodes, np.iinfo(np.int64).max, np.int64)
    rows, cols = plan.node_of.shape
    for j in range(cols):
        np.minimum.at(col_of_plan, plan.node_of[:, j], j)
    col = col_of_plan[surface.plan_node]
    return np.lexsort((surface.nodes[:, 1], surface.node_side, surface.nodes[:, 0], col))


def tip_edge_rows(surface, closure: bool = True) -> tuple[np.ndarray, np.ndarray] | None:
    """(upper, lower) node indices of the tip-edge closure, or None (no streamwise tip, or
    ``closure`` off).

    The tip face is one element high: its bilinear potential cannot resolve the flow
    around the edge, which in the thin limit makes the potential jump there vanish like
    √(distance) (linear theory: ΔΦ → 0 at a streamwise side edge; across a tip face of
    height t the jump is O(√t)). Left to the two collocated equations, the tip nodes kept
    a jump of 0.4–1.0 times the 2-D value (rectangle, M = 2, 8 × 6), and C_Lα came out
    +4.7 %, converging like h^0.6. So for each tip-edge pair (u, l) of nonzero
    thickness, row u becomes row u + row l (the symmetric part of the two equations,
    which carries the thickness flow) and row l becomes Φ_u − Φ_l = 0, right-hand side 0.
    Zero-thickness tip corners (a sharp trailing or leading edge) keep their equations:
    the trailing-edge pair carries the circulation's jump (measured: imposing no jump there
    too moves the same C_Lα to −2.7 %).
    """
    if not closure or not surface.plan.tip_edge.any():
        return None
    n_plan = surface.plan.n_nodes
    thick = surface.nodes[:n_plan, 2] - surface.nodes[n_plan:, 2]
    upper = np.flatnonzero(surface.plan.tip_edge & (thick > 0.0))
    if upper.size == 0:
        return None
    return upper, upper + n_plan


def _weight_entries(surface):
    """(rows, cols, values) of the nonzero collocation weights W (a few per row), kept on the
    surface after the first call (the dense W is what :meth:`ClosedSurface.collocation`
    gives)."""
    cached = surface.__dict__.get("_weight_entries_cache")
    if cached is None:
        _, weights = surface.collocation()
        rows, cols = np.nonzero(weights)
        cached = (rows, cols, weights[rows, cols])
        object.__setattr__(surface, "_weight_entries_cache", cached)       # frozen dataclass
    return cached


def _combine_tip_rows(rows: np.ndarray, pairs) -> np.ndarray:
    """Rows (n, m) of equations or right-hand sides with the tip-edge closure applied (a copy):
    row u += row l, row l = 0 (its condition is set separately on the matrix)."""
    out = np.array(rows, copy=True)
    upper, lower = pairs
    out[upper] += out[lower]
    out[lower] = 0.0
    return out


class DirectSystem:
    """Factorised A = 4πE·W − P2 in downstream order; :meth:`solve` returns Φ (n, m).

    ``formulation`` (:class:`DirectBemFormulation`) gives the free term E and whether the
    tip-edge closure is applied."""

    def __init__(self, surface, P2: np.ndarray, formulation=DEFAULT_FORMULATION) -> None:
        # A = 4πE·W − P2, built directly in downstream order: −P2 gathered once, the few
        # interpolation weights of each row added, the tip-edge rows combined in place
        # (the same numbers, entry by entry, as forming A and then reordering it)
        self.order = downstream_order(surface)
        n = surface.n_nodes
        position = np.empty(n, np.int64)
        position[self.order] = np.arange(n)
        Ao = P2[np.ix_(self.order, self.order)]
        np.negative(Ao, out=Ao)
        rows, cols, values = _weight_entries(surface)
        Ao[position[rows], position[cols]] += 4.0 * math.pi * formulation.free_term * values
        self.tip_pairs = tip_edge_rows(surface, formulation.tip_edge_closure)
        if self.tip_pairs is not None:
            upper, lower = (position[i] for i in self.tip_pairs)
            Ao[upper] += Ao[lower]
            Ao[lower] = 0.0
            Ao[lower, upper] = 1.0
            Ao[lower, lower] = -1.0
        self.op = BlockTriangularOperator(Ao)
        self.n = n

    @property
    def block_sizes(self) -> np.ndarray:
        return self.op.block_sizes

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        r = np.asarray(rhs)
        vec = r.ndim == 1
        r2 = r.reshape(self.n, -1)
        if self.tip_pairs is not None:
            r2 = _combine_tip_rows(r2, self.tip_pairs)
        x = self.op.solve(r2[self.order])
        out = np.empty_like(x)
        out[self.order] = x
        return out[:, 0] if vec else out
