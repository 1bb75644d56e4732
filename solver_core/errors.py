"""Error types of solver_core.

Every error a user can cause derives from :class:`FlutterCoreError`; the command line
prints its message (which names the offending field and value) and exits with status 2,
never a traceback. Subpackages derive their own types from these.
"""

__all__ = ["FlutterCoreError", "InputError", "ConvergenceError"]


class FlutterCoreError(Exception):
    """Base class of every error solver_core raises on purpose."""


class InputError(FlutterCoreError, ValueError):
    """A user-supplied value (file field, argument, table entry) is invalid.

    The message names the field and the value, e.g.
    ``wing.yaml: thickness.max_thickness = -0.001: must be > 0``.
    """


class ConvergenceError(FlutterCoreError, RuntimeError):
    """An iterative solver did not reach its tolerance; the message says which and how far."""
