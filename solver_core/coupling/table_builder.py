"""Build a Q table: generalized aerodynamic forces Q_hh(M, k) over a Mach × k grid.

For each Mach number M and reduced frequency k = ω·b_ref/V (b_ref = c_ref/2,
docs/NOTATION.md), Q_hh = Wᵀ F(W, S)/q (:mod:`.generalized_forces`), W and S the modes'
deflection and slope at the aerodynamic force points, transferred once by the
infinite plate spline (eqs. 29–32, the paper's route) or by the structural shape
functions. The modal matrices and frequencies come with the table
(:class:`solver_core.tables.QTable`); modal damping is zero (structural damping g is
an argument of the flutter solvers).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from solver_core.aero.registry import AERO_MODELS, BEM_FORMULATIONS, DEFAULT_BEM_FORMULATION, METHODS
from solver_core.coupling.mach_rows import MachRowJob
from solver_core.coupling.shape_transfer import CouplingInputError, modes_at_points
from solver_core.numtext import given

__all__ = ["build_qtable", "plan_qtable", "TableBuild", "make_aero_model", "METHODS", "BEM_FORMULATIONS", "check_grid", "piston_modal_Q0_Q1"]

#: progress(done, total, mach, k, elapsed_s) after each (M, k) point.
Progress = Callable[[int, int, float, float, float], None]


def check_grid(name: str, values: Sequence[float], *, minimum: float, strict_min: bool,
               min_count: int) -> np.ndarray:
    """A strictly increasing, finite grid of ``name`` values ≥ (or >) ``minimum`` and at most
    the largest a Q table may hold (``GRID_RANGES`` of :mod:`solver_core.tables.qtable_schema`:
    Mach 100, k 1000), so a table is never built that its own reader would refuse."""
    from solver_core.tables.qtable_schema import GRID_RANGES

    maximum = GRID_RANGES[name][1]
    try:
        arr = np.array(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise CouplingInputError(f"Q table build: {name} = {values!r}: not numbers") from None
    if arr.size < min_count:
        raise CouplingInputError(
            f"Q table build: {name} has {arr.size} value(s): need at least {min_count}")
    shown = list(values) if np.ndim(values) == 1 else arr.tolist()   # quoted as given
    for i, v in enumerate(arr):
        if not math.isfinite(v) or (v <= minimum if strict_min else v < minimum) or v > maximum:
            rel = ">" if strict_min else "≥"
            raise CouplingInputError(
                f"Q table build: {name}[{i}] = {given(shown[i])}: must be finite, {rel} {minimum} "
                f"and ≤ {maximum:g}")
    if np.any(np.diff(arr) <= 0):
        i = int(np.argmax(np.diff(arr) <= 0)) + 1
        raise CouplingInputError(
            f"Q table build: {name}[{i}] = {given(shown[i])} after {given(shown[i - 1])}: must be "
            "strictly increasing")
    return arr


def make_aero_model(wing, method: str, thickness: bool, **options):
    """The aerodynamic model of ``method`` for ``wing`` (:mod:`solver_core.aero.registry`):
    BEM (``options["formulation"]`` one of :data:`BEM_FORMULATIONS`, default "direct") or
    piston theory (third-order, Ashley–Zartarian coefficients unless ``options`` say
    otherwise: the registry's table defaults); the other ``options`` go to the model."""
    if method not in METHODS:
        raise CouplingInputError(
            f"Q table build: method = {method!r}: must be one of {', '.join(METHODS)}")
    formulation = options.pop("formulation", DEFAULT_BEM_FORMULATION) if method == "bem" else None
    if method == "bem" and formulation not in BEM_FORMULATIONS:
        raise CouplingInputError(
            f"Q table build: formulation = {formulation!r}: must be one of "
            f"{', '.join(BEM_FORMULATIONS)}")
    entry = AERO_MODELS[method, formulation]
    return entry.model_class()(wing, thickness=thickness, **(entry.table_defaults | options))


@dataclass
class TableBuild:
    """A Q table ready to be computed: its Mach rows (:class:`MachRowJob`, one per Mach
    number, the unit of work of a sweep) and what the table carries besides Q."""

    job: MachRowJob
    mach: np.ndarray
    reduced_frequency: np.ndarray
    fields: dict

    def table(self, rows):
        """The QTable of ``rows`` (one (n_k, n, n) array per Mach number, in order)."""
        from solver_core.tables import QTable

        q = np.zeros((self.mach.size, self.reduced_frequency.size) + rows[0].shape[1:],
                     dtype=complex)
        for i, row in enumerate(rows):
            q[i] = row
        return QTable(mach=self.mach, reduced_frequency=self.reduced_frequency, Q=q,
                      **self.fields)

    def serial_rows(self, progress: Progress | None = None, start: float | None = None):
        """The rows computed one after the other in this process; ``progress`` after each
        (M, k) point, elapsed time from ``start`` (perf_counter; default now)."""
        start = time.perf_counter() if start is None else start
        n_k, total = self.reduced_frequency.size, self.mach.size * self.reduced_frequency.size
        rows = []
        for i, m in enumerate(self.mach):
            def after_k(j, kk, i=i, m=float(m)):
                if progress is not None:
                    progress(i * n_k + j + 1, total, m, kk, time.perf_counter() - start)
            rows.append(self.job.row(float(m), after_k))
        return rows


def plan_qtable(wing, modal_model, machs: Sequence[float], ks: Sequence[float], *,
                method: str = "bem", thickness: bool = True, n_modes: int | None = None,
                transfer: str = "spline", aero_model=None, aero_options: dict | None = None,
                description: str = "", label: str = "", threads: int | None = None) -> TableBuild:
    """The :class:`TableBuild` of :func:`build_qtable` (same arguments; ``label`` names the
    wing in a sweep's messages, ``threads`` the assembly threads of whoever computes a row):
    grids checked, aerodynamic model built, modes transferred to its force points."""
    from solver_core import __version__

    mach = check_grid("mach", machs, minimum=1.0, strict_min=True, min_count=1)
    k = check_grid("reduced_frequency", ks, minimum=0.0, strict_min=False, min_count=2)
    if method not in METHODS:
        raise CouplingInputError(
            f"Q table build: method = {method!r}: must be one of {', '.join(METHODS)}")
    model = aero_model if aero_model is not None else make_aero_model(
        wing, method, thickness, **dict(aero_options or {}))
    modes = modes_at_points(modal_model, np.asarray(model.points), transfer=transfer,
                            n_modes=n_modes)
    n = modes.deflection.shape[1]
    b_ref = 0.5 * float(wing.reference_chord)
    job = MachRowJob(model, modes, tuple(float(x) for x in k), b_ref, label=label,
                     threads=threads)
    fields = dict(
        modal_mass=np.asarray(modal_model.modal_mass)[:n, :n],
        modal_stiffness=np.asarray(modal_model.modal_stiffness)[:n, :n],
        modal_damping=np.zeros((n, n)), semichord_ref=b_ref,
        natural_frequencies_hz=np.asarray(modal_model.frequencies_hz)[:n],
        method=model.method if aero_model is not None else method,
        thickness=bool(model.thickness), wing_hash=str(wing.content_hash),
        code_version=__version__, description=description,
        metadata={"transfer": transfer, "n_aero_points": int(np.asarray(model.points).shape[0]),
                  "aero_options": {str(a): v for a, v in (aero_options or {}).items()},
                  "bem_formulation": getattr(model, "formulation", None),
                  **({"formulation_options": model.formulation_options}
                     if hasattr(model, "formulation_options") else {}),
                  "structure_source": str(getattr(modal_model, "source", ""))})
    return TableBuild(job, mach, k, fields)


def build_qtable(wing, modal_model, machs: Sequence[float], ks: Sequence[float], *,
                 method: str = "bem", thickness: bool = True, n_modes: int | None = None,
                 progress: Progress | None = None, transfer: str = "spline",
                 aero_model=None, aero_options: dict | None = None, description: str = ""):
    """Q_hh over ``machs`` × ``ks`` for the first ``n_modes`` modes; returns a QTable.

    ``wing``: the wing definition (reference chord, content hash, aero mesh);
    ``modal_model``: a :class:`~solver_core.structure.ModalModel` (node_xyz,
    displacement, modal_mass, modal_stiffness, frequencies_hz, sample);
    ``machs`` strictly increasing, > 1; ``ks`` strictly increasing, ≥ 0, at least two;
    ``aero_model``: an already built AeroModel (then ``method`` only labels the table).
    Q has shape (n_mach, n_k, n, n), m² per unit modal coordinate². The Mach rows are
    computed here one after the other (on a Dask cluster: :mod:`.table_sweep`); the direct
    BEM assembles all k of one Mach number in one pass, other models go k by k.
    """
    start = time.perf_counter()
    plan = plan_qtable(wing, modal_model, machs, ks, method=method, thickness=thickness,
                       n_modes=n_modes, transfer=transfer, aero_model=aero_model,
                       aero_options=aero_options, description=description)
    return plan.table(plan.serial_rows(progress, start))


def piston_modal_Q0_Q1(wing, modal_model, mach: float, *, thickness: bool = True,
                       n_modes: int | None = None, transfer: str = "spline",
                       **piston_options) -> tuple[np.ndarray, np.ndarray]:
    """Piston theory's exact split Q_hh(k) = Q0 + ik·Q1 in modal coordinates, (n, n) each,
    with b = c_ref/2 (the table's convention) — the analytic input of flutter-solver checks.
    ``piston_options`` go to :class:`~solver_core.aero.piston.PistonAeroModel` (order 3
    by default, as in :func:`make_aero_model`)."""
    model = make_aero_model(wing, "piston", thickness, **piston_options)
    modes = modes_at_points(modal_model, model.points, transfer=transfer, n_modes=n_modes)
    return model.Q0_Q1(mach, 0.5 * float(wing.reference_chord), modes.deflection,
                       modes.slope_x)
