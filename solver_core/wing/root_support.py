"""Root support of a cantilever wing: which part of the root chord (y = 0) is clamped.

Two kinds (docs/WING_SCHEMA.md, ``root_condition``):

- ``clamped``: the whole root chord is fixed in every degree of freedom — the cantilever
  of the flutter tests and the default.
- ``clamped_patches``: only the listed intervals of the root chord, given as chord
  fractions ξ = (x − x_le)/c_root in [0, 1], are fixed in every degree of freedom; the
  rest of the root edge is free. This is how a support at a few points (the HA145
  Nastran decks fix two root grids) is stated as a well-posed plate problem: a clamped
  patch of finite width is a proper boundary condition whose solution converges under
  mesh refinement, while a clamped point in a plate does not (its frequencies keep
  falling as the mesh is refined, the point's influence shrinking with the elements).

Patches are held sorted by their start, so the order in which a file lists them does
not matter; they must not overlap or touch (touching patches are one patch).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.wing.errors import require
from solver_core.wing.fields import real_number

__all__ = ["RootSupport", "ROOT_SUPPORT_KINDS", "validated_patches"]

#: Kinds of root support a definition may state.
ROOT_SUPPORT_KINDS = ("clamped", "clamped_patches")


def _fraction(field: str, value) -> float:
    number, why = real_number(value)
    require(why is None, field, value, why or "")
    return number


def validated_patches(patches, field: str = "root_condition.patches"
                      ) -> tuple[tuple[float, float], ...]:
    """Check and sort clamped intervals of the root chord.

    ``patches``: a sequence of [start, end] chord fractions with 0 <= start < end <= 1,
    pairwise disjoint (not even touching). Returns them as a tuple of (start, end) floats
    sorted by start. Raises :class:`~solver_core.wing.errors.WingError` naming
    ``field[i]`` and the offending value otherwise.
    """
    require(isinstance(patches, (list, tuple)), field, patches,
            "must be a list of [start, end] chord-fraction intervals")
    require(len(patches) > 0, field, patches,
            "must list at least one [start, end] interval (use kind: clamped to fix "
            "the whole root chord)")
    checked = []
    for i, patch in enumerate(patches):
        name = f"{field}[{i}]"
        require(isinstance(patch, (list, tuple)) and len(patch) == 2, name, patch,
                "must be a pair [start, end] of chord fractions")
        start, end = (_fraction(name, v) for v in patch)
        require(0.0 <= start <= 1.0 and 0.0 <= end <= 1.0, name, list(patch),
                "both ends must be chord fractions in [0, 1]")
        require(start < end, name, list(patch),
                "empty interval: start must be < end")
        checked.append((start, end, i))
    checked.sort()
    for (a0, b0, i0), (a1, b1, i1) in zip(checked[:-1], checked[1:]):
        first, second = sorted((i0, i1))
        require(a1 > b0, f"{field}[{second}]", list(patches[second]),
                f"overlaps or touches {field}[{first}] = "
                f"[{', '.join(str(v) for v in patches[first])}] (join touching patches "
                "into one)")
    return tuple((a, b) for a, b, _ in checked)


@dataclass(frozen=True)
class RootSupport:
    """How the root chord is supported: ``kind`` and, for ``clamped_patches``, the clamped
    intervals of the root chord as chord fractions ((start, end), ...), sorted."""

    kind: str = "clamped"
    patches: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        require(self.kind in ROOT_SUPPORT_KINDS, "root_condition.kind", self.kind,
                f"must be one of {', '.join(ROOT_SUPPORT_KINDS)}")
        if self.kind == "clamped":
            require(len(self.patches) == 0, "root_condition.patches", list(self.patches),
                    "only for kind: clamped_patches (kind clamped fixes the whole root chord)")
        else:
            object.__setattr__(self, "patches", validated_patches(
                [list(p) if isinstance(p, tuple) else p for p in self.patches]))

    @property
    def clamped_intervals(self) -> tuple[tuple[float, float], ...]:
        """Clamped parts of the root chord as chord-fraction intervals; (0, 1) for clamped."""
        return ((0.0, 1.0),) if self.kind == "clamped" else self.patches

    @property
    def patch_ends(self) -> tuple[float, ...]:
        """Patch ends strictly inside (0, 1), sorted: chord fractions that a structural
        mesh makes grid lines, so each patch is a whole number of element edges."""
        ends = {v for patch in self.clamped_intervals for v in patch if 0.0 < v < 1.0}
        return tuple(sorted(ends))

    def is_clamped(self, chord_fraction, tolerance: float = 1e-9):
        """True where the root chord fraction(s) lie in a clamped interval (ends included,
        within ``tolerance``)."""
        xi = np.asarray(chord_fraction, dtype=float)
        inside = np.zeros(xi.shape, dtype=bool)
        for start, end in self.clamped_intervals:
            inside |= (xi >= start - tolerance) & (xi <= end + tolerance)
        return inside

    def canonical(self, num) -> object:
        """Hashable description for ``WingDefinition.canonical_content`` (``num`` formats
        a float). "clamped" stays the plain string it always was."""
        if self.kind == "clamped":
            return "clamped"
        return {"kind": self.kind, "patches": [[num(a), num(b)] for a, b in self.patches]}

    def __str__(self) -> str:
        if self.kind == "clamped":
            return "clamped"
        return "clamped_patches " + ", ".join(f"[{a:g}, {b:g}]" for a, b in self.patches)
