"""Plate models of the bundled wing definitions.

The HA145 YAML wings meshed finely against the recorded Nastran frequencies of the
decks (README in data/nastran/ha145_15deg_swept_wing). The decks fix only two
root grids (1/8 and 7/8 chord, SPC1 12345) and leave the leading-edge, mid-chord and
trailing-edge root grids free. The wing files state that support as two clamped root
patches centred on those grids, 1/8 chord wide (docs/WING_SCHEMA.md, root_condition);
on the fine mesh (32 x 48) modes 1-3 are then within 1 % of the deck values (Al: +0.3,
-0.6, -0.7 %; Mg: +0.3, -0.6, -0.4 %) and mode 4 is 5.2 % (Al) / 5.1 % (Mg) below it:
the deck's 4 x 7 mesh over-stiffens its fourth mode (the deck with its five root grids
clamped gives 706.8 Hz against the converged clamped YAML wing's 649.7 Hz, +8.8 %,
while its first two modes agree within 1.6 %). With the whole root chord clamped instead,
mode 1 is +12.4 % (Al) / +11.7 % (Mg) and mode 2 +9.0 % / +8.9 % above the deck values,
modes 3 and 4 within +0.6 % and +2.6 %; the deck itself with its five root grids clamped
gives 38.0 / 229.1 Hz (Al), within 1.6 % of that fully clamped model, which is what
identifies the root support as the cause. Convergence of the patch model and the
comparison with point supports: test_structure_root_support.py.
"""
from pathlib import Path

import dataclasses
import numpy as np
import pytest

from reference_data import HA145_DECKS, require

from solver_core.structure import build_plate_model, load_bdf, solve_modes
from solver_core.wing import load_wing

ROOT = Path(__file__).resolve().parents[1]
DECKS = HA145_DECKS
NASTRAN_HZ = {
    "aluminium": np.array([34.344, 210.000, 260.429, 634.761]),
    "magnesium": np.array([35.467, 218.001, 273.680, 655.214]),
}


def wing(name):
    return load_wing(ROOT / "config" / "wings" / f"{name}.yaml")


def clamped(w):
    """The same wing with the whole root chord clamped."""
    return dataclasses.replace(w, root_condition="clamped", root_patches=())


_FINE = {}


def fine_frequencies(material, root="file"):
    """First four frequencies (Hz) of the YAML wing on a 32 x 48 mesh (solved once);
    ``root`` "file" (the file's root patches) or "clamped" (whole root chord)."""
    if (material, root) not in _FINE:
        w = wing(f"ha145_{material}")
        model = build_plate_model(clamped(w) if root == "clamped" else w, n_chord=32, n_span=48)
        _FINE[material, root] = solve_modes(model, 4).frequencies_hz
    return _FINE[material, root]


@pytest.mark.parametrize("material", sorted(NASTRAN_HZ))
def test_fine_yaml_wing_against_nastran(material):
    f = fine_frequencies(material)
    error = f / NASTRAN_HZ[material] - 1.0
    # the 5 % target, met by modes 1-3 with the deck's supports as root patches
    assert np.all(np.abs(error[:3]) < 0.05), error
    # mode 4: 5.1-5.2 % below the deck here, about 6 % converged; the deck's coarse mesh
    # over-stiffens its fourth mode (module docstring), so 5 % is not reached
    assert -0.07 < error[3] < -0.04, error


@pytest.mark.parametrize("material", sorted(NASTRAN_HZ))
def test_fine_fully_clamped_yaml_wing_against_nastran(material):
    f = fine_frequencies(material, "clamped")
    error = f / NASTRAN_HZ[material] - 1.0
    # torsion and second bending do not feel the root support much: within 5 %
    assert np.all(np.abs(error[2:]) < 0.05), f
    # the bending modes are stiffer with the whole root chord clamped (module docstring)
    assert np.all((error[:2] > 0.05) & (error[:2] < 0.15)), f


@pytest.mark.parametrize("material", sorted(NASTRAN_HZ))
def test_root_patches_are_the_better_model_of_the_deck(material):
    patched = np.abs(fine_frequencies(material) / NASTRAN_HZ[material] - 1.0)
    full = np.abs(fine_frequencies(material, "clamped") / NASTRAN_HZ[material] - 1.0)
    assert patched[:2].max() < 0.25 * full[:2].min()      # the bending modes, by far
    assert patched.max() < full.max()


def test_root_support_explains_the_yaml_deck_difference():
    fine = fine_frequencies("aluminium", "clamped")[:2]
    model = load_bdf(require(DECKS / "ha145_structure_aluminium.bdf"))
    constrained = model.constrained.copy()
    constrained[np.isclose(model.node_xyz[:, 1], 0.0)] = True      # all five root grids
    clamped_deck = solve_modes(dataclasses.replace(model, constrained=constrained), 2).frequencies_hz
    assert np.allclose(clamped_deck, fine, rtol=0.02), (clamped_deck, fine)


def test_yaml_wing_mesh_convergence():
    w = clamped(wing("ha145_aluminium"))
    coarse = solve_modes(build_plate_model(w, n_chord=8, n_span=12), 4).frequencies_hz
    medium = solve_modes(build_plate_model(w), 4).frequencies_hz            # file: 16 x 24
    fine = fine_frequencies("aluminium", "clamped")
    assert np.all(np.abs(medium - fine) < np.abs(coarse - fine))
    assert np.all(np.abs(medium / fine - 1) < 0.01)


def test_bevels_are_element_edges_and_clamped_root():
    w = clamped(wing("ha145_aluminium"))
    model = build_plate_model(w)
    n_chord, n_span = w.structural_mesh.n_chord, w.structural_mesh.n_span
    assert model.n_nodes == (n_chord + 1) * (n_span + 1)
    root = np.isclose(model.node_xyz[:, 1], 0.0)
    assert model.constrained[root].all() and not model.constrained[~root].any()
    # corner thicknesses: 0 on the leading and trailing edges, 0.041 in from 1/8 to 7/8
    t = model.corner_thickness.max(axis=1) / 0.0254
    assert t.max() == pytest.approx(0.041)
    le_elements = model.elements[:, 0] % (n_chord + 1) == 0
    assert np.allclose(model.corner_thickness[le_elements][:, [0, 3]], 0.0)


def test_delta_wing_tip_collapses_to_triangles():
    w = wing("delta45_magnesium")
    model = build_plate_model(w, n_chord=8, n_span=8)
    assert model.n_nodes == 8 * 9 + 1                     # the tip row is one node
    assert model.is_triangle.sum() == 8
    modes = solve_modes(model, 3)
    assert np.all(np.diff(modes.frequencies_hz) > 0) and modes.frequencies_hz[0] > 1.0
    # the tip node moves and is sampled exactly at the tip
    tip = np.argmax(model.node_xyz[:, 1])
    sample = modes.sample(model.node_xyz[tip, 0], model.node_xyz[tip, 1])
    assert np.allclose(sample.deflection[0], modes.displacement[tip])


def test_integrated_bending_thickness_converges_faster_than_mean_cubed():
    # Why the elements get <t^3>: on the bevelled wing, <t>^3 makes the bevel elements
    # too soft, so modes 1-3 approach the converged values from below with errors
    # several times larger (measured at 8 x 12: -1.8 % against +0.3 %).
    w = clamped(wing("ha145_aluminium"))
    fine = fine_frequencies("aluminium", "clamped")
    model = build_plate_model(w, n_chord=8, n_span=12)
    integrated = solve_modes(model, 4).frequencies_hz / fine - 1
    mean = solve_modes(dataclasses.replace(model, bending_thickness="mean"), 4).frequencies_hz / fine - 1
    assert np.all(np.abs(integrated[:3]) < 0.5 * np.abs(mean[:3])), (integrated, mean)
    assert np.all(mean[:3] < 0) and np.all(integrated > 0)
