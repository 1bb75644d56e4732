"""Nastran decks whose numbers make no sense are refused, never computed with (issue 15).

Every value the import reads has a physical range in SI (solver_core.structure.bdf_cards.RANGES),
every field is read from its text exactly (solver_core.numtext), and a refusal names the file,
the line, the card, its id, the field and the text as written. An INCLUDE is expanded by the
import itself: a file that is not a deck is named by file and line, never echoed; a directory
or a device says so. Decks are the shipped HA145 aluminium deck with one line changed.
"""
import os
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings, strategies as st
from reference_data import HA145_DECKS, require

from solver_core import units
from solver_core.cli import main
from solver_core.errors import InputError
from solver_core.structure import BdfImportError, load_bdf, solve_modes

DECK = HA145_DECKS / "ha145_structure_aluminium.bdf"


@pytest.fixture(scope="module")
def lines():
    return require(DECK).read_text().splitlines()


def line_of(lines, start: str) -> int:
    """The 1-based number of the first line starting with ``start``."""
    return next(i for i, line in enumerate(lines, 1) if line.startswith(start))


def deck_with(tmp_path, lines, start, new, name="deck.bdf"):
    """The deck with the line starting ``start`` replaced by ``new`` (may hold several lines)."""
    out = list(lines)
    out[line_of(lines, start) - 1] = new
    path = tmp_path / name
    path.write_text("\n".join(out) + "\n")
    return path


def added(tmp_path, lines, card, name="deck.bdf"):
    """The deck with ``card`` (lines) added before ENDDATA."""
    return deck_with(tmp_path, lines, "ENDDATA", card + "\nENDDATA", name)


# line numbers in the shipped deck (the deck's own text, checked here so a test names them)
CQUAD4_1, MAT1_LINE, WTMASS_LINE, PSHELL_LINE, GRID40_LINE = 15, 99, 102, 103, 98
ASET1_LINE, SPC1_LINE = 14, 104


def test_the_line_numbers_used_below(lines):
    assert lines[CQUAD4_1 - 1].startswith("CQUAD4  1 ") and lines[CQUAD4_1].startswith("+M00000")
    assert lines[MAT1_LINE - 1].startswith("MAT1")
    assert lines[WTMASS_LINE - 1].startswith("PARAM   WTMASS")
    assert lines[PSHELL_LINE - 1].startswith("PSHELL")
    assert lines[GRID40_LINE - 1].startswith("GRID    40")
    assert lines[ASET1_LINE - 1].startswith("ASET1   3       26      THRU    40")
    assert lines[SPC1_LINE - 1].startswith("SPC1    1       6       1       THRU    40")


# (line start, replacement, expected message after "deck.bdf, line N: ")
OUT_OF_RANGE = [
    # overflow tracebacks before
    ("PSHELL", "PSHELL  1       1       1.+300  1               1",
     PSHELL_LINE, "PSHELL 1: T = 1.+300: 2.54e+298 m is outside the physical range 0 or [1e-06, 1] m"),
    ("MAT1", "MAT1    1       9.2+300         .3      0.097464",
     MAT1_LINE, "MAT1 1: E = 9.2+300: 6.343e+304 Pa is outside the physical range [1000, 1e+13] Pa"),
    # exit 0 with infinite frequencies and NaN modal masses before
    ("PARAM   WTMASS", "PARAM   WTMASS  0.0",
     WTMASS_LINE, "PARAM WTMASS: V1 = 0.0: 0 is outside the physical range [1e-06, 1e+06]"),
    # accepted before (read as "blank": PSHELL T)
    ("+M00000", "+M00000                 0.0     0.0     -.041   .041",
     CQUAD4_1, "CQUAD4 1: T3 = -.041: -0.001041 m is outside the physical range 0 or [1e-06, 1] m"),
    # RuntimeWarnings, then 'CQUAD4 28: area = nan m^2' without the file, before
    ("GRID    40", "GRID    40              3.55099 5.5251  1.+300",
     GRID40_LINE, "GRID 40: X3 = 1.+300: 2.54e+298 m is outside the physical range [-1000, 1000] m"),
    ("GRID    40", "GRID    40              3.55099 5.5251  1.+999",
     GRID40_LINE, "GRID 40: X3 = 1.+999: beyond the range of a double"),
    ("GRID    40", "GRID    40              nan     5.5251  0.0",
     GRID40_LINE, "GRID 40: X1 = nan: not a real number"),
    ("GRID    40", "GRID    40              inf     5.5251  0.0",
     GRID40_LINE, "GRID 40: X1 = inf: not a real number"),
    ("GRID    40", "GRID    40              3_5.1   5.5251  0.0",   # pyNastran: 35.1
     GRID40_LINE, "GRID 40: X1 = 3_5.1: not a real number"),
    ("GRID    40", "GRID    40              3       5.5251  0.0",   # Nastran: a real needs a point
     GRID40_LINE, "GRID 40: X1 = 3: not a real number"),
    ("MAT1", "MAT1    1       9.2418+6        .3      -.097464",
     MAT1_LINE, "MAT1 1: RHO = -.097464: -2698 kg/m³ (× PARAM WTMASS .0025901) is outside"),
    ("MAT1", "MAT1    1       9.2418+6        .6      0.097464",
     MAT1_LINE, "MAT1 1: NU = .6: must be in (-1, 0.5)"),
    ("MAT1", "MAT1    1       9.2418+63.4993+6        ",
     MAT1_LINE, "MAT1 1: RHO = (blank): required for modes"),
    ("PSHELL", "PSHELL  1       1       .041    1       0.0     1",
     PSHELL_LINE, "PSHELL 1: 12I/T**3 = 0.0: 0 is outside the physical range [0.001, 1000]"),
    ("PSHELL", "PSHELL  1       1       .041    1               1               -1.",
     PSHELL_LINE, "PSHELL 1: NSM = -1.: -703.1 kg/m² (× PARAM WTMASS .0025901) is outside"),
    ("+M00000", "+M00000         2       0.0     0.0     .041    .041",
     CQUAD4_1, "CQUAD4 1: TFLAG = 2: must be 0 (thicknesses) or 1 (factors of PSHELL T)"),
    ("+M00000", "+M00000                 0.0     0.0     .041    .041    7",
     CQUAD4_1, "CQUAD4 1: field 15 = 7: CQUAD4 has nothing in field 15"),
    # pyNastran expanded the range into a list: 2.5 GB and 15 min (SPC1), 1.7 GB in 8 s (ASET1)
    ("SPC1    1       6       1       THRU    40", "SPC1    1       6       1       THRU    99999999",
     SPC1_LINE, "SPC1 1: G (fields 3-5) = 1 THRU 99999999: 99999999 ids, more than the 1000000"),
    ("ASET1   3       26      THRU    40", "ASET1   3       26      THRU    99999999",
     ASET1_LINE, "ASET1 3: G (fields 2-4) = 26 THRU 99999999: 99999974 ids, more than the 1000000"),
    ("SPC1    1       6       1       THRU    40", "SPC1    1       6       40      THRU    1",
     SPC1_LINE, "SPC1 1: G (fields 3-5) = 40 THRU 1: the range must go up"),
]


@pytest.mark.parametrize("start, new, line, message", OUT_OF_RANGE,
                         ids=[f"{m.split(':')[0]}:{m.split(':')[1].strip()[:24]}" for *_, m in OUT_OF_RANGE])
def test_a_value_outside_its_range_is_refused_naming_file_line_card_field_and_text(
        tmp_path, lines, start, new, line, message):
    path = deck_with(tmp_path, lines, start, new)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(BdfImportError) as info:
            load_bdf(path)
    assert str(info.value).startswith(f"deck.bdf, line {line}: {message}"), str(info.value)


@pytest.mark.parametrize("card, message", [
    # 0 Hz for the first mode before
    ("CONM2   500     40              1.+300", "CONM2 500: M = 1.+300: 4.536e+299 kg (× PARAM WTMASS "
                                             ".0025901) is outside the physical range [0, 1e+06] kg"),
    ("CONM2   500     40              1.-4    1.+6", "CONM2 500: X1 = 1.+6: 2.54e+04 m is outside"),
    ("CONM2   500     40              1.-4\n        -1.", "CONM2 500: I11..I33 = -1. (blank) (blank) "
                                                      "(blank) (blank) (blank): not an inertia"),
    ("CONM2   500     40      1       1.-4", "CONM2 500: CID = 1: only 0 (the basic system)"),
    # the same element id twice, different cards
    ("CQUAD4  1       1       1       2       10      9", "CQUAD4 1: the element id 1 is also CQUAD4 1 "
                                                         "at deck.bdf, line 15"),
    ("CONM2   28      40              1.-4", "CONM2 28: the element id 28 is also CQUAD4 28 at deck.bdf, "
                                            "line 55"),
    # degenerate elements: collinear and repeated corners (an area of 0; warnings before)
    # GRID 41 halfway between GRIDs 1 and 2: area 0 in exact arithmetic (rounding leaves < 1e-20)
    ("GRID    41              .1057455.39465  0.0\nCTRIA3  100     1       1       2       41",
     r"CTRIA3 100: G1..G3 = 1 2 41: area (0|\d\.\d+e-2\d) m² for a longest edge of 0\.0208 m: degenerate"),
    ("CQUAD4  100     1       1       2       2       9", r"CQUAD4 100: G1..G4 = 1 2 2 9: a GRID repeats"),
    # a sliver: base .258819 in, height 1e-7 in: area 1.294e-8 in² = 8.35e-12 m², below 1e-6 of
    # the longest edge (0.006574 m) squared
    ("GRID    41              .1      1.-7    0.0\nCTRIA3  100     1       1       41      9",
     r"CTRIA3 100: G1..G3 = 1 41 9: area 8\.35e-12 m² for a longest edge of 0\.00657 m: degenerate"),
    ("CBAR    100     7       1       2       0.0     0.0     1.0", "card CBAR 100: unsupported"),
])
def test_added_cards_that_make_no_sense_are_refused(tmp_path, lines, card, message):
    path = added(tmp_path, lines, card)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(BdfImportError) as info:
            load_bdf(path)
    pattern = message if message.startswith(("CTRIA3", "CQUAD4 100")) else re.escape(message)
    assert re.match(r"deck\.bdf, line \d+: " + pattern, str(info.value)), str(info.value)


def test_the_shipped_values_are_read_from_their_text_exactly(lines):
    # reference: the deck's text (MAT1 9.2418+6 psi, .097464 x WTMASS .0025901; GRID 40)
    model = load_bdf(DECK)
    assert model.youngs_modulus[0] == pytest.approx(9.2418e6 * units.PSI, rel=1e-15)
    assert model.density[0] == pytest.approx(0.097464 * 0.0025901 * units.LBF_S2_PER_IN4, rel=1e-15)
    assert model.node_xyz[-1, 0] == pytest.approx(3.55099 * units.INCH, rel=1e-15)


# --- files: INCLUDE, directories, devices ---------------------------------------------------

def split_deck(tmp_path, lines, include_text, name="props.bdf"):
    """The deck with its MAT1 and PSHELL moved into an INCLUDE file ``name``."""
    moved = [line for line in lines if line.startswith(("MAT1", "PSHELL"))]
    main_lines = [line for line in lines if not line.startswith(("MAT1", "PSHELL"))]
    (tmp_path / name).write_text(include_text(moved))
    main_lines.insert(main_lines.index("ENDDATA"), f"INCLUDE '{name}'")
    path = tmp_path / "main.bdf"
    path.write_text("\n".join(main_lines) + "\n")
    return path


def test_an_include_is_read_and_its_errors_name_the_included_file_and_its_line(tmp_path, lines):
    path = split_deck(tmp_path, lines, lambda moved: "\n".join(moved) + "\n")
    np.testing.assert_allclose(solve_modes(load_bdf(path), 2).frequencies_hz,
                               solve_modes(load_bdf(DECK), 2).frequencies_hz, rtol=1e-12)
    bad = split_deck(tmp_path, lines, lambda moved: "$ properties\n" + "\n".join(moved).replace(
        ".041    1", "-.041   1") + "\n")
    with pytest.raises(BdfImportError, match=r"^props\.bdf, line 3: PSHELL 1: T = -\.041:"):
        load_bdf(bad)


def test_an_include_of_a_file_that_is_not_a_deck_never_echoes_it(tmp_path, lines, monkeypatch):
    secret = tmp_path / "accounts"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n")
    path = added(tmp_path, lines, f"INCLUDE '{secret}'")
    with pytest.raises(BdfImportError) as info:
        load_bdf(path)
    message = str(info.value)
    # before: "card ROOT:X:0 ?: unsupported", the file's first field
    assert message == f"{secret}, line 1: not a Nastran bulk-data card (is the file a Nastran deck?)"
    assert "root" not in message.replace(str(secret), "")


@pytest.mark.parametrize("target, message", [
    ("{tmp}", "is a directory, not a regular file"),
    (os.devnull, "is a character device, not a regular file"),
    ("{tmp}/absent.bdf", "absent.bdf': not found"),
    ("{tmp}/deck.bdf", "includes a file that is including it"),
])
def test_include_targets_that_are_not_files_say_what_they_are(tmp_path, lines, monkeypatch, target, message):
    monkeypatch.chdir(tmp_path)
    path = added(tmp_path, lines, f"INCLUDE '{target.format(tmp=tmp_path)}'")
    before = set(os.listdir(tmp_path))
    with pytest.raises(BdfImportError, match=rf"^deck\.bdf, line 107: INCLUDE.*{message}$"):
        load_bdf(path)
    # pyNastran's own INCLUDE handling wrote pyNastran_crash.bdf into the working directory
    assert set(os.listdir(tmp_path)) == before


def test_a_quoted_include_name_may_continue_on_the_next_line(tmp_path, lines):
    sub = tmp_path / "sub"
    sub.mkdir()
    path = split_deck(sub, lines, lambda moved: "\n".join(moved) + "\n", name="props.bdf")
    text = path.read_text().replace("INCLUDE 'props.bdf'", "INCLUDE 'sub/\n        props.bdf'")
    main = tmp_path / "main.bdf"
    main.write_text(text)
    assert load_bdf(main).n_nodes == 40


def test_a_directory_a_device_and_a_fifo_given_as_the_deck_say_so(tmp_path, capsys):
    fifo = tmp_path / "pipe.bdf"
    os.mkfifo(fifo)
    for path, what in ((tmp_path, "is a directory"), (os.devnull, "is a character device"),
                       (fifo, "is a FIFO")):
        with pytest.raises(BdfImportError, match=what):
            load_bdf(path)
        assert main(["modes", str(path)]) == 2            # before: "not found" for all three
        assert what in capsys.readouterr().err


@pytest.mark.parametrize("start, new", [(s, n) for s, n, *_ in OUT_OF_RANGE[:5]])
def test_the_cli_prints_one_line_and_no_warning(tmp_path, lines, capsys, start, new):
    path = deck_with(tmp_path, lines, start, new)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["modes", str(path), "--n", "2"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("flutter-core modes: error: deck.bdf, line")


# --- property: one mutated field of a card --------------------------------------------------

def card_slots(lines):
    """(line index, slot) of every 8-column field of the deck's bulk data (slot 1..8)."""
    begin = lines.index("BEGIN BULK")
    return [(i, k) for i, line in enumerate(lines) if i > begin and not line.startswith(("$", "ENDDATA"))
            for k in range(1, 9)]


def field_texts():
    real = st.floats(allow_nan=True, allow_infinity=True)
    nastran = st.builds(lambda v, style: style(v), real, st.sampled_from([
        lambda v: f"{v:.3g}", lambda v: f"{v:.2E}".replace("E", ""), lambda v: f"{v:.4f}",
        lambda v: repr(v), lambda v: f"{v:.1E}"]))
    junk = st.text(alphabet=" 0123456789.+-EeDnaifTHRU_", max_size=10)
    named = st.sampled_from(["", "0", "0.", "-1.", "1.+300", "1.-300", "nan", "inf", "THRU", "123456",
                             "7", "1.+38", "-.041", "99999999", "1.+999", "١.٠"])
    return st.one_of(nastran, junk, named, st.integers(-10**9, 10**9).map(str))


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_one_mutated_card_field_gives_consistent_modes_or_one_error(tmp_path, lines, data):
    i, k = data.draw(st.sampled_from(card_slots(lines)), label="slot")
    text = data.draw(field_texts(), label="text")
    line = lines[i].ljust(80)
    mutated = (line[:8 * k] + text[:8].ljust(8) + line[8 * k + 8:]).rstrip()
    out = list(lines)
    out[i] = mutated
    path = tmp_path / "mutated.bdf"
    path.write_text("\n".join(out) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # no RuntimeWarning before the answer
        try:
            modes = solve_modes(load_bdf(path), 2)
        except InputError as exc:
            message = str(exc)
            assert "mutated.bdf" in message and "\n" not in message, message
            event("refused")
            return
    event("accepted")
    f = modes.frequencies_hz
    assert np.all(np.isfinite(f)) and np.all(f >= 0) and np.all(np.diff(f) >= 0), f
    mass = modes.unit_deflection_mass()
    assert np.all(np.isfinite(mass)) and np.all(mass > 0), mass


def test_a_deck_larger_than_the_bound_is_refused_before_it_is_read(tmp_path, lines, monkeypatch):
    # the bound (16 MiB) scaled down to the shipped deck (5268 bytes) to test it without 16 MiB
    import solver_core.structure.bdf_deck as bdf_deck
    monkeypatch.setattr(bdf_deck, "MAX_DECK_BYTES", 5000)
    with pytest.raises(BdfImportError, match=r"ha145_structure_aluminium\.bdf: is 5268 bytes \(5\.14 KiB\); "
                                             r"a Nastran deck is refused above 5000 bytes"):
        load_bdf(DECK)
    monkeypatch.setattr(bdf_deck, "MAX_DECK_BYTES", 5300)
    path = split_deck(tmp_path, lines, lambda moved: "\n".join(moved) + "\n" + "$" * 100 + "\n")
    with pytest.raises(BdfImportError, match=r"main\.bdf, line 105: INCLUDE: .*props\.bdf: is \d+ bytes "
                                             r".*; a Nastran deck is refused above \d+ bytes"):
        load_bdf(path)


def test_the_last_card_of_a_deck_without_enddata_is_named_at_its_own_line(tmp_path, lines):
    # pyNastran placed that card at the deck's last line (here the empty one after it)
    out = [line for line in lines if line != "ENDDATA"]
    out[-1] = "SPC1    1       12345   nan"
    path = tmp_path / "open.bdf"
    path.write_text("\n".join(out) + "\n\n")
    with pytest.raises(BdfImportError, match=r"^open\.bdf, line 106: SPC1 1: G \(field 3\) = nan:"):
        load_bdf(path)
    assert lines[105] == "SPC1    1       12345   25"
