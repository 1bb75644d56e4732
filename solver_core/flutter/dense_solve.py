"""A small dense solve inside the compiled Newton kernels (:mod:`.pk_newton`, :mod:`.flutter_newton`)."""
from __future__ import annotations

from solver_core.numba_cache import njit

__all__ = ["solve_small"]


@njit(cache=True)
def solve_small(A, b):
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
