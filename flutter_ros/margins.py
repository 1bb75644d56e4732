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
                 previous: Any = None, mach_tol: float = 1e-5,
                 max_iterations: int = 12) -> tuple[Optional[float], str]:
    """Matched flutter Mach number at constant altitude (density and speed of sound fixed).

    Solves f(M) = V_f(M, ρ) − M·a = 0 for M inside ``solver.mach_range``. The first guess
    is M₁ = V_f(M)/a (exact if V_f did not depend on Mach); secant steps follow, each
    flutter solve warm-started from the last, and the bracket [M, table end] is kept so
    that a wild step falls back to bisection (regula falsi with bisection safeguard).
    A missing flutter speed (none in the searched range) counts as V_f = +inf. Returns
    (M*, "") or (None, reason) when the match lies outside the table or a solve fails;
    ``mach_tol`` is the absolute tolerance on M*.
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
        f0 = excess_speed(mach)
        if f0 == 0.0:
            return mach, ""
        end = hi if f0 > 0.0 else lo
        guess = min(max((f0 + mach * speed_of_sound) / speed_of_sound, lo), hi)
        if f0 > 0.0 and guess >= hi or f0 < 0.0 and guess <= lo:
            guess = end
        a, fa = mach, f0                       # bracket end with the sign of f0
        m, fm = guess, excess_speed(guess)
        if (fm > 0.0) == (f0 > 0.0):
            if m == end:
                side = "above" if f0 > 0.0 else "below"
                return None, f"lies {side} the table's Mach range [{lo:g}, {hi:g}]"
            fe = excess_speed(end)
            if (fe > 0.0) == (f0 > 0.0):
                side = "above" if f0 > 0.0 else "below"
                return None, f"lies {side} the table's Mach range [{lo:g}, {hi:g}]"
            a, fa = m, fm
            b, fb = end, fe
        else:
            b, fb = m, fm
        # a and b bracket the root; Illinois regula falsi: the end that stays gets its
        # function value halved, so both ends move in and the bracket shrinks.
        side, previous_x = 0, m
        for _ in range(max_iterations):
            x = (a * fb - b * fa) / (fb - fa)
            if not min(a, b) < x < max(a, b):
                x = 0.5 * (a + b)
            fx = excess_speed(x)
            if abs(x - previous_x) < mach_tol or fx == 0.0:
                return float(x), ""
            previous_x = x
            if (fx > 0.0) == (fb > 0.0):
                b, fb = x, fx
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a, fa = x, fx
                if side == 1:
                    fb *= 0.5
                side = 1
        return None, (f"no convergence in {max_iterations} steps "
                      f"(bracket [{min(a, b):g}, {max(a, b):g}])")
    except (ValueError, ArithmeticError, RuntimeError) as exc:
        return None, f"failed: {exc}"
