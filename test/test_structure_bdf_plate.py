"""A cantilever square plate written as a Nastran deck (generated here, lbf-in-s),
read through the BDF path: CTRIA3 and CQUAD4 meshes against Leissa's converged
λ = ω a² √(ρh/D) = 3.471, 8.507, 21.29, 27.20, 30.96 (ν = 0.3); SPC vs SPC1; bulk
data without executive/case control."""
import numpy as np
import pytest

from solver_core import units
from solver_core.structure import load_bdf, solve_modes

LEISSA = np.array([3.471, 8.507, 21.29, 27.20, 30.96])
A_IN, H_IN, E_PSI, NU, RHO = 10.0, 0.05, 1.0e7, 0.3, 2.5e-4      # in, in, psi, -, lbf s^2/in^4


def write_deck(path, n, *, triangles=False, spc_card="SPC1", case_control=False):
    grid = lambda i, j: 1 + i + j * (n + 1)
    lines = ["SOL 103", "CEND", "SPC = 7", "BEGIN BULK"] if case_control else ["BEGIN BULK"]
    lines += ["MAT1    1       1.+7            .3      2.5-4",
              "PSHELL  1       1       .05     1               1",
              "PARAM   COUPMASS1"]
    for j in range(n + 1):
        for i in range(n + 1):
            lines.append(f"GRID    {grid(i, j):<8d}        {A_IN * i / n:<8.4f}{A_IN * j / n:<8.4f}0.0")
    eid = 1
    for j in range(n):
        for i in range(n):
            q = [grid(i, j), grid(i + 1, j), grid(i + 1, j + 1), grid(i, j + 1)]
            if triangles:
                for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
                    lines.append(f"CTRIA3  {eid:<8d}1       " + "".join(f"{g:<8d}" for g in tri))
                    eid += 1
            else:
                lines.append(f"CQUAD4  {eid:<8d}1       " + "".join(f"{g:<8d}" for g in q))
                eid += 1
    if spc_card == "SPC1":
        lines.append(f"SPC1    7       123456  1       THRU    {n + 1}")
    else:
        lines += [f"SPC     7       {grid(i, 0):<8d}123456  0.0" for i in range(n + 1)]
    lines.append("ENDDATA")
    path.write_text("\n".join(lines) + "\n")
    return path


def plate_lambda(model):
    rigidity = E_PSI * H_IN**3 / (12 * (1 - NU**2)) * units.LBF * units.INCH    # N m
    mass_per_area = RHO * units.LBF_S2_PER_IN4 * H_IN * units.INCH               # kg/m^2
    return solve_modes(model, 5).omega * (A_IN * units.INCH) ** 2 * np.sqrt(mass_per_area / rigidity)


def test_ctria3_plate_converges_to_leissa(tmp_path):
    errors = [np.abs(plate_lambda(load_bdf(write_deck(tmp_path / f"t{n}.bdf", n, triangles=True)))
                     / LEISSA - 1) for n in (8, 16)]
    # measured: 15 % (8x8x2), 1.7 % (16x16x2), 0.6 % (24x24x2)
    assert np.all(errors[1] < errors[0]) and errors[1].max() < 0.02, errors


def test_cquad4_plate_deck_matches_leissa(tmp_path):
    lam = plate_lambda(load_bdf(write_deck(tmp_path / "q.bdf", 16)))
    assert np.abs(lam / LEISSA - 1).max() < 0.01, lam            # measured 0.88 %


def test_spc_and_spc1_and_case_control_agree(tmp_path):
    one = load_bdf(write_deck(tmp_path / "a.bdf", 6))
    other = load_bdf(write_deck(tmp_path / "b.bdf", 6, spc_card="SPC", case_control=True))
    assert np.array_equal(one.constrained, other.constrained)
    assert np.allclose(solve_modes(one, 3).frequencies_hz, solve_modes(other, 3).frequencies_hz)


def test_a_deck_too_big_to_solve_is_refused_before_it_is_parsed(tmp_path, monkeypatch):
    """The memory check counts the deck's GRID cards before pyNastran reads any card: with a
    10 MB budget a 30 x 30 plate (961 grids, ~96 MB by the estimate) is refused, and the
    parser is never called."""
    import pytest

    from solver_core.resource_estimate import ResourceLimitError
    from solver_core.structure import bdf_deck

    def parser_called(*args, **kwargs):
        raise AssertionError("pyNastran was called on a deck the memory check refuses")
    monkeypatch.setattr(bdf_deck, "_run_pynastran", parser_called)
    monkeypatch.setenv("FLUTTER_CORE_MEMORY_LIMIT", "10M")
    deck = write_deck(tmp_path / "plate.bdf", 30)
    with pytest.raises(ResourceLimitError, match=r"^plate\.bdf: the plate model of 961 nodes needs"):
        load_bdf(deck)


def test_case_control_spc_that_is_no_set_id_is_one_line(tmp_path):
    """``SPC = G<bytes>1`` in case control: pyNastran stores the text and raises a TypeError
    when it is read as an integer (a traceback, found by the fuzz campaign)."""
    import pytest

    from solver_core.structure.errors import BdfImportError

    deck = write_deck(tmp_path / "plate.bdf", 2, case_control=True)
    deck.write_text(deck.read_text().replace("SPC = 7", "SPC = GARBAGE1"))
    with pytest.raises(BdfImportError, match=r"^plate\.bdf: case control SPC = 'GARBAGE1': must be "
                                             r"an SPC set id \(an integer\)$"):
        load_bdf(deck)


def test_control_characters_from_a_damaged_deck_are_escaped_in_the_one_line_error(tmp_path, capsys):
    """A vertical tab read from a damaged GRID id was printed raw: the error took two lines."""
    from solver_core.cli import main

    deck = write_deck(tmp_path / "plate.bdf", 2)
    text = deck.read_text().replace("GRID    1       ", "GRID    6\x0bQ     ", 1)
    deck.write_text(text)
    assert main(["modes", str(deck), "--n", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "6\\x0bQ" in err, err


def test_case_control_spc_of_a_set_the_deck_does_not_have_is_refused(tmp_path):
    """Case control asks for SPC set 7 and the bulk data has no SPC card at all (a deck cut
    short before its SPC1): it was solved as a free plate (rigid-body modes at 0 Hz, exit 0;
    found by the fuzz campaign). Nastran stops on a missing set; so does the import."""
    import pytest

    from solver_core.structure.errors import BdfImportError

    deck = write_deck(tmp_path / "plate.bdf", 2, case_control=True)
    deck.write_text("\n".join(line for line in deck.read_text().splitlines()
                              if not line.startswith("SPC1")) + "\n")
    with pytest.raises(BdfImportError, match=r"^plate\.bdf: case control SPC = 7: no such "
                                             r"SPC/SPC1/SPCADD set$"):
        load_bdf(deck)


def test_an_spc_set_holding_only_grids_no_element_connects_is_refused(tmp_path):
    """A deck whose root elements are gone (cut, damaged: the fuzz campaign's find) still
    constrains the root GRIDs, which now carry nothing: the plate was solved free, three 0 Hz
    modes with exit 0. Refused; with one root element left the constraint holds."""
    from solver_core.structure.errors import BdfImportError

    deck = write_deck(tmp_path / "plate.bdf", 2)
    text = deck.read_text()
    root_elements = ["CQUAD4  1       1       1       2       5       4       ",
                     "CQUAD4  2       1       2       3       6       5       "]
    assert all(line in text for line in root_elements)
    cut = tmp_path / "cut.bdf"
    cut.write_text("".join(line for line in text.splitlines(keepends=True)
                           if not any(line.startswith(r) for r in root_elements)))
    with pytest.raises(BdfImportError, match=r"^cut\.bdf: SPC set 7 constrains only GRIDs no "
                                             r"element connects \(1, 2, 3\): it holds nothing"):
        load_bdf(cut)
    one_left = tmp_path / "one_left.bdf"
    one_left.write_text("".join(line for line in text.splitlines(keepends=True)
                                if not line.startswith(root_elements[0])))
    # GRIDs 2 and 3 still carry element 2: clamped there, no rigid-body mode
    assert solve_modes(load_bdf(one_left), 3).omega.min() > 1.0


@pytest.mark.parametrize("components", ["", "0"])
def test_spc1_with_no_grid_components_is_refused_not_solved_free(tmp_path, components):
    """Nastran's SPC1 C: digits 1-6 for GRIDs, blank or 0 only for scalar points. A blank C
    fixed nothing, so the cantilever was solved as a free plate (three 0 Hz modes, exit 0;
    found by the fuzz campaign)."""
    from solver_core.structure.errors import BdfImportError

    deck = write_deck(tmp_path / "plate.bdf", 2)
    text = deck.read_text()
    assert "SPC1    7       123456  " in text
    deck.write_text(text.replace("SPC1    7       123456  ", f"SPC1    7       {components:<8}"))
    with pytest.raises(BdfImportError, match=r"SPC1 7: C = .*(required: the degrees of freedom|"
                                             r"must be the degrees of freedom of a GRID)"):
        load_bdf(deck)

