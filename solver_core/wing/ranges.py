"""The range of every physical field of a wing definition, in SI: one table, used at load
(:mod:`.loader`, naming the value as written) and by the records themselves (a definition
built in code), and documented in docs/WING_SCHEMA.md ("Ranges").

Why ranges at all: numbers that are valid floats but no wing were computed with and gave
answers that look like results — semispan 1e-300 m gave C_Lα = 0 (exit 0), a density of
1e300 kg/m³ every natural frequency 0.0, a sweep of 89.9999° three modes at exactly 0 Hz,
semispan 1e9 a LinAlgError traceback. The bounds are those of real wings and real
materials, wide enough for wind-tunnel models and full-size aircraft alike.
"""
from __future__ import annotations

import math
from typing import Mapping

from ..physical_range import PhysicalRange

__all__ = ["RANGES", "range_problem", "MIN_CHORD_SEGMENT", "MAX_SWEEP_DEG"]

#: Largest leading- and trailing-edge sweep (deg): the mesh's grid lines follow the edges,
#: so the plate and aerodynamic elements are sheared by the sweep; at 89.9999° the plate
#: model had three modes at exactly 0 Hz. No wing is swept further than about 80°.
MAX_SWEEP_DEG = 80.0
#: Smallest chord segment between two chord breaks (bevel ends, ridge, flat-top ends, root
#: patch ends, the edges), as a fraction of the chord: every segment gets at least one
#: element column, so a narrower one makes sliver elements.
MIN_CHORD_SEGMENT = 1.0e-3


_LENGTH_WHY = "a wing from 1 mm to 100 m"
RANGES: Mapping[str, PhysicalRange] = {
    "planform.root_chord": PhysicalRange(1e-3, 100.0, "m", _LENGTH_WHY),
    # 0 (a pointed tip) or at least 1/1000 of the root chord: see range_problem
    "planform.tip_chord": PhysicalRange(0.0, 100.0, "m", _LENGTH_WHY),
    "planform.semispan": PhysicalRange(1e-3, 100.0, "m", _LENGTH_WHY),
    "planform.leading_edge_sweep_deg": PhysicalRange(0.0, MAX_SWEEP_DEG, "deg",
                                                     "sheared elements degenerate beyond it"),
    "planform.trailing_edge_sweep_deg": PhysicalRange(-MAX_SWEEP_DEG, MAX_SWEEP_DEG, "deg",
                                                      "sheared elements degenerate beyond it"),
    #: tip chord / root chord (taper ratio) when the tip is not pointed
    "planform.taper_ratio": PhysicalRange(1e-3, 10.0, "", "chords a thousand times apart make "
                                          "sliver elements at one end"),
    #: semispan / root chord
    "planform.slenderness": PhysicalRange(1e-2, 1e3, "", "elements of any mesh in range would "
                                          "be slivers"),
    "reference_chord": PhysicalRange(1e-3, 100.0, "m", _LENGTH_WHY),
    #: thickness / root chord (plate) or thickness / local chord (the ratio kinds)
    "thickness.thickness_ratio": PhysicalRange(1e-4, 0.5, "", "a foil of 1/10000 of the chord "
                                               "up to a thick section", open_high=True),
    #: chord fraction of the crest (double wedge, biconvex): a crest at 4.9e-324 chord made
    #: the slope of the section overflow
    "thickness.max_thickness_position": PhysicalRange(0.01, 0.99, "", "a crest within 1 % of "
                                                      "an edge is no section"),
    "material.youngs_modulus": PhysicalRange(1e6, 1.5e12, "Pa", "soft elastomers to diamond"),
    "material.shear_modulus": PhysicalRange(3e5, 1.5e12, "Pa", "soft elastomers to diamond"),
    "material.density": PhysicalRange(10.0, 25000.0, "kg/m^3", "rigid foams to osmium"),
}


def range_problem(field: str, si_value: float) -> str | None:
    """Why ``si_value`` (SI) is outside the range of ``field``, or None when it is inside:
    "must be in [0.001, 100] m (a wing from 1 mm to 100 m)"."""
    rule = RANGES[field]
    if math.isfinite(si_value) and rule.contains(si_value):
        return None
    return f"must be in {rule.text()} ({rule.why})"


def definition_problem(planform, thickness, material, reference_chord: float
                       ) -> tuple[str, float, str] | None:
    """The first field of a definition (SI records, built in code or loaded) outside its
    range, as (field, SI value, why); None when every field is in range. The loader checks
    the same ranges first, naming the values as written in the file."""
    tan_le = math.tan(planform.leading_edge_sweep)
    te_deg = math.degrees(math.atan(tan_le + (planform.tip_chord - planform.root_chord)
                                    / planform.semispan))
    ratio = (thickness.max_thickness / planform.root_chord if thickness.kind == "plate"
             else thickness.parameters["thickness_ratio"])
    checks = [("planform.root_chord", planform.root_chord),
              ("planform.tip_chord", planform.tip_chord),
              ("planform.semispan", planform.semispan),
              ("planform.leading_edge_sweep_deg", math.degrees(planform.leading_edge_sweep)),
              ("planform.trailing_edge_sweep_deg", te_deg),
              ("planform.slenderness", planform.semispan / planform.root_chord),
              ("thickness.thickness_ratio", ratio),
              ("material.youngs_modulus", material.youngs_modulus),
              ("material.shear_modulus", material.shear_modulus),
              ("material.density", material.density),
              ("reference_chord", reference_chord)]
    if planform.tip_chord > 0.0:
        checks.append(("planform.taper_ratio", planform.tip_chord / planform.root_chord))
    if "max_thickness_position" in thickness.parameters:
        checks.append(("thickness.max_thickness_position",
                       thickness.parameters["max_thickness_position"]))
    for field, value in checks:
        why = range_problem(field, value)
        if why is not None:
            return field, value, why
    return None
