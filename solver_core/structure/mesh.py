"""Structured quadrilateral plate meshes from a grid of planform points.

The grid comes from :func:`solver_core.wing.planform_grid` (or any (n_span+1,
n_chord+1) arrays); element edges follow the grid lines, so the thickness kinks of
a bevelled section (``chord_breaks``) fall on element edges and the bilinear corner
thickness interpolation of each element is exact there.
"""
from __future__ import annotations

import numpy as np

from solver_core.structure.errors import StructureInputError
from solver_core.structure.plate_model import DOF_PER_NODE, PlateModel

__all__ = ["plate_from_grid"]


def plate_from_grid(x: np.ndarray, y: np.ndarray, thickness: np.ndarray, *,
                    youngs_modulus: float, poisson_ratio: float, density: float,
                    clamped_rows: tuple[int, ...] = (0,), source: str = "") -> PlateModel:
    """Flat (z = 0) plate model on a structured grid.

    ``x``, ``y``, ``thickness``: (n_span+1, n_chord+1) m, row j = spanwise station,
    column i = chordwise station; ``thickness`` at the grid nodes (bilinear within
    each element, as CQUAD4 T1..T4). E (Pa), ν, ρ (kg/m³) uniform. Every DOF of the
    nodes of ``clamped_rows`` is fixed (cantilever root: all six, so neither the
    translations nor the drilling rotation are left free there). Elements are
    counter-clockwise seen from +z, so their normals point up.
    """
    x, y, t = (np.asarray(a, dtype=float) for a in (x, y, thickness))
    if x.shape != y.shape or x.shape != t.shape or x.ndim != 2 or min(x.shape) < 2:
        raise StructureInputError(f"grid shapes x {x.shape}, y {y.shape}, thickness {t.shape}: "
                                  "expected equal (n_span+1 >= 2, n_chord+1 >= 2)")
    if not np.all(np.isfinite(t)) or (t < 0).any():
        bad = t[~(np.isfinite(t) & (t >= 0))][0]
        raise StructureInputError(f"thickness = {bad!r} m: must be finite and >= 0")
    if not (t > 0).any():
        raise StructureInputError("thickness: zero everywhere")
    n_rows, n_cols = x.shape
    node = np.arange(n_rows * n_cols).reshape(n_rows, n_cols)
    quads = np.stack([node[:-1, :-1], node[:-1, 1:], node[1:, 1:], node[1:, :-1]], axis=-1)
    quads = quads.reshape(-1, 4)
    flat_t = t.ravel()
    n_elem = quads.shape[0]
    constrained = np.zeros((n_rows * n_cols, DOF_PER_NODE), dtype=bool)
    for row in clamped_rows:
        constrained[node[row]] = True
    return PlateModel(
        node_ids=np.arange(1, n_rows * n_cols + 1),
        node_xyz=np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)]),
        elements=quads,
        element_ids=np.arange(1, n_elem + 1),
        corner_thickness=flat_t[quads],
        youngs_modulus=np.full(n_elem, float(youngs_modulus)),
        poisson_ratio=np.full(n_elem, float(poisson_ratio)),
        density=np.full(n_elem, float(density)),
        bending_factor=np.ones(n_elem),
        nonstructural_mass=np.zeros(n_elem),
        constrained=constrained,
        consistent_mass=True,
        source=source,
    )
