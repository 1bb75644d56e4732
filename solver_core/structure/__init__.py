"""Structural model of thin wings: plate finite elements (pyfe3d), natural modes.

Workflow: a :class:`PlateModel` (from a wing definition with
:func:`build_plate_model`, or from a Nastran deck with :func:`load_bdf`) →
:func:`solve_modes` → :class:`ModalModel` (frequencies, mass-normalised modes,
mode shapes sampled anywhere on the planform with :meth:`ModalModel.sample`).
"""
from solver_core.structure.errors import BdfImportError, SamplingError, StructureInputError
from solver_core.structure.modal import ModalModel, ModeSample, load_modes, save_modes
from solver_core.structure.modes import solve_modes
from solver_core.structure.plate_model import PlateModel, PointMass

__all__ = [
    "PlateModel", "PointMass", "ModalModel", "ModeSample", "solve_modes",
    "save_modes", "load_modes", "build_plate_model", "load_bdf", "plate_from_grid",
    "StructureInputError", "BdfImportError", "SamplingError",
]


def __getattr__(name):
    # the wing and Nastran paths import their readers lazily
    if name == "build_plate_model":
        from solver_core.structure.wing_model import build_plate_model
        return build_plate_model
    if name == "load_bdf":
        from solver_core.structure.bdf_import import load_bdf
        return load_bdf
    if name == "plate_from_grid":
        from solver_core.structure.mesh import plate_from_grid
        return plate_from_grid
    raise AttributeError(f"module 'solver_core.structure' has no attribute {name!r}")
