"""Wing definitions: YAML schema (docs/WING_SCHEMA.md), planform, thickness, material.

    wing = load_wing("config/wings/ha145_aluminium.yaml")   # SI inside
    x, y = planform_grid(wing.planform, 16, 24, chord_breaks=wing.chord_breaks)
    t = wing.thickness_at(x, y)
    # grid lines on bevel ends that are not at a constant chord fraction (absolute widths):
    x, y = planform_grid(wing.planform, 16, 24, chord_breaks=wing.chord_breaks_at)
    wing.root_support.clamped_intervals     # clamped root-chord fractions, ((0.0625, 0.1875), ...)
"""
from solver_core.wing.definition import (AeroMeshDensity, Material, StructuralMeshDensity,
                                         WingDefinition)
from solver_core.wing.errors import WingError
from solver_core.wing.grid import chord_fractions, planform_grid
from solver_core.wing.loader import load_wing, load_wing_dict
from solver_core.wing.planform import Planform
from solver_core.wing.root_support import RootSupport
from solver_core.wing.thickness import ThicknessDistribution

__all__ = [
    "load_wing", "load_wing_dict", "WingDefinition", "Planform", "ThicknessDistribution",
    "Material", "StructuralMeshDensity", "AeroMeshDensity", "WingError", "planform_grid",
    "chord_fractions", "RootSupport",
]
