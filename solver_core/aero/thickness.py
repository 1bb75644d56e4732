"""Thickness correction factor of the linearized pressure (eqs. 20–23; Van Dyke 1953).

    C_p = [1 + (M_n⁴(γ + 1) − 4 β_n²) / (2 β_n³) · dz_t/dx] · C_p,lin,    β_n = √(M_n² − 1)

with dz_t/dx the local slope of the upper surface z_t = t/2 (positive ahead of the maximum
thickness). For swept and delta wings the paper evaluates the bracket with the Mach number
normal to the leading edge, M_n = M cos Λ_LE (after eq. 23); the slope stays the streamwise
one. The bracket is the first-order term of Van Dyke's second-order theory and needs a
supersonic normal Mach number: below :data:`MIN_NORMAL_MACH` it is refused, never guessed.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.errors import InputError
from solver_core.numtext import given

__all__ = ["thickness_factor", "thickness_coefficient", "normal_mach", "wing_pressure_factor",
           "ThicknessInputError", "MIN_NORMAL_MACH", "GAMMA_AIR"]

GAMMA_AIR = 1.4
#: Lowest normal Mach number for the bracket: at M_n = 1.05 its coefficient is already 69,
#: i.e. a 1 % slope changes the pressure by 69 %, and the expansion has lost its meaning.
MIN_NORMAL_MACH = 1.05


class ThicknessInputError(InputError):
    """The thickness correction cannot be applied at this Mach number and sweep."""


def normal_mach(mach: float, sweep: float = 0.0) -> float:
    """M_n = M cos Λ (Λ the leading-edge sweep, rad)."""
    return float(mach) * math.cos(float(sweep))


def thickness_coefficient(mach: float, *, sweep: float = 0.0, gamma: float = GAMMA_AIR) -> float:
    """(M_n⁴(γ+1) − 4β_n²)/(2β_n³), the factor multiplying dz_t/dx in eq. 23 (dimensionless)."""
    m_n = normal_mach(mach, sweep)
    if not math.isfinite(m_n) or m_n < MIN_NORMAL_MACH:
        raise ThicknessInputError(
            f"thickness correction: normal Mach number M cos(sweep) = {given(mach)} * cos({sweep:.4g} rad) "
            f"= {m_n:.4g}: must be >= {MIN_NORMAL_MACH} (the eq. 23 bracket needs a supersonic "
            f"leading edge; switch the thickness correction off)")
    beta_n2 = m_n * m_n - 1.0
    return (m_n ** 4 * (gamma + 1.0) - 4.0 * beta_n2) / (2.0 * beta_n2 ** 1.5)


def thickness_factor(mach: float, half_thickness_slope, *, sweep: float = 0.0,
                     gamma: float = GAMMA_AIR) -> np.ndarray:
    """The bracket of eq. 23 at each point: 1 + coefficient · dz_t/dx; shape of the slope array."""
    slope = np.asarray(half_thickness_slope, dtype=float)
    return 1.0 + thickness_coefficient(mach, sweep=sweep, gamma=gamma) * slope


def wing_pressure_factor(wing, mach: float, *, gamma: float = GAMMA_AIR):
    """The eq. 23 bracket of ``wing`` at ``mach`` as a callable F(x, y) (x, y in m; arrays),
    with the normal Mach number M cos Λ_LE and the streamwise half-thickness slope."""
    coef = thickness_coefficient(mach, sweep=wing.planform.leading_edge_sweep, gamma=gamma)
    slope = wing.half_thickness_slope_x

    def factor(x, y):
        g = np.asarray(slope(x, y), dtype=float)
        f = 1.0 + coef * g
        if f.size and not (np.all(np.isfinite(f)) and f.min() > 0.0):
            # the bracket is the first term of a series in coef·dz/dx: where it reaches zero
            # the series is long past its range and the pressure would change sign
            worst = int(np.argmin(np.where(np.isfinite(f), f, -np.inf)))
            raise ThicknessInputError(
                f"thickness correction at Mach {given(mach)}: the eq. 23 bracket 1 + {coef:.4g}·dz/dx "
                f"is {float(f.ravel()[worst]):.3g} <= 0 where the half-thickness slope dz/dx = "
                f"{float(g.ravel()[worst]):.4g} (a pressure of the wrong sign); use a thinner section or a wider "
                "bevel, a higher Mach number, or switch the thickness correction off")
        return f

    return factor
