"""The paper's flutter cases (section 5.2, Tables 4 and 5) run through the whole chain.

wing file → plate model → modes → Q table (BEM or piston theory, with or without the
thickness factor) → interpolator → K method (the paper's, eq. 33) and p-k → flutter speed
(m/s true airspeed) and frequency (Hz), set beside the paper's printed rows.

Conditions are the paper's: Table 5, the 15° swept wing, M = 1.3 aluminium at
0.00049 slug/ft³ and M = 3.0 magnesium at 0.00093 slug/ft³; Table 4, the 45° delta,
magnesium, M = 1.3 at 0.00066 slug/ft³ and M = 3.0 at 0.00072 slug/ft³.

The paper tuned its structural models ("weight and second natural frequency set to the
experimental values"); the experimental frequencies are not printed there, so the modes
here are the plate model of the wing file, as they are (docs/PAPER_TABLES.md).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from solver_core.errors import InputError
from solver_core.units import FOOT, SLUG_PER_FT3

__all__ = ["PaperCase", "AeroVariant", "CaseResult", "PAPER_CASES", "VARIANTS", "SOLVERS",
           "DEFAULT_VARIANTS", "WINGS_DIR", "DECKS_DIR", "STRUCTURES", "case_k_list", "case_mach_list",
           "case_speed_range", "run_paper_tables",
           "PaperTablesInputError", "FreeStreamThicknessBem"]

#: Bundled wing files (config/wings/ of the source tree).
WINGS_DIR = Path(__file__).resolve().parents[2] / "config" / "wings"
#: The 15° swept wing's Nastran decks (HA145, lbf-in-s; README there).
DECKS_DIR = Path("/work/shared/benchmarks/ha145_15deg_swept_wing")
SOLVERS = ("k", "pk")
#: "plate": modes of the wing file's plate model; "deck": modes of the case's Nastran deck.
STRUCTURES = ("plate", "deck")


class PaperTablesInputError(InputError):
    """Unknown case, variant or solver name, or a bad grid option."""


@dataclass(frozen=True)
class PaperCase:
    """One column pair of Table 4 or 5. ``rows``: (source, V_f ft/s, f_f Hz) as printed."""

    key: str
    table: str
    title: str
    wing_file: str
    mach: float
    density_slug_ft3: float
    present_work: tuple[float, float]
    rows: tuple[tuple[str, float | None, float | None], ...]
    deck_file: str | None = None

    @property
    def density(self) -> float:
        """Air density, kg/m³."""
        return self.density_slug_ft3 * SLUG_PER_FT3

    @property
    def present_speed(self) -> float:
        """The paper's "present work" flutter speed, m/s."""
        return self.present_work[0] * FOOT

    def paper_reduced_frequency(self, semichord_ref: float) -> float:
        """k_f = ω_f b / V_f of the paper's "present work" row (b in m)."""
        v, f = self.present_work
        return 2.0 * math.pi * f * semichord_ref / (v * FOOT)


_EXP = "Experiment (Tuovila & McCarty 1955)"
PAPER_CASES: tuple[PaperCase, ...] = (
    PaperCase("swept_m13", "5", "15° swept, aluminium, M = 1.3", "ha145_aluminium.yaml", 1.3,
              0.00049, (1418.0, 135.0),
              ((_EXP, 1280.0, 102.0), ("Rodden et al. (1962)", 1397.0, 124.0),
               ("Rodden (1991)", 1547.0, 127.0), ("Liu et al. (1997)", 1397.0, 119.0),
               ("Present work (paper)", 1418.0, 135.0)), "ha145_structure_aluminium.bdf"),
    PaperCase("swept_m30", "5", "15° swept, magnesium, M = 3.0", "ha145_magnesium.yaml", 3.0,
              0.00093, (1863.0, 145.0),
              ((_EXP, 2030.0, 146.0), ("Rodden et al. (1962)", 1913.0, 149.0),
               ("Rodden (1991)", 2170.0, 148.0), ("Liu et al. (1997)", 1805.0, 147.0),
               ("Present work (paper)", 1863.0, 145.0)), "ha145_structure_magnesium.bdf"),
    PaperCase("delta_m13", "4", "45° delta, magnesium, M = 1.3", "delta45_magnesium.yaml", 1.3,
              0.00066, (1163.0, 159.0),
              ((_EXP, 1280.0, 150.0), ("Present work (paper)", 1163.0, 159.0),
               ("Piston theory, no thickness (paper)", 1427.0, 155.0),
               ("Piston theory, thickness (paper)", 1179.0, 166.0))),
    PaperCase("delta_m30", "4", "45° delta, magnesium, M = 3.0", "delta45_magnesium.yaml", 3.0,
              0.00072, (2178.0, 146.0),
              ((_EXP, 2030.0, 159.0), ("Present work (paper)", 2178.0, 146.0),
               ("Piston theory, no thickness (paper)", None, None),
               ("Piston theory, thickness (paper)", None, None))),
)


@dataclass(frozen=True)
class AeroVariant:
    """An aerodynamic model choice: ``method`` "bem"|"piston", ``thickness``, model options."""

    key: str
    label: str
    method: str
    thickness: bool
    options: dict = field(default_factory=dict)
    free_stream_thickness: bool = False
    #: the direct BEM on the closed surface (solver_core.aero.bem.direct) instead of the
    #: mean-plane source BEM; slow (≈ 10 s per (M, k) at 12 × 16), so not run by default
    direct: bool = False


VARIANTS: tuple[AeroVariant, ...] = (
    AeroVariant("bem_thick", "BEM + thickness (eq. 23, M_n = M cos Λ)", "bem", True),
    AeroVariant("bem_thick_fs", "BEM + thickness (eq. 23 at free-stream M)", "bem", True,
                free_stream_thickness=True),
    AeroVariant("bem", "BEM, no thickness", "bem", False),
    AeroVariant("dbem_thick", "Direct BEM (closed surface) + eq. 23 at M_n", "bem", True,
                direct=True),
    AeroVariant("dbem", "Direct BEM (closed surface), no eq. 23 factor", "bem", False,
                direct=True),
    AeroVariant("piston1", "Piston 1st order, no thickness", "piston", False, {"order": 1}),
    AeroVariant("piston1_thick", "Piston 1st order + thickness (C2 = (γ+1)/4)", "piston", True,
                {"order": 1}),
    AeroVariant("piston3_thick", "Piston 3rd order + thickness", "piston", True, {"order": 3}),
    AeroVariant("piston_vd_thick", "Piston Van Dyke C1, C2 + thickness", "piston", True,
                {"order": 1, "van_dyke": True}),
)


#: Variants run when none are named: all but the slow direct-BEM ones.
DEFAULT_VARIANTS = tuple(v.key for v in VARIANTS if not v.direct)


def _bem_class(direct: bool = False):
    if direct:
        from solver_core.aero.bem.direct.model import DirectBemAeroModel
        return DirectBemAeroModel
    from solver_core.aero.bem.model import BemAeroModel
    return BemAeroModel


class FreeStreamThicknessBem:
    """Factory of a BemAeroModel whose eq. 23 factor uses the free-stream Mach number.

    The paper's rule (normal Mach number, after eq. 23) has no meaning on a subsonic
    leading edge (45° delta at M = 1.3: M cos Λ = 0.92), where the paper still reports a
    thickness result; this variant shows what the streamwise-Mach bracket gives there.
    """

    def __new__(cls, wing, **options):
        from solver_core.aero.thickness import thickness_coefficient

        base = _bem_class()

        class _Model(base):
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


def case_k_list(case: PaperCase, semichord_ref: float, n_k: int = 9,
                span: float = 2.5):
    """Reduced frequencies 0 … span·k_f (k_f from the paper's row), ``n_k`` evenly spaced."""
    import numpy as np

    if n_k < 4:
        raise PaperTablesInputError(f"paper tables: n_k = {n_k}: need at least 4")
    return np.linspace(0.0, span * case.paper_reduced_frequency(semichord_ref), int(n_k))


def case_mach_list(case: PaperCase, n_mach: int = 3, step: float = 0.05) -> list[float]:
    """``n_mach`` (1 or 3) Mach numbers centred on the case's: the interpolator never
    extrapolates, and with one Mach the table is used at exactly that Mach."""
    if n_mach == 1:
        return [case.mach]
    if n_mach == 3:
        return [case.mach - step, case.mach, case.mach + step]
    raise PaperTablesInputError(f"paper tables: n_mach = {n_mach}: must be 1 or 3")


def case_speed_range(case: PaperCase) -> tuple[float, float]:
    """Searched speeds (m/s): 0.4 to 2.5 times the paper's flutter speed."""
    return 0.4 * case.present_speed, 2.5 * case.present_speed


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
    mesh = {} if aero_mesh is None else {"n_chord": aero_mesh[0], "n_span": aero_mesh[1]}
    if variant.method == "bem":
        make = FreeStreamThicknessBem if variant.free_stream_thickness else _bem_class(
            variant.direct)
        return make(wing, thickness=variant.thickness, **mesh, **variant.options)
    from solver_core.aero.piston import PistonAeroModel
    return PistonAeroModel(wing, thickness=variant.thickness, **mesh, **variant.options)


def run_paper_tables(cases: Sequence[str] | None = None, variants: Sequence[str] | None = None,
                     solvers: Sequence[str] = SOLVERS, *, n_modes: int = 6,
                     structural_mesh: tuple[int, int] | None = None,
                     aero_mesh: tuple[int, int] | None = None, n_k: int = 9, n_mach: int = 3,
                     structure: str = "plate", wings_dir: Path = WINGS_DIR,
                     decks_dir: Path = DECKS_DIR,
                     log: Callable[[str], None] | None = None) -> list[CaseResult]:
    """Flutter of every selected (case, variant) by every selected solver ("k", "pk").

    ``cases``/``variants``: keys of :data:`PAPER_CASES`/:data:`VARIANTS` (None: all cases,
    :data:`DEFAULT_VARIANTS`); the direct-BEM variants always use one Mach number;
    ``structural_mesh``/``aero_mesh``: (n_chord, n_span) overrides of the wing files';
    ``n_k`` reduced frequencies over 0 … 2.5 k_f, ``n_mach`` 1 or 3 Mach numbers per table;
    ``structure`` "plate" (the wing file's plate model) or "deck" (the case's Nastran deck,
    splined to the aerodynamic points; cases without a deck give ``error`` results).
    A model that refuses the case (an InputError, e.g. the eq. 23 bracket on a subsonic
    leading edge) gives results with ``error`` set instead of numbers.
    """
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.flutter import find_flutter
    from solver_core.structure import build_plate_model, load_bdf, solve_modes
    from solver_core.tables import QTableInterpolator
    from solver_core.wing import load_wing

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
                table = build_qtable(wing, modal, [case.mach] if variant.direct else machs, ks,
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
