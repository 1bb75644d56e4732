"""Units a wing file may declare, with the SI value of one of each (built on solver_core.units)."""
from __future__ import annotations

from types import MappingProxyType

from solver_core import units as u

__all__ = ["LENGTH_UNITS", "STRESS_UNITS", "DENSITY_UNITS", "UNIT_SYSTEMS"]

#: m per unit: every length in the file (planform, thickness, bevel widths, reference chord).
LENGTH_UNITS = MappingProxyType(dict(u.LENGTH_UNITS))

#: Pa per unit: Young's and shear moduli.
STRESS_UNITS = MappingProxyType({
    "Pa": 1.0, "kPa": 1.0e3, "MPa": 1.0e6, "GPa": 1.0e9,
    "psi": u.PSI, "ksi": 1.0e3 * u.PSI, "Msi": 1.0e6 * u.PSI,
})

#: kg/m³ per unit: density. "lb/in^3" is pound-mass per cubic inch, numerically the same
#: as a weight density in lbf/in³ (1 lbf = 1 lb × standard gravity), so "lbf/in^3" is an
#: alias of it; "lbf-s^2/in^4" is the mass density of lbf-in-s Nastran decks.
DENSITY_UNITS = MappingProxyType({
    "kg/m^3": 1.0, "g/cm^3": 1.0e3,
    "lb/in^3": u.LB_PER_IN3, "lbf/in^3": u.LB_PER_IN3,
    "lb/ft^3": u.LB_PER_IN3 / 1728.0, "lbf/ft^3": u.LB_PER_IN3 / 1728.0,
    "lbf-s^2/in^4": u.LBF_S2_PER_IN4, "slug/ft^3": u.SLUG_PER_FT3,
})

#: Shorthands for the whole ``units`` section.
UNIT_SYSTEMS = MappingProxyType({
    "SI": {"length": "m", "stress": "Pa", "density": "kg/m^3"},
})
