"""Hostile and absurd wing files (issue 15): every one ends in a loaded wing of sensible values
or in one line naming the file, the field and the value as written — never a traceback, a
number the user did not write, a hang or a memory blow-up.

The files are the bundled HA145 wing with one line changed, written here.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from solver_core.strict_yaml import parse_yaml
from solver_core.wing import WingError, load_wing

REPO = Path(__file__).resolve().parents[1]
BASE = (REPO / "config" / "wings" / "ha145_aluminium.yaml").read_text()


def wing_text(old: str, new: str) -> str:
    """The bundled HA145 aluminium file with the text ``old`` (present once) replaced."""
    assert BASE.count(old) == 1, old
    return BASE.replace(old, new)


def write(tmp_path, text: str, name: str = "w.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def run_cli(*args, cap_bytes: int = 3_000_000_000, timeout: float = 120.0):
    """``python -m solver_core ARGS`` under an address-space cap; (status, stderr)."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    out = subprocess.run(["prlimit", f"--as={cap_bytes}", sys.executable, "-m", "solver_core",
                          *map(str, args)], capture_output=True, text=True, timeout=timeout,
                         env=env, cwd=REPO)
    return out.returncode, out.stderr


# --- 1. numbers as written -----------------------------------------------------------------

NUMBER_FORMS = [
    # (old text, new text, field, what the message says after "<field> = <text>: ")
    ("n_chord: 16 ", "n_chord: 1:0 ", "structural_mesh.n_chord", "1:0: not a plain decimal "
     "number (write digits with an optional point and exponent, e.g. 16, 0.041, 9.2418e6; "
     "YAML 1.1 reads it as 60, base 60 (sexagesimal))"),
    ("n_chord: 16 ", "n_chord: 020 ", "structural_mesh.n_chord", "020: not a plain decimal "
     "number (write digits with an optional point and exponent, e.g. 16, 0.041, 9.2418e6; "
     "YAML 1.1 reads it as 16, octal)"),
    ("n_chord: 16 ", "n_chord: 1_6 ", "structural_mesh.n_chord", "1_6: not a plain decimal"),
    ("n_chord: 16 ", "n_chord: 0x10 ", "structural_mesh.n_chord", "0x10: not a plain decimal"),
    ("n_chord: 16 ", "n_chord: 16.0 ", "structural_mesh.n_chord", "16.0: must be an integer"),
    ("n_chord: 16 ", "n_chord: 1.6e1 ", "structural_mesh.n_chord", "1.6e1: must be an integer"),
    ("semispan: 5.5251", "semispan: 5:30", "planform.semispan", "5:30: not a plain decimal "
     "number (write digits with an optional point and exponent, e.g. 16, 0.041, 9.2418e6; "
     "YAML 1.1 reads it as 330, base 60 (sexagesimal))"),
    ("semispan: 5.5251", "semispan: 0_5.5", "planform.semispan", "0_5.5: not a plain decimal"),
    ("semispan: 5.5251", "semispan: '5.5251'", "planform.semispan",
     "'5.5251': must be a number, not quoted text (write it without quotes)"),
    ("semispan: 5.5251", "semispan: 1" + "0" * 399, "planform.semispan",
     "1" + "0" * 56 + "...: a number of 400 characters: more than 40 is not a measured value"),
    ("semispan: 5.5251", "semispan: 1e400", "planform.semispan", "1e400: must be finite"),
    ("semispan: 5.5251", "semispan: .nan", "planform.semispan", ".nan: must be finite"),
    ("clustering: uniform", "clustering: off", "aero_mesh.clustering",
     "'off': must be one of uniform, cosine"),
]


@pytest.mark.parametrize("old, new, field, message", NUMBER_FORMS,
                         ids=[f"{c[2]}:{c[1][-12:]}" for c in NUMBER_FORMS])
def test_numbers_are_read_as_written_or_refused_naming_the_text(tmp_path, old, new, field,
                                                                message):
    """YAML 1.1 reads 1:0 as 60, 020 as 16, 1_6 as 16, 0x10 as 16 and off as False; a
    16.0 was reported as "16". Each is now refused with the text exactly as written."""
    path = write(tmp_path, wing_text(old, new))
    with pytest.raises(WingError) as info:
        load_wing(path)
    text = str(info.value)
    assert text.startswith(f"{path}: {field} = {message}"), text
    assert "\n" not in text and info.value.field == field


def test_a_plain_exponent_and_a_signed_one_are_the_numbers_written(tmp_path):
    """9.2418e6 (YAML 1.1: a string) and 9.2418E+6 are both the number 9 241 800 psi."""
    psi = 0.45359237 * 9.80665 / 0.0254**2
    for form in ("9.2418e6", "9.2418E+6", "9241800", "9241800."):
        path = write(tmp_path, wing_text("youngs_modulus: 9.2418e6", f"youngs_modulus: {form}"))
        assert load_wing(path).material.youngs_modulus == pytest.approx(9.2418e6 * psi,
                                                                        rel=1e-15)


def test_a_value_in_a_message_is_the_text_of_the_file(tmp_path):
    """A range error on 9.5e1 says "9.5e1", not a float's repr."""
    path = write(tmp_path, wing_text("leading_edge_sweep_deg: 15.0",
                                     "leading_edge_sweep_deg: 9.5e1"))
    with pytest.raises(WingError, match=re.escape(
            f"{path}: planform.leading_edge_sweep_deg = 9.5e1: must be")):
        load_wing(path)


def test_params_files_read_the_same_by_the_strict_reader():
    """The node params files (read by rcl for the nodes, by PyYAML in tests and tools) have
    no YAML 1.1 number forms: the strict reader reads them to the same values."""
    import yaml
    for path in sorted((REPO / "config").glob("*.yaml")):
        text = path.read_text()
        assert parse_yaml(text, str(path)) == yaml.safe_load(text), path


# --- 2. bounded input --------------------------------------------------------------------

def test_a_file_far_larger_than_a_wing_file_is_refused_before_parsing(tmp_path):
    """A 50 MB YAML list of 25 million items took 140 s and 3.5 GB before a traceback."""
    path = tmp_path / "big.yaml"
    path.write_bytes(b"name: [" + b"0," * 25_000_000 + b"0]\n")
    size = path.stat().st_size
    with pytest.raises(WingError) as info:
        load_wing(path)
    assert str(info.value) == (f"{path}: is {size} bytes (47.7 MiB); a wing file is refused "
                               "above 1048576 bytes (1 MiB)")


def test_a_valid_wing_padded_beyond_the_limit_is_refused(tmp_path):
    """The limit is on the file, not on what it parses to: 1 MiB + 1 byte of comment."""
    text = BASE + "#" * ((1 << 20) + 1 - len(BASE.encode()) - 1) + "\n"
    path = write(tmp_path, text)
    assert path.stat().st_size == (1 << 20) + 1
    with pytest.raises(WingError, match=re.escape(f"{path}: is 1048577 bytes")):
        load_wing(path)


@pytest.mark.parametrize("text, message", [
    ("name: " + "[" * 5000 + "]" * 5000 + "\n", "line 1: collections nested more than 8 deep"),
    ("name:\n" + "".join(" " * i + "- \n" for i in range(1, 40)),
     "collections nested more than 8 deep"),
    ("name: [" + "0, " * 3000 + "0]\n", "more than 2000 YAML nodes"),
])
def test_deep_nesting_and_many_nodes_are_refused_before_composing(tmp_path, text, message):
    """Nesting 5,000 deep gave a 3,000-line RecursionError from PyYAML's composer."""
    path = write(tmp_path, text)
    with pytest.raises(WingError) as info:
        load_wing(path)
    assert str(info.value).startswith(f"{path}: ") and message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("command, kind", [("modes", "directory"), ("steady", "directory"),
                                           ("steady", "device"), ("modes", "fifo")])
def test_a_directory_or_device_given_as_the_wing_says_so(tmp_path, kind, command):
    """``modes DIR.yaml`` said "not found"; ``steady /dev/zero`` read forever (memory) and a
    FIFO blocked forever. Each is now one line saying what the path is, exit 2."""
    if kind == "directory":
        path, what = tmp_path / "wing.yaml", "is a directory"
        path.mkdir()
    elif kind == "device":
        path, what = Path("/dev/zero"), "is a character device"
    else:
        path, what = tmp_path / "pipe.yaml", "is a FIFO (named pipe)"
        os.mkfifo(path)
    extra = ["--mach", "2.0"] if command == "steady" else []
    status, err = run_cli(command, path, *extra, timeout=60)
    assert status == 2, err
    assert err.strip().startswith(f"flutter-core {command}: error: {path}: {what}, not a "), err
    assert len(err.strip().splitlines()) == 1, err
