"""Supersonic boundary-element method (the paper's section 3).

- :mod:`.direct`: the paper's direct BEM on the wing's closed surface (the product;
  ``method="bem"``), :class:`DirectBemAeroModel`;
- :mod:`.mean_plane`: the mean-plane source BEM, the independent check,
  :class:`MeanPlaneBemAeroModel`;
- :mod:`.common`: kernels, linear solver, operator cache, planform grid and force matrices
  both stand on;
- :mod:`.reference`: adaptive reference integrators for the tests and the error study.

``direct``, ``mean_plane`` and ``reference`` each import only ``common`` (and the rest of
solver_core), never one another (test/test_layout.py).
"""
from solver_core.aero.bem.common.planform import BemMeshError
from solver_core.aero.bem.direct import DirectBemAeroModel, DirectBemInputError
from solver_core.aero.bem.mean_plane import MeanPlaneBemAeroModel, MeanPlaneBemInputError

__all__ = ["DirectBemAeroModel", "DirectBemInputError", "MeanPlaneBemAeroModel",
           "MeanPlaneBemInputError", "BemMeshError"]
