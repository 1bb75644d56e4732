"""A deck its SPCs hold has no zero-energy mode: such a "mode" is refused, never printed.

The fuzz campaign (run 5) cut a deck down to one root CTRIA3 (GRIDs 1, 4, 8; GRID 1 clamped)
that holds the rest of the plate by the one GRID 8 it shares with it; ``modes`` answered
0 Hz with exit 0. The triangle alone, clamped at one corner, shows why: it has a motion of
zero strain energy there (its stiffness matrix on the free DOF is singular), which no
support of a real wing leaves free."""
from __future__ import annotations

import numpy as np
import pytest

from solver_core.structure import load_bdf, solve_modes
from solver_core.structure.errors import StructureInputError
from solver_core.structure.modes import check_supported_modes

HEAD = """GRID    1               0.      0.      0.
GRID    4               0.2709854.0924280.
GRID    8               5.0512728.1848560.
CTRIA3  1       1       1       4       8
"""
TAIL = """PSHELL  1       1       0.035   1
MAT1    1       2.3715+7        0.2732340.238561
PARAM   WTMASS  0.00259
SPC1    1       123456  1
ENDDATA
"""
REST = """GRID    5               5.02265 4.0924280.
GRID    6               9.7743154.0924280.
GRID    7               0.5419718.1848560.
GRID    9               9.5605738.1848560.
GRID    10              0.81295612.277280.
GRID    11              5.07989312.277280.
GRID    12              9.34683112.277280.
CTRIA3  7       1       5       6       9
CTRIA3  8       1       5       9       8
CTRIA3  9       1       7       8       11
CTRIA3  10      1       7       11      10
CTRIA3  11      1       8       9       12
CTRIA3  12      1       8       12      11
"""


def write(tmp_path, text, name="deck.dat"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("body", ["", REST], ids=["one triangle", "run-5 deck"])
def test_a_supported_deck_with_a_zero_energy_mode_is_refused(tmp_path, capsys, body):
    from solver_core.cli import main

    path = write(tmp_path, HEAD + body + TAIL)
    for extra in ([], ["--no-guyan"]):
        assert main(["modes", str(path), "--n", "2", "--json", *extra]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert "mode 1 is no vibration" in captured.err and "Traceback" not in captured.err


def test_the_one_triangle_has_a_singular_stiffness_on_its_free_dof(tmp_path):
    """Independent of the eigensolver: the smallest eigenvalue of K on the free DOF is zero
    to round-off (the triangle's zero-energy mode), so no positive frequency exists."""
    from solver_core.structure.assembly import assemble

    model = load_bdf(write(tmp_path, HEAD + TAIL))
    stiffness, _ = assemble(model)
    free = ~model.constrained.reshape(-1)
    eig = np.linalg.eigvalsh(stiffness.toarray()[np.ix_(free, free)])
    assert abs(eig[0]) <= 1e-13 * eig[-1]


def test_the_bundled_decks_first_mode_is_far_above_the_zero_energy_bound():
    """The margin behind ZERO_ENERGY_RATIO: the HA145 deck's first mode is far above it."""
    from solver_core.resources import data_path

    deck = data_path("nastran", "ha145_15deg_swept_wing", "ha145_structure_aluminium.bdf")
    modal = solve_modes(load_bdf(deck), 1)
    omega2 = (2 * np.pi * modal.frequencies_hz[0]) ** 2
    assert modal.zero_energy_omega2 > 0
    assert omega2 > 1e5 * modal.zero_energy_omega2
    check_supported_modes(modal, "deck")


def test_a_mode_just_below_the_bound_is_refused_one_above_it_passes():
    modal = solve_modes(load_bdf_tiny(), 1)
    import dataclasses

    bound = modal.zero_energy_omega2

    at = dataclasses.replace(modal, frequencies_hz=np.array([np.sqrt(0.999 * bound) / (2 * np.pi)]))
    with pytest.raises(StructureInputError, match="mode 1 is no vibration"):
        check_supported_modes(at, "deck")
    above = dataclasses.replace(modal, frequencies_hz=np.array([np.sqrt(2 * bound) / (2 * np.pi)]))
    check_supported_modes(above, "deck")


def load_bdf_tiny():
    from solver_core.resources import data_path

    return load_bdf(data_path("nastran", "ha145_15deg_swept_wing", "ha145_structure_magnesium.bdf"))


def test_modes_read_from_a_file_are_not_judged(tmp_path):
    from solver_core.structure import load_modes, save_modes

    modal = solve_modes(load_bdf_tiny(), 1)
    save_modes(modal, tmp_path / "m.npz")
    assert load_modes(tmp_path / "m.npz").zero_energy_omega2 is None


def test_a_grid_moved_far_away_is_refused_with_the_reason(tmp_path, capsys):
    """Run 4's find: GRID 16 of a 24-triangle deck moved from x = 7.5 in to 1024 in. Its
    1000-inch slivers give a mode near 0.004 Hz below what round-off leaves of zero in this
    model (1e-13·‖K‖/‖M‖), and the next mode's ω² is then only good to ~1e-4."""
    from solver_core.cli import main

    rows = [(0.0, 1.000005, 2.00001), (1.500213, 2.483551, 3.466889), (3.000426, 3.967097, 4.933769),
            (4.500639, 5.450644, 6.400648), (6.000852, 6.93419, 7.867528), (1024.0, 8.417736, 9.334407),
            (9.001278, 9.901282, 10.80129)]
    lines = []
    for j, xs in enumerate(rows):
        for i, x in enumerate(xs):
            lines.append(f"GRID    {3 * j + i + 1:<8}        {f'{x:.6f}'[:8]}"
                         f"{f'{3.097538 * j:.6f}'[:8]}0.")
    eid = 0
    for j in range(6):
        for i in range(2):
            a, b = 3 * j + i + 1, 3 * j + i + 2
            c, d = a + 3, b + 3
            for tri in ((a, b, d), (a, d, c)):
                eid += 1
                lines.append("CTRIA3  " + "".join(f"{v:<8}" for v in (eid, 1, *tri)))
    text = "\n".join(lines) + """
PSHELL  1       1       0.12    1
MAT1    1       2.635+7 1.0135+7        0.211259
PARAM   WTMASS  0.00259
SPC1    1       123456  1       2       3
ENDDATA
"""
    path = write(tmp_path, text)
    assert main(["modes", str(path), "--n", "3", "--json"]) == 2
    err = capsys.readouterr().err
    assert "mode 1 is no vibration" in err and "far from the others" in err
    # the same deck with GRID 16 where it was has three real modes
    assert main(["modes", str(write(tmp_path, text.replace("1024.000", "7.501065"), "ok.dat")),
                 "--n", "3", "--json"]) == 0
