"""Plain numpy p-k at one speed: the classical eigenvalue iteration (the benchmark baseline,
and the path used from nothing) and the readable twin of :func:`._kernels.pk_newton_kernel`.

Flutter equation (docs/FLUTTER.md; Hassig form written for f = qQξ, e^{st}):
    [M s² + (B − (ρbV/2)·Q^I(k)/k + g_s K/ω) s + K − q Q^R(k)] ξ = 0,   k = b·ω/V, ω = Im s,
structural damping g_s entering as the equivalent viscous term (exact where g = 0).
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter._kernels import ABOVE_TABLE, BELOW_TABLE, NOT_CONVERGED, OK
from solver_core.tables.interpolate import MachSlice

__all__ = ["pk_roots_reference", "pk_newton_reference", "null_vector"]


def null_vector(F: np.ndarray) -> np.ndarray:
    """Right singular vector of the smallest singular value of F (unit norm), (n,) complex."""
    _, _, vh = np.linalg.svd(F)
    return vh[-1].conj()


def _matrices(M, B, K, g_s, mach_slice, rho, b, V, k, s):
    q_re, q_imk = mach_slice.parts(max(k, mach_slice.k_grid[0]))
    damp = B - 0.5 * rho * b * V * q_imk
    om = abs(s.imag)
    if g_s > 0 and om > 1e-9 * abs(s):
        damp = damp + (g_s / om) * K
    return damp, K - 0.5 * rho * V**2 * q_re


def pk_roots_reference(mass, damping, stiffness, structural_damping, mach_slice: MachSlice,
                       density, semichord, speed, s_start, *, tol_k=1e-4, max_iter=50, roots=None,
                       taken=(), mass_inverse=None):
    """Classical p-k of the roots ``roots`` (default all) at ``speed`` (m/s).

    Root r: eigenvalues of the 2n state matrix at k_r, take the one (Im s ≥ 0) nearest the
    root's current estimate (starting at s_start[r]), k_r = b·Im(s)/V, until |Δk| < tol_k.
    Returns (s (n,) complex rad/s, k (n,), iterations (n,), status (n,), vectors (n, n));
    entries of roots not asked for are copied from s_start / NaN. Eigenvalues within 1e-7
    (relative) of a value in ``taken`` (roots already assigned) are not selected.
    ``mass_inverse``: M⁻¹ when the caller has it already.
    """
    M, B, K = (np.asarray(a, dtype=float) for a in (mass, damping, stiffness))
    n = M.shape[0]
    M_inv = np.linalg.inv(M) if mass_inverse is None else mass_inverse
    k_lo, k_hi = mach_slice.k_grid[0], mach_slice.k_grid[-1]
    out_s = np.array(s_start, dtype=complex)
    out_k = np.full(n, np.nan)
    out_it = np.zeros(n, int)
    out_status = np.full(n, NOT_CONVERGED, int)
    out_vec = np.full((n, n), np.nan, complex)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    for r in (range(n) if roots is None else roots):
        s_cur = complex(s_start[r])
        k = min(max(semichord * abs(s_cur.imag) / speed, k_lo), k_hi)
        status = NOT_CONVERGED
        for it in range(1, max_iter + 1):
            damp, stiff = _matrices(M, B, K, structural_damping, mach_slice, density, semichord,
                                    speed, k, s_cur)
            A[n:, :n] = -M_inv @ stiff
            A[n:, n:] = -M_inv @ damp
            lam = np.linalg.eigvals(A)
            upper = lam[lam.imag >= 0]
            for t in taken:
                free = np.abs(upper - t) > 1e-7 * abs(t)
                if np.any(free):
                    upper = upper[free]
            s_cur = upper[np.argmin(np.abs(upper - s_cur))]
            k_new = semichord * abs(s_cur.imag) / speed
            out_it[r] = it
            if abs(k_new - k) < tol_k:
                k, status = k_new, OK
                break
            if k_new > k_hi and k >= k_hi:
                status = ABOVE_TABLE
                break
            if k_new < k_lo and k <= k_lo:
                k, status = k_new, BELOW_TABLE
                break
            # plain substitution first; if k still moves, under-relax it (a steep Q(k) makes the
            # substitution oscillate), halving the step weight every 10 iterations
            weight = 1.0 if it <= 5 else 0.5 ** (1 + (it - 6) // 10)
            k = min(max(k + weight * (k_new - k), k_lo), k_hi)
        if status == OK and k > k_hi * (1 + 1e-12):
            status = ABOVE_TABLE
        if status == OK and k < k_lo * (1 - 1e-12):
            status = BELOW_TABLE
        out_s[r], out_k[r], out_status[r] = s_cur, k, status
        out_vec[:, r] = null_vector(M * s_cur**2 + damp * s_cur + stiff)
    return out_s, out_k, out_it, out_status, out_vec


def pk_newton_reference(mass, damping, stiffness, structural_damping, mach_slice: MachSlice,
                        density, semichord, speed, s_start, vec_start, *, tol_k=1e-4, max_iter=50,
                        which=None):
    """Numpy twin of :func:`._kernels.pk_newton_kernel` (same outputs, same iteration);
    roots outside ``which`` keep their start values with status NOT_CONVERGED."""
    M, B, K = (np.asarray(a, dtype=float) for a in (mass, damping, stiffness))
    n = M.shape[0]
    out_s, out_k = np.array(s_start, dtype=complex), np.full(n, np.nan)
    out_it, out_status = np.zeros(n, int), np.full(n, NOT_CONVERGED, int)
    out_vec = np.array(vec_start, dtype=complex)
    done = np.zeros(n, bool)
    for r in (range(n) if which is None else which):
        s0, x0 = complex(s_start[r]), np.array(vec_start[:, r], dtype=complex)
        for attempt in range(2):
            s, x, k, it, status = _newton_root(M, B, K, structural_damping, mach_slice, density,
                                               semichord, speed, s0, x0, tol_k, max_iter)
            out_s[r], out_k[r], out_it[r], out_status[r] = s, k, it, status
            out_vec[:, r] = x
            twin = next((j for j in range(n) if status == OK and done[j]
                         and abs(out_s[j] - s) <= 1e-7 * abs(s)), -1)
            if twin < 0:
                break
            # collapsed onto an earlier root: after a coalescence the partner is its mirror
            # image (−σ + iω for σ + iω); tried once, then NOT_CONVERGED for the caller
            out_status[r] = NOT_CONVERGED
            if attempt == 1 or abs(out_s[twin].real) <= 1e-9 * abs(out_s[twin]):
                break
            s0, x0 = complex(-out_s[twin].real, out_s[twin].imag), out_vec[:, twin].copy()
        done[r] = True
    return out_s, out_k, out_it, out_status, out_vec


def _newton_root(M, B, K, g_s, mach_slice, density, semichord, speed, s, x, tol_k, max_iter):
    """Newton continuation of one root (the loop of pk_newton_kernel): (s, ξ, k, iterations, status)."""
    n = M.shape[0]
    k_lo, k_hi = mach_slice.k_grid[0], mach_slice.k_grid[-1]
    x = x / np.linalg.norm(x)
    c = x.conj()
    status, k, it = NOT_CONVERGED, semichord * abs(s.imag) / speed, 0
    for it in range(1, max_iter + 1):
        k = semichord * abs(s.imag) / speed
        if k > k_hi * (1 + 1e-12):
            status = ABOVE_TABLE
            break
        damp, stiff = _matrices(M, B, K, g_s, mach_slice, density, semichord, speed, k, s)
        T = M * s**2 + damp * s + stiff
        bordered = np.block([[T, ((2 * s * M + damp) @ x)[:, None]], [c[None, :], np.zeros((1, 1))]])
        d = np.linalg.solve(bordered, np.concatenate([-(T @ x), [1.0 - c @ x]]))
        x, s = x + d[:n], s + d[n]
        k_new = semichord * abs(s.imag) / speed
        if abs(d[n]) <= 1e-7 * abs(s) and abs(k_new - k) < tol_k:
            k, status = k_new, OK
            break
    if status == OK and s.imag < -1e-9 * abs(s):
        status = NOT_CONVERGED   # went to the conjugate (lower half-plane) root
    if status == OK and k > k_hi * (1 + 1e-12):
        status = ABOVE_TABLE
    if status == OK and k < k_lo * (1 - 1e-12):
        status = BELOW_TABLE
    return s, x / np.linalg.norm(x), k, it, status
