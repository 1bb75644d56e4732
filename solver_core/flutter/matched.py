"""Matched-point flutter at a standard-atmosphere altitude: V_f(M, ρ(h)) = M·a(h).

At altitude h the density ρ(h) and speed of sound a(h) are fixed (:func:`standard_atmosphere`);
the flight speed at Mach M is M·a. The matched point is the lowest Mach of the table's range
where the flutter speed found at (M, ρ(h)) falls to the flight speed: brentq on
f(M) = V_f(M, ρ)/a − M after a scan of the table's Mach grid (and mid-points).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from solver_core.errors import ConvergenceError
from solver_core.flutter.atmosphere import standard_atmosphere
from solver_core.flutter.flutter_point import find_flutter
from solver_core.flutter.modal_system import ModalSystem, as_interpolator
from solver_core.flutter.speed_range import default_speed_range

__all__ = ["MatchedResult", "matched_flutter"]

SEA_LEVEL_DENSITY = 1.225  # kg/m³, for equivalent airspeed


@dataclass
class MatchedResult:
    """Matched flutter point: ``mach`` and ``flutter_speed`` (m/s true, = M·a) or None when
    there is none in the table's Mach range; ``equivalent_airspeed`` V·sqrt(ρ/ρ₀) m/s."""

    altitude: float
    density: float
    speed_of_sound: float
    mach: float | None
    flutter_speed: float | None
    equivalent_airspeed: float | None
    flutter_frequency: float | None
    critical_mode: int | None
    mach_range: tuple[float, float]
    method: str
    message: str

    def to_dict(self) -> dict:
        d = asdict(self)
        d["mach_range"] = list(self.mach_range)
        return d


def matched_flutter(source, altitude_m: float, *, method: str = "pk",
                    structural_damping: float = 0.0) -> MatchedResult:
    """Matched-point flutter Mach and speed at ``altitude_m`` (m) over the table's Mach range."""
    interp = as_interpolator(source)
    _, _, rho, a = standard_atmosphere(altitude_m)
    lo_m, hi_m = interp.mach_range
    base = dict(altitude=float(altitude_m), density=rho, speed_of_sound=a, mach_range=(lo_m, hi_m),
                method=method)

    def solve(mach):
        lo, hi = default_speed_range(ModalSystem(interp, mach))
        hi = max(hi, 1.5 * mach * a)
        return find_flutter(interp, mach, rho, method=method, structural_damping=structural_damping,
                            speed_range=(min(lo, 0.5 * max(mach, 1e-3) * a), hi))

    def excess(mach):
        res = solve(mach)
        if res.flutter_speed is None:
            if not res.converged:
                raise ConvergenceError(f"flutter solution failed at Mach {mach:g}: {res.message}")
            return res.speed_range[1] / a - mach, res     # no flutter up to hi: V_f > hi
        return res.flutter_speed / a - mach, res

    if hi_m == lo_m:
        f, res = excess(lo_m)
        return MatchedResult(mach=None, flutter_speed=None, equivalent_airspeed=None,
                             flutter_frequency=None, critical_mode=None,
                             message=f"the table has one Mach number ({lo_m:g}): no matched point; "
                             f"V_f/a − M = {f:.4g} there", **base)
    grid = np.unique(np.concatenate([interp.mach_grid, 0.5 * (interp.mach_grid[1:] + interp.mach_grid[:-1])]))
    prev_m, (prev_f, _) = grid[0], excess(grid[0])
    if prev_f <= 0:
        return MatchedResult(mach=None, flutter_speed=None, equivalent_airspeed=None,
                             flutter_frequency=None, critical_mode=None,
                             message=f"already flutters at the lowest table Mach {grid[0]:g} "
                             f"(V_f/a − M = {prev_f:.4g}): matched point below the table", **base)
    for m in grid[1:]:
        f, _ = excess(m)
        if f <= 0:
            m_f = brentq(lambda x: excess(x)[0], prev_m, m, xtol=1e-8, rtol=1e-10)
            _, res = excess(m_f)
            v = m_f * a
            return MatchedResult(mach=float(m_f), flutter_speed=float(v),
                                 equivalent_airspeed=float(v * np.sqrt(rho / SEA_LEVEL_DENSITY)),
                                 flutter_frequency=res.flutter_frequency, critical_mode=res.critical_mode,
                                 message="matched point found", **base)
        prev_m, prev_f = m, f
    return MatchedResult(mach=None, flutter_speed=None, equivalent_airspeed=None, flutter_frequency=None,
                         critical_mode=None, message=f"no matched point in the table's Mach range "
                         f"[{lo_m:g}, {hi_m:g}] (flutter speed above M·a throughout)", **base)
