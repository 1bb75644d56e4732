"""Newton continuation of the p-k roots from a nearby solution (docs/FLUTTER.md, p-k method).

For each root, Newton on the n × n p-k equation T(s) ξ = 0 (:mod:`.pk_matrices`) with the
normalisation ξ_startᴴ ξ = 1, k held at b·|Im s|/V of the current iterate, so that the fixed
point is the p-k root: the bordered system

    [ T(s)     ∂T/∂s ξ ] [Δξ]   [ −T(s) ξ      ]
    [ ξ_startᴴ    0    ] [Δs] = [ 1 − ξ_startᴴ ξ ],

until |Δs| ≤ NEWTON_STEP_RTOL·|s| and |Δk| < tol_k. A root that lands on the conjugate
(lower half-plane) root, leaves the table or collapses onto a root already continued is
flagged (:mod:`.root_status`); after a collapse the root is tried once more from the mirror
image −σ + iω of the root it collapsed onto (the partner after a coalescence).

:func:`pk_newton_kernel` is the compiled form (used by :class:`solver_core.flutter.PkSolver`
and the warm start), :func:`pk_newton_numpy` its numpy twin, the same iteration step for
step (``use_numba=False``: the benchmark baseline, and the kernel's check).
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter.dense_solve import solve_small
from solver_core.flutter.k_spline import spline_values_into
from solver_core.flutter.pk_matrices import pk_dynamic_matrix, pk_matrices
from solver_core.flutter.root_status import (ABOVE_TABLE, BELOW_TABLE, NEGLIGIBLE_RTOL,
                                             NOT_CONVERGED, OK, SAME_ROOT_RTOL, TABLE_EDGE_RTOL)
from solver_core.numba_cache import njit

__all__ = ["pk_newton_kernel", "pk_newton_numpy", "NEWTON_STEP_RTOL"]

#: Newton has converged on s when its last step is below this fraction of |s| (with k
#: settled to tol_k): ~1e-7 relative is far below what a flutter speed needs and well above
#: the bordered solve's round-off.
NEWTON_STEP_RTOL = 1e-7


@njit(cache=True)
def pk_newton_kernel(M, B, K, g_s, k_grid, c_re, c_im, rho, b, V, s_start, vec_start, which, tol_k,
                     max_iter, out_s, out_k, out_iter, out_status, out_vec):
    """p-k at one speed V (m/s) for the roots r in ``which`` (int array), continued from
    ``s_start`` (n,) complex rad/s and ``vec_start`` (n, n) (module docstring).

    k_grid (n_k,), c_re, c_im (4, n_k − 1, n, n) the k-splines of Q^R and Q^I/k at one Mach
    (:class:`solver_core.tables.MachSlice`); rho kg/m³, b m. At most ``max_iter`` steps per
    root. Fills out_s, out_k, out_iter, out_status (:mod:`.root_status`) and out_vec (n, n)
    (unit vectors); returns 0.
    """
    n = M.shape[0]
    k_lo = k_grid[0]
    k_hi = k_grid[-1]
    q = 0.5 * rho * V * V      # the dynamic pressure in this kernel's order (pk_matrices)
    T_ext = np.zeros((n + 1, n + 1), dtype=np.complex128)
    q_re = np.empty((n, n))
    q_imk = np.empty((n, n))
    rhs = np.zeros(n + 1, dtype=np.complex128)
    done = np.zeros(n, dtype=np.bool_)
    for r in which:
        twin = -1
        for attempt in range(2):  # the second attempt starts from the mirrored partner
            if attempt == 0:
                s = s_start[r]
                x = vec_start[:, r].copy()
            else:
                s = complex(-out_s[twin].real, out_s[twin].imag)
                x = out_vec[:, twin].copy()
            nrm = np.sqrt(np.sum(np.abs(x) ** 2))
            x = x / nrm
            c = x.conj()
            status = NOT_CONVERGED
            it = 0
            k = b * abs(s.imag) / V
            while it < max_iter:
                it += 1
                k = b * abs(s.imag) / V
                if k > k_hi * (1.0 + TABLE_EDGE_RTOL):
                    status = ABOVE_TABLE
                    break
                k_eval = max(k, k_lo)
                spline_values_into(k_grid, c_re, c_im, k_eval, q_re, q_imk)
                damping, stiffness = pk_matrices(B, K, g_s, rho, b, V, q, s, q_re, q_imk)
                T, dT_ds = pk_dynamic_matrix(M, damping, stiffness, s)
                for i in range(n):
                    acc_t = 0j
                    acc_p = 0j
                    for j in range(n):
                        T_ext[i, j] = T[i, j]
                        acc_t += T[i, j] * x[j]
                        acc_p += dT_ds[i, j] * x[j]
                    T_ext[i, n] = acc_p
                    rhs[i] = -acc_t
                acc_c = 0j
                for j in range(n):
                    T_ext[n, j] = c[j]
                    acc_c += c[j] * x[j]
                T_ext[n, n] = 0.0
                rhs[n] = 1.0 - acc_c
                if not solve_small(T_ext, rhs):
                    break
                for j in range(n):
                    x[j] += rhs[j]
                s = s + rhs[n]
                d_s = rhs[n]
                k_new = b * abs(s.imag) / V
                if abs(d_s) <= NEWTON_STEP_RTOL * abs(s) and abs(k_new - k) < tol_k:
                    k = k_new
                    status = OK
                    break
            if status == OK and s.imag < -NEGLIGIBLE_RTOL * abs(s):
                status = NOT_CONVERGED   # went to the conjugate (lower half-plane) root
            if status == OK and k > k_hi * (1.0 + TABLE_EDGE_RTOL):
                status = ABOVE_TABLE
            if status == OK and k < k_lo * (1.0 - TABLE_EDGE_RTOL):
                status = BELOW_TABLE
            out_s[r] = s
            out_k[r] = k
            out_iter[r] = it
            out_status[r] = status
            nrm = np.sqrt(np.sum(np.abs(x) ** 2))
            out_vec[:, r] = x / nrm
            twin = -1
            if status == OK:
                for j in range(n):
                    if done[j] and abs(out_s[j] - s) <= SAME_ROOT_RTOL * abs(s):
                        twin = j
                        break
            if twin < 0:
                break
            # collapsed onto root `twin`: after a coalescence the partner is its mirror
            # image (−σ + iω for σ + iω); a second collapse leaves NOT_CONVERGED
            out_status[r] = NOT_CONVERGED
            if attempt == 1 or abs(out_s[twin].real) <= NEGLIGIBLE_RTOL * abs(out_s[twin]):
                break
        done[r] = True
    return 0


def pk_newton_numpy(mass, damping, stiffness, structural_damping, mach_slice, density, semichord,
                    speed, s_start, vec_start, *, tol_k=1e-4, max_iter=50, which=None):
    """Numpy twin of :func:`pk_newton_kernel` (same outputs, same iteration) on a
    :class:`~solver_core.tables.MachSlice`; returns (s, k, iterations, status, vectors).
    Roots outside ``which`` keep their start values with status NOT_CONVERGED."""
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
                         and abs(out_s[j] - s) <= SAME_ROOT_RTOL * abs(s)), -1)
            if twin < 0:
                break
            # collapsed onto an earlier root: after a coalescence the partner is its mirror
            # image (−σ + iω for σ + iω); tried once, then NOT_CONVERGED for the caller
            out_status[r] = NOT_CONVERGED
            if attempt == 1 or abs(out_s[twin].real) <= NEGLIGIBLE_RTOL * abs(out_s[twin]):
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
        if k > k_hi * (1 + TABLE_EDGE_RTOL):
            status = ABOVE_TABLE
            break
        q_re, q_imk = mach_slice.parts(max(k, k_lo))
        # the dynamic pressure in the numpy paths' order (pk_matrices)
        damp, stiff = pk_matrices.py_func(B, K, g_s, density, semichord, speed,
                                          0.5 * density * speed**2, s, q_re, q_imk)
        T, dT_ds = pk_dynamic_matrix.py_func(M, damp, stiff, s)
        bordered = np.block([[T, (dT_ds @ x)[:, None]], [c[None, :], np.zeros((1, 1))]])
        d = np.linalg.solve(bordered, np.concatenate([-(T @ x), [1.0 - c @ x]]))
        x, s = x + d[:n], s + d[n]
        k_new = semichord * abs(s.imag) / speed
        if abs(d[n]) <= NEWTON_STEP_RTOL * abs(s) and abs(k_new - k) < tol_k:
            k, status = k_new, OK
            break
    if status == OK and s.imag < -NEGLIGIBLE_RTOL * abs(s):
        status = NOT_CONVERGED   # went to the conjugate (lower half-plane) root
    if status == OK and k > k_hi * (1 + TABLE_EDGE_RTOL):
        status = ABOVE_TABLE
    if status == OK and k < k_lo * (1 - TABLE_EDGE_RTOL):
        status = BELOW_TABLE
    return s, x / np.linalg.norm(x), k, it, status
