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
                 previous: Any = None, mach_tol: float = 1e-5, max_evaluations: int = 24,
                 state: Optional[dict] = None) -> tuple[Optional[float], str]:
    """Matched flutter Mach number at constant altitude (density and speed of sound fixed).

    Solves f(M) = V_f(M, ρ) − M·a = 0 for M inside ``solver.mach_range``. ``mach`` is the
    starting point (``previous`` its flutter result, if known): M* depends on density and
    speed of sound alone, so a caller passes the last M* and converges in a few steps.
    The first step goes to M₁ = V_f(M)/a (exact if V_f did not depend on Mach); the
    bracket is then widened step by doubling steps until f changes sign (or the table
    ends), and closed by Illinois regula falsi. Every flutter solve is warm-started from
    the evaluated point nearest in Mach, so the solver's Newton update (not a full
    search) answers. A missing flutter speed counts as V_f = +inf. Returns (M*, "") or
    (None, reason) when the match lies outside the table or a solve fails; ``mach_tol``
    is the absolute tolerance on M*. ``state`` (optional dict) receives under "mach" and
    "result" the last point evaluated and its flutter result (a start for the next call).
    """
    lo, hi = solver.mach_range
    evaluated: list[tuple[float, Any]] = [] if previous is None else [(mach, previous)]
    count = {"n": 0}

    def excess_speed(m: float) -> float:
        count["n"] += 1
        if count["n"] > max_evaluations:
            raise RuntimeError(f"more than {max_evaluations} flutter solves")
        warm = min(evaluated, key=lambda e: abs(e[0] - m))[1] if evaluated else None
        result = solver.flutter(m, density, previous=warm)
        if not result.converged:
            raise RuntimeError(f"not converged at mach {m:g}: {result.message}")
        evaluated.append((m, result))
        if state is not None:
            state["mach"], state["result"] = m, result
        vf = math.inf if result.flutter_speed is None else float(result.flutter_speed)
        return min(vf, 1e12) - m * speed_of_sound

    outside = lambda side: (None, f"lies {side} the table's Mach range [{lo:g}, {hi:g}]")  # noqa: E731
    try:
        a, fa = mach, excess_speed(mach)
        if fa == 0.0:
            return mach, ""
        up = fa > 0.0                           # the root lies at higher Mach
        end = hi if up else lo
        if a == end:
            return outside("above" if up else "below")
        target = (fa + a * speed_of_sound) / speed_of_sound if math.isfinite(fa) else end
        step = max(abs(target - a), 4.0 * mach_tol)
        while True:                             # widen until the sign changes
            b = min(a + step, hi) if up else max(a - step, lo)
            fb = excess_speed(b)
            if (fb > 0.0) != (fa > 0.0):
                break
            if b == end:
                return outside("above" if up else "below")
            a, fa, step = b, fb, 2.0 * step
        # Illinois regula falsi on [a, b]: the end that stays gets its value halved.
        side, last = 0, b
        while True:
            if math.isfinite(fa) and math.isfinite(fb):
                x = (a * fb - b * fa) / (fb - fa)
            else:
                x = 0.5 * (a + b)
            if not min(a, b) < x < max(a, b):
                x = 0.5 * (a + b)
            fx = excess_speed(x)
            if abs(x - last) < mach_tol or fx == 0.0:
                return float(x), ""
            last = x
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
    except (ValueError, ArithmeticError, RuntimeError) as exc:
        return None, f"failed: {exc}"
