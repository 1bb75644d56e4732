"""The direct-BEM system A Φ = B Ψ' (eq. 18) ordered downstream and solved block by block.

A = 4πE·W − P2 (eq. 9 moved to one side; P2 includes the first-order Green term, see
:mod:`.influence`), E = ½ at every collocation point: smooth nodes are collocated at the
node (W the unit row), trailing-edge and tip-edge nodes at an offset smooth point where W
holds the bilinear interpolation weights (:meth:`ClosedSurface.collocation`). A node whose
fore-cone meets no surface (a supersonic leading edge) gets Φ = 0 from its equation.

Unknowns are sorted by chordwise grid column (:func:`downstream_order`); the matrix is then
block lower triangular (a point sees nothing downstream of its fore-cone; blocks group the
nodes that share elements straddling them),
and :class:`solver_core.aero.bem.solver.BlockTriangularOperator` factorises the diagonal
blocks and solves by forward substitution: O(N²) plus Σ n_b³.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.aero.bem.solver import BlockTriangularOperator

__all__ = ["DirectSystem", "downstream_order"]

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


class DirectSystem:
    """Factorised A = diag(4πE) − P2 in downstream order; :meth:`solve` returns Φ (n, m)."""

    def __init__(self, surface, P2: np.ndarray, four_pi_e: np.ndarray | None = None) -> None:
        _, weights = surface.collocation()
        self.order = downstream_order(surface)
        if four_pi_e is None:
            four_pi_e = np.full(surface.n_nodes, 2.0 * math.pi)
        A = four_pi_e[:, None] * weights - P2
        Ao = np.ascontiguousarray(A[np.ix_(self.order, self.order)])
        self.op = BlockTriangularOperator(Ao)
        self.n = surface.n_nodes

    @property
    def block_sizes(self) -> np.ndarray:
        return self.op.block_sizes

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        r = np.asarray(rhs)
        vec = r.ndim == 1
        r2 = r.reshape(self.n, -1)
        x = self.op.solve(r2[self.order])
        out = np.empty_like(x)
        out[self.order] = x
        return out[:, 0] if vec else out
