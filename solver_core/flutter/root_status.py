"""How a p-k root is classified: status codes and the tolerances that decide them.

The p-k kernels, their numpy twins and the eigenvalue iteration (:mod:`.pk_newton`,
:mod:`.eigen_iteration`) all return a status per root; :class:`solver_core.flutter.PkState`
carries it and the flutter search reads it. The tolerances are relative, so that they mean
the same for a 3 Hz and a 3 kHz root.
"""
from __future__ import annotations

__all__ = ["OK", "NOT_CONVERGED", "ABOVE_TABLE", "BELOW_TABLE", "STATUS_TEXT",
           "TABLE_EDGE_RTOL", "NEGLIGIBLE_RTOL", "SAME_ROOT_RTOL"]

#: Root status codes.
OK, NOT_CONVERGED, ABOVE_TABLE, BELOW_TABLE = 0, 1, 2, 3
STATUS_TEXT = {OK: "ok", NOT_CONVERGED: "k iteration not converged",
               ABOVE_TABLE: "k above the table", BELOW_TABLE: "k below the table"}

#: A root's k within this fraction of the table's end reduced frequencies is inside the
#: table: the end value reached through b·ω/V in floating point, not an excursion beyond it.
TABLE_EDGE_RTOL = 1e-12
#: A part of the root s smaller than this times |s| counts as zero: Im s, a
#: non-oscillatory root (no damping g, no structural term g_s K/ω) or a root in the lower
#: half-plane only by round-off; Re s, a root that is its own mirror image −σ + iω.
NEGLIGIBLE_RTOL = 1e-9
#: Two roots closer than this times |s| are the same root (a continuation that collapsed
#: onto another root, an eigenvalue already taken by another root).
SAME_ROOT_RTOL = 1e-7
