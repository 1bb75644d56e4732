"""Plate model of a wing definition (solver_core.wing) on a structured mesh.

The mesh is :func:`solver_core.wing.planform_grid` with the thickness kinks as grid
lines (``wing.chord_breaks_at``), so each bevel is meshed by its own element columns
and the corner thicknesses interpolate the section exactly. A pointed tip (tip chord
0) collapses the last grid row to one point: coincident nodes are merged and the
elements there become triangles.

Root condition "clamped" fixes the whole root chord. The HA145 Nastran decks instead
fix two root grids (1/8 and 7/8 chord) of a 4 × 7 mesh; their bending modes are
therefore softer than this model's: on a 32 × 48 mesh the aluminium wing gives 38.59,
228.87, 261.94, 650.95 Hz against the decks' 34.344, 210.000, 260.429, 634.761 Hz
(+12.4, +9.0, +0.6, +2.6 %), and the deck with all five root grids clamped gives
38.0 and 229.1 Hz for the first two, which pins the difference on the root support
(test_structure_wing.py).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from solver_core.structure.errors import StructureInputError
from solver_core.structure.mesh import plate_from_grid
from solver_core.structure.plate_model import PlateModel

__all__ = ["build_plate_model", "merge_coincident_nodes"]


def _nodal_thickness(wing, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Thickness (m) at grid nodes; nodes on the outline are clipped onto it, so
    round-off does not put a trailing-edge node 'outside' (where t would read 0)."""
    planform = wing.planform
    chord = np.maximum(planform.chord(y), 0.0)
    distance = np.clip(x - planform.leading_edge_x(y), 0.0, chord)
    with np.errstate(divide="ignore", invalid="ignore"):
        thickness, _ = wing.thickness.profile(distance, chord)
    return np.where(chord > 0.0, np.nan_to_num(thickness), 0.0)


def merge_coincident_nodes(model: PlateModel, *, rtol: float = 1e-9) -> PlateModel:
    """Merge nodes closer than ``rtol`` × model size; quads with a repeated corner
    become triangles, elements with fewer than three distinct corners are removed.
    A merged node is constrained if any of its originals was."""
    xyz = model.node_xyz
    size = float(np.ptp(xyz, axis=0).max())
    key = np.round(xyz / (rtol * size)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    if len(first) == model.n_nodes:
        return model
    order = np.argsort(first)                    # keep the original node order
    renumber = np.empty(len(first), dtype=int)
    renumber[order] = np.arange(len(first))
    new_index = renumber[inverse]
    constrained = np.zeros((len(first), model.constrained.shape[1]), dtype=bool)
    np.logical_or.at(constrained, new_index, model.constrained)
    elements, thickness, keep = [], [], []
    for e, nodes in enumerate(model.elements):
        corners = [int(n) for n in nodes if n >= 0]
        mapped, t = [], []
        for k, n in enumerate(corners):
            if new_index[n] not in mapped:
                mapped.append(int(new_index[n]))
                t.append(model.corner_thickness[e, k])
        if len(mapped) < 3:
            continue
        keep.append(e)
        elements.append(mapped + [-1] * (4 - len(mapped)))
        thickness.append(t + [0.0] * (4 - len(t)))
    keep = np.array(keep)
    per_element = {name: getattr(model, name)[keep] for name in
                   ("element_ids", "youngs_modulus", "poisson_ratio", "density",
                    "bending_factor", "nonstructural_mass")}
    return dataclasses.replace(
        model, node_ids=model.node_ids[np.sort(first)], node_xyz=xyz[np.sort(first)],
        elements=np.array(elements, dtype=int), corner_thickness=np.array(thickness),
        constrained=constrained, **per_element)


def build_plate_model(wing, *, n_chord: int | None = None, n_span: int | None = None) -> PlateModel:
    """Plate model of ``wing`` (a :class:`solver_core.wing.WingDefinition`).

    Mesh divisions default to ``wing.structural_mesh``; material from ``wing.material``;
    root condition "clamped": all six DOF of the root-chord nodes fixed.
    """
    from solver_core.wing import planform_grid

    if wing.root_condition != "clamped":
        raise StructureInputError(f"root_condition = {wing.root_condition!r}: only 'clamped' is supported")
    n_chord = wing.structural_mesh.n_chord if n_chord is None else n_chord
    n_span = wing.structural_mesh.n_span if n_span is None else n_span
    x, y = planform_grid(wing.planform, n_chord, n_span, chord_breaks=wing.chord_breaks_at)
    material = wing.material
    model = plate_from_grid(
        x, y, _nodal_thickness(wing, x, y), youngs_modulus=material.youngs_modulus,
        poisson_ratio=material.poisson_ratio, density=material.density, clamped_rows=(0,),
        source=f"{wing.source_path} (wing {wing.name}, content {wing.content_hash[:16]}, "
               f"mesh {n_chord}x{n_span})")
    return merge_coincident_nodes(model)
