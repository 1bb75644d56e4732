"""Closed forms for simply supported plate modes under first-order piston theory.

Modes φ_mn = sin(mπx/a)·sin(nπy/b) on [0, a] × [0, b]. With Δp_j/q = −(4/M)(∂φ_j/∂x +
i(k/b_r)φ_j) (no thickness, both surfaces), Q_ij = ∫ φ_i Δp_j/q dA is, for i = (m, n),
j = (r, s), by sin A cos B = ½[sin(A+B) + sin(A−B)]:

    Q_ij = −(4/M)·[ m·r·b/(m² − r²) if m + r odd else 0 ]·δ_ns − i(k/b_r)(4/M)(ab/4)·δ_ij.

Independent of solver_core (imports only numpy).
"""
import math

import numpy as np

__all__ = ["sin_modes", "piston_q_sine_modes"]


def sin_modes(xy, modes, a, b):
    """Deflection φ_mn and streamwise slope ∂φ_mn/∂x at points ``xy`` (n, 2): two (n, len(modes))."""
    w = np.column_stack([np.sin(m * math.pi * xy[:, 0] / a) * np.sin(n * math.pi * xy[:, 1] / b)
                         for m, n in modes])
    s = np.column_stack([(m * math.pi / a) * np.cos(m * math.pi * xy[:, 0] / a)
                         * np.sin(n * math.pi * xy[:, 1] / b) for m, n in modes])
    return w, s


def piston_q_sine_modes(mach, k, b_ref, modes, a, b):
    """Q_ij (m², complex, (len(modes),)*2) of the module docstring at Mach ``mach`` and
    reduced frequency ``k`` on the semichord ``b_ref``."""
    q = np.zeros((len(modes), len(modes)), complex)
    for i, (m, n) in enumerate(modes):
        for j, (r, s) in enumerate(modes):
            if n == s and (m + r) % 2 == 1:
                q[i, j] += -(4 / mach) * m * r * b / (m * m - r * r)
            if i == j:
                q[i, j] += -1j * (k / b_ref) * (4 / mach) * a * b / 4
    return q
