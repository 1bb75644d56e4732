"""Units a telemetry map may name, and their factors to SI (m, K, Pa).

1 ft = 0.3048 m (the international foot, exact), 1 inHg = 3386.389 Pa (the conventional
inch of mercury at 0 degC and standard gravity, as NIST rounds it: 13 595.1 kg/m³ ×
9.806 65 m/s² × 0.0254 m = 3386.3886 Pa), 1 hPa = 100 Pa, T/K = T/degC + 273.15.
"""
from __future__ import annotations

__all__ = ["QUANTITY_UNITS", "to_si", "FOOT", "INCH_OF_MERCURY", "CELSIUS_ZERO"]

FOOT = 0.3048
INCH_OF_MERCURY = 3386.389
CELSIUS_ZERO = 273.15

#: quantity -> {unit: (factor, offset)}: SI value = factor * value + offset.
QUANTITY_UNITS = {
    "mach": {"1": (1.0, 0.0)},
    "pressure_altitude": {"ft": (FOOT, 0.0), "m": (1.0, 0.0)},
    "static_air_temperature": {"degC": (1.0, CELSIUS_ZERO), "K": (1.0, 0.0)},
    "static_pressure": {"inHg": (INCH_OF_MERCURY, 0.0), "hPa": (100.0, 0.0), "Pa": (1.0, 0.0)},
}


def to_si(quantity: str, unit: str, value):
    """``value`` (scalar or array) in ``unit`` as SI: m, K or Pa (Mach as it is)."""
    factor, offset = QUANTITY_UNITS[quantity][unit]
    return value * factor + offset
