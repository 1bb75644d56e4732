"""Mode shapes at the aerodynamic force points: deflection and streamwise slope (eq. 31–32).

Two routes, giving the (n_points, n_modes) arrays W (m per unit modal coordinate) and
S = ∂W/∂x (per unit modal coordinate) that every :class:`~solver_core.aero.model.AeroModel`
takes:

* ``"spline"`` — the paper's route (eq. 29): the infinite plate spline through the
  structural nodes' deflections, W = G Φ_s, S = G_x Φ_s (:mod:`.spline`);
* ``"direct"`` — where the aerodynamic points lie on the structural plate, the finite
  elements' own shape-function interpolation of the nodal w and ∂w/∂x
  (``ModalModel.sample``), an independent cross-check of the spline.

The downwash of eq. 31 then follows per mode as w_a/U = S + i(k/b)·W (e^{iωt}).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from solver_core.coupling.spline import infinite_plate_spline
from solver_core.errors import InputError
from solver_core.resource_estimate import require, spline_estimate

__all__ = ["ModesAtPoints", "modes_at_points", "downwash_over_speed", "TRANSFERS",
           "CouplingInputError", "merge_coincident_nodes"]

TRANSFERS = ("spline", "direct")


class CouplingInputError(InputError):
    """Invalid argument of the structure–aerodynamics coupling."""


class ModesAtPoints(NamedTuple):
    """Mode shapes at force points, each (n_points, n_modes)."""

    deflection: np.ndarray
    slope_x: np.ndarray


def _select(n_available: int, n_modes: int | None) -> int:
    if n_modes is None:
        return n_available
    if not (isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= n_available):
        raise CouplingInputError(
            f"coupling: n_modes = {n_modes!r}: must be an integer in 1..{n_available}")
    return int(n_modes)


def modes_at_points(modal_model, points: np.ndarray, *, transfer: str = "spline",
                    n_modes: int | None = None) -> ModesAtPoints:
    """W, S of the first ``n_modes`` modes of ``modal_model`` at ``points`` (n_points, 2), m.

    ``modal_model`` provides ``node_xyz`` (n_nodes, 3), ``displacement`` (n_nodes, n) and,
    for ``transfer="direct"``, ``sample(x, y)`` (a :class:`ModalModel`).
    """
    if transfer not in TRANSFERS:
        raise CouplingInputError(
            f"coupling: transfer = {transfer!r}: must be one of {', '.join(TRANSFERS)}")
    n = _select(np.asarray(modal_model.displacement).shape[1], n_modes)
    pts = np.asarray(points, float)
    if transfer == "direct":
        sample = modal_model.sample(pts[:, 0], pts[:, 1])
        return ModesAtPoints(np.asarray(sample.deflection)[:, :n],
                             np.asarray(sample.slope_x)[:, :n])
    xy, phi = merge_coincident_nodes(np.asarray(modal_model.node_xyz)[:, :2],
                                     np.asarray(modal_model.displacement)[:, :n])
    # the dense spline system, before it is allocated
    require(spline_estimate(xy.shape[0], pts.shape[0]))
    spline = infinite_plate_spline(xy, pts)
    return ModesAtPoints(spline.deflection(phi), spline.slope_x(phi))


def merge_coincident_nodes(node_xy: np.ndarray, displacement: np.ndarray, *,
                           rtol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Structural nodes in one planform position (e.g. a pointed tip kept as a collapsed
    row) merged into one spline point carrying their mean deflection; a spline through
    two equal points is singular. ``rtol`` is relative to the largest extent."""
    scale = float(np.max(np.ptp(node_xy, axis=0))) or 1.0
    keys = np.round((node_xy - node_xy.min(axis=0)) / (rtol * scale)).astype(np.int64)
    _, first, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    group = group.ravel()
    if first.size == node_xy.shape[0]:
        return node_xy, displacement
    counts = np.bincount(group)
    merged = np.zeros((first.size, displacement.shape[1]))
    np.add.at(merged, group, displacement)
    return node_xy[first], merged / counts[:, None]


def downwash_over_speed(modes: ModesAtPoints, reduced_frequency: float,
                        semichord_ref: float) -> np.ndarray:
    """w_a/U = ∂w/∂x + i(k/b)·w (eq. 31 with s = iω, ω/U = k/b), (n_points, n_modes)."""
    return modes.slope_x + 1j * (reduced_frequency / semichord_ref) * modes.deflection
