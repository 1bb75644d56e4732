"""Aerodynamics: the supersonic boundary-element method (``aero.bem``: the paper's direct BEM
and the mean-plane check) and piston theory (``aero.piston``), behind the
:class:`~solver_core.aero.model.AeroModel` interface, with the map of the methods a table
can be built with (:mod:`solver_core.aero.registry`).

Only the interface and the map are imported here: the models (and their compiled kernels)
load when a model class is asked for.
"""
from solver_core.aero.model import AeroModel
from solver_core.aero.registry import (AERO_MODELS, BEM_FORMULATIONS, DEFAULT_BEM_FORMULATION,
                                       DEFAULT_METHOD, METHODS, AeroMethod, model_class)

__all__ = ["AeroModel", "AeroMethod", "AERO_MODELS", "METHODS", "BEM_FORMULATIONS",
           "DEFAULT_METHOD", "DEFAULT_BEM_FORMULATION", "model_class"]
