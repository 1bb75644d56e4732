"""The planform elements in Prandtl–Glauert coordinates, as the source integrals read them.

A :class:`PanelSet` holds convex quadrilaterals with two sides of constant Y (the planform
grid lines), PG coordinates X = x/β, Y = y (m): per element Y1 < Y2 and the fore and aft X
at each of them, corners in the local order (Xf1, Y1), (Xa1, Y1), (Xa2, Y2), (Xf2, Y2).
:meth:`solver_core.aero.bem.common.planform.WingSurfaceMesh.panels` makes one per Mach number.
"""
from __future__ import annotations

import numpy as np

__all__ = ["PanelSet"]


class PanelSet:
    """Quadrilateral elements of the mean plane in PG coordinates (arrays of shape (n_el,)).

    ``nodes`` (n_el, 4) are the global indices of the corners in local order.
    """

    def __init__(self, y1, y2, xf1, xa1, xf2, xa2, nodes):
        self.y1 = np.ascontiguousarray(y1, float)
        self.y2 = np.ascontiguousarray(y2, float)
        self.xf1 = np.ascontiguousarray(xf1, float)
        self.xa1 = np.ascontiguousarray(xa1, float)
        self.xf2 = np.ascontiguousarray(xf2, float)
        self.xa2 = np.ascontiguousarray(xa2, float)
        self.nodes = np.ascontiguousarray(nodes, np.int64)

    def __len__(self) -> int:
        return len(self.y1)

    def element(self, e: int) -> tuple[float, ...]:
        return (self.y1[e], self.y2[e], self.xf1[e], self.xa1[e], self.xf2[e], self.xa2[e])

