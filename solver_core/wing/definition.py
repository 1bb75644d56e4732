"""The wing definition record: planform, thickness, material, root condition, meshes.

Everything is SI (m, kg/m³, Pa, rad) and immutable. :func:`solver_core.wing.load_wing`
builds it from a YAML file (docs/WING_SCHEMA.md); code may build it directly.
"""
from __future__ import annotations

import hashlib
import json
import math
import numbers
from dataclasses import dataclass

import numpy as np

from solver_core.wing.errors import require
from solver_core.wing.planform import Planform
from solver_core.wing.ranges import definition_problem
from solver_core.wing.root_support import ROOT_SUPPORT_KINDS, RootSupport
from solver_core.wing.thickness import ThicknessDistribution

__all__ = ["Material", "StructuralMeshDensity", "AeroMeshDensity", "WingDefinition",
           "ROOT_CONDITIONS", "CLUSTERINGS", "MAX_DIVISIONS", "MAX_AERO_DIVISIONS",
           "is_division_count"]

#: Root boundary conditions a definition may state (:mod:`solver_core.wing.root_support`).
#: "clamped": every degree of freedom on the root chord (y = 0) fixed — the cantilever of
#: the flutter tests; "clamped_patches": only the intervals ``root_patches`` of the root
#: chord (chord fractions) fixed in every degree of freedom, the rest of the root free.
ROOT_CONDITIONS = ROOT_SUPPORT_KINDS
#: Point spacings of the aerodynamic mesh (see :func:`solver_core.wing.planform_grid`).
CLUSTERINGS = ("uniform", "cosine")
#: Significant digits kept when hashing, so that 2 in and 50.8 mm hash alike.
HASH_DIGITS = 12


def _finite(name: str, value) -> float:
    require(isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value), name, value, "must be a finite number")
    return float(value)


@dataclass(frozen=True)
class Material:
    """Isotropic elastic material: Young's modulus E (Pa), Poisson's ratio ν, density ρ (kg/m³)."""

    youngs_modulus: float
    poisson_ratio: float
    density: float

    def __post_init__(self) -> None:
        for name in ("youngs_modulus", "poisson_ratio", "density"):
            object.__setattr__(self, name, _finite(f"material.{name}", getattr(self, name)))
        require(self.youngs_modulus > 0.0, "material.youngs_modulus", self.youngs_modulus,
                "must be > 0")
        require(-1.0 < self.poisson_ratio < 0.5, "material.poisson_ratio", self.poisson_ratio,
                "must be in (-1, 0.5)")
        require(self.density > 0.0, "material.density", self.density, "must be > 0")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2(1 + ν)) (Pa)."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


def is_division_count(value, high: int) -> bool:
    """True for a mesh division count: an integer (not a bool) in [1, ``high``]."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) \
        and 1 <= value <= high


def _count(name: str, value, high: int) -> int:
    require(is_division_count(value, high), name, value, f"must be an integer in [1, {high}]")
    return int(value)


#: Upper bound on structural mesh divisions per direction (guards against a typo like 4000);
#: what a mesh costs is checked against the memory by solver_core.resource_estimate.
MAX_DIVISIONS = 1000
#: Upper bound on aerodynamic mesh divisions per direction: the BEM's (its dense matrices
#: grow as the square of the node count; solver_core.resource_estimate checks the memory).
MAX_AERO_DIVISIONS = 400


@dataclass(frozen=True)
class StructuralMeshDensity:
    """Plate-element divisions: ``n_chord`` chordwise × ``n_span`` spanwise."""

    n_chord: int
    n_span: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_chord", _count("structural_mesh.n_chord", self.n_chord,
                                                   MAX_DIVISIONS))
        object.__setattr__(self, "n_span", _count("structural_mesh.n_span", self.n_span,
                                                  MAX_DIVISIONS))


@dataclass(frozen=True)
class AeroMeshDensity:
    """Aerodynamic mesh divisions and spacing.

    ``clustering`` is the chordwise spacing within each segment between chord breaks and
    ``span_clustering`` the spanwise one, each ``"uniform"`` or ``"cosine"``.
    """

    n_chord: int
    n_span: int
    clustering: str = "uniform"
    span_clustering: str = "uniform"

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_chord", _count("aero_mesh.n_chord", self.n_chord,
                                                   MAX_AERO_DIVISIONS))
        object.__setattr__(self, "n_span", _count("aero_mesh.n_span", self.n_span,
                                                  MAX_AERO_DIVISIONS))
        for name in ("clustering", "span_clustering"):
            require(getattr(self, name) in CLUSTERINGS, f"aero_mesh.{name}",
                    getattr(self, name), f"must be one of {', '.join(CLUSTERINGS)}")


@dataclass(frozen=True)
class WingDefinition:
    """A complete wing: geometry, thickness, material, root condition and mesh densities (SI).

    ``reference_chord`` (m) is the chord of coefficients and of k = ω·(c_ref/2)/V;
    ``source_path`` is the file it came from ("<dict>" when built in code).
    ``root_condition`` is the kind of root support (:data:`ROOT_CONDITIONS`) and
    ``root_patches`` its clamped root-chord intervals ((start, end) chord fractions,
    sorted) when the kind is "clamped_patches", () otherwise; :attr:`root_support`
    gives both as one :class:`~solver_core.wing.root_support.RootSupport`.
    """

    name: str
    planform: Planform
    thickness: ThicknessDistribution
    material: Material
    root_condition: str
    structural_mesh: StructuralMeshDensity
    aero_mesh: AeroMeshDensity
    reference_chord: float
    source_path: str = "<dict>"
    root_patches: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        require(isinstance(self.name, str) and self.name.strip() != "", "name", self.name,
                "must be a non-empty string")
        for name, kind in (("planform", Planform), ("thickness", ThicknessDistribution),
                           ("material", Material), ("structural_mesh", StructuralMeshDensity),
                           ("aero_mesh", AeroMeshDensity)):
            value = getattr(self, name)
            require(isinstance(value, kind), name, type(value).__name__,
                    f"must be a {kind.__name__}")
        require(self.root_condition in ROOT_CONDITIONS, "root_condition", self.root_condition,
                f"must be one of {', '.join(ROOT_CONDITIONS)}")
        support = RootSupport(self.root_condition, tuple(self.root_patches))
        object.__setattr__(self, "root_patches", support.patches)
        ref = _finite("reference_chord", self.reference_chord)
        require(ref > 0.0, "reference_chord", ref, "must be > 0")
        object.__setattr__(self, "reference_chord", ref)
        # the documented ranges of real wings (solver_core.wing.ranges), in SI
        problem = definition_problem(self.planform, self.thickness, self.material, ref)
        if problem is not None:
            field, value, why = problem
            require(False, field, value, f"{why} (SI)")

    @property
    def root_support(self) -> RootSupport:
        """The root support (kind and clamped root-chord intervals) as one record."""
        return RootSupport(self.root_condition, self.root_patches)

    # --- thickness on the planform -------------------------------------------------------
    def _profile(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        x, y = np.broadcast_arrays(x, y)
        d = x - self.planform.leading_edge_x(y)
        c = self.planform.chord(y)
        inside = self.planform.contains(x, y)
        t, slope = self.thickness.profile(np.clip(d, 0.0, np.maximum(c, 0.0)), np.maximum(c, 0.0))
        return np.where(inside, t, 0.0), np.where(inside, slope, 0.0)

    def thickness_at(self, x, y) -> np.ndarray:
        """Local full thickness t(x, y) (m); 0 outside the planform. x, y in m, broadcast."""
        return self._profile(x, y)[0]

    def thickness_slope_x(self, x, y) -> np.ndarray:
        """Streamwise thickness slope ∂t/∂x (m/m) at fixed y; 0 outside the planform."""
        return self._profile(x, y)[1]

    def half_thickness_slope_x(self, x, y) -> np.ndarray:
        """dz_t/dx of the upper surface z_t = t/2 (the slope of eqs. 20–23), m/m."""
        return 0.5 * self._profile(x, y)[1]

    @property
    def chord_breaks(self) -> tuple[float, ...]:
        """Chord fractions of the thickness kinks at the root chord, for meshing.

        For bevels given as chord fractions (and the ratio kinds) the kinks lie on these
        fractions at every span station. An absolute bevel width ends on a line parallel
        to its edge, which on a tapered wing is a constant fraction only approximately;
        the value here is its root-chord fraction.
        """
        return self.thickness.chord_breaks(self.planform.root_chord)

    def chord_breaks_at(self, y) -> np.ndarray:
        """Chord fractions of the thickness kinks at span stations y (m): (n, n_breaks).

        Column k is the kink that is ``chord_breaks[k]`` at the root; NaN where it does
        not exist (see :meth:`ThicknessDistribution.kink_fractions`). Pass this method
        as ``chord_breaks`` to :func:`solver_core.wing.planform_grid` to have grid lines
        follow kinks that are not at constant chord fractions (absolute bevel widths).
        """
        return self.thickness.kink_fractions(self.planform.chord(y), self.planform.root_chord)

    # --- identity --------------------------------------------------------------------------
    def canonical_content(self) -> dict:
        """The SI content that defines the results (everything but name and source path)."""
        def num(v: float) -> str:
            return format(float(v), f".{HASH_DIGITS}g")

        p, m = self.planform, self.material
        return {
            "planform": {k: num(getattr(p, k)) for k in
                         ("root_chord", "tip_chord", "semispan", "leading_edge_sweep")},
            "thickness": {"kind": self.thickness.kind,
                          "max_thickness": num(self.thickness.max_thickness),
                          **{k: num(v) for k, v in sorted(self.thickness.parameters.items())}},
            "material": {k: num(getattr(m, k)) for k in
                         ("youngs_modulus", "poisson_ratio", "density")},
            "root_condition": self.root_support.canonical(num),
            "structural_mesh": [self.structural_mesh.n_chord, self.structural_mesh.n_span],
            "aero_mesh": [self.aero_mesh.n_chord, self.aero_mesh.n_span,
                          self.aero_mesh.clustering, self.aero_mesh.span_clustering],
            "reference_chord": num(self.reference_chord),
        }

    @property
    def content_hash(self) -> str:
        """sha256 (hex) of :meth:`canonical_content`: the same for the same wing whatever the
        key order or units of the file it was read from; the name is not part of it."""
        text = json.dumps(self.canonical_content(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()
