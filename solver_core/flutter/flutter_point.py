"""Flutter speed search with the p-k method: sweep, track, root-find the damping crossing.

The sweep (:mod:`.sweep`) starts at the lowest speed of the range (:mod:`.speed_range`) from
the in-vacuo roots, continues every root speed by speed (:meth:`PkSolver.roots`), re-pairs
roots with their predecessors by eigenvector correlation, and stops at the first speed
interval where a tracked root's damping g goes from stable or neutral to unstable
(:mod:`.neutral`: g >= NEUTRAL_DAMPING); humps between sweep speeds are probed
(:mod:`.humps`); brentq on g(V) of that root (continued from the interval's lower end) then
gives the flutter speed. Divergence is reported separately (:mod:`.divergence`). The K
method lives in :mod:`.kmethod`; ``find_flutter(method="k")`` hands over to it.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from solver_core.defaults import MAX_N_SPEEDS
from solver_core.errors import InputError
from solver_core.flutter.divergence import divergence_speeds
from solver_core.flutter.humps import probe_humps
from solver_core.flutter.kmethod import find_flutter_k
from solver_core.flutter.modal_system import as_interpolator, check_flight
from solver_core.flutter.neutral import NEUTRAL_DAMPING, is_neutral, is_unstable
from solver_core.flutter.pk import PkSolver, PkState
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.root_status import NOT_CONVERGED, OK
from solver_core.flutter.speed_range import check_speed_range, default_speed_range
from solver_core.flutter.sweep import crossing, entering_unstable, pk_sweep
from solver_core.flutter.tracking import coalescence_partners, match_modes

__all__ = ["find_flutter", "N_SPEEDS", "SPEED_RTOL", "COALESCENCE_PARTNER_RTOL"]

#: Speeds of the sweep (geometric between the range's ends).
N_SPEEDS = 36
#: Relative tolerance of the flutter speed from brentq.
SPEED_RTOL = 1e-8
#: Roots within this fraction of |s| of the critical root at the flutter point are its
#: coalescence partner (the other root of the pair), which sits at g ≈ 0 there by nature.
COALESCENCE_PARTNER_RTOL = 0.05


def _unevaluated(states: list[PkState], upto: float) -> dict[int, list[float]]:
    """{root: [lowest, highest] swept speed (m/s) <= upto where it was not evaluated}."""
    out = {}
    for st in states:
        if st.speed > upto:
            break
        for r in np.flatnonzero((st.status != OK) | ~np.isfinite(st.damping)):
            lo_hi = out.setdefault(int(r), [st.speed, st.speed])
            lo_hi[1] = st.speed
    return out


def _not_converged(states: list[PkState], upto: float):
    """(root, speed) of the first root whose p-k iteration failed at a swept speed <= upto."""
    for st in states:
        if st.speed > upto:
            break
        bad = np.flatnonzero(st.status == NOT_CONVERGED)
        if bad.size:
            return int(bad[0]), float(st.speed)
    return None


def _unevaluated_note(unevaluated: dict[int, list[float]]) -> str:
    if not unevaluated:
        return ""
    parts = ", ".join(f"{r} ({v[0]:.4g}..{v[1]:.4g} m/s)" for r, v in sorted(unevaluated.items()))
    return f"; roots not evaluated (k outside the table or non-oscillatory) at: {parts}"


def find_flutter(source, mach: float, density: float, *, method: str = "pk",
                 structural_damping: float = 0.0, speed_range=None, n_speeds: int = N_SPEEDS,
                 use_numba: bool = True) -> FlutterResult:
    """Flutter speed (m/s), frequency (Hz), critical mode and divergence at one Mach and density.

    ``source``: QTable or QTableInterpolator; ``density`` kg/m³ (> 0); ``method`` "pk" or "k";
    ``structural_damping`` g_s (= 2ζ) on every mode; ``speed_range`` (lo, hi) m/s, default
    :func:`default_speed_range`. OutOfTableError when Mach is outside the table.
    """
    if method == "k":
        return find_flutter_k(source, mach, density, structural_damping=structural_damping,
                              speed_range=speed_range)
    if method != "pk":
        raise InputError(f"flutter: method = {method!r}: must be 'pk' or 'k'")
    mach, density, g_s = check_flight(mach, density, structural_damping)
    solver = PkSolver(as_interpolator(source), mach, density, structural_damping=g_s,
                      use_numba=use_numba)
    lo, hi = default_speed_range(solver) if speed_range is None else check_speed_range(speed_range)
    n_speeds = int(n_speeds)
    if not 2 <= n_speeds <= MAX_N_SPEEDS:
        raise InputError(f"flutter: n_speeds = {n_speeds}: must be from 2 to {MAX_N_SPEEDS}")
    divergence = [v for v in divergence_speeds(solver.K, solver.slice, density) if lo <= v <= hi]
    base = dict(method="pk", mach=mach, density=density, structural_damping=g_s,
                search_point=(mach, density),
                speed_range=(lo, hi), divergence_speed=float(divergence[0]) if divergence else None)
    states = pk_sweep(solver, np.geomspace(lo, hi, n_speeds), stop_at_flutter=True)
    first = states[0]
    unstable = np.flatnonzero((first.status == OK) & is_unstable(first.damping))
    if unstable.size:
        r = int(unstable[0])
        return FlutterResult(None, None, r, None, converged=False, iterations=0, residual=float("nan"),
                             message=f"root {r} has damping g = {first.damping[r]:.4g} >= 0 already at "
                             f"the lowest speed searched ({lo:.6g} m/s): flutter at or below the range",
                             **base)
    a, b = (states[-2], states[-1]) if len(states) > 1 else (first, first)
    entering = np.flatnonzero(entering_unstable(a, b)) if len(states) > 1 else np.array([], int)
    if entering.size:
        r = int(entering[0])
        return FlutterResult(
            None, None, r, None, converged=False, iterations=len(states), residual=float("nan"),
            message=f"root {r} becomes evaluable (k inside the table, oscillatory) only at "
            f"{b.speed:.6g} m/s and is already unstable there (g = {b.damping[r]:.4g}): flutter at or "
            f"below {b.speed:.6g} m/s, not resolved" + _unevaluated_note(_unevaluated(states, b.speed)),
            unevaluated_roots=_unevaluated(states, b.speed), **base)
    hump = probe_humps(solver, states[:-1] if len(states) > 1 else states)
    if hump is not None:
        a, b, r_hump = hump
        crossing_roots = np.array([r_hump])
    else:
        crossing_roots = np.flatnonzero(crossing(a, b))
    failed = _not_converged(states, hi if crossing_roots.size == 0 else b.speed)
    if failed:
        r, v = failed
        return FlutterResult(None, None, r, None, converged=False, iterations=len(states),
                             residual=float("nan"), message=f"p-k iteration of root {r} did not converge "
                             f"at {v:.6g} m/s: its damping there is unknown, so no flutter speed is claimed"
                             + _unevaluated_note(_unevaluated(states, v)),
                             unevaluated_roots=_unevaluated(states, v), **base)
    if crossing_roots.size == 0:
        unevaluated = _unevaluated(states, hi)
        top = states[-1]
        blind = np.flatnonzero((top.status != OK) | ~np.isfinite(top.damping))
        if blind.size:
            # a root not evaluated at the top of the range was never seen there: "no flutter
            # in the range" cannot be claimed for it (e.g. a density so high that every k
            # leaves the table)
            r = int(blind[0])
            return FlutterResult(None, None, r, None, converged=False, iterations=len(states),
                                 residual=float("nan"), message=f"root {r} is not evaluated at the "
                                 f"top of the speed range ({top.speed:.6g} m/s): no flutter cannot be "
                                 "claimed" + _unevaluated_note(unevaluated),
                                 unevaluated_roots=unevaluated, **base)
        return FlutterResult(None, None, None, None, converged=True, iterations=len(states),
                             residual=0.0, message="no flutter in the speed range" + _unevaluated_note(unevaluated),
                             **base, other_modes_max_damping=_max_damping(states, None),
                             unevaluated_roots=unevaluated)
    # brentq on the largest damping of all roots, continued from the bracket's lower end: it
    # is continuous whatever labels the roots get (after a coalescence the two roots of the
    # pair are interchangeable), and < 0 at a, >= 0 at b.
    # Only the roots that cross and their coalescence partners (frequency within 15 % at b)
    # can change sign inside the bracket: the others stay stable there (checked at both ends).
    involved = coalescence_partners(b.frequency_hz, crossing_roots)
    # exactly neutral roots at a (no damping at all: g = 0 up to round-off) give no sign
    # change at g = 0, so there the crossing is taken at g = NEUTRAL_DAMPING, which on the
    # √(V − V_f) onset past an undamped coalescence lies (NEUTRAL_DAMPING/c)² above V_f;
    # from a stable root the crossing is g = 0 itself
    g_a = a.damping[involved]
    offset = NEUTRAL_DAMPING if np.any(is_neutral(g_a[np.isfinite(g_a)])) else 0.0
    counter = [0]
    evaluated = [a, b]

    def largest_damping(speed):
        # continue from the nearest speed already solved: the largest damping of the involved
        # roots does not depend on their labels, so the path does not matter, and a close
        # start keeps Newton quick near the coalescence
        counter[0] += 1
        start = min(evaluated, key=lambda st: abs(st.speed - speed))
        state = solver.roots(speed, previous=start, which=involved)
        evaluated.append(state)
        g = state.damping[involved]
        if not np.any(np.isfinite(g)):
            raise FloatingPointError(f"every root lost at {speed:.6g} m/s")
        return float(np.nanmax(g)) - offset
    try:
        v_f = brentq(largest_damping, a.speed, b.speed, rtol=SPEED_RTOL, xtol=SPEED_RTOL * b.speed)
    except (ValueError, FloatingPointError) as exc:
        return FlutterResult(None, None, int(crossing_roots[0]), None, converged=False, iterations=counter[0],
                             residual=float("nan"), message=f"flutter root-finding failed: {exc}", **base)
    iterations = counter[0]
    at_flutter = solver.roots(v_f, previous=a)
    order, _ = match_modes(a.vectors, at_flutter.vectors)
    at_flutter = at_flutter.permuted(order)
    r = int(np.nanargmax(at_flutter.damping))
    return FlutterResult(
        float(v_f), float(at_flutter.frequency_hz[r]), r, float(at_flutter.k[r]), converged=True,
        iterations=iterations, residual=float(abs(at_flutter.damping[r])),
        message="flutter found (p-k, brentq on the damping of the crossing root)"
        + _unevaluated_note(_unevaluated(states, v_f)), unevaluated_roots=_unevaluated(states, v_f),
        state=at_flutter,
        other_modes_max_damping=_max_damping(states[:-1] + [at_flutter], r), **base)


def _max_damping(states: list[PkState], critical: int | None) -> float | None:
    """Largest damping of the non-critical roots at their humps (interior local maxima of
    g(V) over the swept speeds) and at the last speed if rising there; None when none. The
    low-speed end is left out: there every g tends to −g_s as V → 0, which is no hump."""
    g = np.array([s.damping for s in states])            # (n_speeds, n)
    if critical is not None:
        # the coalescence partner of the critical root sits at g ≈ 0 there by nature: it
        # is part of the same crossing
        last = states[-1].s
        partners = np.flatnonzero(np.abs(last - last[critical])
                                  <= COALESCENCE_PARTNER_RTOL * np.abs(last[critical]))
        g = np.delete(g, partners, axis=1)
    # the last speed counts only where g is still rising (a coalescence partner sits just
    # below zero at V_f but is falling away)
    candidates = [np.where(g[-1] > g[-2], g[-1], np.nan) if g.shape[0] >= 2 else g[-1]]
    if g.shape[0] >= 3:
        inner = g[1:-1]
        hump = (inner > g[:-2]) & (inner >= g[2:])
        candidates.append(np.where(hump, inner, np.nan))
    values = np.concatenate([np.ravel(c) for c in candidates])
    values = values[np.isfinite(values)]
    return float(values.max()) if values.size else None
