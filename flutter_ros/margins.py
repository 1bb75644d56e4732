"""Margin helpers of the monitor that combine solver answers (no ROS, no numerics of their own).

- :func:`matched_mach`: the matched flutter point at constant altitude, i.e. the Mach
  number M* at which the flutter speed at the current density equals the true airspeed
  M*·a(h); the matched-point margin is M*/M − 1 (= V*/V − 1, a being constant).
- :func:`lowest_damping`: the least-damped mode of a damping vector.
"""
from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from scipy.optimize import brentq

__all__ = ["matched_mach", "lowest_damping"]


def lowest_damping(damping: Any) -> tuple[float, int]:
    """(lowest g, its mode index) of a 1-D array of modal damping values g (positive when
    damped), over the oscillatory roots: NaN marks a non-oscillatory root and is skipped
    (a real root going unstable is divergence, reported separately).

    Raises ValueError when no root has a finite damping, or a damping is ±inf.
    """
    g = np.asarray(damping, dtype=float).ravel()
    finite = np.isfinite(g)
    if not finite.any() or np.isinf(g).any():
        raise ValueError(f"modal damping {g.tolist()!r}: no finite damping of an oscillatory root")
    mode = int(np.nanargmin(g))
    return float(g[mode]), mode


def matched_mach(solver, mach: float, density: float, speed_of_sound: float, *,
                 previous: Any = None, mach_tol: float = 1e-5) -> tuple[Optional[float], str]:
    """Matched flutter Mach number at constant altitude (density and speed of sound fixed).

    Solves V_f(M, ρ) = M·a for M inside ``solver.mach_range`` by Brent's method on the
    bracket between the current ``mach`` and the table end that the sign of
    V_f(mach) − mach·a points to. A missing flutter speed (none in the searched range)
    counts as V_f = +∞. Returns (M*, "") or (None, reason) when the match lies outside
    the table or a solve fails; ``mach_tol`` is the absolute tolerance on M*.
    """
    lo, hi = solver.mach_range
    warm = {"result": previous}

    def excess_speed(m: float) -> float:
        result = solver.flutter(m, density, previous=warm["result"])
        if not result.converged:
            raise RuntimeError(f"not converged at mach {m:g}: {result.message}")
        warm["result"] = result
        vf = math.inf if result.flutter_speed is None else float(result.flutter_speed)
        return min(vf, 1e12) - m * speed_of_sound

    try:
        here = excess_speed(mach)
        if here == 0.0:
            return mach, ""
        end = hi if here > 0.0 else lo
        if end == mach:
            return None, f"at the table edge mach {end:g}"
        there = excess_speed(end)
        if (here > 0.0) == (there > 0.0):
            side = "above" if here > 0.0 else "below"
            return None, f"lies {side} the table's Mach range [{lo:g}, {hi:g}]"
        return float(brentq(excess_speed, min(mach, end), max(mach, end), xtol=mach_tol)), ""
    except (ValueError, ArithmeticError, RuntimeError) as exc:
        return None, f"failed: {exc}"
