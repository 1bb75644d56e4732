"""Trapezoidal half-wing planform: straight leading and trailing edges, root at y = 0.

Axes as in docs/NOTATION.md: x streamwise (aft), y spanwise (toward the tip), root-chord
leading edge at the origin. The chord varies linearly from ``root_chord`` at y = 0 to
``tip_chord`` at y = ``semispan``; ``tip_chord = 0`` is a pointed (delta) tip. All lengths
in m, angles in rad. Functions of y are vectorised and defined for 0 <= y <= semispan
(outside that they extrapolate the straight edges; use :meth:`Planform.contains`).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from solver_core.wing.errors import require

__all__ = ["Planform"]


@dataclass(frozen=True)
class Planform:
    """Half-wing trapezoid: chords and semispan in m, leading-edge sweep in rad."""

    root_chord: float
    tip_chord: float
    semispan: float
    leading_edge_sweep: float

    def __post_init__(self) -> None:
        for name in ("root_chord", "tip_chord", "semispan", "leading_edge_sweep"):
            value = getattr(self, name)
            require(isinstance(value, numbers.Real) and not isinstance(value, bool)
                    and math.isfinite(value), f"planform.{name}", value,
                    "must be a finite number")
            object.__setattr__(self, name, float(value))
        require(self.root_chord > 0.0, "planform.root_chord", self.root_chord, "must be > 0")
        require(self.tip_chord >= 0.0, "planform.tip_chord", self.tip_chord, "must be >= 0")
        require(self.semispan > 0.0, "planform.semispan", self.semispan, "must be > 0")
        require(0.0 <= self.leading_edge_sweep < 0.5 * math.pi, "planform.leading_edge_sweep",
                self.leading_edge_sweep, "must be in [0, pi/2) rad")

    # --- edges -------------------------------------------------------------------------
    def chord(self, y) -> np.ndarray:
        """Local streamwise chord c(y) = c_r + (c_t − c_r)·y/s (m); y in m, any shape."""
        y = np.asarray(y, dtype=float)
        return self.root_chord + (self.tip_chord - self.root_chord) * (y / self.semispan)

    def leading_edge_x(self, y) -> np.ndarray:
        """Leading-edge position x_le(y) = y·tan Λ_le (m)."""
        return np.asarray(y, dtype=float) * math.tan(self.leading_edge_sweep)

    def trailing_edge_x(self, y) -> np.ndarray:
        """Trailing-edge position x_te(y) = x_le(y) + c(y) (m)."""
        return self.leading_edge_x(y) + self.chord(y)

    @property
    def trailing_edge_sweep(self) -> float:
        """Trailing-edge sweep (rad), positive swept back; negative for a forward-swept TE."""
        return math.atan(math.tan(self.leading_edge_sweep)
                         + (self.tip_chord - self.root_chord) / self.semispan)

    # --- integral properties -----------------------------------------------------------
    @property
    def taper_ratio(self) -> float:
        """λ = c_t / c_r."""
        return self.tip_chord / self.root_chord

    @property
    def area(self) -> float:
        """Half-wing planform area (c_r + c_t)·s/2 (m²)."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.semispan

    @property
    def aspect_ratio(self) -> float:
        """Full-span aspect ratio (2s)² / (2·area)."""
        return (2.0 * self.semispan) ** 2 / (2.0 * self.area)

    @property
    def mean_aerodynamic_chord(self) -> float:
        """Mean aerodynamic chord (2/3)·c_r·(1 + λ + λ²)/(1 + λ) (m)."""
        lam = self.taper_ratio
        return (2.0 / 3.0) * self.root_chord * (1.0 + lam + lam * lam) / (1.0 + lam)

    # --- membership --------------------------------------------------------------------
    def contains(self, x, y, *, tolerance: float | None = None) -> np.ndarray:
        """Boolean array: (x, y) (m, broadcast together) lies on the closed half-wing.

        ``tolerance`` (m) widens every edge so that points computed on an edge by a
        different rounding path still count as inside; default 1e-9 × root chord.
        """
        tol = 1e-9 * self.root_chord if tolerance is None else float(tolerance)
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        return ((y >= -tol) & (y <= self.semispan + tol)
                & (x >= self.leading_edge_x(y) - tol) & (x <= self.trailing_edge_x(y) + tol))
