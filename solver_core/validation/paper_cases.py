"""The paper's flutter cases (section 5.2, Tables 4 and 5), the aerodynamic variants run on
them, and the grids chosen for each case (the run itself: :mod:`.paper_run`).

Conditions are the paper's: Table 5, the 15° swept wing, M = 1.3 aluminium at
0.00049 slug/ft³ and M = 3.0 magnesium at 0.00093 slug/ft³; Table 4, the 45° delta,
magnesium, M = 1.3 at 0.00066 slug/ft³ and M = 3.0 at 0.00072 slug/ft³.

The paper tuned its structural models ("weight and second natural frequency set to the
experimental values"); the experimental frequencies are not printed there, so the modes
here are the plate model of the wing file, as they are (docs/PAPER_TABLES.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from solver_core.errors import InputError
from solver_core.units import FOOT, SLUG_PER_FT3

__all__ = ["PaperCase", "AeroVariant", "PAPER_CASES", "VARIANTS", "SOLVERS", "DEFAULT_VARIANTS",
           "wings_dir", "decks_dir", "STRUCTURES", "case_k_list", "case_mach_list",
           "case_speed_range", "PaperTablesInputError"]

def wings_dir() -> Path:
    """The bundled wing files (``config/wings/``, shipped with the package)."""
    from solver_core.resources import config_path

    return config_path("wings")


def decks_dir() -> Path:
    """The 15° swept wing's Nastran decks (HA145, lbf-in-s; README there), shipped with the
    package in ``data/nastran/ha145_15deg_swept_wing/``."""
    from solver_core.resources import data_path

    return data_path("nastran", "ha145_15deg_swept_wing")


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
    #: with method "bem", the formulation (solver_core.aero.registry): "direct", the closed
    #: surface (the paper's method), or "mean-plane", the source BEM kept as an
    #: independent check; None for the others
    formulation: str | None = None


VARIANTS: tuple[AeroVariant, ...] = (
    AeroVariant("bem_thick", "BEM + thickness (eq. 23, M_n = M cos Λ)", "bem", True,
                formulation="direct"),
    AeroVariant("bem_thick_fs", "BEM + thickness (eq. 23 at free-stream M)", "bem", True,
                free_stream_thickness=True, formulation="direct"),
    AeroVariant("bem", "BEM, no eq. 23 factor", "bem", False, formulation="direct"),
    AeroVariant("mp_thick", "Mean-plane BEM (check) + thickness (eq. 23 at M_n)", "bem", True,
                formulation="mean-plane"),
    AeroVariant("mp_thick_fs", "Mean-plane BEM (check) + thickness (eq. 23 at M)", "bem", True,
                free_stream_thickness=True, formulation="mean-plane"),
    AeroVariant("mp", "Mean-plane BEM (check), no thickness", "bem", False,
                formulation="mean-plane"),
    AeroVariant("piston1", "Piston 1st order, no thickness", "piston", False, {"order": 1}),
    AeroVariant("piston1_thick", "Piston 1st order + thickness (C2 = (γ+1)/4)", "piston", True,
                {"order": 1}),
    AeroVariant("piston3_thick", "Piston 3rd order + thickness", "piston", True, {"order": 3}),
    AeroVariant("piston_vd_thick", "Piston Van Dyke C1, C2 + thickness", "piston", True,
                {"order": 1, "van_dyke": True}),
)


#: Variants run when none are named: all.
DEFAULT_VARIANTS = tuple(v.key for v in VARIANTS)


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
