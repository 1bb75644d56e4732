"""``flutter-core modes`` through solver_core.cli.main."""
import json
from pathlib import Path

import numpy as np
import pytest

from reference_data import HA145_DECKS, require

from solver_core.cli import main
from solver_core.structure import load_modes

ROOT = Path(__file__).resolve().parents[1]
WING = ROOT / "config" / "wings" / "ha145_aluminium.yaml"
DECK = HA145_DECKS / "ha145_structure_aluminium.bdf"


def test_modes_json_for_the_bundled_wing(capsys, tmp_path):
    out_file = tmp_path / "modes.npz"
    assert main(["modes", str(WING), "--n", "4", "--json", "--write-modes", str(out_file)]) == 0
    result = json.loads(capsys.readouterr().out)
    f = np.array(result["frequencies_hz"])
    assert f.shape == (4,) and np.all(np.diff(f) > 0)
    # the wing file models the Nastran deck's root support (two clamped patches); its
    # first mode on the file's own mesh against the deck's recorded 34.344 Hz (the
    # converged comparison is in test_structure_wing.py / test_structure_root_support.py)
    assert f[0] == pytest.approx(34.344, rel=0.03)
    assert np.allclose(result["mass_normalised_modal_mass"], 1.0)
    assert np.all(np.array(result["modal_mass_unit_peak_kg"]) > 0)
    modes = load_modes(out_file)
    assert np.allclose(modes.frequencies_hz, f)


def test_modes_table_for_the_deck(capsys):
    assert main(["modes", str(require(DECK)), "--n", "2"]) == 0
    text = capsys.readouterr().out
    assert "frequency (Hz)" in text
    assert "34.3" in text.splitlines()[-2]          # Nastran: 34.344 Hz


def test_modes_bad_input_is_one_line(capsys, tmp_path):
    assert main(["modes", str(tmp_path / "absent.yaml")]) == 2
    assert "not found" in capsys.readouterr().err
    junk = tmp_path / "junk.bdf"
    junk.write_text("just some words\n")
    assert main(["modes", str(junk)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flutter-core modes: error:") and len(err.strip().splitlines()) == 1
    assert main(["modes", str(WING), "--n", "0"]) == 2
    assert "--n = 0" in capsys.readouterr().err
