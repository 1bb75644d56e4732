"""The monitor's solver over a Q table file: a thin adapter onto solver_core.

:class:`TableSolver` loads and validates a table (:func:`solver_core.tables.load_table`
checks version, content hash, shapes and finiteness), and answers
:class:`flutter_ros.monitor_core.FlutterSolver` calls with
:func:`solver_core.flutter.find_flutter` (from nothing), :func:`update_flutter` (warm
start from the previous answer) and :func:`modal_damping_at`. No numerics here.
"""
from __future__ import annotations

import hashlib
import os
from typing import Any, Optional

import numpy as np

from solver_core import defaults

__all__ = ["TableSolver", "file_sha256"]

#: Largest relative change of Mach, density or speed across which the modal damping is
#: continued from the previous roots rather than solved afresh.
_CONTINUATION_STEP = 0.05


def file_sha256(path: str | os.PathLike) -> str:
    """sha256 hex digest of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class TableSolver:
    """Flutter answers at (Mach, density) from the Q table at ``path``.

    ``method`` is the flutter method of :func:`solver_core.flutter.find_flutter` ("pk" or
    "k"), ``structural_damping`` the structural damping g, ``speed_range`` the searched
    true-airspeed range (m/s) or None for the solver's range from the table's k range
    (defaults: :mod:`solver_core.defaults`, as the monitor's parameters). ``expected_hash``, when
    given, must equal the table's content hash (the one announced on /flutter/table).
    A relative ``path`` is looked up in the working directory, then in share/flutter_ros
    (:func:`solver_core.resources.resolve_user_path`).
    Raises :class:`solver_core.tables.TableError` for a bad file or hash mismatch.
    """

    def __init__(self, path: str | os.PathLike, *, method: str = defaults.FLUTTER_METHOD,
                 structural_damping: float = defaults.STRUCTURAL_DAMPING,
                 speed_range: Optional[tuple[float, float]] = (defaults.SPEED_MIN,
                                                               defaults.SPEED_MAX),
                 expected_hash: Optional[str] = None):
        from solver_core.tables import QTableInterpolator, TableError, load_table

        from solver_core.resources import resolve_user_path

        self.path = resolve_user_path(path).resolve()
        self.table = load_table(self.path)
        if expected_hash and self.table.content_hash != expected_hash:
            raise TableError(f"Q table file {self.path}: content hash "
                             f"{self.table.content_hash[:16]}... differs from the announced "
                             f"{expected_hash[:16]}...")
        self.interpolator = QTableInterpolator(self.table)
        self.method = method
        self.structural_damping = float(structural_damping)
        self.speed_range = speed_range
        lo, hi = self.interpolator.mach_range
        self.mach_range = (float(lo), float(hi))
        self.content_hash = self.table.content_hash
        self._damping_state = None    # (mach, density, speed, PkState) of the last call
        from flutter_ros.table_build import table_formulation

        self.identity = {
            # as given (a params file's relative name, an announced path): a replay's bag
            # records it, and the machine's own folders do not belong there
            "table_path": str(path),
            "table_hash": self.content_hash,
            "table_aero_method": self.table.method,
            "table_bem_formulation": table_formulation(self.table) or "",
            "table_thickness": str(self.table.thickness).lower(),
            "table_modes": str(self.table.n_modes),
            "table_mach_range": f"{lo:g}..{hi:g}",
            "table_description": self.table.description,
            "flutter_method": method,
        }

    def warm_up(self, density: float = 0.3) -> None:
        """One throw-away solution mid-table, so that compiled kernels are loaded before
        the first real sample arrives (that sample's latency then is the usual one)."""
        from solver_core.errors import FlutterCoreError

        lo, hi = self.mach_range
        try:
            mach = 0.5 * (lo + hi)
            result = self.flutter(mach, density)
            for step in (1.0, 1.001):      # from nothing, then by continuation
                self.modal_damping(mach * step, density, mach * step * 300.0)
            if result.flutter_speed is not None:
                self.flutter(mach * 1.001, density, previous=result)
        except (FlutterCoreError, ValueError, ArithmeticError, RuntimeError):
            pass    # a real sample will report whatever is wrong
        self._damping_state = None      # the monitor's first sample starts afresh

    def flutter(self, mach: float, density: float, previous: Any = None) -> Any:
        """:class:`solver_core.flutter.FlutterResult` at (mach, density kg/m³)."""
        from solver_core.flutter import find_flutter, update_flutter

        if previous is not None and previous.flutter_speed is not None:
            return update_flutter(self.interpolator, mach, density, previous=previous)
        return find_flutter(self.interpolator, mach, density, method=self.method,
                            structural_damping=self.structural_damping,
                            speed_range=self.speed_range)

    def modal_damping(self, mach: float, density: float, speed: float) -> Any:
        """Damping of every mode at true airspeed ``speed`` (m/s), shape (n_modes,),
        positive when damped; NaN for a non-oscillatory root and for a root solver_core
        flags (k outside the table, not converged).

        solver_core's p-k reports g = 2 Re(s)/Im(s), negative when damped (the V-g
        convention, flutter where it crosses zero from below); the monitor's threshold
        (MIL-A-8870C, g >= 0.03) is on the damping itself, so the sign is turned here.
        """
        from solver_core.flutter import PkSolver, modal_damping_at

        state = None
        last = self._damping_state
        if last is not None and all(abs(new / old - 1.0) <= _CONTINUATION_STEP for new, old in
                                    ((mach, last[0]), (density, last[1]), (speed, last[2]))):
            # Newton continuation of every root from the last sample's roots (compiled
            # kernel) instead of the eigenvalue iteration from the in-vacuo modes
            try:
                solver = PkSolver(self.interpolator, mach, density,
                                  structural_damping=self.structural_damping)
                state = solver.roots(speed, previous=last[3])
            except (ValueError, ArithmeticError, RuntimeError):
                state = None
        if state is None:
            state = modal_damping_at(self.interpolator, mach, density, speed,
                                     structural_damping=self.structural_damping)
        self._damping_state = (mach, density, speed, state)
        damping = -np.asarray(state.damping, dtype=float)
        # a root whose reduced frequency left the table's k range (or did not converge)
        # has no damping we can stand behind: NaN, which lowest_damping skips
        damping[np.asarray(state.status) != 0] = np.nan
        return damping
