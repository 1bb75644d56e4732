"""The interface every aerodynamic model offers to the coupling (spline → Q_hh).

A model is built for one wing and one aerodynamic mesh; it owns a set of *force points*
on the planform (x, y in m, see docs/NOTATION.md). The coupling gives it, at those points,
the amplitude of the deflection w (m, positive up) and of its streamwise slope ∂w/∂x of
one or more harmonic motions (time dependence e^{iωt}); the model returns the amplitude
of the net aerodynamic z-force at each point (lower- minus upper-surface pressure,
integrated with the point's shape function, eqs. 26–28) divided by the dynamic pressure
q = ½ρV², in m². The generalized force matrix then follows as
Q_hh = W_hᵀ · F(w_h, ∂w_h/∂x), W_h the mode displacements at the force points.
"""
from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["AeroModel"]


@runtime_checkable
class AeroModel(Protocol):
    """Linear frequency-domain aerodynamic operator on a fixed set of planform points."""

    #: (n_points, 2) planform coordinates x, y (m) of the force points.
    points: np.ndarray
    #: short method name stored in tables: "bem" or "piston".
    method: str
    #: whether the thickness correction (eq. 23, or the thickness terms of piston theory) is on.
    thickness: bool

    def force_per_dynamic_pressure(
        self,
        mach: float,
        reduced_frequency: float,
        semichord_ref: float,
        deflection: np.ndarray,
        slope_x: np.ndarray,
    ) -> np.ndarray:
        """Net z-force / q (m²) at each point for each motion, shape (n_points, n_cases), complex.

        ``deflection`` and ``slope_x`` have shape (n_points, n_cases) (m and m/m) and are the
        complex amplitudes of w and ∂w/∂x; ``reduced_frequency`` is k = ω·b/V with
        b = ``semichord_ref`` (m). Raises :class:`solver_core.errors.InputError` for a Mach
        number or k the model cannot stand behind (subsonic, too close to 1, k < 0, NaN).
        """
        ...
