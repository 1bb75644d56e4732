"""Damping humps between sweep speeds (docs/FLUTTER.md, "Flutter point, divergence").

A root whose damping g(V) rises to a local maximum on the swept speeds may cross zero and
come back between two of them, unseen by the sweep. Wherever such a maximum comes within
HUMP_PROBE of zero, g(V) of that root is maximised over the two neighbouring intervals
(golden section) and a speed where it is unstable, if any, is handed to the flutter search.
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter.neutral import NEUTRAL_DAMPING, is_unstable
from solver_core.flutter.pk import PkSolver, PkState

__all__ = ["probe_humps", "HUMP_PROBE", "GOLDEN_EVALUATIONS"]

#: Interior maxima of a root's damping above −HUMP_PROBE are searched for an unseen crossing.
HUMP_PROBE = 0.02
#: Evaluations of the golden-section search per hump: its bracket, the two sweep intervals
#: around the maximum, shrinks to 0.618¹² ≈ 0.3 % of itself.
GOLDEN_EVALUATIONS = 12


def probe_humps(solver: PkSolver, states: list[PkState]):
    """Look between sweep speeds for a hump that crosses zero unseen.

    Wherever a root's damping has an interior local maximum above −HUMP_PROBE on the swept
    speeds, maximise g(V) of that root over the two neighbouring intervals (golden section,
    the root continued from the maximum's state). Returns (state below, state at a speed
    where g is unstable, root) for the lowest such hump, or None."""
    if len(states) < 3:
        return None
    g = np.array([st.damping for st in states])
    for i in range(1, len(states) - 1):
        for r in range(g.shape[1]):
            g0, g1, g2 = g[i - 1, r], g[i, r], g[i + 1, r]
            if not (np.isfinite(g0) and np.isfinite(g1) and np.isfinite(g2)):
                continue
            # a rise within NEUTRAL_DAMPING is round-off on neutral roots, not a hump
            if not (g1 > g0 + NEUTRAL_DAMPING and g1 >= g2 and -HUMP_PROBE < g1 < NEUTRAL_DAMPING):
                continue
            top = _golden_max(lambda v: solver.roots(v, previous=states[i], which=[r]).damping[r],
                              states[i - 1].speed, states[i + 1].speed, states[i].speed, g1)
            if top is not None:
                return states[i - 1], solver.roots(top, previous=states[i]), r
    return None


def _golden_max(f, lo, hi, x_start, f_start, n_eval=GOLDEN_EVALUATIONS):
    """Golden-section search for a speed in [lo, hi] where f is unstable (f >= NEUTRAL_DAMPING;
    None when the maximum found stays below); stops at the first such value."""
    inv_phi = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - inv_phi * (b - a), a + inv_phi * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(n_eval):
        for x, fx in ((c, fc), (d, fd)):
            if is_unstable(fx):
                return x
        if not (np.isfinite(fc) and np.isfinite(fd)):
            return None
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - inv_phi * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + inv_phi * (b - a)
            fd = f(d)
    return None
