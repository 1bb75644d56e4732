"""Plate model of a wing definition (solver_core.wing) on a structured mesh.

The mesh is :func:`solver_core.wing.planform_grid` with the thickness kinks as grid
lines (``wing.chord_breaks_at``), so each bevel is meshed by its own element columns
and the corner thicknesses interpolate the section exactly. A pointed tip (tip chord
0) collapses the last grid row to one point: coincident nodes are merged and the
elements there become triangles.

Root support (``wing.root_support``): "clamped" fixes all six DOF of every root-chord
node. "clamped_patches" fixes all six DOF of the root nodes inside the listed chord
intervals and leaves the rest of the root free; the patch ends are added to the grid's
chord breaks (at the same chord fraction along the whole span), so every patch is a
whole number of element edges and the clamped length is exact on every mesh.

Why patches: the HA145 Nastran decks fix two root grids (1/8 and 7/8 chord) of a 4 × 7
mesh. With the whole root clamped the fine (64 × 96) aluminium wing gives 38.58, 228.80,
261.93, 649.67 Hz against the decks' 34.344, 210.000, 260.429, 634.761 Hz (+12.3, +9.0,
+0.6, +2.4 %); the deck itself with all five root grids clamped gives 38.0 and 229.1 Hz,
so the difference is the root support. A clamped point in a plate is not a well-posed
support (the frequencies fall without limit as the mesh is refined), a clamped patch is.
The bundled HA145 files state the decks' grids as patches centred on them, 1/8 chord
wide (docs/WING_SCHEMA.md gives the rule); measured figures are in
test/test_structure_root_support.py.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from solver_core.structure.errors import StructureInputError
from solver_core.structure.mesh import plate_from_grid
from solver_core.structure.plate_model import PlateModel

__all__ = ["build_plate_model", "wing_modes", "check_cantilever_frequencies",
           "merge_coincident_nodes", "structural_chord_breaks", "root_constraints"]

#: Smallest ratio ω²_i / max ω² a natural mode of a clamped wing may have. A clamped plate
#: has no rigid-body mode, and its first ten modes span a factor of a few hundred in
#: frequency (ω² ratio ~1e-5): an ω² this small is a degenerate model, not a mode.
MIN_OMEGA2_RATIO = 1e-10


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


def structural_chord_breaks(wing):
    """Chord breaks of the structural grid, as a function of the span stations y (m)
    for :func:`solver_core.wing.planform_grid`: the thickness kinks
    (``wing.chord_breaks_at``) and the root-patch ends (constant chord fractions),
    columns ordered by their root value; a patch end that coincides with a kink at the
    root is the kink's grid line."""
    kinks_at_root = np.asarray(wing.chord_breaks, dtype=float)
    ends = [e for e in wing.root_support.patch_ends
            if not np.any(np.isclose(kinks_at_root, e, rtol=0.0, atol=1e-9))]
    if not ends:
        return wing.chord_breaks_at

    def breaks(y):
        kinks = np.asarray(wing.chord_breaks_at(y), dtype=float).reshape(len(y), -1)
        columns = np.column_stack([kinks, np.tile(ends, (len(y), 1))])
        return columns[:, np.argsort(columns[0], kind="stable")]
    return breaks


def root_constraints(wing, root_x: np.ndarray) -> np.ndarray:
    """(n_chord+1,) bool: which root-row nodes (streamwise positions ``root_x``, m) the
    root support fixes; chord fraction from the root leading edge."""
    planform = wing.planform
    chord_fraction = (np.asarray(root_x, dtype=float) - planform.leading_edge_x(0.0)) / planform.root_chord
    return wing.root_support.is_clamped(chord_fraction)


def build_plate_model(wing, *, n_chord: int | None = None, n_span: int | None = None) -> PlateModel:
    """Plate model of ``wing`` (a :class:`solver_core.wing.WingDefinition`).

    Mesh divisions default to ``wing.structural_mesh``; material from ``wing.material``;
    root support ``wing.root_support``: all six DOF fixed at the root-chord nodes of the
    clamped intervals (the whole root chord for "clamped"; see the module docstring).
    """
    from solver_core.resource_estimate import check_structure
    from solver_core.wing import planform_grid

    n_chord = wing.structural_mesh.n_chord if n_chord is None else n_chord
    n_span = wing.structural_mesh.n_span if n_span is None else n_span
    if isinstance(n_chord, int) and isinstance(n_span, int) and min(n_chord, n_span) >= 1:
        # refuse a mesh that cannot fit in memory before allocating anything for it
        check_structure(n_chord, n_span, source=wing.source_path)
    x, y = planform_grid(wing.planform, n_chord, n_span, chord_breaks=structural_chord_breaks(wing))
    material = wing.material
    thickness = _nodal_thickness(wing, x, y)
    # round-off (7e-17 m at a pointed tip's edges) is no thickness either
    if np.all(np.isfinite(thickness)) and not (thickness > 1e-9 * wing.thickness.max_thickness).any():
        raise StructureInputError(
            f"{wing.source_path}: structural_mesh {n_chord} x {n_span}: the thickness is zero at "
            "every node of this mesh (a section has none at its leading and trailing edges): "
            "use more chordwise divisions")
    model = plate_from_grid(
        x, y, thickness, youngs_modulus=material.youngs_modulus,
        poisson_ratio=material.poisson_ratio, density=material.density, clamped_rows=(0,),
        # the file's name and content hash, never the build machine's path (tables record it)
        source=f"{Path(wing.source_path).name} (wing {wing.name}, content {wing.content_hash[:16]}, "
               f"mesh {n_chord}x{n_span}, root {wing.root_support})")
    if wing.root_condition != "clamped":
        constrained = model.constrained.copy()
        constrained[:n_chord + 1] = root_constraints(wing, x[0])[:, None]   # row 0 = root
        model = dataclasses.replace(model, constrained=constrained)
    return merge_coincident_nodes(model)


def check_cantilever_frequencies(modal, source: str) -> None:
    """Refuse natural modes of a clamped wing that are no result: a frequency that is not
    finite, or an ω² not > 0 (below :data:`MIN_OMEGA2_RATIO` of the largest). The
    eigensolver clips round-off negatives to 0 Hz, so a degenerate plate (a sweep of
    89.9999° gave 0, 0, 0, 0, 147.9, 275.4 Hz) would otherwise pass as modes."""
    freq = np.asarray(modal.frequencies_hz, dtype=float)
    omega2 = (2.0 * np.pi * freq) ** 2
    bad = ~np.isfinite(freq) | ~(omega2 > MIN_OMEGA2_RATIO * np.nanmax(np.append(omega2, 0.0)))
    from solver_core.structure.modes import below_zero_energy

    # what round-off leaves of zero in this model: the ratio above has nothing to compare a
    # single mode with
    bad |= below_zero_energy(modal)
    if bad.any():
        i = int(np.argmax(bad))
        listed = ", ".join(f"{f:.6g}" for f in freq)
        raise StructureInputError(
            f"{source}: natural frequencies {listed} Hz: mode {i + 1} is not a finite "
            "frequency > 0; a clamped wing has no rigid-body mode, so its plate model is "
            "degenerate (check the planform, thickness and material for values no wing has)")


def wing_modes(wing, n_modes: int, *, n_chord: int | None = None, n_span: int | None = None,
               **solve_options):
    """The ``n_modes`` lowest natural modes of ``wing``'s plate model, checked.

    Before building: the memory the model needs against the limit (in
    :func:`build_plate_model`, :mod:`solver_core.resource_estimate`); after solving: every
    frequency finite and > 0 (:func:`check_cantilever_frequencies`). Mesh divisions
    default to ``wing.structural_mesh``; ``solve_options`` go to :func:`solve_modes`.
    """
    from solver_core.structure.modes import solve_modes

    modal = solve_modes(build_plate_model(wing, n_chord=n_chord, n_span=n_span), n_modes,
                        **solve_options)
    check_cantilever_frequencies(modal, wing.source_path)
    return modal
