"""The classical p-k eigenvalue iteration at one speed (numpy; docs/FLUTTER.md, p-k method).

Per root: the eigenvalues of the 2n state matrix [[0, I], [−M⁻¹K̃(k), −M⁻¹C(k)]] of the p-k
equation (:mod:`.pk_matrices`) at the root's k, the one (Im s ≥ 0) nearest the root's
current estimate taken, k = b·Im(s)/V updated, until |Δk| < tol_k. Slower than the Newton
continuation (:mod:`.pk_newton`) but it needs no start vector and finds a root Newton
loses near a coalescence: :class:`solver_core.flutter.PkSolver` runs it for the roots the
continuation could not converge (and from nothing with ``use_numba=False``, the benchmark
baseline).
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter.pk_matrices import pk_dynamic_matrix, pk_matrices
from solver_core.flutter.root_status import (ABOVE_TABLE, BELOW_TABLE, NOT_CONVERGED, OK,
                                             SAME_ROOT_RTOL, TABLE_EDGE_RTOL)
from solver_core.tables.interpolate import MachSlice

__all__ = ["pk_roots_eigen", "null_vector", "PLAIN_SUBSTITUTIONS", "RELAXATION_HALVING"]

#: Iterations of plain substitution k ← b·Im(s)/V before the update of k is under-relaxed
#: (a steep Q(k) makes the plain substitution oscillate between two k).
PLAIN_SUBSTITUTIONS = 5
#: After the plain substitutions the relaxation weight starts at ½ and halves every this
#: many iterations, so an oscillation is damped out within the iteration cap.
RELAXATION_HALVING = 10


def null_vector(F: np.ndarray) -> np.ndarray:
    """Right singular vector of the smallest singular value of F (unit norm), (n,) complex."""
    _, _, vh = np.linalg.svd(F)
    return vh[-1].conj()


def _matrices(B, K, g_s, mach_slice, rho, b, V, k, s):
    """(C, K̃) of the p-k equation at (k, s), the spline read at k (≥ the table's lowest)."""
    q_re, q_imk = mach_slice.parts(max(k, mach_slice.k_grid[0]))
    # the dynamic pressure in the numpy paths' order (pk_matrices)
    return pk_matrices.py_func(B, K, g_s, rho, b, V, 0.5 * rho * V**2, s, q_re, q_imk)


def pk_roots_eigen(mass, damping, stiffness, structural_damping, mach_slice: MachSlice,
                   density, semichord, speed, s_start, *, tol_k=1e-4, max_iter=50, roots=None,
                   taken=(), mass_inverse=None):
    """Classical p-k of the roots ``roots`` (default all) at ``speed`` (m/s).

    Root r: eigenvalues of the 2n state matrix at k_r, take the one (Im s ≥ 0) nearest the
    root's current estimate (starting at s_start[r]), k_r = b·Im(s)/V, until |Δk| < tol_k.
    Returns (s (n,) complex rad/s, k (n,), iterations (n,), status (n,), vectors (n, n));
    entries of roots not asked for are copied from s_start / NaN. Eigenvalues within
    SAME_ROOT_RTOL (relative) of a value in ``taken`` (roots already assigned) are not
    selected.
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
            damp, stiff = _matrices(B, K, structural_damping, mach_slice, density, semichord,
                                    speed, k, s_cur)
            A[n:, :n] = -M_inv @ stiff
            A[n:, n:] = -M_inv @ damp
            lam = np.linalg.eigvals(A)
            upper = lam[lam.imag >= 0]
            for t in taken:
                free = np.abs(upper - t) > SAME_ROOT_RTOL * abs(t)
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
            # plain substitution first; if k still moves, under-relax it
            weight = 1.0 if it <= PLAIN_SUBSTITUTIONS else \
                0.5 ** (1 + (it - PLAIN_SUBSTITUTIONS - 1) // RELAXATION_HALVING)
            k = min(max(k + weight * (k_new - k), k_lo), k_hi)
        if status == OK and k > k_hi * (1 + TABLE_EDGE_RTOL):
            status = ABOVE_TABLE
        if status == OK and k < k_lo * (1 - TABLE_EDGE_RTOL):
            status = BELOW_TABLE
        out_s[r], out_k[r], out_status[r] = s_cur, k, status
        out_vec[:, r] = null_vector(pk_dynamic_matrix.py_func(M, damp, stiff, s_cur)[0])
    return out_s, out_k, out_it, out_status, out_vec
