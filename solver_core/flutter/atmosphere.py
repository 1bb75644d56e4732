"""The U.S. Standard Atmosphere 1976 (= ISA) from −610 m to 86 km geometric altitude.

Layers in geopotential altitude H = r₀ h / (r₀ + h) (r₀ = 6 356 766 m) with linear
temperature: T = T_b + L_b (H − H_b); pressure from the hydrostatic equation,
p = p_b (T_b/T)^{g₀M/(R* L_b)} (L_b ≠ 0) or p_b exp(−g₀M (H − H_b)/(R* T_b)) (L_b = 0);
ρ = p M/(R* T), a = sqrt(γ R* T / M). Above 86 km the 1976 standard changes form (not modelled).
"""
from __future__ import annotations

import math

from solver_core.errors import InputError
from solver_core.numtext import given

__all__ = ["standard_atmosphere", "pressure_altitude_state", "ALTITUDE_RANGE", "GAS_CONSTANT"]

_G0 = 9.80665            # m/s²
_R_STAR = 8.31432        # J/(mol·K), the 1976 standard's value
_MOLAR_MASS = 0.0289644  # kg/mol
_GAMMA = 1.4
_EARTH_RADIUS = 6356766.0
#: (base geopotential altitude m, lapse rate K/m) of the seven layers.
_LAYERS = ((0.0, -0.0065), (11000.0, 0.0), (20000.0, 0.001), (32000.0, 0.0028),
           (47000.0, 0.0), (51000.0, -0.0028), (71000.0, -0.002))
_TOP_GEOPOTENTIAL = 84852.0
#: The specific gas constant of air R*/M, J/(kg·K), of the 1976 standard.
GAS_CONSTANT = _R_STAR / _MOLAR_MASS
#: Geometric altitudes (m) the function accepts.
ALTITUDE_RANGE = (-610.0, 86000.0)


def _bases():
    T, p = 288.15, 101325.0
    out = []
    for i, (H_b, L) in enumerate(_LAYERS):
        out.append((H_b, L, T, p))
        H_next = _LAYERS[i + 1][0] if i + 1 < len(_LAYERS) else _TOP_GEOPOTENTIAL
        T, p = _step(H_next - H_b, L, T, p)
    return tuple(out)


def _step(dH, L, T_b, p_b):
    factor = _G0 * _MOLAR_MASS / _R_STAR
    if L == 0.0:
        return T_b, p_b * math.exp(-factor * dH / T_b)
    T = T_b + L * dH
    return T, p_b * (T_b / T) ** (factor / L)


_BASES = _bases()


def standard_atmosphere(altitude_m: float) -> tuple[float, float, float, float]:
    """(T K, p Pa, ρ kg/m³, a m/s) at geometric altitude ``altitude_m`` (m).

    InputError outside :data:`ALTITUDE_RANGE` or for a non-finite altitude.
    """
    h = float(altitude_m)
    lo, hi = ALTITUDE_RANGE
    if not (math.isfinite(h) and lo <= h <= hi):
        raise InputError(f"atmosphere: altitude = {given(altitude_m)} m: the standard atmosphere "
                         f"model covers {lo:g} to {hi:g} m")
    H = _EARTH_RADIUS * h / (_EARTH_RADIUS + h)
    base = _BASES[0]
    for layer in _BASES:
        if H >= layer[0]:
            base = layer
    H_b, L, T_b, p_b = base
    T, p = _step(H - H_b, L, T_b, p_b)
    rho = p * _MOLAR_MASS / (_R_STAR * T)
    a = math.sqrt(_GAMMA * _R_STAR * T / _MOLAR_MASS)
    return T, p, rho, a


def pressure_altitude_state(geopotential_m: float) -> tuple[float, float]:
    """(T K, p Pa) of the standard atmosphere at geopotential altitude ``geopotential_m`` (m):
    the static pressure that a pressure altitude (an altimeter set to 1013.25 hPa) stands
    for. InputError outside the layers (−610 m to 84 852 m geopotential)."""
    H = float(geopotential_m)
    lo = _EARTH_RADIUS * ALTITUDE_RANGE[0] / (_EARTH_RADIUS + ALTITUDE_RANGE[0])
    if not (math.isfinite(H) and lo <= H <= _TOP_GEOPOTENTIAL):
        raise InputError(f"atmosphere: pressure altitude = {given(geopotential_m)} m: the "
                         f"standard atmosphere covers {lo:.0f} to {_TOP_GEOPOTENTIAL:g} m "
                         "geopotential")
    base = _BASES[0]
    for layer in _BASES:
        if H >= layer[0]:
            base = layer
    H_b, L, T_b, p_b = base
    return _step(H - H_b, L, T_b, p_b)
