"""The mean-plane source BEM (docs/BEM.md): the independent check of the direct BEM.

Collocation on the mean plane z = 0 of the thin wing, where the doublet kernel vanishes:
the symmetric (thickness) part is a direct evaluation, the antisymmetric (motion) part a
block lower-triangular solve for the wing's potential jump and the upwash on the
diaphragms beside a streamwise tip and ahead of a subsonic leading edge. Eqs. 9–13, 19,
23–28, 31 of the paper, on the same planform grid and force points as the direct BEM.
"""
from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel, MeanPlaneBemInputError

__all__ = ["MeanPlaneBemAeroModel", "MeanPlaneBemInputError"]
