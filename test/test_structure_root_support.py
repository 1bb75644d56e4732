"""Root support by clamped patches (wing schema root_condition: clamped_patches).

References from outside the code: the recorded Nastran frequencies of the HA145 decks
(data/nastran/ha145_15deg_swept_wing/README.md), the patch geometry stated
by the rule in docs/WING_SCHEMA.md (each deck grid at 1/8 and 7/8 chord, +- 1/16), and
the Courant-Fischer min-max theorem: on one mesh, fixing more degrees of freedom can
only raise every natural frequency (the constrained spaces are nested).

Measured (aluminium, Hz; docs/WING_SCHEMA.md has the table): the bundled patches give
34.90, 34.44, 34.15, 33.96 for mode 1 on 16x24, 32x48, 64x96, 128x192 meshes
(successive differences shrinking by 0.6-0.65: convergent), while two clamped points at
the same grids give 33.13, 31.22, 29.72, 28.06 on 8x12 ... 64x96 (falling 1.5-1.9 Hz per
halving: a point support does not converge).
"""
from pathlib import Path

import dataclasses
import numpy as np
import pytest

from solver_core.structure import build_plate_model, solve_modes
from solver_core.wing import load_wing

ROOT = Path(__file__).resolve().parents[1]
NASTRAN_HZ = {
    "aluminium": np.array([34.344, 210.000, 260.429, 634.761]),
    "magnesium": np.array([35.467, 218.001, 273.680, 655.214]),
}
#: The rule of docs/WING_SCHEMA.md written out: deck grids 9 and 25 at 1/8 and 7/8 of the
#: root chord, half-way (1/16) to the nearest root grid (LE, TE) on each side.
DECK_PATCHES = ((1 / 8 - 1 / 16, 1 / 8 + 1 / 16), (7 / 8 - 1 / 16, 7 / 8 + 1 / 16))


def wing(name="ha145_aluminium"):
    return load_wing(ROOT / "config" / "wings" / f"{name}.yaml")


def with_root(w, patches=None):
    if patches is None:
        return dataclasses.replace(w, root_condition="clamped", root_patches=())
    return dataclasses.replace(w, root_condition="clamped_patches", root_patches=patches)


def root_fractions(model, w):
    return model.node_xyz[:, 0] / w.planform.root_chord, np.isclose(model.node_xyz[:, 1], 0.0)


def point_supported(model, w, fractions=(1 / 8, 7 / 8)):
    """``model`` with only the root nodes at ``fractions`` clamped (the deck's SPC1)."""
    xi, root = root_fractions(model, w)
    constrained = np.zeros_like(model.constrained)
    at_point = root & np.any(np.isclose(xi[:, None], fractions, atol=1e-9), axis=1)
    assert at_point.sum() == len(fractions)
    constrained[at_point] = True
    return dataclasses.replace(model, constrained=constrained)


def test_bundled_ha145_wings_state_the_deck_rule():
    for name in ("ha145_aluminium", "ha145_magnesium"):
        w = wing(name)
        assert w.root_condition == "clamped_patches"
        assert np.allclose(w.root_patches, DECK_PATCHES, rtol=0, atol=1e-15)
    assert wing("delta45_magnesium").root_condition == "clamped"


@pytest.mark.parametrize("n_chord, n_span", [(16, 4), (20, 3), (40, 2)])
def test_exactly_the_patch_nodes_are_clamped_in_all_dof(n_chord, n_span):
    w = wing()
    model = build_plate_model(w, n_chord=n_chord, n_span=n_span)
    xi, root = root_fractions(model, w)
    # the patch ends and the bevel ends are grid lines at the root
    for end in (1 / 16, 1 / 8, 3 / 16, 13 / 16, 7 / 8, 15 / 16):
        assert np.isclose(xi[root], end, atol=1e-12).sum() == 1, end
    inside = root & np.any((xi[:, None] >= np.array(DECK_PATCHES)[:, 0] - 1e-12)
                           & (xi[:, None] <= np.array(DECK_PATCHES)[:, 1] + 1e-12), axis=1)
    assert inside.sum() >= 4
    assert model.constrained[inside].all()                 # all six DOF
    assert not model.constrained[~inside].any()            # the rest of the root is free
    # the clamped root length is exactly the patches' 2/8 of the chord
    clamped_x = np.sort(xi[inside])
    steps = np.diff(clamped_x)
    assert np.sum(steps[steps < 0.5]) == pytest.approx(0.25, abs=1e-12)


def test_tapered_wing_patch_ends_follow_constant_chord_fractions():
    w = wing("delta45_magnesium")
    clipped = dataclasses.replace(w, planform=dataclasses.replace(
        w.planform, tip_chord=0.4 * w.planform.root_chord))
    patched = with_root(clipped, ((0.2, 0.3), (0.6, 0.75)))
    model = build_plate_model(patched, n_chord=24, n_span=6)
    xi, root = root_fractions(model, patched)
    inside = root & (((xi >= 0.2 - 1e-12) & (xi <= 0.3 + 1e-12))
                     | ((xi >= 0.6 - 1e-12) & (xi <= 0.75 + 1e-12)))
    assert np.isclose(xi[root], 0.2).sum() == np.isclose(xi[root], 0.75).sum() == 1
    assert model.constrained[inside].all() and not model.constrained[~inside].any()
    # every grid row has the patch-end columns at the same chord fractions
    p = patched.planform
    y = model.node_xyz[:, 1]
    local = (model.node_xyz[:, 0] - p.leading_edge_x(y)) / p.chord(y)
    for row_y in np.unique(y):
        row = np.isclose(y, row_y)
        for end in (0.2, 0.3, 0.6, 0.75):
            assert np.isclose(local[row], end, atol=1e-9).sum() == 1


def test_a_patch_over_the_whole_root_is_the_clamped_wing():
    w = wing()
    full = build_plate_model(with_root(w), n_chord=16, n_span=8)
    patch = build_plate_model(with_root(w, ((0.0, 1.0),)), n_chord=16, n_span=8)
    assert np.array_equal(full.node_xyz, patch.node_xyz)
    assert np.array_equal(full.constrained, patch.constrained)
    assert np.allclose(solve_modes(full, 3).frequencies_hz, solve_modes(patch, 3).frequencies_hz,
                       rtol=1e-10)


def test_patch_ends_on_the_bevel_ends_share_their_grid_lines():
    """[1/8, 7/8], the full-thickness part of the root: its ends are the bevel kinks, so
    the mesh is the clamped wing's; 38.5 Hz (32 x 48), just under the whole root's 38.6."""
    w = wing()
    inner = build_plate_model(with_root(w, ((0.125, 0.875),)), n_chord=16, n_span=8)
    full = build_plate_model(with_root(w), n_chord=16, n_span=8)
    assert np.array_equal(inner.node_xyz, full.node_xyz)
    xi, root = root_fractions(inner, w)
    assert inner.constrained[root & (xi > 0.12) & (xi < 0.88)].all()
    assert not inner.constrained[root & ((xi < 0.12) | (xi > 0.88))].any()
    f_inner, f_full = (solve_modes(m, 2).frequencies_hz for m in (inner, full))
    assert np.all(f_inner < f_full) and np.all(f_inner > 0.98 * f_full)


def test_more_clamped_root_raises_every_frequency():
    """Courant-Fischer on one mesh: points at 1/8, 7/8 < the deck patches < the whole
    tributary segments [1/16, 5/16], [11/16, 15/16] < the whole root clamped."""
    w = wing()
    models = {
        "patches": build_plate_model(w, n_chord=16, n_span=12),
        "tributary": build_plate_model(with_root(w, ((1 / 16, 5 / 16), (11 / 16, 15 / 16))),
                                       n_chord=16, n_span=12),
        "clamped": build_plate_model(with_root(w), n_chord=16, n_span=12),
    }
    models["points"] = point_supported(models["patches"], w)
    mesh = models["patches"].node_xyz
    assert all(np.allclose(m.node_xyz, mesh, rtol=0, atol=1e-15) for m in models.values())
    f = {k: solve_modes(m, 4).frequencies_hz for k, m in models.items()}
    order = ("points", "patches", "tributary", "clamped")
    for weaker, stronger in zip(order[:-1], order[1:]):
        assert np.all(f[weaker] < f[stronger]), (weaker, f[weaker], stronger, f[stronger])


def test_patches_converge_where_points_do_not():
    w = wing()
    patch_f, point_f = [], []
    for n_chord, n_span in ((8, 12), (16, 24), (32, 48)):
        model = build_plate_model(w, n_chord=n_chord, n_span=n_span)
        patch_f.append(solve_modes(model, 1).frequencies_hz[0])
        point_f.append(solve_modes(point_supported(model, w), 1).frequencies_hz[0])
    patch_steps, point_steps = -np.diff(patch_f), -np.diff(point_f)
    # both approach from above on these meshes; the patch steps shrink fast (measured
    # ratio 0.24), the point steps hardly (0.79) and go on (1.66 Hz to 64 x 96)
    assert np.all(patch_steps > 0) and np.all(point_steps > 0)
    assert patch_steps[1] < 0.5 * patch_steps[0], patch_f
    assert point_steps[1] > 0.7 * point_steps[0], point_f
    assert point_f[-1] < 0.9 * NASTRAN_HZ["aluminium"][0]   # 29.7 Hz: far below the deck


@pytest.mark.slow
def test_fine_mesh_convergence_against_nastran():
    """16x24, 32x48, 64x96 (about 15 s): successive changes shrink for every mode and
    the finest mesh meets the issue's 5 % on modes 1-3; mode 4 stays 4-7 % below the
    deck (docs/WING_SCHEMA.md: the deck's 4 x 7 mesh over-stiffens its fourth mode)."""
    w = wing()
    f = np.array([solve_modes(build_plate_model(w, n_chord=16 * k, n_span=24 * k), 4).frequencies_hz
                  for k in (1, 2, 4)])
    steps = np.abs(np.diff(f, axis=0))
    assert np.all(steps[1] < 0.75 * steps[0]), f
    assert np.all(steps[1] / f[2] < 0.01), f     # last halving: < 1 % (measured 0.84 % mode 1)
    error = f[2] / NASTRAN_HZ["aluminium"] - 1.0
    assert np.all(np.abs(error[:3]) < 0.05), error
    assert -0.07 < error[3] < -0.04, error
