"""Flutter speed search with the p-k method: sweep, track, root-find the damping crossing.

The sweep starts at the lowest speed of the range from the in-vacuo roots, continues every
root speed by speed (:meth:`PkSolver.roots`), re-pairs roots with their predecessors by
eigenvector correlation (:func:`match_modes`), and stops at the first speed interval where a
tracked root's damping g goes from stable or neutral to unstable (:mod:`.neutral`: g >=
NEUTRAL_DAMPING); brentq on g(V) of that root (continued from the interval's lower end) then
gives the flutter speed. Divergence is reported separately (:mod:`.divergence`). The K method
lives in :mod:`.kmethod`.
"""
from __future__ import annotations

from solver_core.defaults import MAX_N_SPEEDS, SPEED_LIMITS

import numpy as np
from scipy.optimize import brentq

from solver_core.errors import InputError
from solver_core.numtext import given
from solver_core.flutter.divergence import divergence_speeds
from solver_core.flutter.neutral import NEUTRAL_DAMPING, is_neutral, is_unstable
from solver_core.flutter.pk import PkSolver, PkState, as_interpolator, check_flight
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.tracking import coalescence_partners, match_modes

__all__ = ["find_flutter", "default_speed_range", "pk_sweep", "SPEED_RANGE_SPAN", "N_SPEEDS"]

#: Default least and largest upper/lower ratio of the searched speed range, number of sweep speeds.
SPEED_RANGE_SPAN = 30.0
SPEED_RANGE_CAP = 200.0
#: Interior maxima of a root's damping above −HUMP_PROBE are searched for an unseen crossing.
HUMP_PROBE = 0.02
N_SPEEDS = 36
#: Relative tolerance of the flutter speed from brentq.
SPEED_RTOL = 1e-8


def default_speed_range(solver: PkSolver) -> tuple[float, float]:
    """(lo, hi) m/s: lo puts the lowest in-vacuo mode at the table's highest k
    (V = b ω₁ / k_max); hi puts it at the smallest positive k of the table (b ω₁ / k₊),
    but at least SPEED_RANGE_SPAN · lo and at most SPEED_RANGE_CAP · lo."""
    omega = np.abs(solver.structural_start()[0].imag)
    omega_1 = float(np.min(omega[omega > 0])) if np.any(omega > 0) else 1.0
    grid = solver.slice.k_grid
    k_plus = float(grid[grid > 0][0])
    lo = solver.semichord * omega_1 / float(grid[-1])
    hi = min(max(SPEED_RANGE_SPAN * lo, solver.semichord * omega_1 / k_plus), SPEED_RANGE_CAP * lo)
    return float(lo), float(hi)


def _check_range(speed_range) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in speed_range)
    except (TypeError, ValueError):
        raise InputError(f"flutter: speed_range = {speed_range!r}: expected (lo, hi) in m/s") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and SPEED_LIMITS[0] <= lo < hi <= SPEED_LIMITS[1]):
        raise InputError(f"flutter: speed_range = ({', '.join(given(v) for v in speed_range)}): "
                         f"need {SPEED_LIMITS[0]:g} <= lo < hi <= {SPEED_LIMITS[1]:g} (m/s)")
    return lo, hi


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
        if stop_at_flutter and (np.any(_crossing(prev, state)) or np.any(_entering_unstable(prev, state))):
            break
    return states


def _entering_unstable(a: PkState, b: PkState) -> np.ndarray:
    """Roots not evaluated at a (k outside the table, not converged, non-oscillatory) that are
    evaluated and unstable at b: an instability that began where it could not be seen."""
    seen_a = (a.status == 0) & np.isfinite(a.damping)
    seen_b = (b.status == 0) & np.isfinite(b.damping)
    return ~seen_a & seen_b & is_unstable(np.where(seen_b, b.damping, -1.0))


def _unevaluated(states: list[PkState], upto: float) -> dict[int, list[float]]:
    """{root: [lowest, highest] swept speed (m/s) <= upto where it was not evaluated}."""
    out = {}
    for st in states:
        if st.speed > upto:
            break
        for r in np.flatnonzero((st.status != 0) | ~np.isfinite(st.damping)):
            lo_hi = out.setdefault(int(r), [st.speed, st.speed])
            lo_hi[1] = st.speed
    return out


def _not_converged(states: list[PkState], upto: float):
    """(root, speed) of the first root whose p-k iteration failed at a swept speed <= upto."""
    for st in states:
        if st.speed > upto:
            break
        bad = np.flatnonzero(st.status == 1)
        if bad.size:
            return int(bad[0]), float(st.speed)
    return None


def _unevaluated_note(unevaluated: dict[int, list[float]]) -> str:
    if not unevaluated:
        return ""
    parts = ", ".join(f"{r} ({v[0]:.4g}..{v[1]:.4g} m/s)" for r, v in sorted(unevaluated.items()))
    return f"; roots not evaluated (k outside the table or non-oscillatory) at: {parts}"


def _crossing(a: PkState, b: PkState) -> np.ndarray:
    ok = (a.status == 0) & (b.status == 0) & np.isfinite(a.damping) & np.isfinite(b.damping)
    return ok & ~is_unstable(a.damping) & is_unstable(b.damping)


def find_flutter(source, mach: float, density: float, *, method: str = "pk",
                 structural_damping: float = 0.0, speed_range=None, n_speeds: int = N_SPEEDS,
                 use_numba: bool = True) -> FlutterResult:
    """Flutter speed (m/s), frequency (Hz), critical mode and divergence at one Mach and density.

    ``source``: QTable or QTableInterpolator; ``density`` kg/m³ (> 0); ``method`` "pk" or "k";
    ``structural_damping`` g_s (= 2ζ) on every mode; ``speed_range`` (lo, hi) m/s, default
    :func:`default_speed_range`. OutOfTableError when Mach is outside the table.
    """
    if method == "k":
        from solver_core.flutter.kmethod import find_flutter_k
        return find_flutter_k(source, mach, density, structural_damping=structural_damping,
                              speed_range=speed_range)
    if method != "pk":
        raise InputError(f"flutter: method = {method!r}: must be 'pk' or 'k'")
    mach, density, g_s = check_flight(mach, density, structural_damping)
    solver = PkSolver(as_interpolator(source), mach, density, structural_damping=g_s,
                      use_numba=use_numba)
    lo, hi = default_speed_range(solver) if speed_range is None else _check_range(speed_range)
    n_speeds = int(n_speeds)
    if not 2 <= n_speeds <= MAX_N_SPEEDS:
        raise InputError(f"flutter: n_speeds = {n_speeds}: must be from 2 to {MAX_N_SPEEDS}")
    divergence = [v for v in divergence_speeds(solver.K, solver.slice, density) if lo <= v <= hi]
    base = dict(method="pk", mach=mach, density=density, structural_damping=g_s,
                search_point=(mach, density),
                speed_range=(lo, hi), divergence_speed=float(divergence[0]) if divergence else None)
    states = pk_sweep(solver, np.geomspace(lo, hi, n_speeds), stop_at_flutter=True)
    first = states[0]
    unstable = np.flatnonzero((first.status == 0) & is_unstable(first.damping))
    if unstable.size:
        r = int(unstable[0])
        return FlutterResult(None, None, r, None, converged=False, iterations=0, residual=float("nan"),
                             message=f"root {r} has damping g = {first.damping[r]:.4g} >= 0 already at "
                             f"the lowest speed searched ({lo:.6g} m/s): flutter at or below the range",
                             **base)
    a, b = (states[-2], states[-1]) if len(states) > 1 else (first, first)
    entering = np.flatnonzero(_entering_unstable(a, b)) if len(states) > 1 else np.array([], int)
    if entering.size:
        r = int(entering[0])
        return FlutterResult(
            None, None, r, None, converged=False, iterations=len(states), residual=float("nan"),
            message=f"root {r} becomes evaluable (k inside the table, oscillatory) only at "
            f"{b.speed:.6g} m/s and is already unstable there (g = {b.damping[r]:.4g}): flutter at or "
            f"below {b.speed:.6g} m/s, not resolved" + _unevaluated_note(_unevaluated(states, b.speed)),
            unevaluated_roots=_unevaluated(states, b.speed), **base)
    hump = _probe_humps(solver, states[:-1] if len(states) > 1 else states)
    if hump is not None:
        a, b, r_hump = hump
        crossing = np.array([r_hump])
    else:
        crossing = np.flatnonzero(_crossing(a, b))
    failed = _not_converged(states, hi if crossing.size == 0 else b.speed)
    if failed:
        r, v = failed
        return FlutterResult(None, None, r, None, converged=False, iterations=len(states),
                             residual=float("nan"), message=f"p-k iteration of root {r} did not converge "
                             f"at {v:.6g} m/s: its damping there is unknown, so no flutter speed is claimed"
                             + _unevaluated_note(_unevaluated(states, v)),
                             unevaluated_roots=_unevaluated(states, v), **base)
    if crossing.size == 0:
        unevaluated = _unevaluated(states, hi)
        top = states[-1]
        blind = np.flatnonzero((top.status != 0) | ~np.isfinite(top.damping))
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
    involved = coalescence_partners(b.frequency_hz, crossing)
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
        return FlutterResult(None, None, int(crossing[0]), None, converged=False, iterations=counter[0],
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


def _probe_humps(solver: PkSolver, states: list[PkState]):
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


def _golden_max(f, lo, hi, x_start, f_start, n_eval=12):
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


def _max_damping(states: list[PkState], critical: int | None) -> float | None:
    """Largest damping of the non-critical roots at their humps (interior local maxima of
    g(V) over the swept speeds) and at the last speed if rising there; None when none. The
    low-speed end is left out: there every g tends to −g_s as V → 0, which is no hump."""
    g = np.array([s.damping for s in states])            # (n_speeds, n)
    if critical is not None:
        # the coalescence partner of the critical root (the other root of the pair, within
        # 5 % of it at V_f) sits at g ≈ 0 there by nature: it is part of the same crossing
        last = states[-1].s
        partners = np.flatnonzero(np.abs(last - last[critical]) <= 0.05 * np.abs(last[critical]))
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
