"""Nastran deck import: the HA145 decks against their recorded Nastran frequencies, and
bad input. Reference frequencies: data/nastran/ha145_15deg_swept_wing/README.md
(MSC Nastran SOL 103, modified Givens, on the decks' own 4 x 7 CQUAD4 mesh)."""
import re
from pathlib import Path

import numpy as np
import pytest

from reference_data import HA145_DECKS, require

from solver_core import units
from solver_core.structure import BdfImportError, load_bdf, solve_modes

DECKS = HA145_DECKS
NASTRAN_HZ = {
    "aluminium": np.array([34.344, 210.000, 260.429, 634.761]),
    "magnesium": np.array([35.467, 218.001, 273.680, 655.214]),
}


def deck(material: str) -> Path:
    return require(DECKS / f"ha145_structure_{material}.bdf")


@pytest.mark.parametrize("material", sorted(NASTRAN_HZ))
def test_ha145_deck_frequencies_match_nastran(material):
    model = load_bdf(deck(material))
    f = solve_modes(model, 4).frequencies_hz
    error = f / NASTRAN_HZ[material] - 1.0
    # measured: Al +0.14 %, +0.27 %, -0.83 %, +2.79 %; Mg +0.30 %, +0.69 %, -0.89 %, +3.39 %
    assert np.all(np.abs(error[:2]) < 0.03), f
    assert np.all(np.abs(error[2:]) < 0.05), f


@pytest.mark.parametrize("material", sorted(NASTRAN_HZ))
def test_integrated_bending_thickness_is_stiffer_on_the_coarse_bevels(material):
    # The plate's actual <t^3> on the 1/8-chord bevel elements (corner t = 0, 0, t, t) is
    # twice <t>^3; the measured effect on this coarse mesh is +1.5 ... +6.4 %.
    mean = solve_modes(load_bdf(deck(material)), 4).frequencies_hz
    integrated = solve_modes(load_bdf(deck(material), bending_thickness="integrated"), 4).frequencies_hz
    assert np.all(integrated > mean)
    error = integrated / NASTRAN_HZ[material] - 1.0
    assert np.all(np.abs(error) < 0.07), integrated


def test_deck_is_read_as_stated():
    model = load_bdf(deck("aluminium"))
    grid = {int(g): i for i, g in enumerate(model.node_ids)}
    assert model.n_nodes == 40 and model.elements.shape == (28, 4)
    # SPC1 6 on all grids; 12345 on grids 9 and 25; grids 1, 17, 33 free
    assert model.constrained[:, 5].all()
    for g in (9, 25):
        assert model.constrained[grid[g]].all()
    for g in (1, 17, 33):
        assert not model.constrained[grid[g], :5].any()
    assert model.constrained.sum() == 40 + 2 * 5
    # ASET1 component 3 of every grid but 9, 17, 25
    assert model.analysis_set[:, 2].sum() == 37 and model.analysis_set.sum() == 37
    assert not model.analysis_set[grid[17]].any()
    # units: E = 9.2418e6 psi, rho = 0.097464 * WTMASS 0.0025901 lbf s^2/in^4, t = .041 in
    assert model.youngs_modulus[0] == pytest.approx(9.2418e6 * 6894.757293168, rel=1e-9)
    assert model.density[0] == pytest.approx(0.097464 * 0.0025901 * units.LBF_S2_PER_IN4, rel=1e-12)
    assert model.poisson_ratio[0] == pytest.approx(9.2418 / (2 * 3.4993) - 1, rel=1e-12)
    assert model.corner_thickness.max() == pytest.approx(0.041 * 0.0254)
    assert model.consistent_mass
    assert model.node_xyz[grid[40]] == pytest.approx([3.55099 * 0.0254, 5.5251 * 0.0254, 0.0])


def test_guyan_reduction_effect_is_negligible_here():
    # the a-set keeps w of 37 grids; condensing the rotations (their inertia ~ t^2/12
    # of the translational one) changes these modes by far less than 0.01 %
    model = load_bdf(deck("aluminium"))
    reduced = solve_modes(model, 4, guyan=True).frequencies_hz
    full = solve_modes(model, 4, guyan=False).frequencies_hz
    assert np.all(reduced >= full * (1 - 1e-12))         # Guyan is an upper bound
    assert np.allclose(reduced, full, rtol=1e-4)


def test_pyfe3d_one_point_shear_has_the_hourglass_mode_on_this_deck():
    # why the quads carry MITC4 shear: with Quad4's own shear the checkerboard w pattern,
    # which the deck's two root supports do not restrain, has zero energy
    model = load_bdf(deck("aluminium"))
    modes = solve_modes(model, 1, guyan=False, quad_shear="pyfe3d")
    assert modes.frequencies_hz[0] < 1.0
    assert solve_modes(model, 1).frequencies_hz[0] > 30.0


# --- bad input ------------------------------------------------------------------------

def edited(tmp_path, text_edit, name="deck.bdf") -> Path:
    text = deck("aluminium").read_text()
    path = tmp_path / name
    path.write_text(text_edit(text))
    return path


def drop_lines(prefix):
    return lambda text: "\n".join(l for l in text.splitlines() if not l.startswith(prefix)) + "\n"


def add_before_enddata(card):
    return lambda text: text.replace("ENDDATA", card + "\nENDDATA")


def test_missing_material(tmp_path):
    with pytest.raises(BdfImportError, match=r"deck.bdf, line 102: PSHELL 1: MAT1 1 is missing"):
        load_bdf(edited(tmp_path, drop_lines("MAT1")))


def test_missing_property(tmp_path):
    with pytest.raises(BdfImportError, match=r"CQUAD4 1: property 1 is missing"):
        load_bdf(edited(tmp_path, drop_lines("PSHELL")))


def test_missing_grid(tmp_path):
    with pytest.raises(BdfImportError, match=r"CQUAD4 \d+: GRID 40 is not defined"):
        load_bdf(edited(tmp_path, drop_lines("GRID    40")))


@pytest.mark.parametrize("card, name, eid", [
    ("CBAR    100     7       1       2       0.0     0.0     1.0", "CBAR", "100"),
    ("RBE2    300     1       123456  2", "RBE2", "300"),
    ("CHEXA   200     9       1       2       3       4       5       6\n"
     "        7       8", "CHEXA", "200"),
])
def test_unsupported_element(tmp_path, card, name, eid):
    with pytest.raises(BdfImportError, match=rf"card {name} {eid}: unsupported"):
        load_bdf(edited(tmp_path, add_before_enddata(card)))


def test_zero_thickness_everywhere(tmp_path):
    def zero(text):
        text = re.sub(r"\.041", "0.0 ", text)
        return text
    with pytest.raises(BdfImportError, match=r"thickness is zero everywhere"):
        load_bdf(edited(tmp_path, zero))


def test_not_a_bdf(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("These are meeting notes, not a Nastran deck.\nSecond line.\n")
    with pytest.raises(BdfImportError, match=r"notes.txt, line 1: not a Nastran bulk-data card"):
        load_bdf(path)
    binary = tmp_path / "blob.bdf"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(BdfImportError, match=r"blob.bdf, line 1: a NUL byte: not a text file"):
        load_bdf(binary)


def test_missing_file(tmp_path):
    with pytest.raises(BdfImportError, match=r"Nastran deck '.*absent.bdf': not found"):
        load_bdf(tmp_path / "absent.bdf")


def test_no_elements(tmp_path):
    with pytest.raises(BdfImportError, match=r"no CQUAD4 or CTRIA3 elements"):
        load_bdf(edited(tmp_path, lambda t: re.sub(r"(?m)^(CQUAD4|\+M).*\n", "", t)))


def test_unsupported_param_and_units(tmp_path):
    with pytest.raises(BdfImportError, match=r"PARAM LGDISP: unsupported"):
        load_bdf(edited(tmp_path, add_before_enddata("PARAM   LGDISP  1")))
    with pytest.raises(BdfImportError, match=r"units_system = 'mm-t-s'"):
        load_bdf(deck("aluminium"), units_system="mm-t-s")


def test_conm2_adds_mass_and_lowers_frequencies(tmp_path):
    # 1e-4 lbf s^2/in at the tip trailing edge grid 40
    path = edited(tmp_path, add_before_enddata("CONM2   500     40              1.-4"))
    model = load_bdf(path)
    assert len(model.point_masses) == 1
    # WTMASS applies to CONM2 mass as well: 1e-4 * 0.0025901 lbf s^2/in in kg
    assert model.point_masses[0].mass == pytest.approx(1e-4 * 0.0025901 * units.LBF / units.INCH)
    base = solve_modes(load_bdf(deck("aluminium")), 2).frequencies_hz
    loaded = solve_modes(model, 2).frequencies_hz
    assert np.all(loaded < base)


def test_free_drilling_rotations_add_no_spurious_modes():
    # pyfe3d's physical (Allman / Hughes-Brezzi) drilling stiffness: with the deck's
    # SPC 6 removed and all six DOF solved, the lowest modes are the same bending modes
    import dataclasses
    model = load_bdf(deck("aluminium"))
    constrained = model.constrained.copy()
    constrained[:, 5] = False
    constrained[np.isin(model.node_ids, [9, 25])] = True
    free_drilling = dataclasses.replace(model, constrained=constrained)
    full = solve_modes(free_drilling, 4, include_membrane=True, guyan=False).frequencies_hz
    bending = solve_modes(model, 4, guyan=False).frequencies_hz
    assert np.allclose(full, bending, rtol=1e-8), (full, bending)


def test_inconsistent_shear_modulus(tmp_path):
    # MAT1 with E, G and NU all given and G != E / (2 (1 + NU))
    card = "MAT1    1       9.2418+63.4993+6.2      0.097464"
    with pytest.raises(BdfImportError, match=r"line 99: MAT1 1: G = 3\.4993\+6: differs from E/\(2\(1\+NU\)\)"):
        load_bdf(edited(tmp_path, lambda t: re.sub(r"(?m)^MAT1.*$", card, t)))
