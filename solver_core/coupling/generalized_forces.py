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

__all__ = ["generalized_forces", "generalized_forces_at_frequencies"]


def _mode_arrays(aero_model, modes: ModesAtPoints, semichord_ref: float):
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
    return w, s


def generalized_forces_at_frequencies(aero_model, modes: ModesAtPoints, mach: float,
                                      reduced_frequencies, semichord_ref: float) -> np.ndarray:
    """Q_hh (n_k, n_modes, n_modes) complex at one Mach number for every reduced frequency
    k_j = ω_j b/V of ``reduced_frequencies``; entry j equals
    :func:`generalized_forces` at k_j. A model with ``forces_at_frequencies`` (the direct BEM:
    one assembly pass for all k of a Mach number) answers all k at once; any other model is
    called once per k."""
    w, s = _mode_arrays(aero_model, modes, semichord_ref)
    ks = [float(k) for k in np.ravel(reduced_frequencies)]
    batch = getattr(aero_model, "forces_at_frequencies", None)
    if batch is not None:
        force = np.asarray(batch(mach, ks, semichord_ref, w, s))
        return np.stack([w.T @ f for f in force])
    return np.stack([w.T @ np.asarray(aero_model.force_per_dynamic_pressure(
        mach, k, semichord_ref, w, s)) for k in ks])


def generalized_forces(aero_model, modes: ModesAtPoints, mach: float,
                       reduced_frequency: float, semichord_ref: float) -> np.ndarray:
    """Q_hh (n_modes, n_modes) complex at one Mach number and reduced frequency k = ωb/V.

    ``modes`` holds W and S (n_points, n_modes) at ``aero_model.points``; b =
    ``semichord_ref`` (m). Errors of the model (Mach, k) propagate as InputError.
    """
    w, s = _mode_arrays(aero_model, modes, semichord_ref)
    force = aero_model.force_per_dynamic_pressure(mach, reduced_frequency, semichord_ref, w, s)
    return w.T @ np.asarray(force)
