"""Block forward substitution for the causal BEM system A x = b (eq. 18).

A collocation point sees only what lies in its Mach fore-cone, so with the unknowns sorted
by X (downstream) the matrix is lower triangular except for couplings between points of
nearly the same X (an element straddling a point's X has corners slightly downstream of it).
:func:`causal_blocks` finds the finest partition into consecutive diagonal blocks such that
every nonzero A[i, j] has j inside or before the block of i; :class:`BlockTriangularOperator`
factorises the diagonal blocks once (LU) and solves by forward substitution,
x_b = A_bb⁻¹ (b_b − A_b,<b x_<b): O(N²) work for the matrix–vector parts plus Σ n_b³ for the
blocks (small), instead of the O(N³) of a dense LU.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as la

from solver_core.errors import FlutterCoreError
from solver_core.numba_cache import njit

__all__ = ["causal_blocks", "BlockTriangularOperator", "SingularSystemError"]


class SingularSystemError(FlutterCoreError, RuntimeError):
    """A diagonal block of the BEM system is singular (a mesh defect, not a user input)."""


def causal_blocks(matrix: np.ndarray, *, tol: float = 0.0) -> np.ndarray:
    """Block boundaries [0, e_1, ..., N] of an X-sorted system matrix (n, n).

    Entries with |A_ij| <= tol·max|A| count as zero. Each block [s, e) is the smallest
    range starting at s that contains every column a row of it reaches.
    """
    matrix = np.asarray(matrix)
    n = matrix.shape[0]
    if tol == 0.0:
        # last nonzero column of each row (at least the diagonal), one compiled scan
        reach = _row_reach(np.ascontiguousarray(matrix))
    else:
        a = np.abs(matrix)
        thresh = tol * (a.max() if a.size else 0.0)
        nz = a > thresh
        rev = nz[:, ::-1]
        reach = np.where(nz.any(axis=1), n - 1 - np.argmax(rev, axis=1), 0)
        reach = np.maximum(reach, np.arange(n))
    bounds = [0]
    start = 0
    while start < n:
        end = start + 1
        far = reach[start]
        while end <= far:
            far = max(far, reach[end])
            end += 1
        bounds.append(end)
        start = end
    return np.asarray(bounds, np.int64)


@njit(cache=True)
def _row_reach(matrix):
    """Per row i: the last column j >= i with matrix[i, j] != 0 (i when there is none)."""
    n = matrix.shape[0]
    reach = np.empty(n, np.int64)
    for i in range(n):
        r = i
        for j in range(n - 1, i, -1):
            if matrix[i, j] != 0:
                r = j
                break
        reach[i] = r
    return reach


class BlockTriangularOperator:
    """A (n, n) block lower-triangular matrix, factorised block by block.

    ``matrix`` must already be ordered (sorted by X); ``bounds`` from :func:`causal_blocks`.
    Entries above the diagonal blocks are ignored (they are zero by causality; with given
    ``bounds`` the constructor checks that their size is below ``check_tol`` relative to
    max|A|; the bounds it finds itself leave only exact zeros there, so it does not).
    """

    def __init__(self, matrix: np.ndarray, bounds: np.ndarray | None = None,
                 *, check_tol: float = 1e-12) -> None:
        self.matrix = np.asarray(matrix)
        n = self.matrix.shape[0]
        given = bounds is not None
        self.bounds = np.asarray(bounds) if given else causal_blocks(self.matrix)
        scale = float(np.abs(self.matrix).max()) if n and given else 1.0
        self._lu = []
        for s, e in zip(self.bounds[:-1], self.bounds[1:]):
            above = self.matrix[s:e, e:]
            if given and above.size and np.abs(above).max() > check_tol * scale:
                raise SingularSystemError(
                    f"BEM system rows {s}..{e - 1} reach downstream unknowns "
                    f"(|A| = {np.abs(above).max():.3e}): ordering is not causal")
            block = self.matrix[s:e, s:e]
            if not np.all(np.isfinite(block)) or np.abs(block).max() == 0.0:
                raise SingularSystemError(f"BEM system block {s}..{e - 1} is zero or not finite")
            self._lu.append(la.lu_factor(block, check_finite=False))

    @property
    def block_sizes(self) -> np.ndarray:
        return np.diff(self.bounds)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """x with A x = rhs; ``rhs`` (n,) or (n, m)."""
        b = np.array(rhs, dtype=np.result_type(self.matrix, rhs, np.complex128), copy=True)
        vec = b.ndim == 1
        if vec:
            b = b[:, None]
        x = np.zeros_like(b)
        for (s, e), lu in zip(zip(self.bounds[:-1], self.bounds[1:]), self._lu):
            r = b[s:e] - self.matrix[s:e, :s] @ x[:s] if s else b[s:e]
            x[s:e] = la.lu_solve(lu, r, check_finite=False)
        if not np.all(np.isfinite(x)):
            raise SingularSystemError("BEM solve produced non-finite potentials")
        return x[:, 0] if vec else x
