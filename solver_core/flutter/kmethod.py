"""The K method (paper eq. 33; docs/FLUTTER.md).

With the modal force f = q Q(k) ξ and harmonic motion e^{iωt}, the equation of motion with
artificial structural damping g, [−ω² M + (1 + ig) K − q Q(k)] ξ = 0 and q = ρω²b²/(2k²),
becomes the eigenproblem

    [M + (ρ b² / (2 k²)) Q(k)] ξ = λ K ξ,    λ = (1 + i g) / ω²,

so each eigenvalue at a chosen k gives ω = 1/sqrt(Re λ), g = Im λ / Re λ, V = ω b / k.
The system flutters where a branch's g rises through the structural damping g_s as k falls
(g − g_s from below −NEUTRAL_DAMPING to at least +NEUTRAL_DAMPING, :mod:`.neutral`); the
flutter speed is the lowest such crossing speed over the whole k sweep. Branches are followed
in k by eigenvector correlation. The crossing is found by brentq in k on the largest g of the
branch and its coalescence partners: right after a coalescence of undamped branches the two
are a complex-conjugate pair (g = ±γ, conjugate vectors), which correlation cannot tell
apart, while their largest g is continuous. A root is accepted only with |g − g_s| <=
ROOT_RESIDUAL; a sign change that brentq cannot close (a jump of g(k)) is reported as not
converged. A branch that leaves g_s from exactly neutral (no aerodynamic and no structural
damping, g_s = 0) is a coalescence of undamped branches, not a crossing: not converged either.

Rigid-body (zero-stiffness) modes: K is singular and the pencil has λ = ∞ (ω = 0) there. The
finite eigenvalues are still the exact harmonic solutions of the coupled system, so the
oscillatory flutter point is found as usual; but a zero-frequency branch has no harmonic
(ω > 0) solution, so the K method cannot say whether it is stable (its roots are real:
use p-k). Such branches get NaN speed, frequency and g, are left out of the flutter search,
and every result message says so.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from solver_core.errors import InputError
from solver_core.flutter.divergence import divergence_speeds
from solver_core.flutter.modal_system import ModalSystem, as_interpolator, check_flight
from solver_core.flutter.neutral import NEUTRAL_DAMPING, is_neutral, is_unstable
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.speed_range import check_speed_range, default_speed_range
from solver_core.flutter.tracking import coalescence_partners, match_modes

__all__ = ["k_method_eigen", "find_flutter_k", "N_K", "ROOT_RESIDUAL"]

#: Number of reduced frequencies of the K-method sweep.
N_K = 120
#: The sweep's k range: from K_SWEEP_TOP × the k of the highest in-vacuo mode at the
#: range's lowest speed down to K_SWEEP_BOTTOM × the k of the lowest mode at its highest
#: speed (the branches' frequencies move with the airspeed, so the margins let every branch
#: reach the range's ends), within the table and above K_SWEEP_MIN_RATIO × the top k
#: (a table starting at k = 0 has no log-spaced bottom).
K_SWEEP_TOP = 1.5
K_SWEEP_BOTTOM = 0.5
K_SWEEP_MIN_RATIO = 1e-6

#: Largest |g − g_s| accepted at a K-method root: brentq (xtol 1e-14 in k) closes a true
#: crossing to far less, even on the √ onset of g just after a coalescence; more means it
#: closed in on a jump of g(k).
ROOT_RESIDUAL = 1e-6

#: |β| below this times ‖K‖ (QZ pair (α, β), λ = α/β) is an infinite λ: a zero-frequency branch.
_RIGID_TOL = 1e-10


def k_method_eigen(mach_slice, mass, stiffness, density, semichord, k):
    """Eigen-solution at one k: (speed (n,) m/s, frequency (n,) Hz, g (n,), λ (n,), ξ (n, n)).
    Branches with Re λ <= 0 (no real frequency) get NaN speed, frequency and g; zero-frequency
    (rigid-body) branches, λ = ∞ because K is singular, get λ = inf and NaN too."""
    A = mass + (density * semichord**2 / (2.0 * k**2)) * mach_slice.Q(k)
    (alpha, beta), vec = scipy.linalg.eig(A, stiffness, homogeneous_eigvals=True)
    rigid = np.abs(beta) <= _RIGID_TOL * max(np.linalg.norm(stiffness), np.finfo(float).tiny)
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.where(rigid, np.inf, alpha / np.where(rigid, 1.0, beta))
        good = (lam.real > 0) & ~rigid
        omega = np.where(good, 1.0 / np.sqrt(np.abs(lam.real)), np.nan)
        g = np.where(good, lam.imag / lam.real, np.nan)
    return omega * semichord / k, omega / (2 * np.pi), g, lam, vec / np.linalg.norm(vec, axis=0)


def find_flutter_k(source, mach, density, *, structural_damping=0.0, speed_range=None,
                   n_k: int = N_K) -> FlutterResult:
    """Flutter point by the K method: lowest speed where a branch's g reaches g_s from below.

    The k sweep spans the table's k range limited to the speeds of ``speed_range`` (default
    as for p-k, :func:`default_speed_range`), log-spaced, from high k (low speed) down.
    """
    mach, density, g_s = check_flight(mach, density, structural_damping)
    system = ModalSystem(as_interpolator(source), mach)
    lo, hi = default_speed_range(system) if speed_range is None else check_speed_range(speed_range)
    omega = np.abs(system.structural_start()[0].imag)
    stiff = np.linalg.eigvalsh(0.5 * (system.K + system.K.T))
    n_rigid = int(np.sum(stiff <= _RIGID_TOL * max(np.abs(stiff).max(), np.finfo(float).tiny)))
    if n_rigid == system.n:
        raise InputError(f"K method: modal_stiffness has no elastic (nonzero-stiffness) mode "
                         f"({system.n} rigid-body modes): there is no harmonic branch to follow; use p-k")
    b, sl = system.semichord, system.slice
    k_lo, k_hi = float(sl.k_grid[0]), float(sl.k_grid[-1])
    k_top = min(k_hi, K_SWEEP_TOP * b * omega.max() / lo)
    k_bottom = max(k_lo, K_SWEEP_BOTTOM * b * omega[omega > 0].min() / hi, K_SWEEP_MIN_RATIO * k_top)
    divergence = [v for v in divergence_speeds(system.K, sl, density) if lo <= v <= hi]
    base = dict(method="k", mach=mach, density=density, structural_damping=g_s, speed_range=(lo, hi),
                divergence_speed=float(divergence[0]) if divergence else None)
    if not k_bottom < k_top:
        # the speeds asked for map to reduced frequencies the table does not hold (all above
        # k_hi at speeds far below flutter): nothing can be evaluated, so no answer is claimed
        return FlutterResult(None, None, None, None, converged=False, iterations=0,
                             residual=float("nan"),
                             message=f"K method: no reduced frequency of the table ({k_lo:g}..{k_hi:g}) "
                             f"lies within the speed range {lo:.6g}..{hi:.6g} m/s: nothing evaluated, "
                             "no flutter cannot be claimed", **base)
    ks = np.geomspace(k_top, k_bottom, int(n_k))
    args = (sl, system.M, system.K, density, b)
    note = (" (the table's viscous modal_damping B is ignored by the K method; use p-k)"
            if np.any(system.B != 0) else "")
    if n_rigid:
        note += (f" ({n_rigid} rigid-body (zero-stiffness) mode(s): no harmonic solution, their "
                 "stability is not assessed by the K method; use p-k)")
    prev = k_method_eigen(*args, ks[0])
    best = None
    entry = _unstable_entries(prev, None, lo, hi, g_s)   # [(V, branch, g)] entering unstable
    neutral, jumps = [], []    # [(V, message, branch)]: a crossing above them cannot be claimed
    for k_prev, k in zip(ks[:-1], ks[1:]):
        cur = k_method_eigen(*args, k)
        order, _ = match_modes(prev[4], cur[4])
        cur = tuple(a[order] if a.ndim == 1 else a[:, order] for a in cur)
        entry += _unstable_entries(cur, prev, lo, hi, g_s)
        for r in range(system.n):
            g0, g1 = prev[2][r], cur[2][r]
            # along a branch V need not grow as k falls (V-g loops): the crossing counts anyway
            if not (np.isfinite(g0) and np.isfinite(g1)) or is_unstable(g0, g_s) or not is_unstable(g1, g_s):
                continue
            v_seen = _speed_in_range(prev[0][r], cur[0][r], lo, hi)
            if is_neutral(g0, g_s):
                if v_seen is not None:
                    message = (f"K method: branch {r} is neutral (|g − g_s| < {NEUTRAL_DAMPING:g}) at "
                               f"k = {k_prev:.4g} (V = {prev[0][r]:.6g} m/s) and has g = {g1:.4g} > g_s at "
                               f"k = {k:.4g}: a coalescence of undamped branches (no aerodynamic and no "
                               "structural damping), not a crossing of g_s, so the K method cannot place "
                               "this flutter point (any damping moves it); use p-k")
                    neutral.append((v_seen, message, r))
                continue
            found = _crossing(args, prev, r, g_s, k, k_prev)
            if isinstance(found, str):
                if v_seen is not None:
                    message = (f"K method: branch {r} between k = {k:.4g} and {k_prev:.4g} (V = "
                               f"{min(prev[0][r], cur[0][r]):.6g}..{max(prev[0][r], cur[0][r]):.6g} m/s): "
                               f"{found}; flutter at or below that speed is not resolved")
                    jumps.append((v_seen, message, r))
                continue
            k_f, v_f, f_f, branch, res = found
            if lo <= v_f <= hi and (best is None or v_f < best[0]):
                best = (v_f, f_f, branch, k_f, res)
        prev = cur
    # whatever keeps the K method from seeing a crossing, below the lowest root found, stops
    # the claim: (V, message, branch)
    stops = neutral + jumps
    if entry:
        v_e, r_e, g_e = min(entry)
        message = (f"K method: branch {r_e} has g = {g_e:.4g} >= g_s where it enters the searched "
                   f"range (V = {v_e:.6g} m/s): flutter at or below that speed, not resolved")
        stops.append((v_e, message, r_e))
    first_stop = min(stops, key=lambda stop: stop[0]) if stops else None
    if first_stop is not None and (best is None or first_stop[0] <= best[0]):
        _, message, branch = first_stop
        return FlutterResult(None, None, branch, None, converged=False, iterations=len(ks),
                             residual=float("nan"), message=message + note, **base)
    if best is None:
        # NaN speed counts as not reaching, except a zero-frequency (λ = ∞) branch: never harmonic
        short = np.flatnonzero(~(prev[0] >= hi) & np.isfinite(prev[3]))
        if short.size:
            # at the smallest k swept this branch is still below the top of the range (or has
            # no real frequency): the range above it was never seen on that branch
            r = int(short[0])
            return FlutterResult(None, None, r, None, converged=False, iterations=len(ks),
                                 residual=float("nan"), message=f"K method: branch {r} reaches only "
                                 f"V = {prev[0][r]:.6g} m/s at the smallest k swept ({ks[-1]:.4g}), below "
                                 f"the top of the speed range ({hi:.6g} m/s): no flutter cannot be "
                                 "claimed" + note, **base)
        return FlutterResult(None, None, None, None, converged=True, iterations=len(ks), residual=0.0,
                             message="no flutter in the speed range (K method)" + note, **base)
    v_f, f_f, r, k_f, res = best
    return FlutterResult(v_f, f_f, r, float(k_f), converged=True, iterations=len(ks), residual=float(res),
                         message="flutter found (K method, brentq on g(k) of the crossing branch and its "
                         "coalescence partners)" + note, **base)


def _speed_in_range(v_a, v_b, lo, hi):
    """Lowest speed (m/s) of the interval between a branch's speeds at two k that lies inside
    [lo, hi], or None when the interval misses the range."""
    v_lo, v_hi = (min(v_a, v_b), max(v_a, v_b))
    if not (np.isfinite(v_lo) and np.isfinite(v_hi)) or v_hi < lo or v_lo > hi:
        return None
    return float(max(v_lo, lo))


def _crossing(args, prev, r, g_s, k_lo, k_hi):
    """Root of g = g_s of branch r between k_hi (``prev``, g < g_s) and k_lo (g >= g_s).

    brentq runs on the largest g − g_s of the branches that can carry the crossing: r and its
    coalescence partners (:func:`coalescence_partners` at k_hi) that are below g_s at k_hi,
    each found at the trial k by correlation (MAC) with ``prev``. Returns (k, speed m/s,
    frequency Hz, branch label, |g − g_s|), or a string saying why there is no root."""
    below = np.isfinite(prev[2]) & (prev[2] - g_s <= -NEUTRAL_DAMPING)
    involved = np.array([j for j in coalescence_partners(prev[1], r) if below[j]] or [r])

    def solve(kk):
        sol = k_method_eigen(*args, kk)
        order, _ = match_modes(prev[4], sol[4])
        g = sol[2][order[involved]]
        if not np.any(np.isfinite(g)):
            raise FloatingPointError(f"the branch has no real frequency at k = {kk:.6g}")
        i = int(np.nanargmax(g))
        return float(g[i]) - g_s, sol, int(order[involved[i]]), int(involved[i])
    try:
        k_f = brentq(lambda kk: solve(kk)[0], k_lo, k_hi, xtol=1e-14, rtol=1e-12)
        excess, sol, j, branch = solve(k_f)
    except (ValueError, FloatingPointError) as exc:
        return f"no root of g = g_s found ({exc})"
    if not abs(excess) <= ROOT_RESIDUAL:
        return (f"g(k) jumps across g_s: brentq closed in on k = {k_f:.8g}, where |g − g_s| = "
                f"{abs(excess):.3g} > {ROOT_RESIDUAL:g}, which is no root")
    return k_f, float(sol[0][j]), float(sol[1][j]), branch, abs(excess)


def _unstable_entries(cur, prev, lo, hi, g_s):
    """[(V, branch, g)] for branches inside [lo, hi] with g >= g_s at this k that were not
    inside the range (or had no real frequency) at the previous k (prev None: the first k)."""
    speed, g = cur[0], cur[2]
    inside = np.isfinite(g) & np.isfinite(speed) & (speed >= lo) & (speed <= hi)
    if prev is not None:
        was = np.isfinite(prev[2]) & np.isfinite(prev[0]) & (prev[0] >= lo) & (prev[0] <= hi)
        inside &= ~was
    return [(float(speed[r]), int(r), float(g[r])) for r in np.flatnonzero(inside & is_unstable(g, g_s))]
