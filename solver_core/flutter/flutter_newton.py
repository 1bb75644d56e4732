"""Newton on the neutral-point flutter equations: the warm start of a known flutter point.

At a flutter point the critical p-k root is neutral, s = iω, so with the p-k matrix
T(s) = M s² + C s + K̃ of :mod:`.pk_matrices` (where the structural term is the hysteretic
i·g_s·K) the point (V, ω, ξ) solves

    F(iω, V) ξ = T(iω) ξ = 0,    ξ0ᴴ ξ = 1,

2n + 2 real equations in V, ω (real) and ξ (complex n), k = bω/V.

F is written out here (:func:`neutral_matrix`) rather than formed by
:func:`.pk_matrices.pk_matrices`:

    F(iω, V) = −ω² M + iω (B − ½ρbV·Q^I(k)/k) + (1 + i g_s) K − ½ρV²·Q^R(k),

which is T(iω) term for term, in the warm start's own order of floating-point operations
(the one it had before issue 11). Through the shared function the sums associate
differently and the answers move in the last bits (the flutter frequency of a warm-start
chain by an ulp);
kept so, the warm start — the monitor's per-sample answer — stays bit-identical.
test_flutter_kernels.py holds F to T(iω) of pk_matrices to round-off. Newton with the analytic
Jacobian (dQ/dk from the spline, :func:`.k_spline.spline_eval`) continues a flutter point to
a nearby Mach number and density (:func:`solver_core.flutter.update_flutter`, docs/FLUTTER.md
"Warm start").
"""
from __future__ import annotations

import numpy as np

from solver_core.flutter.dense_solve import solve_small
from solver_core.flutter.k_spline import spline_eval
from solver_core.flutter.root_status import TABLE_EDGE_RTOL
from solver_core.numba_cache import njit

__all__ = ["flutter_newton_kernel", "neutral_matrix", "CONVERGED", "NOT_CONVERGED", "LEFT_TABLE"]

#: Status codes of :func:`flutter_newton_kernel` (``out[5]``).
CONVERGED, NOT_CONVERGED, LEFT_TABLE = 0, 1, 2


@njit(cache=True)
def neutral_matrix(M, B, K, g_s, rho, b, V, om, q_re, q_imk):
    """F(iω, V) (n, n) complex, T(iω) of the p-k equation written out in the warm start's own
    order of operations (module docstring; not through :func:`.pk_matrices.pk_matrices`, so
    that the warm start's answers stay bit-identical to those before issue 11)."""
    s = 1j * om
    return -om * om * M + s * (B - 0.5 * rho * b * V * q_imk) + K * (1.0 + 1j * g_s) \
        - 0.5 * rho * V * V * q_re


@njit(cache=True)
def flutter_newton_kernel(M, B, K, g_s, k_grid, c_re, c_im, rho, b, V0, omega0, xi0, tol, max_iter,
                          out):
    """Newton on the neutral-point equations F(iω, V) ξ = T(iω) ξ = 0, ξ0ᴴ ξ = 1 (module
    docstring), from V0 (m/s), omega0 (rad/s) and xi0 (n,) complex; k-splines as in
    :func:`solver_core.flutter.pk_newton.pk_newton_kernel`, rho kg/m³, b m. Stops when the
    residual is below ``tol`` times max|K|·|ξ|, or after ``max_iter`` steps. Fills
    out = [V, ω, k, iterations, residual, status] (status CONVERGED, NOT_CONVERGED or
    LEFT_TABLE) and returns the final ξ.
    """
    n = M.shape[0]
    V = V0
    om = omega0
    xi = xi0.copy()
    c = xi0.conj()
    status = NOT_CONVERGED
    res = np.inf
    it = 0
    J = np.zeros((2 * n + 2, 2 * n + 2))
    rhs = np.zeros(2 * n + 2)
    k = b * om / V
    while it < max_iter:
        k = b * om / V
        if k < k_grid[0] * (1.0 - TABLE_EDGE_RTOL) or k > k_grid[-1] * (1.0 + TABLE_EDGE_RTOL) \
                or V <= 0 or om <= 0:
            status = LEFT_TABLE
            break
        q_re, q_imk, dq_re, dq_imk = spline_eval(k_grid, c_re, c_im, k)
        s = 1j * om
        F = neutral_matrix(M, B, K, g_s, rho, b, V, om, q_re, q_imk)
        # the derivatives of F at s = iω, k = bω/V; there the structural term i·g_s·K is
        # independent of ω and V, so it has no part in them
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
            status = CONVERGED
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
        if not solve_small(J, rhs):
            status = NOT_CONVERGED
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
