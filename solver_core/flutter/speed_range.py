"""The speeds a flutter search sweeps: the default range from the table, and the check of a
given one (docs/FLUTTER.md, "Flutter point, divergence").

The p-k search (:mod:`.flutter_point`), the K method (:mod:`.kmethod`), the V-g diagram and
the matched point all take their speeds from here.
"""
from __future__ import annotations

import numpy as np

from solver_core.defaults import SPEED_LIMITS
from solver_core.errors import InputError
from solver_core.flutter.modal_system import ModalSystem
from solver_core.numtext import given

__all__ = ["default_speed_range", "check_speed_range", "SPEED_RANGE_SPAN", "SPEED_RANGE_CAP"]

#: Least and largest upper/lower ratio of the default speed range: the top lies at the
#: lowest mode at the table's smallest positive k, kept within these multiples of the bottom.
SPEED_RANGE_SPAN = 30.0
SPEED_RANGE_CAP = 200.0


def default_speed_range(system: ModalSystem) -> tuple[float, float]:
    """(lo, hi) m/s: lo puts the lowest in-vacuo mode at the table's highest k
    (V = b ω₁ / k_max); hi puts it at the smallest positive k of the table (b ω₁ / k₊),
    but at least SPEED_RANGE_SPAN · lo and at most SPEED_RANGE_CAP · lo."""
    omega = np.abs(system.structural_start()[0].imag)
    omega_1 = float(np.min(omega[omega > 0])) if np.any(omega > 0) else 1.0
    grid = system.slice.k_grid
    k_plus = float(grid[grid > 0][0])
    lo = system.semichord * omega_1 / float(grid[-1])
    hi = min(max(SPEED_RANGE_SPAN * lo, system.semichord * omega_1 / k_plus), SPEED_RANGE_CAP * lo)
    return float(lo), float(hi)


def check_speed_range(speed_range) -> tuple[float, float]:
    """``speed_range`` as floats (lo, hi) m/s, SPEED_LIMITS[0] <= lo < hi <= SPEED_LIMITS[1];
    InputError naming the values otherwise."""
    try:
        lo, hi = (float(v) for v in speed_range)
    except (TypeError, ValueError):
        raise InputError(f"flutter: speed_range = {speed_range!r}: expected (lo, hi) in m/s") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and SPEED_LIMITS[0] <= lo < hi <= SPEED_LIMITS[1]):
        raise InputError(f"flutter: speed_range = ({', '.join(given(v) for v in speed_range)}): "
                         f"need {SPEED_LIMITS[0]:g} <= lo < hi <= {SPEED_LIMITS[1]:g} (m/s)")
    return lo, hi
