"""What every flutter solution starts from: a Q table, a flight condition, and the table's
modal system at that Mach number (docs/FLUTTER.md).

The p-k solver (:class:`solver_core.flutter.PkSolver`, which is a :class:`ModalSystem` with a
density), the K method and the speed ranges read the same matrices from here.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from solver_core.defaults import DENSITY_LIMITS
from solver_core.errors import InputError
from solver_core.numtext import GivenNumber, given
from solver_core.tables.interpolate import QTableInterpolator
from solver_core.tables.qtable import QTable

__all__ = ["ModalSystem", "as_interpolator", "check_flight"]


def as_interpolator(source) -> QTableInterpolator:
    """A :class:`QTableInterpolator` from a table or an interpolator."""
    if isinstance(source, QTableInterpolator):
        return source
    if isinstance(source, QTable):
        return QTableInterpolator(source)
    raise InputError(f"flutter: table = {type(source).__name__}: expected a QTable or QTableInterpolator")


def check_flight(mach: float, density: float, structural_damping: float = 0.0) -> tuple[float, float, float]:
    """Validated (mach, density kg/m³, g_s); InputError naming the bad value. A Mach number
    read from an argument (:class:`~solver_core.numtext.GivenNumber`) is returned as it came,
    so a later out-of-table message still quotes its text."""
    given_values = mach, density, structural_damping       # quoted as given in the messages
    mach, density, g_s = float(mach), float(density), float(structural_damping)
    if not np.isfinite(mach) or mach < 0:
        raise InputError(f"flutter: mach = {given(given_values[0])}: must be a finite number >= 0")
    low, high = DENSITY_LIMITS
    if not (np.isfinite(density) and low <= density <= high):
        raise InputError(f"flutter: density = {given(given_values[1])}: must be a density from "
                         f"{low:g} to {high:g} kg/m³")
    if not np.isfinite(g_s) or g_s < 0 or g_s >= 1:
        raise InputError(f"flutter: structural_damping = {given(given_values[2])}: must be in "
                         "[0, 1)")
    return (given_values[0] if isinstance(given_values[0], GivenNumber) else mach), density, g_s


class ModalSystem:
    """A table's modal system at one Mach number (SI).

    ``interp`` the table's interpolator; ``slice`` its k-splines at ``mach``
    (:class:`~solver_core.tables.MachSlice`; OutOfTableError outside the table);
    ``semichord`` the reference semichord b (m); ``M``, ``B``, ``K`` (n, n) the modal mass,
    viscous damping and stiffness, C-contiguous floats (the compiled kernels' layout).
    """

    def __init__(self, source, mach: float) -> None:
        self.interp = as_interpolator(source)
        self.mach = mach
        self.slice = self.interp.slice(mach)
        self.semichord = self.interp.semichord_ref
        self.M = np.ascontiguousarray(self.interp.modal_mass, dtype=float)
        self.B = np.ascontiguousarray(self.interp.modal_damping, dtype=float)
        self.K = np.ascontiguousarray(self.interp.modal_stiffness, dtype=float)
        self.n = self.M.shape[0]

    def structural_start(self) -> tuple[np.ndarray, np.ndarray]:
        """In-vacuo roots s = iω (n,) in increasing ω (rad/s) and their unit mode vectors (n, n)."""
        w2, vec = scipy.linalg.eigh(self.K, self.M)
        omega = np.sqrt(np.clip(w2, 0.0, None))
        return 1j * omega, vec / np.linalg.norm(vec, axis=0)
