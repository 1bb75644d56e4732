"""Error types of :mod:`solver_core.structure`.

Each message names the offending field (card, element id, file) and its value.
"""
from solver_core.errors import InputError

__all__ = ["StructureInputError", "BdfImportError", "SamplingError"]


class StructureInputError(InputError):
    """A structural model is not usable as given (thickness, material, constraints)."""


class BdfImportError(StructureInputError):
    """A Nastran bulk-data deck cannot be imported (unsupported or missing card, bad value)."""


class SamplingError(InputError):
    """Mode shapes were requested at a point that lies outside the structure."""
