"""The paper's flutter cases run through the whole chain (docs/PAPER_TABLES.md).

wing file → plate model (or Nastran deck) → modes → Q table (BEM or piston theory, with or
without the thickness factor) → interpolator → K method (the paper's, eq. 33) and p-k →
flutter speed (m/s true airspeed) and frequency (Hz), to set beside the paper's rows.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from solver_core.aero.registry import model_class
from solver_core.errors import InputError
from solver_core.units import FOOT
from solver_core.validation.paper_cases import (DEFAULT_VARIANTS, PAPER_CASES, SOLVERS,
                                                STRUCTURES, VARIANTS, AeroVariant,
                                                PaperTablesInputError,
                                                case_k_list, case_mach_list, case_speed_range)
from solver_core.validation.paper_cases import decks_dir as default_decks_dir
from solver_core.validation.paper_cases import wings_dir as default_wings_dir

__all__ = ["CaseResult", "run_paper_tables", "free_stream_thickness_bem"]


def free_stream_thickness_bem(wing, *, formulation: str = "direct", **options):
    """A BEM (``formulation`` "direct" or "mean-plane", :mod:`solver_core.aero.registry`)
    whose eq. 23 factor uses the free-stream Mach number.

    The paper's rule (normal Mach number, after eq. 23) has no meaning on a subsonic
    leading edge (45° delta at M = 1.3: M cos Λ = 0.92), where the paper still reports a
    thickness result; this variant shows what the streamwise-Mach bracket gives there.
    It overrides the models' ``pressure_factor``; if that method changes, so must this.
    """
    from solver_core.aero.thickness import thickness_coefficient

    class _Model(model_class("bem", formulation)):
        def pressure_factor(self, mach):
            if not self.thickness:
                return None
            coef = thickness_coefficient(mach, sweep=0.0, gamma=self.gamma)
            slope = self.wing.half_thickness_slope_x
            return lambda x, y: 1.0 + coef * slope(x, y)

    return _Model(wing, **options)


@dataclass
class CaseResult:
    """One (case, variant, solver) flutter solution, SI; ``error`` set when refused."""

    case: str
    variant: str
    solver: str
    structure: str = "plate"
    flutter_speed: float | None = None
    flutter_frequency: float | None = None
    reduced_frequency: float | None = None
    critical_mode: int | None = None
    message: str = ""
    error: str | None = None
    table_seconds: float = 0.0

    @property
    def speed_ft_s(self) -> float | None:
        return None if self.flutter_speed is None else self.flutter_speed / FOOT

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["flutter_speed_ft_s"] = self.speed_ft_s
        return d


def _select(items, names, what):
    if names is None:
        return list(items)
    by_key = {item.key: item for item in items}
    unknown = [n for n in names if n not in by_key]
    if unknown:
        raise PaperTablesInputError(f"paper tables: {what} = {unknown[0]!r}: must be one of "
                                    f"{', '.join(by_key)}")
    return [by_key[n] for n in names]


def _aero_model(wing, variant: AeroVariant, aero_mesh):
    """The variant's model (its class from :mod:`solver_core.aero.registry`, the variant's
    own options: a piston variant says its order)."""
    mesh = {} if aero_mesh is None else {"n_chord": aero_mesh[0], "n_span": aero_mesh[1]}
    if variant.free_stream_thickness:
        return free_stream_thickness_bem(wing, formulation=variant.formulation,
                                         thickness=variant.thickness, **mesh, **variant.options)
    return model_class(variant.method, variant.formulation)(wing, thickness=variant.thickness,
                                                             **mesh, **variant.options)


def run_paper_tables(cases: Sequence[str] | None = None, variants: Sequence[str] | None = None,
                     solvers: Sequence[str] = SOLVERS, *, n_modes: int = 6,
                     structural_mesh: tuple[int, int] | None = None,
                     aero_mesh: tuple[int, int] | None = None, n_k: int = 9, n_mach: int = 3,
                     structure: str = "plate", wings_dir: Path | None = None,
                     decks_dir: Path | None = None,
                     log: Callable[[str], None] | None = None) -> list[CaseResult]:
    """Flutter of every selected (case, variant) by every selected solver ("k", "pk").

    ``cases``/``variants``: keys of :data:`PAPER_CASES`/:data:`VARIANTS` (None: all cases,
    :data:`DEFAULT_VARIANTS`); the (direct) BEM variants use one Mach number, the case's
    (≈ 5–13 s per table at 12 × 16; the interpolator is then used at exactly that Mach);
    ``structural_mesh``/``aero_mesh``: (n_chord, n_span) overrides of the wing files';
    ``n_k`` reduced frequencies over 0 … 2.5 k_f, ``n_mach`` 1 or 3 Mach numbers per table;
    ``structure`` "plate" (the wing file's plate model) or "deck" (the case's Nastran deck,
    splined to the aerodynamic points; cases without a deck give ``error`` results).
    ``wings_dir``/``decks_dir``: where the wing files and decks are (default: the shipped ones).
    A model that refuses the case (an InputError, e.g. the eq. 23 bracket on a subsonic
    leading edge) gives results with ``error`` set instead of numbers.
    """
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.flutter import find_flutter
    from solver_core.structure import build_plate_model, load_bdf, solve_modes
    from solver_core.structure.wing_model import check_cantilever_frequencies
    from solver_core.tables import QTableInterpolator
    from solver_core.wing import load_wing

    wings_dir = default_wings_dir() if wings_dir is None else wings_dir
    decks_dir = default_decks_dir() if decks_dir is None and structure == "deck" else decks_dir
    chosen_cases = _select(PAPER_CASES, cases, "case")
    chosen_variants = _select(VARIANTS, DEFAULT_VARIANTS if variants is None else variants,
                              "variant")
    bad = [s for s in solvers if s not in SOLVERS]
    if bad:
        raise PaperTablesInputError(f"paper tables: solver = {bad[0]!r}: must be 'k' or 'pk'")
    if structure not in STRUCTURES:
        raise PaperTablesInputError(f"paper tables: structure = {structure!r}: must be "
                                    f"'plate' or 'deck'")
    log = log or (lambda _msg: None)
    modal_cache: dict[str, tuple] = {}
    results: list[CaseResult] = []
    for case in chosen_cases:
        if structure == "deck" and case.deck_file is None:
            msg = f"no Nastran deck for the wing of case {case.key}"
            results += [CaseResult(case.key, v.key, s, structure, error=msg)
                        for v in chosen_variants for s in solvers]
            continue
        source = case.wing_file if structure == "plate" else case.deck_file
        if source not in modal_cache:
            wing = load_wing(Path(wings_dir) / case.wing_file)
            if structure == "deck":
                deck = Path(decks_dir) / case.deck_file
                if not deck.is_file():
                    raise PaperTablesInputError(f"paper tables: deck = {str(deck)!r}: no such file")
                plate = load_bdf(deck)
            else:
                mesh = {} if structural_mesh is None else dict(
                    n_chord=structural_mesh[0], n_span=structural_mesh[1])
                plate = build_plate_model(wing, **mesh)
            modal = solve_modes(plate, n_modes)
            if structure == "plate":
                check_cantilever_frequencies(modal, wing.source_path)
            modal_cache[source] = (wing, modal)
            log(f"{source}: modes (Hz) " + " ".join(f"{f:.1f}" for f in modal.frequencies_hz))
        wing, modal = modal_cache[source]
        b_ref = 0.5 * float(wing.reference_chord)
        ks = case_k_list(case, b_ref, n_k)
        machs = case_mach_list(case, n_mach)
        for variant in chosen_variants:
            start = time.perf_counter()
            try:
                model = _aero_model(wing, variant, aero_mesh)
                # a direct-BEM table at the case's Mach only (the slow one, ≈ 5–13 s each)
                one_mach = variant.formulation == "direct"
                table = build_qtable(wing, modal, [case.mach] if one_mach else machs, ks,
                                     method=variant.method,
                                     thickness=variant.thickness, n_modes=n_modes,
                                     aero_model=model)
            except InputError as exc:
                log(f"{case.key} {variant.key}: refused: {exc}")
                results += [CaseResult(case.key, variant.key, s, structure, error=str(exc))
                            for s in solvers]
                continue
            seconds = time.perf_counter() - start
            interp = QTableInterpolator(table)
            for solver in solvers:
                r = find_flutter(interp, case.mach, case.density, method=solver,
                                 speed_range=case_speed_range(case))
                results.append(CaseResult(
                    case.key, variant.key, solver, structure, r.flutter_speed, r.flutter_frequency,
                    r.reduced_frequency, r.critical_mode, r.message, table_seconds=seconds))
                log(f"{case.key} {variant.key} {solver} ({structure}): V_f = "
                    + (f"{r.flutter_speed / FOOT:.0f} ft/s, f_f = {r.flutter_frequency:.1f} Hz"
                       if r.flutter_speed is not None else f"none ({r.message})")
                    + f" [table {seconds:.1f} s]")
    return results
