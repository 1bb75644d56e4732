"""The paper's DIRECT boundary-element method (eqs. 7–19, 23–28, 31) on the closed surface.

Upper and lower surfaces of the real thickness distribution (plus the tip face), nodal
unknowns Φ, source integrals P1 (eq. 13) and hypersingular doublet integrals P2 (eq. 14,
Hadamard finite part) with the exact frequency-domain kernels (eqs. 10–11), A Φ = B Ψ'
(eq. 18) with E = ½, solved block lower-triangular in downstream order. docs/DIRECT_BEM.md
has the formulation and the derivation of each sign. The mean-plane source method of
:mod:`solver_core.aero.bem.mean_plane` is kept beside it as an independent check.
"""
from solver_core.aero.bem.direct.errors import DirectBemInputError
from solver_core.aero.bem.direct.formulation import DirectBemFormulation
from solver_core.aero.bem.direct.model import DirectBemAeroModel

__all__ = ["DirectBemAeroModel", "DirectBemInputError", "DirectBemFormulation"]
