"""``flutter-core modes`` through solver_core.cli.main."""
import json
from pathlib import Path

import numpy as np
import pytest

from solver_core.cli import main
from solver_core.structure import load_modes

ROOT = Path(__file__).resolve().parents[1]
WING = ROOT / "config" / "wings" / "ha145_aluminium.yaml"
DECK = Path("/work/shared/benchmarks/ha145_15deg_swept_wing/ha145_structure_aluminium.bdf")


def test_modes_json_for_the_bundled_wing(capsys, tmp_path):
    out_file = tmp_path / "modes.npz"
    assert main(["modes", str(WING), "--n", "4", "--json", "--write-modes", str(out_file)]) == 0
    result = json.loads(capsys.readouterr().out)
    f = np.array(result["frequencies_hz"])
    assert f.shape == (4,) and np.all(np.diff(f) > 0)
    # the 16 x 24 mesh of the file is within 1 % of the 32 x 48 mesh (38.59, 228.87,
    # 261.94, 650.95 Hz measured), see test_structure_wing.py for the Nastran comparison
    assert f[0] == pytest.approx(38.6, rel=0.01)
    assert np.allclose(result["mass_normalised_modal_mass"], 1.0)
    assert np.all(np.array(result["modal_mass_unit_peak_kg"]) > 0)
    modes = load_modes(out_file)
    assert np.allclose(modes.frequencies_hz, f)


def test_modes_table_for_the_deck(capsys):
    if not DECK.is_file():
        pytest.skip("shared benchmark deck not present")
    assert main(["modes", str(DECK), "--n", "2"]) == 0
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
