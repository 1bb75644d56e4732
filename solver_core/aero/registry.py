"""The aerodynamic methods of the project, in one map.

A Q table's ``method`` is "bem" or "piston" (and "nastran" for a table imported from an
OUTPUT4 file, which no model here builds); the BEM comes in two formulations, "direct"
(the paper's closed-surface method, the default) and "mean-plane" (the independent check).
Every place that offers the choice — the CLI's ``--method``/``--aero`` and
``--bem-formulation``, the table builder, the Q table schema, the precompute node's
parameters, the paper run — reads it from :data:`AERO_MODELS`, so a new method is one more
entry here (with its model class, an :class:`solver_core.aero.model.AeroModel`).

The model classes are imported when first asked for: this module is read by the CLI's
argument parser and the table schema, which should not load the BEM kernels.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

__all__ = ["AeroMethod", "AERO_MODELS", "METHODS", "BEM_FORMULATIONS", "TABLE_METHODS",
           "DEFAULT_METHOD", "DEFAULT_BEM_FORMULATION", "model_class"]


def _direct_bem():
    from solver_core.aero.bem.direct import DirectBemAeroModel
    return DirectBemAeroModel


def _mean_plane_bem():
    from solver_core.aero.bem.mean_plane import MeanPlaneBemAeroModel
    return MeanPlaneBemAeroModel


def _piston():
    from solver_core.aero.piston import PistonAeroModel
    return PistonAeroModel


@dataclass(frozen=True)
class AeroMethod:
    """One aerodynamic model: the table's ``method``, the BEM ``formulation`` (None for
    others), what it is, its class (imported on :meth:`model_class`) and the options a Q
    table is built with unless the caller gives others (``table_defaults``)."""

    method: str
    formulation: str | None
    summary: str
    load: Callable[[], type]
    table_defaults: dict = field(default_factory=dict)

    def model_class(self) -> type:
        """The AeroModel class (its module imported now)."""
        return self.load()


#: (method, formulation) → the model. Piston tables are third order unless asked otherwise
#: (the paper's comparison rows; the class's own default, used by ``steady``/``aero``, is
#: first order).
AERO_MODELS: dict[tuple[str, str | None], AeroMethod] = {
    ("bem", "direct"): AeroMethod("bem", "direct", "the paper's direct BEM on the real upper "
                                  "and lower surfaces (eqs. 7-19, 23-28)", _direct_bem),
    ("bem", "mean-plane"): AeroMethod("bem", "mean-plane", "the mean-plane thin-wing source BEM "
                                      "(the independent check)", _mean_plane_bem),
    ("piston", None): AeroMethod("piston", None, "piston theory (first or third order, "
                                 "Ashley-Zartarian or Van Dyke coefficients)", _piston,
                                 {"order": 3}),
}

#: Methods a table can be built with, in the order the CLI offers them (the first the default).
METHODS: tuple[str, ...] = tuple(dict.fromkeys(m for m, _ in AERO_MODELS))
#: BEM formulations, the first the default.
BEM_FORMULATIONS: tuple[str, ...] = tuple(f for m, f in AERO_MODELS if m == "bem")
DEFAULT_METHOD = METHODS[0]
DEFAULT_BEM_FORMULATION = BEM_FORMULATIONS[0]
#: What a Q table's ``method`` may say: the methods above, or an imported Nastran table.
TABLE_METHODS: tuple[str, ...] = METHODS + ("nastran",)


def model_class(method: str, formulation: str | None = None) -> type:
    """The AeroModel class of ``method`` (for the BEM, of ``formulation``, default
    :data:`DEFAULT_BEM_FORMULATION`). KeyError for a combination not in the map: callers
    check the names against :data:`METHODS` and :data:`BEM_FORMULATIONS` first, with their
    own messages."""
    if method == "bem" and formulation is None:
        formulation = DEFAULT_BEM_FORMULATION
    return AERO_MODELS[method, formulation if method == "bem" else None].model_class()
