"""The formulation choices of the direct BEM: keyword options of :class:`DirectBemAeroModel`.

Each is a step of the derivation in docs/DIRECT_BEM.md that the code keeps switchable so
that its effect can be measured; the defaults are the derived or measured choice, and a
Q table records all of them (``metadata["formulation_options"]``).

- ``convective_coefficient`` c of the first-order Green term c·S·M·N_X·G·Φ in the doublet
  density (§2: the convective operator 2MS∂_X integrated by parts gives c = 2; it vanishes
  in steady flow, S = 0, and on elements with N_X = 0);
- ``conormal_term``: keep the implicit conormal part −(M²/β²) N_X Φ_X of the boundary
  condition Ψ' = ∂Φ/∂N' (§2: O(t·α) and dropped; keeping it made the steady 2-D moment
  about 1 % worse);
- ``span_collocation``: "midspan" (every span row but the root row collocated half an
  element inboard of its node line) or "node" (on the node lines, only the tip row offset)
  (§3: on the node lines the thin-wing lift errs like h·log(h/t));
- ``tip_edge_closure``: replace the two equations of each tip-edge node pair of nonzero
  thickness by their sum and Φ_upper = Φ_lower (§3: linear theory has no potential jump at a
  streamwise side edge; left to the collocated equations C_Lα came out +4.7 %);
- ``free_term`` E of eq. 9 at every collocation point: ½, the value at a smooth point of the
  surface, which every collocation point is by construction (§3, §5).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from solver_core.aero.bem.direct.errors import DirectBemInputError

__all__ = ["DirectBemFormulation", "DEFAULT_FORMULATION", "SPAN_COLLOCATIONS"]

#: Where the collocation points of a span row lie (:meth:`ClosedSurface.collocation`).
SPAN_COLLOCATIONS = ("midspan", "node")


@dataclass(frozen=True)
class DirectBemFormulation:
    """The direct BEM's formulation choices (module docstring); defaults are the paper's
    derivation as docs/DIRECT_BEM.md carries it out. Raises DirectBemInputError for a value
    outside its choices."""

    convective_coefficient: float = 2.0
    conormal_term: bool = False
    span_collocation: str = "midspan"
    tip_edge_closure: bool = True
    free_term: float = 0.5

    def __post_init__(self) -> None:
        c = self.convective_coefficient
        if isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c):
            raise DirectBemInputError(f"direct BEM: convective_coefficient = {c!r}: must be a "
                                      "finite number (the derived value is 2)")
        for name in ("conormal_term", "tip_edge_closure"):
            if not isinstance(getattr(self, name), bool):
                raise DirectBemInputError(f"direct BEM: {name} = {getattr(self, name)!r}: must be "
                                          "True or False")
        if self.span_collocation not in SPAN_COLLOCATIONS:
            raise DirectBemInputError(f"direct BEM: span_collocation = {self.span_collocation!r}: "
                                      f"must be one of {', '.join(SPAN_COLLOCATIONS)}")
        e = self.free_term
        if isinstance(e, bool) or not isinstance(e, (int, float)) or not 0.0 < e <= 1.0:
            raise DirectBemInputError(f"direct BEM: free_term = {e!r}: must be a number in (0, 1] "
                                      "(½ at a smooth point of the surface)")

    def as_metadata(self) -> dict:
        """The choices as a JSON-able dict (what a Q table records)."""
        return {name: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
                for name, v in asdict(self).items()}


#: The defaults: what DirectBemAeroModel uses unless told otherwise.
DEFAULT_FORMULATION = DirectBemFormulation()
