"""The plate finite-element model record shared by the YAML and Nastran paths.

A :class:`PlateModel` is pure data in SI units: nodes, shell elements with corner
thicknesses, isotropic material per element, constrained degrees of freedom,
concentrated masses and, optionally, a Guyan analysis set. :mod:`.assembly` turns it
into sparse stiffness and mass matrices and :mod:`.modes` into natural modes.

Degrees of freedom per node, in global axes (docs/NOTATION.md): 0 u, 1 v, 2 w,
3 r_x, 4 r_y, 5 r_z (right-hand rotations, rad). Nastran components 1..6 are these + 1.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from solver_core.structure.errors import StructureInputError

__all__ = ["DOF_PER_NODE", "BENDING_THICKNESS", "PlateModel", "PointMass"]

DOF_PER_NODE = 6
#: How an element's bending stiffness follows from its corner thicknesses.
BENDING_THICKNESS = ("integrated", "mean")


@dataclass(frozen=True)
class PointMass:
    """A concentrated mass (Nastran CONM2) attached to one node.

    ``node`` index into the model's nodes; ``mass`` kg; ``offset`` (3,) m from the node
    to the mass centre; ``inertia`` (3, 3) kg·m² about the mass centre, global axes.
    """

    node: int
    mass: float
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def matrix(self) -> np.ndarray:
        """The (6, 6) mass matrix at the node: Tᵀ diag(mI, J) T with u_cg = u + θ × r."""
        r = np.asarray(self.offset, dtype=float)
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        transfer = np.eye(6)
        transfer[:3, 3:] = -skew        # θ × r = -r × θ = -S(r) θ
        centre = np.zeros((6, 6))
        centre[:3, :3] = self.mass * np.eye(3)
        centre[3:, 3:] = self.inertia
        return transfer.T @ centre @ transfer


@dataclass(frozen=True)
class PlateModel:
    """Shell finite-element model of a thin wing (SI units).

    Attributes (n nodes, e elements):
      node_ids (n,) int: user ids (Nastran GRID ids, or 1..n for generated meshes).
      node_xyz (n, 3) m.
      elements (e, 4) int: node indices in connectivity order; column 3 is -1 for a
        triangle.
      element_ids (e,) int.
      corner_thickness (e, 4) m (column 3 unused for triangles).
      youngs_modulus, poisson_ratio, density (e,): Pa, -, kg/m³.
      bending_factor (e,): multiplies D (Nastran PSHELL 12I/T³), normally 1.
      nonstructural_mass (e,) kg/m².
      constrained (n, 6) bool: fixed degrees of freedom (single-point constraints).
      point_masses: tuple of :class:`PointMass`.
      consistent_mass: consistent (True) or lumped (False) element mass matrices.
      analysis_set (n, 6) bool or None: degrees of freedom kept by a Guyan reduction
        (Nastran ASET); None keeps all free ones.
      bending_thickness: "integrated" (D from the element average ⟨t³⟩, the plate's
        actual bending stiffness, see :mod:`.section`) or "mean" (D from ⟨t⟩³, the
        convention the recorded Nastran CQUAD4 results follow, see :mod:`.bdf_import`).
      source: description of where the model came from (path and content hash).
    """

    node_ids: np.ndarray
    node_xyz: np.ndarray
    elements: np.ndarray
    element_ids: np.ndarray
    corner_thickness: np.ndarray
    youngs_modulus: np.ndarray
    poisson_ratio: np.ndarray
    density: np.ndarray
    bending_factor: np.ndarray
    nonstructural_mass: np.ndarray
    constrained: np.ndarray
    point_masses: tuple = ()
    consistent_mass: bool = True
    analysis_set: np.ndarray | None = None
    bending_thickness: str = "integrated"
    source: str = ""

    def __post_init__(self) -> None:
        n_nodes = self.node_xyz.shape[0]
        n_elem = self.elements.shape[0]
        if self.node_xyz.shape != (n_nodes, 3) or n_nodes < 3:
            raise StructureInputError(f"node_xyz shape {self.node_xyz.shape}: expected (n>=3, 3)")
        if n_elem == 0:
            raise StructureInputError("elements: the model has no shell elements")
        if self.elements.shape != (n_elem, 4) or self.corner_thickness.shape != (n_elem, 4):
            raise StructureInputError(
                f"elements {self.elements.shape} / corner_thickness "
                f"{self.corner_thickness.shape}: expected ({n_elem}, 4)")
        if self.constrained.shape != (n_nodes, DOF_PER_NODE):
            raise StructureInputError(f"constrained shape {self.constrained.shape}: expected ({n_nodes}, 6)")
        if self.bending_thickness not in BENDING_THICKNESS:
            raise StructureInputError(f"bending_thickness = {self.bending_thickness!r}: must be one "
                                      f"of {BENDING_THICKNESS}")
        if self.elements.max() >= n_nodes or self.elements[:, :3].min() < 0:
            raise StructureInputError("elements: node index out of range")

    @property
    def n_nodes(self) -> int:
        return int(self.node_xyz.shape[0])

    @property
    def is_triangle(self) -> np.ndarray:
        """(e,) bool: which elements are triangles."""
        return self.elements[:, 3] < 0

    def is_flat(self, rtol: float = 1e-9) -> bool:
        """True when every node lies in the plane z = const (bending decouples from membrane)."""
        z = self.node_xyz[:, 2]
        size = np.ptp(self.node_xyz[:, :2], axis=0).max()
        return bool(np.ptp(z) <= rtol * size)
