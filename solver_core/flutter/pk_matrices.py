"""The matrices of the p-k flutter equation, formed in one place (docs/FLUTTER.md, p-k method).

Written for the modal force f = q·Q(M, k)·ξ and e^{st} (Hassig; Rodden & Johnson, MSC
Nastran Aeroelastic User's Guide, PK method, with Q = Q^R + iQ^I):

    T(s) ξ = [M s² + C s + K̃] ξ = 0,
    C = B − (ρ b V / 2)·Q^I(k)/k + (g_s/ω)·K,    K̃ = K − ½ρV²·Q^R(k),    ω = |Im s|,

k = b·ω/V. The structural damping g_s enters as the equivalent viscous term g_s K/ω: on a
neutral root (s = iω) it is the hysteretic i·g_s·K of the equation of motion
M ξ̈ + B ξ̇ + K(1 + i g_s) ξ = qQξ exactly, so the p-k, the K method and the warm start's
neutral-point Newton all solve the same equation there; away from it the p-k damping g(V)
with g_s > 0 is the viscous-equivalent one (docs/REVIEW_CONVENTIONS.md §A7). A root with
ω ≤ NEGLIGIBLE_RTOL·|s| (non-oscillatory) gets no structural term.

The compiled Newton continuation (:mod:`.pk_newton`), its numpy twin and the eigenvalue
iteration (:mod:`.eigen_iteration`) form the matrices with these two functions: compiled
inside the kernel, and on the numpy paths their Python source (``.py_func``) on numpy
arrays, the same arithmetic without a compilation. Only the dynamic pressure q = ½ρV² is
the caller's: the kernel forms it as ((½ρ)V)V, the numpy paths as (½ρ)(V²), the orders each
had before issue 11 (they differ in the last bit, and so would every answer). The
neutral-point Newton of the warm start (:mod:`.flutter_newton`) writes the same equation at
s = iω out in its own order of floating-point operations, for the same reason
(test_flutter_kernels.py holds the two to round-off). A reorganisation keeps every result
bit for bit; making these orders one is a change of numbers, for a commit of its own.

SI: M, B, K (n, n) modal mass, damping, stiffness; g_s structural damping; rho density
(kg/m³), b reference semichord (m), V true airspeed (m/s), q = ½ρV² (Pa); s (rad/s);
q_re, q_imk the Mach slice's Q^R(k) and Q^I(k)/k at the root's k
(:class:`solver_core.tables.MachSlice`).
"""
from __future__ import annotations

from solver_core.flutter.root_status import NEGLIGIBLE_RTOL
from solver_core.numba_cache import njit

__all__ = ["pk_matrices", "pk_dynamic_matrix"]


@njit(cache=True)
def pk_matrices(B, K, g_s, rho, b, V, q, s, q_re, q_imk):
    """(C, K̃) of the p-k equation (module docstring), each (n, n) real: the damping
    B − (ρbV/2)·Q^I/k + (g_s/ω)·K and the stiffness K − q·Q^R at root ``s``.

    ``q`` is the dynamic pressure ½ρV² (Pa) as the caller formed it: the compiled Newton
    kernel as ``0.5 * rho * V * V``, the numpy paths as ``0.5 * rho * V**2``. The two round
    differently in the last bit; they are the orders of operations each path had before
    issue 11, kept so that every answer stays bit-identical (module docstring)."""
    omega = abs(s.imag)
    g_over_omega = g_s / omega if (g_s > 0.0 and omega > NEGLIGIBLE_RTOL * abs(s)) else 0.0
    damping = B - 0.5 * rho * b * V * q_imk + g_over_omega * K
    stiffness = K - q * q_re
    return damping, stiffness


@njit(cache=True)
def pk_dynamic_matrix(M, damping, stiffness, s):
    """(T, ∂T/∂s) (n, n) complex: T(s) = M s² + C s + K̃ and its derivative 2 s M + C with
    C, K̃ held (k fixed) — what the Newton continuation of a root differentiates."""
    T = M * (s * s) + damping * s + stiffness
    dT_ds = 2.0 * s * M + damping
    return T, dT_ds
