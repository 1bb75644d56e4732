"""When a damping value counts as unstable, stable or neutral (docs/FLUTTER.md).

A system with neither aerodynamic nor structural damping (aerodynamic stiffness only, no
Q^I, g_s = 0) has exactly neutral roots, g = 0, up to round-off, until two of them coalesce;
the p-k and K solutions of such a 2-DOF section carry |g| below 1e-13
(test/test_flutter_typical_section.py). Such a root must not count as unstable. So a damping
g is *unstable* only when g − g_ref >= NEUTRAL_DAMPING and *neutral* when |g − g_ref| <
NEUTRAL_DAMPING, with g_ref = 0 for the p-k damping and g_ref = g_s for the K method's
artificial damping. A physical damping of 1e-9 is far below anything a structure or a flow
provides (structural damping is of order 1e-2).
"""
from __future__ import annotations

import numpy as np

__all__ = ["NEUTRAL_DAMPING", "is_unstable", "is_neutral"]

#: |g − g_ref| below this is neutral (neither stable nor unstable); dimensionless like g.
NEUTRAL_DAMPING = 1e-9


def is_unstable(g, g_ref: float = 0.0):
    """True where the damping g (array or scalar) is at least NEUTRAL_DAMPING above g_ref;
    False for NaN (a root that was not evaluated is not called unstable here)."""
    with np.errstate(invalid="ignore"):
        return np.asarray(g, dtype=float) - g_ref >= NEUTRAL_DAMPING


def is_neutral(g, g_ref: float = 0.0):
    """True where |g − g_ref| < NEUTRAL_DAMPING; False for NaN."""
    with np.errstate(invalid="ignore"):
        return np.abs(np.asarray(g, dtype=float) - g_ref) < NEUTRAL_DAMPING
