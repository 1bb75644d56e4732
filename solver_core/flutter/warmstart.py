"""Warm-start update of a known flutter point after a small change of Mach and density.

Newton on the g = 0 flutter equations (:func:`.flutter_newton.flutter_newton_kernel`): unknowns
V, ω and the complex mode ξ, equations F(iω, V) ξ = 0 and ξ₀ᴴ ξ = 1 — the p-k root at its
neutral point. The answer is accepted only when all of these hold, else the full search of
:func:`find_flutter` runs and the result says why:

* the previous result is a converged p-k flutter point with its root state, same g_s;
* the change is small: |ΔM| <= max_mach_step, |Δρ|/ρ <= max_density_change, and the chain of
  warm starts has not drifted from the last full search by more than max_drift_mach and
  max_drift_density (relative);
* the other roots were clear of instability during the previous sweep (largest damping
  <= −hump_clearance), so no hump mode can have crossed below the new point unseen;
* Newton converges, k stays in the table, the mode still correlates (MAC >= MIN_MODE_MAC)
  with the previous one and the speed moved by less than max_speed_change;
* the other roots, continued to the new point, are stable (g < 0) and none within
  hump_clearance / 2 of zero has moved toward instability since the previous point.
"""
from __future__ import annotations

import numpy as np

from solver_core.errors import InputError
from solver_core.flutter import flutter_newton, pk_newton
from solver_core.flutter.divergence import divergence_speeds
from solver_core.flutter.flutter_point import COALESCENCE_PARTNER_RTOL, find_flutter
from solver_core.flutter.modal_system import as_interpolator, check_flight
from solver_core.flutter.neutral import NEUTRAL_DAMPING
from solver_core.flutter.pk import TOL_K, PkState, pk_damping
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.root_status import NEGLIGIBLE_RTOL, OK

__all__ = ["update_flutter"]

#: Newton on the neutral-point equations: residual tolerance (relative to max|K|·|ξ|) and
#: step cap.
NEWTON_TOL = 1e-10
NEWTON_MAX_ITER = 12
#: The new flutter mode must correlate with the previous one at least this well (MAC), or
#: Newton has jumped to another mode's neutral point.
MIN_MODE_MAC = 0.9
#: Newton steps the other roots get when they are continued to the new point (a short
#: continuation from the previous point's roots, to see whether one has turned unstable).
OTHER_ROOTS_NEWTON_STEPS = 2
#: Another root with g at or above −STABLE_MARGIN at the new point is not clearly stable.
STABLE_MARGIN = 1e-6


def update_flutter(source, mach: float, density: float, *, previous: FlutterResult,
                   structural_damping: float | None = None, max_mach_step: float = 0.05,
                   max_density_change: float = 0.1, hump_clearance: float = 0.01,
                   max_speed_change: float = 0.2, max_drift_mach: float = 0.2,
                   max_drift_density: float = 0.3, speed_range=None) -> FlutterResult:
    """Flutter point at (``mach``, ``density``) from ``previous`` (a :class:`FlutterResult`).

    Same fields as :func:`find_flutter`; ``warm_start`` is True when Newton answered, and
    ``message`` says why the full search ran otherwise. ``structural_damping`` defaults to the
    previous one; ``speed_range`` to the previous range. A chain of warm starts is re-anchored
    by a full search once Mach or density has drifted from the last full search's point by
    more than ``max_drift_mach`` or ``max_drift_density`` (relative), whatever the steps.
    """
    if not isinstance(previous, FlutterResult):
        raise InputError(f"update_flutter: previous = {type(previous).__name__}: expected a FlutterResult")
    g_s = previous.structural_damping if structural_damping is None else structural_damping
    mach, density, g_s = check_flight(mach, density, g_s)
    interp = as_interpolator(source)
    rng = previous.speed_range if speed_range is None else speed_range
    reason = _refusal(previous, mach, density, g_s, max_mach_step, max_density_change, hump_clearance)
    if reason is None and previous.search_point is not None:
        m0, rho0 = previous.search_point
        if abs(mach - m0) > max_drift_mach or abs(density / rho0 - 1) > max_drift_density:
            reason = (f"drifted from the last full search at M = {m0:g}, rho = {rho0:g} "
                      f"beyond ({max_drift_mach}, {max_drift_density})")
    if reason is None:
        result, reason = _newton(interp, mach, density, g_s, previous, hump_clearance,
                                 max_speed_change, rng)
        if result is not None:
            return result
    full = find_flutter(interp, mach, density, method=previous.method if previous.method in ("pk", "k")
                        else "pk", structural_damping=g_s, speed_range=rng)
    full.message = f"warm start not used ({reason}); full search: {full.message}"
    return full


def _refusal(prev, mach, density, g_s, max_mach_step, max_density_change, hump_clearance):
    if prev.method != "pk" or not prev.converged or prev.flutter_speed is None or prev.state is None:
        return "previous result is not a converged p-k flutter point"
    if g_s != prev.structural_damping:
        return "structural damping changed"
    if abs(mach - prev.mach) > max_mach_step:
        return f"Mach step {abs(mach - prev.mach):.4g} > {max_mach_step}"
    if abs(density - prev.density) > max_density_change * prev.density:
        return f"density change {abs(density / prev.density - 1):.3g} > {max_density_change}"
    if prev.other_modes_max_damping is not None and prev.other_modes_max_damping > -hump_clearance:
        return (f"another root came within g = {prev.other_modes_max_damping:.4g} of instability "
                "in the previous sweep")
    return None


def _newton(interp, mach, density, g_s, prev, hump_clearance, max_speed_change, speed_range):
    state: PkState = prev.state
    r = prev.critical_mode
    sl = interp.slice(mach)   # OutOfTableError when the new Mach is outside the table
    M, B, K = interp.modal_mass, interp.modal_damping, interp.modal_stiffness
    b = interp.semichord_ref
    xi0 = np.ascontiguousarray(state.vectors[:, r])
    out = np.empty(6)
    xi = flutter_newton.flutter_newton_kernel(
        M, B, K, g_s, sl.k_grid, sl.coef_real, sl.coef_imag_over_k, density, b,
        prev.flutter_speed, 2 * np.pi * prev.flutter_frequency, xi0, NEWTON_TOL, NEWTON_MAX_ITER,
        out)
    speed, omega, k, iterations, residual, status = out
    if status != flutter_newton.CONVERGED:
        return None, ("Newton left the table" if status == flutter_newton.LEFT_TABLE else
                      f"Newton did not converge (residual {residual:.3g})")
    lo, hi = speed_range
    if not (lo <= speed <= hi):
        return None, f"Newton speed {speed:.6g} m/s outside the range [{lo:.6g}, {hi:.6g}]"
    if abs(speed / prev.flutter_speed - 1) > max_speed_change:
        return None, f"flutter speed moved by {abs(speed / prev.flutter_speed - 1):.3g}"
    mac = abs(np.vdot(xi0, xi)) ** 2 / (np.vdot(xi0, xi0).real * np.vdot(xi, xi).real)
    if mac < MIN_MODE_MAC:
        return None, f"flutter mode changed (MAC {mac:.3f})"
    # the critical root's coalescence partner belongs to the same crossing
    near = np.abs(state.s - state.s[r]) <= COALESCENCE_PARTNER_RTOL * np.abs(state.s[r])
    others = np.array([j for j in range(state.s.size) if not near[j]], dtype=np.int64)
    n = state.s.size
    s, kk = state.s.copy(), state.k.copy()
    it, st = np.zeros(n, np.int64), state.status.copy()
    vec = state.vectors.copy()
    if others.size:
        # C order as pk.py passes them: another layout is another compiled (and cached)
        # variant of the kernel, seconds of a cold start
        pk_newton.pk_newton_kernel(M, B, K, g_s, sl.k_grid, sl.coef_real, sl.coef_imag_over_k,
                                   density, b, speed, state.s, np.ascontiguousarray(state.vectors),
                                   others, TOL_K, OTHER_ROOTS_NEWTON_STEPS, s, kk, it, st, vec)
        g_other = pk_damping(s[others])
        if not np.all(np.isfinite(g_other)
                      | (np.abs(s[others].imag) <= NEGLIGIBLE_RTOL * np.abs(s[others]))):
            return None, "another root could not be continued"
        if np.any(g_other >= -STABLE_MARGIN):
            return None, f"another root has g = {np.nanmax(g_other):.4g} >= 0 at the new point"
        # within half the hump clearance of zero and rising by more than round-off
        rising = (g_other > -0.5 * hump_clearance) & (g_other > state.damping[others] + NEUTRAL_DAMPING)
        if np.any(rising):
            return None, (f"another root approaches instability (g = {g_other[rising].max():.4g}, "
                          "rising)")
    s[r], kk[r], vec[:, r], st[r] = 1j * omega, k, xi / np.linalg.norm(xi), OK
    divergence = [v for v in divergence_speeds(K, sl, density) if lo <= v <= hi]
    new_state = PkState(speed, s, kk, pk_damping(s), np.abs(s.imag) / (2 * np.pi), st, it, vec)
    return FlutterResult(
        float(speed), float(omega / (2 * np.pi)), r, float(k),
        float(divergence[0]) if divergence else None, converged=True,
        iterations=int(iterations), residual=float(residual), speed_range=tuple(speed_range),
        message="warm start: Newton on the g = 0 flutter equations",
        method="pk", mach=mach, density=density, structural_damping=g_s, warm_start=True,
        other_modes_max_damping=prev.other_modes_max_damping, search_point=prev.search_point,
        state=new_state), None
