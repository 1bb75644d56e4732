"""Numba kernels of the p-k method (docs/FLUTTER.md); readable twins in :mod:`.pk_reference`.

Every kernel only fills arrays and returns status codes; the public wrappers in
:mod:`.pk` and :mod:`.newton` check inputs and raise. Constants arrive as arguments.

Symbols (SI): M, B, K modal mass, damping, stiffness (n, n); g_s structural damping;
k_grid (n_k,), c_re, c_im (4, n_k - 1, n, n) the k-splines of Q^R and Q^I/k at one Mach
(:class:`solver_core.tables.MachSlice`); rho density, b reference semichord, V speed.
"""
from __future__ import annotations

import numpy as np

from solver_core.numba_cache import njit

#: Root status codes of the p-k kernels and their numpy twins.
OK, NOT_CONVERGED, ABOVE_TABLE, BELOW_TABLE = 0, 1, 2, 3


@njit(cache=True)
def spline_eval(k_grid, c_re, c_im, k):
    """(Q^R(k), Q^I(k)/k, dQ^R/dk, d(Q^I/k)/dk), each (n, n); k must lie in the grid."""
    n_int = k_grid.size - 1
    i = np.searchsorted(k_grid, k) - 1
    if i < 0:
        i = 0
    if i > n_int - 1:
        i = n_int - 1
    t = k - k_grid[i]
    re = ((c_re[0, i] * t + c_re[1, i]) * t + c_re[2, i]) * t + c_re[3, i]
    im = ((c_im[0, i] * t + c_im[1, i]) * t + c_im[2, i]) * t + c_im[3, i]
    dre = (3.0 * c_re[0, i] * t + 2.0 * c_re[1, i]) * t + c_re[2, i]
    dim = (3.0 * c_im[0, i] * t + 2.0 * c_im[1, i]) * t + c_im[2, i]
    return re, im, dre, dim


@njit(cache=True)
def _spline_values_into(k_grid, c_re, c_im, k, out_re, out_im):
    """Q^R(k) and Q^I(k)/k into preallocated (n, n) arrays (the hot-loop form of spline_eval)."""
    n_int = k_grid.size - 1
    i = np.searchsorted(k_grid, k) - 1
    if i < 0:
        i = 0
    if i > n_int - 1:
        i = n_int - 1
    t = k - k_grid[i]
    n = out_re.shape[0]
    for a in range(n):
        for b in range(n):
            out_re[a, b] = ((c_re[0, i, a, b] * t + c_re[1, i, a, b]) * t + c_re[2, i, a, b]) * t \
                + c_re[3, i, a, b]
            out_im[a, b] = ((c_im[0, i, a, b] * t + c_im[1, i, a, b]) * t + c_im[2, i, a, b]) * t \
                + c_im[3, i, a, b]


@njit(cache=True)
def _solve_small(A, b):
    """Solve A x = b in place (A, b overwritten; x returned in b) by Gaussian elimination with
    partial pivoting; for the small bordered systems here this beats LAPACK's call overhead.
    Returns False when a pivot is exactly zero."""
    n = A.shape[0]
    for c in range(n):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, n):
            v = abs(A[r, c])
            if v > best:
                best = v
                p = r
        if best == 0.0:
            return False
        if p != c:
            for j in range(c, n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, n):
            f = A[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, n):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for j in range(c + 1, n):
            acc -= A[c, j] * b[j]
        b[c] = acc / A[c, c]
    return True


@njit(cache=True)
def pk_newton_kernel(M, B, K, g_s, k_grid, c_re, c_im, rho, b, V, s_start, vec_start, which, tol_k,
                     max_iter, out_s, out_k, out_iter, out_status, out_vec):
    """p-k at one speed V for every root, continued from a nearby solution (docs/FLUTTER.md).

    Roots r in ``which`` (int array): Newton on [M s² + C(k) s + K̃(k)] ξ = 0 with the normalisation ξ_startᴴ ξ = 1, k held at
    b·|Im s|/V of the current iterate (so the fixed point is the p-k root), until |Δk| < tol_k
    and |Δs| < 1e-7 |s|. C(k) = B − (ρbV/2)·Q^I/k + g_s K/|Im s| (structural damping as the
    equivalent viscous term, exact at g = 0), K̃(k) = K − q Q^R. Fills out_s, out_k, out_iter,
    out_status (codes above) and out_vec (n, n); returns 0.
    """
    n = M.shape[0]
    k_lo = k_grid[0]
    k_hi = k_grid[-1]
    q = 0.5 * rho * V * V
    T_ext = np.zeros((n + 1, n + 1), dtype=np.complex128)
    q_re = np.empty((n, n))
    q_imk = np.empty((n, n))
    damp = np.empty((n, n))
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
                if k > k_hi * (1.0 + 1e-12):
                    status = ABOVE_TABLE
                    break
                k_eval = max(k, k_lo)
                _spline_values_into(k_grid, c_re, c_im, k_eval, q_re, q_imk)
                om = abs(s.imag)
                g_over_om = g_s / om if (g_s > 0.0 and om > 1e-9 * abs(s)) else 0.0
                for i in range(n):
                    for j in range(n):
                        damp[i, j] = B[i, j] - 0.5 * rho * b * V * q_imk[i, j] + g_over_om * K[i, j]
                s2 = s * s
                for i in range(n):
                    acc_t = 0j
                    acc_p = 0j
                    for j in range(n):
                        t_ij = M[i, j] * s2 + damp[i, j] * s + (K[i, j] - q * q_re[i, j])
                        T_ext[i, j] = t_ij
                        acc_t += t_ij * x[j]
                        acc_p += (2.0 * s * M[i, j] + damp[i, j]) * x[j]
                    T_ext[i, n] = acc_p
                    rhs[i] = -acc_t
                acc_c = 0j
                for j in range(n):
                    T_ext[n, j] = c[j]
                    acc_c += c[j] * x[j]
                T_ext[n, n] = 0.0
                rhs[n] = 1.0 - acc_c
                if not _solve_small(T_ext, rhs):
                    break
                for j in range(n):
                    x[j] += rhs[j]
                s = s + rhs[n]
                d_s = rhs[n]
                k_new = b * abs(s.imag) / V
                if abs(d_s) <= 1e-7 * abs(s) and abs(k_new - k) < tol_k:
                    k = k_new
                    status = OK
                    break
            if status == OK and s.imag < -1e-9 * abs(s):
                status = NOT_CONVERGED   # went to the conjugate (lower half-plane) root
            if status == OK and k > k_hi * (1.0 + 1e-12):
                status = ABOVE_TABLE
            if status == OK and k < k_lo * (1.0 - 1e-12):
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
                    if done[j] and abs(out_s[j] - s) <= 1e-7 * abs(s):
                        twin = j
                        break
            if twin < 0:
                break
            # collapsed onto root `twin`: after a coalescence the partner is its mirror
            # image (−σ + iω for σ + iω); a second collapse leaves NOT_CONVERGED
            out_status[r] = NOT_CONVERGED
            if attempt == 1 or abs(out_s[twin].real) <= 1e-9 * abs(out_s[twin]):
                break
        done[r] = True
    return 0


@njit(cache=True)
def flutter_newton_kernel(M, B, K, g_s, k_grid, c_re, c_im, rho, b, V0, omega0, xi0, tol, max_iter,
                          out):
    """Newton on the g = 0 flutter equations F(iω, V) ξ = 0, ξ0ᴴ ξ = 1 (docs/FLUTTER.md).

    Unknowns V, ω (real) and ξ (complex n): 2n + 2 real equations. Fills
    out = [V, ω, k, iterations, residual, status] (status 0 converged, 1 not converged,
    2 k left the table) and returns the final ξ.
    """
    n = M.shape[0]
    V = V0
    om = omega0
    xi = xi0.copy()
    c = xi0.conj()
    status = 1
    res = np.inf
    it = 0
    J = np.zeros((2 * n + 2, 2 * n + 2))
    rhs = np.zeros(2 * n + 2)
    k = b * om / V
    while it < max_iter:
        k = b * om / V
        if k < k_grid[0] * (1.0 - 1e-12) or k > k_grid[-1] * (1.0 + 1e-12) or V <= 0 or om <= 0:
            status = 2
            break
        q_re, q_imk, dq_re, dq_imk = spline_eval(k_grid, c_re, c_im, k)
        s = 1j * om
        F = -om * om * M + s * (B - 0.5 * rho * b * V * q_imk) + K * (1.0 + 1j * g_s) \
            - 0.5 * rho * V * V * q_re
        dk_dom = b / V
        dk_dV = -b * om / (V * V)
        dF_dk = -s * 0.5 * rho * b * V * dq_imk - 0.5 * rho * V * V * dq_re
        dF_dom = -2.0 * om * M + 1j * (B - 0.5 * rho * b * V * q_imk) + dF_dk * dk_dom
        dF_dV = -s * 0.5 * rho * b * q_imk - rho * V * q_re + dF_dk * dk_dV
        r1 = F @ xi
        r2 = np.sum(c * xi) - 1.0
        res = np.sqrt(np.sum(np.abs(r1) ** 2) + abs(r2) ** 2)
        scale = np.abs(K).max() * np.sqrt(np.sum(np.abs(xi) ** 2))
        if res <= tol * scale and it > 0:
            status = 0
            break
        it += 1
        a_V = dF_dV @ xi
        a_om = dF_dom @ xi
        J[:n, :n] = F.real
        J[:n, n:2 * n] = -F.imag
        J[n:2 * n, :n] = F.imag
        J[n:2 * n, n:2 * n] = F.real
        J[:n, 2 * n] = a_V.real
        J[n:2 * n, 2 * n] = a_V.imag
        J[:n, 2 * n + 1] = a_om.real
        J[n:2 * n, 2 * n + 1] = a_om.imag
        J[2 * n, :n] = c.real
        J[2 * n, n:2 * n] = -c.imag
        J[2 * n + 1, :n] = c.imag
        J[2 * n + 1, n:2 * n] = c.real
        J[2 * n:, 2 * n:] = 0.0
        rhs[:n] = -r1.real
        rhs[n:2 * n] = -r1.imag
        rhs[2 * n] = -r2.real
        rhs[2 * n + 1] = -r2.imag
        if not _solve_small(J, rhs):
            status = 1
            break
        d = rhs
        xi = xi + d[:n] + 1j * d[n:2 * n]
        V += d[2 * n]
        om += d[2 * n + 1]
    out[0] = V
    out[1] = om
    out[2] = b * om / V
    out[3] = it
    out[4] = res
    out[5] = status
    return xi
