"""Generalized aerodynamic forces Q_hh(M, k) of the retained modes (NOTATION.md).

Q_hh[i, j] = W_iᵀ F(W_j, S_j) / q: the work of mode j's aerodynamic force in mode i,
F the nodal net z-force / q of any :class:`~solver_core.aero.model.AeroModel`
(eqs. 26–28) and W, S the modes' deflection and slope at its force points (eqs. 29–32,
:mod:`.shape_transfer`). With the spline route this is Φᵀ Gᵀ F(GΦ, G_xΦ) (eq. 30).
Units m² per unit modal coordinate² when modes are in m.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.coupling.shape_transfer import CouplingInputError, ModesAtPoints

__all__ = ["generalized_forces"]


def generalized_forces(aero_model, modes: ModesAtPoints, mach: float,
                       reduced_frequency: float, semichord_ref: float) -> np.ndarray:
    """Q_hh (n_modes, n_modes) complex at one Mach number and reduced frequency k = ωb/V.

    ``modes`` holds W and S (n_points, n_modes) at ``aero_model.points``; b =
    ``semichord_ref`` (m). Errors of the model (Mach, k) propagate as InputError.
    """
    w = np.asarray(modes.deflection, float)
    s = np.asarray(modes.slope_x, float)
    n_points = np.asarray(aero_model.points).shape[0]
    if w.shape != s.shape or w.ndim != 2 or w.shape[0] != n_points:
        raise CouplingInputError(
            f"generalized forces: mode arrays {w.shape}, {s.shape}: must both be "
            f"({n_points}, n_modes) for the aerodynamic model's points")
    if not (math.isfinite(semichord_ref) and semichord_ref > 0):
        raise CouplingInputError(
            f"generalized forces: semichord_ref = {semichord_ref!r} m: must be finite > 0")
    force = aero_model.force_per_dynamic_pressure(mach, reduced_frequency, semichord_ref, w, s)
    return w.T @ np.asarray(force)
