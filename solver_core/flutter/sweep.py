"""The p-k sweep over speeds: every root continued speed by speed and kept by its identity
(docs/FLUTTER.md, "Tracking"), and the test for a root going unstable between two speeds.
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter.neutral import is_unstable
from solver_core.flutter.pk import PkSolver, PkState
from solver_core.flutter.root_status import OK
from solver_core.flutter.tracking import match_modes

__all__ = ["pk_sweep", "crossing", "entering_unstable"]


def pk_sweep(solver: PkSolver, speeds: np.ndarray, *, stop_at_flutter: bool = False) -> list[PkState]:
    """Tracked p-k states at increasing ``speeds`` (m/s); root r keeps its identity (MAC).
    With ``stop_at_flutter`` the sweep ends at the first speed where a root goes unstable."""
    states = [solver.roots(float(speeds[0]))]
    for speed in speeds[1:]:
        prev = states[-1]
        state = solver.roots(float(speed), previous=prev)
        order, _ = match_modes(prev.vectors, state.vectors)
        if np.any(order != np.arange(order.size)):
            state = state.permuted(order)
        states.append(state)
        if stop_at_flutter and (np.any(crossing(prev, state)) or np.any(entering_unstable(prev, state))):
            break
    return states


def entering_unstable(a: PkState, b: PkState) -> np.ndarray:
    """Roots not evaluated at a (k outside the table, not converged, non-oscillatory) that are
    evaluated and unstable at b: an instability that began where it could not be seen."""
    seen_a = (a.status == OK) & np.isfinite(a.damping)
    seen_b = (b.status == OK) & np.isfinite(b.damping)
    return ~seen_a & seen_b & is_unstable(np.where(seen_b, b.damping, -1.0))


def crossing(a: PkState, b: PkState) -> np.ndarray:
    """Roots evaluated at both speeds that go from stable or neutral at a to unstable at b
    (:mod:`.neutral`): the bracket of a flutter crossing."""
    ok = (a.status == OK) & (b.status == OK) & np.isfinite(a.damping) & np.isfinite(b.damping)
    return ok & ~is_unstable(a.damping) & is_unstable(b.damping)
