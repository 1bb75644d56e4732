"""Nastran OUTPUT4 import of the HA145B BAH wing matrices, checked against the file's own text
(a separate minimal reader written here) and for unit consistency; then its flutter solution."""
import re
from pathlib import Path

import numpy as np
import pytest
from reference_data import HA145B_OP4, require

from solver_core.flutter import find_flutter
from solver_core.tables import QTable, QTableInterpolator, TableError, load_table, save_table
from solver_core.tables.nastran_op4 import import_op4
from solver_core.units import INCH, LBF, LBF_S2_PER_IN4

OP4 = HA145B_OP4


@pytest.fixture(autouse=True)
def _reference_file_present():
    require(OP4)


K_LIST = [0.000001, 0.001, 0.05, 0.10, 0.20, 0.50, 1.0]   # MKAERO1 of the deck (README)
REFC_IN = 131.232
RHO_IN = 1.1468e-7                                        # lbf·s²/in⁴, sea level



def read_ascii_op4(path):
    """Dense ASCII OUTPUT4 (1P,5E16.9): {name: array (nrows, ncols)}, independent of pyNastran."""
    lines = Path(path).read_text().splitlines()
    out, i = {}, 0
    while i < len(lines):
        head = lines[i].split()
        ncol, nrow, _, typ = (int(v) for v in head[:3] + [re.match(r"\d+", head[3]).group()])
        name = re.sub(r"^\d+", "", head[3])
        cplx = typ in (3, 4)
        mat = np.zeros((nrow, ncol), complex if cplx else float)
        i += 1
        while True:
            col, row, nwords = (int(v) for v in lines[i].split())
            i += 1
            if col > ncol:
                i += 1
                break
            words = []
            while len(words) < nwords:
                text = lines[i]
                words += [float(text[j:j + 16]) for j in range(0, len(text), 16) if text[j:j + 16].strip()]
                i += 1
            vals = np.array(words[0::2]) + 1j * np.array(words[1::2]) if cplx else np.array(words)
            mat[row - 1:row - 1 + vals.size, col - 1] = vals
        out[name] = mat
    return out


@pytest.fixture(scope="module")
def table():
    return import_op4(OP4, reduced_frequencies=K_LIST, reference_chord=REFC_IN, mach=[0.0])


def test_matrices_match_the_file_text_in_si(table):
    raw = read_ascii_op4(OP4)
    assert table.Q.shape == (1, 7, 10, 10)
    energy = LBF * INCH
    np.testing.assert_allclose(table.modal_stiffness, raw["KHH"] * energy, rtol=1e-12)
    np.testing.assert_allclose(table.modal_mass, raw["MHH"] * energy, rtol=1e-12)
    for p in range(7):
        np.testing.assert_allclose(table.Q[0, p], raw["QHHL"][:, 10 * p:10 * p + 10] * INCH**3, rtol=1e-12)
    assert table.semichord_ref == pytest.approx(REFC_IN / 2 * INCH, rel=1e-15)
    # first value in the file: KHH(1,1) = 1.336571171E+03 lbf·in
    assert table.modal_stiffness[0, 0] == pytest.approx(1336.571171 * 0.1129848290276167, rel=1e-9)
    fn = np.sqrt(np.diag(raw["KHH"]) / np.diag(raw["MHH"])) / (2 * np.pi)   # diagonal matrices
    np.testing.assert_allclose(table.natural_frequencies_hz, np.sort(fn), rtol=1e-10)
    assert table.method == "nastran" and table.metadata["regime"] == "subsonic"
    assert np.all(table.modal_damping == 0)         # no BHH in this file


def test_unit_conversion_leaves_the_flutter_point_unchanged(table):
    """Solving in the deck's own units (in, lbf·s²/in⁴) gives the same speed in in/s."""
    raw = read_ascii_op4(OP4)
    Q = raw["QHHL"].reshape(10, 7, 10).transpose(1, 0, 2)[None]
    deck = QTable([0.0], K_LIST, Q, raw["MHH"], raw["KHH"], np.zeros((10, 10)), REFC_IN / 2,
                  table.natural_frequencies_hz, "nastran", False, metadata={"k_interpolation": "linear"})
    in_deck_units = find_flutter(deck, 0.0, RHO_IN, speed_range=(100.0 / INCH, 600.0 / INCH))
    si = find_flutter(table, 0.0, RHO_IN * LBF_S2_PER_IN4, speed_range=(100.0, 600.0))
    assert si.flutter_speed == pytest.approx(in_deck_units.flutter_speed * INCH, rel=1e-8)
    assert si.flutter_frequency == pytest.approx(in_deck_units.flutter_frequency, rel=1e-8)


def test_ha145b_flutter_solution_is_consistent(table, tmp_path):
    """p-k and K on the imported table, linear interpolation in k as in the deck. The number
    is reported, not checked against Nastran (no reliable published figure at hand)."""
    rho = RHO_IN * LBF_S2_PER_IN4
    loaded = load_table(save_table(table, tmp_path / "ha145b.npz"))
    interp = QTableInterpolator(loaded)
    assert interp.k_interpolation == "linear"
    pk = find_flutter(interp, 0.0, rho)
    k = find_flutter(interp, 0.0, rho, method="k")
    assert pk.converged and pk.flutter_speed is not None
    assert abs(pk.flutter_speed / k.flutter_speed - 1) < 0.005
    assert abs(pk.flutter_frequency / k.flutter_frequency - 1) < 0.005
    # the flutter frequency lies near the second in-vacuo mode (the critical root)
    assert pk.critical_mode == 1
    assert 0.7 * table.natural_frequencies_hz[1] < pk.flutter_frequency < 1.1 * table.natural_frequencies_hz[1]
    assert pk.reduced_frequency == pytest.approx(2 * np.pi * pk.flutter_frequency * table.semichord_ref
                                                 / pk.flutter_speed, rel=1e-6)
    print(f"\nHA145B (not a reference): V_f = {pk.flutter_speed:.2f} m/s "
          f"({pk.flutter_speed / INCH:.0f} in/s), f_f = {pk.flutter_frequency:.3f} Hz, k = {pk.reduced_frequency:.4f}")


@pytest.mark.parametrize("kwargs, match", [
    (dict(reduced_frequencies=K_LIST[:6], reference_chord=REFC_IN), r"QHHL shape \(10, 70\): expected \(10, 60\)"),
    (dict(reduced_frequencies=K_LIST), r"exactly one of reference_chord"),
    (dict(reduced_frequencies=K_LIST, reference_chord=REFC_IN, units="furlong"), r"units = 'furlong'"),
    (dict(reduced_frequencies=K_LIST, reference_chord=-1.0), r"reference chord REFC \(--refc\) = -1.0"),
    (dict(reduced_frequencies=K_LIST, reference_chord=REFC_IN, qhh_name="QKKL"), r"no QKKL matrix"),
])
def test_bad_import_options(kwargs, match):
    with pytest.raises(TableError, match=match):
        import_op4(OP4, **kwargs)


def test_bad_import_files(tmp_path):
    with pytest.raises(TableError, match="Nastran OUTPUT4 file '.*none.op4': not found"):
        import_op4(tmp_path / "none.op4", reduced_frequencies=K_LIST, reference_chord=1.0)
    junk = tmp_path / "junk.op4"
    junk.write_text("this is not an OUTPUT4 file\n")
    with pytest.raises(TableError, match="junk.op4"):
        import_op4(junk, reduced_frequencies=K_LIST, reference_chord=1.0)
