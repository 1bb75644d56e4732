"""The error of the direct BEM's inputs (its own class, so callers can tell it from others)."""
from __future__ import annotations

from solver_core.errors import InputError

__all__ = ["DirectBemInputError"]


class DirectBemInputError(InputError):
    """Invalid argument of the direct BEM (Mach, k, b, kernel, motion arrays, geometry,
    formulation options)."""
