"""Flutter solutions from a Q table: p-k and K methods, tracking, warm start, atmosphere.

See docs/FLUTTER.md for the equations, conventions and the tests' closed-form references,
and docs/ARCHITECTURE.md for which module does what (the p-k matrices are formed in one
place, :mod:`.pk_matrices`).
"""
from solver_core.flutter.atmosphere import standard_atmosphere
from solver_core.flutter.flutter_point import find_flutter
from solver_core.flutter.pk import PkSolver, PkState, modal_damping_at
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.warmstart import update_flutter

__all__ = ["find_flutter", "update_flutter", "FlutterResult", "modal_damping_at", "PkSolver",
           "PkState", "standard_atmosphere"]
