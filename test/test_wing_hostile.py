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

from solver_core.physical_range import PhysicalRange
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

    from solver_core.strict_yaml import parse_yaml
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
    assert err.strip().startswith(f"flutter-core {command}: error: "), err
    assert f"{str(path)!r}: {what}, not a regular file" in err, err
    assert len(err.strip().splitlines()) == 1, err


# --- 3. numbers no wing has ----------------------------------------------------------------

ABSURD = [
    # (old, new, field, start of the reason); the file's units are in, psi, lbf-s^2/in^4
    ("semispan: 5.5251", "semispan: 1e9", "planform.semispan",
     "must be in [0.001, 100] m (a wing from 1 mm to 100 m) (here 2.54e+07 m)"),
    ("semispan: 5.5251", "semispan: 1e-300", "planform.semispan", "must be in [0.001, 100] m"),
    ("root_chord: 2.07055", "root_chord: 1e-300", "planform.root_chord",
     "must be in [0.001, 100] m"),
    ("tip_chord: 2.07055", "tip_chord: 1e-300", "planform.tip_chord",
     "tip_chord / root_chord = 4.83e-301: must be 0 (a pointed tip) or in [0.001, 10]"),
    ("leading_edge_sweep_deg: 15.0", "leading_edge_sweep_deg: 89.9999",
     "planform.leading_edge_sweep_deg", "must be in [0, 80] deg"),
    ("density: 2.524415064e-4", "density: 1e300", "material.density",
     "must be in [10, 25000] kg/m^3 (rigid foams to osmium)"),
    ("density: 2.524415064e-4", "density: 1e-300", "material.density",
     "must be in [10, 25000] kg/m^3"),
    ("youngs_modulus: 9.2418e6", "youngs_modulus: 9.2418e300", "material.youngs_modulus",
     "must be in [1e+06, 1.5e+12] Pa"),
    ("max_thickness: 0.041", "max_thickness: 1e-300", "thickness.max_thickness",
     "max_thickness / planform.root_chord = 4.83e-301: must be in [0.0001, 0.5)"),
    ("leading_edge_bevel: 0.125", "leading_edge_bevel: 1e-11", "thickness.leading_edge_bevel",
     "the leading edge bevel is 1e-11 of the root chord: must be 0 (no bevel) or at least "
     "0.001, or the elements on it are slivers"),
    # the fuzz campaign's (third 100,000-case run): the bevel's end rounded onto the trailing
    # edge, so no chord-break rule saw it, and its slope t / bevel overflowed (warning, exit 0)
    ("trailing_edge_bevel: 0.125", "trailing_edge_bevel: 5e-324",
     "thickness.trailing_edge_bevel", "the trailing edge bevel is 4.94e-324 of the root chord"),
    # 1e-300 in normal to a 15° edge on a 2.07055 in root chord: 1e-300 / cos 15° / 2.07055
    ("leading_edge_bevel: 0.125", "leading_edge_bevel_width: 1e-300",
     "thickness.leading_edge_bevel_width", "the leading edge bevel is 5e-301 of the root "
     "chord: must be 0 (no bevel) or at least 0.001"),
    ("trailing_edge_bevel: 0.125", "trailing_edge_bevel: 0.8745", "thickness",
     "chord breaks at 0.125 and 0.1255"),
    ("patches: [[0.0625, 0.1875]", "patches: [[0.0625, 0.1250000001]", "root_condition.patches",
     "chord breaks at 0.125 and 0.125 (thickness kinks, root patch ends, the edges) are 1e-10 "
     "of the chord apart: must be at least 0.001"),
]


@pytest.mark.parametrize("old, new, field, reason", ABSURD, ids=[c[1] for c in ABSURD])
def test_numbers_no_wing_has_are_refused_naming_field_value_and_range(tmp_path, old, new,
                                                                      field, reason):
    """semispan 1e9 gave a LinAlgError traceback, 1e-300 C_Lα = 0 with exit 0, density
    1e300 every frequency 0.0, sweep 89.9999° three modes at exactly 0 Hz."""
    path = write(tmp_path, wing_text(old, new))
    with pytest.raises(WingError) as info:
        load_wing(path)
    text = str(info.value)
    value = new.split(": ", 1)[1].split(", ")[-1].strip("[]")
    whole = field in ("thickness", "root_condition.patches")     # a rule between fields
    expected = f"{path}: {field}: " if whole else f"{path}: {field} = {value}: "
    assert text.startswith(expected) and reason in text, text
    assert "\n" not in text


def test_steady_on_a_one_attometre_wing_is_refused_not_zero(tmp_path, capsys):
    """``steady`` on semispan 1e-300 answered C_Lα = 0 with exit status 0."""
    from solver_core import cli
    path = write(tmp_path, wing_text("semispan: 5.5251", "semispan: 1e-300"))
    assert cli.main(["steady", str(path), "--mach", "2.0", "--method", "piston"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"flutter-core steady: error: {path}: planform.semispan = 1e-300: "), err


def test_zero_hz_modes_of_a_degenerate_clamped_wing_are_refused(tmp_path, capsys, monkeypatch):
    """The result check behind the ranges: with the sweep limit lifted, the 89.9999° wing's
    plate model gives 0 Hz modes (the eigensolver clips negative ω² to 0), and a clamped
    wing has no rigid-body mode, so ``modes`` refuses them instead of printing them."""
    from solver_core import cli
    from solver_core.wing import ranges

    wide = PhysicalRange(-90.0, 90.0, "deg", "lifted for this test", open_high=True)
    monkeypatch.setitem(ranges.RANGES, "planform.leading_edge_sweep_deg", wide)
    monkeypatch.setitem(ranges.RANGES, "planform.trailing_edge_sweep_deg", wide)
    path = write(tmp_path, wing_text("leading_edge_sweep_deg: 15.0",
                                     "leading_edge_sweep_deg: 89.9999"))
    assert cli.main(["modes", str(path), "--n", "6"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"flutter-core modes: error: {path}: natural frequencies 0, "), err
    assert "mode 1 is not a finite frequency > 0" in err and "\n" not in err


def test_a_single_mode_below_the_models_zero_is_refused():
    """With one mode the ratio to the largest has nothing to compare with: a tiny positive
    ω² (round-off above a clipped 0) passed it; the model's own zero refuses it."""
    import dataclasses

    import numpy as np

    from solver_core.structure.errors import StructureInputError
    from solver_core.structure.wing_model import check_cantilever_frequencies, wing_modes

    modal = wing_modes(load_wing(REPO / "config" / "wings" / "ha145_aluminium.yaml"), 1)
    bound = modal.zero_energy_omega2
    tiny = dataclasses.replace(modal, frequencies_hz=np.array([np.sqrt(0.5 * bound) / (2 * np.pi)]))
    with pytest.raises(StructureInputError, match="mode 1 is not a finite frequency > 0"):
        check_cantilever_frequencies(tiny, "w.yaml")
    check_cantilever_frequencies(modal, "w.yaml")


def test_the_check_accepts_the_bundled_wings_modes():
    """The bundled wing's modes (all well above 0 Hz) pass the result check."""
    from solver_core.structure.wing_model import wing_modes
    modal = wing_modes(load_wing(REPO / "config" / "wings" / "ha145_aluminium.yaml"), 4)
    assert modal.frequencies_hz.min() > 30.0        # docs/WING_SCHEMA.md: 34.90 Hz first


# --- 4. bounded resources ------------------------------------------------------------------

CAP = 3_000_000_000        # the address-space cap the refusals are shown under (3 GB)


@pytest.mark.parametrize("args, mesh, model", [
    (["modes", "{wing}"], "structural mesh 1000 x 1000", "the plate model of 1002001 nodes"),
    (["steady", "{wing}", "--mach", "2.0", "--n-chord", "60", "--n-span", "80"],
     "aerodynamic mesh 60 x 80", "the direct BEM on 4941 planform nodes"),
    (["steady", "{wing}", "--mach", "2.0", "--n-chord", "100", "--n-span", "100"],
     "aerodynamic mesh 100 x 100", "the direct BEM on 10201 planform nodes"),
    (["steady", "{wing}", "--mach", "2.0", "--n-chord", "400", "--n-span", "400"],
     "aerodynamic mesh 400 x 400", "the direct BEM on 160801 planform nodes"),
    (["steady", "{wing}", "--mach", "2.0", "--n-chord", "400", "--n-span", "400",
      "--bem-formulation", "mean-plane"], "aerodynamic mesh 400 x 400",
     "the mean-plane BEM on 160801 planform nodes"),
], ids=["structure-1000x1000", "direct-60x80", "direct-100x100", "direct-400x400",
        "mean-plane-400x400"])
def test_meshes_inside_the_documented_ranges_that_cannot_fit_are_refused_first(
        tmp_path, args, mesh, model):
    """structural_mesh 1000 x 1000 asked for 4.3 GiB, aero_mesh 60 x 80 peaked at 3.2 GB,
    100 x 100 at 3.4 GB and 400 x 400 asked for 771 GiB, all as tracebacks. Under a 3 GB
    address-space cap the estimate refuses each before allocating, naming the estimate,
    the memory available and the largest mesh that fits."""
    wing = write(tmp_path, wing_text("n_chord: 16 ", "n_chord: 1000 ").replace(
        "n_span: 24\naero", "n_span: 1000\naero"))
    status, err = run_cli(*[a.format(wing=wing) for a in args], cap_bytes=CAP, timeout=120)
    line = err.strip()
    assert status == 2 and len(line.splitlines()) == 1, err
    assert f"error: {wing}: {mesh}: {model} needs about " in line, line
    assert "(the address-space limit (ulimit -v) 2.79 GiB less the" in line, line
    best = re.search(r"the largest \w+ mesh of these proportions that fits is (\d+) x (\d+)$",
                     line)
    assert best, line


def test_the_limit_is_settable_by_the_environment(tmp_path):
    """FLUTTER_CORE_MEMORY_LIMIT is a budget for the process: 1 GiB refuses the direct BEM
    on 50 x 50 (estimate 320 B × 2601² = 2.2 GB), which a 3 GB cap would leave room for."""
    env = dict(os.environ, PYTHONPATH=str(REPO), FLUTTER_CORE_MEMORY_LIMIT="1GiB")
    wing = REPO / "config" / "wings" / "ha145_aluminium.yaml"
    out = subprocess.run([sys.executable, "-m", "solver_core", "steady", str(wing), "--mach",
                          "2.0", "--n-chord", "50", "--n-span", "50"], capture_output=True,
                         text=True, timeout=120, env=env, cwd=REPO)
    assert out.returncode == 2, out.stderr
    assert "(FLUTTER_CORE_MEMORY_LIMIT=1GiB less the " in out.stderr, out.stderr


@pytest.mark.parametrize("value", ["lots", "-1G", "8 parsecs", "0"])
def test_a_bad_limit_in_the_environment_is_one_line(monkeypatch, value):
    from solver_core.errors import InputError
    from solver_core.resource_estimate import available_memory
    monkeypatch.setenv("FLUTTER_CORE_MEMORY_LIMIT", value)
    with pytest.raises(InputError, match=re.escape(
            f"environment variable FLUTTER_CORE_MEMORY_LIMIT = {value!r}: must be a memory size")):
        available_memory()


@pytest.mark.parametrize("kind", ["structure", "direct", "mean-plane", "piston"])
@pytest.mark.parametrize("budget", [2.0e8, 3.0e9, 5.0e10])
def test_the_largest_mesh_named_is_the_largest_that_fits(kind, budget):
    """Against the estimate itself: the mesh named fits the budget, and one more division
    in each direction (of the same proportions) would not."""
    from solver_core import resource_estimate as re_
    of = {"structure": lambda nc, ns: re_.structure_estimate(re_.grid_nodes(nc, ns)),
          "direct": lambda nc, ns: re_.direct_bem_estimate(re_.grid_nodes(nc, ns)),
          "mean-plane": lambda nc, ns: re_.mean_plane_bem_estimate(re_.grid_nodes(nc, ns)),
          "piston": lambda nc, ns: re_.piston_estimate(re_.grid_nodes(nc, ns))}[kind]
    nc, ns = re_.largest_fitting_mesh(10_000, 10_000, of, budget)
    assert nc == ns and of(nc, ns).bytes <= budget < of(nc + 1, ns + 1).bytes


_MEASURE = """
import resource, sys
from solver_core.wing import load_wing
wing = load_wing(sys.argv[1])
kind, nc, ns = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1]) * 1024
def work(nc, ns):
    if kind == "structure":
        from solver_core.structure import build_plate_model, solve_modes
        solve_modes(build_plate_model(wing, n_chord=nc, n_span=ns), 10)
    else:
        from solver_core.coupling.table_builder import make_aero_model
        model = make_aero_model(wing, "bem", True, n_chord=nc, n_span=ns, formulation=kind)
        model.operator(2.0, 1.0)
work(8, 8)                       # imports, compiled kernels and their first-call costs
rss, size = status("VmRSS"), status("VmSize")
work(nc, ns)
# growth of the peak resident and of the peak virtual size, whichever is larger
print(max(status("VmHWM") - rss, status("VmPeak") - size))
"""


@pytest.mark.parametrize("kind, mesh, estimate", [
    ("structure", (32, 48), "structure_estimate"),
    ("direct", (18, 24), "direct_bem_estimate"),
    ("mean-plane", (30, 40), "mean_plane_bem_estimate"),
])
def test_the_estimate_bounds_the_measured_peak(kind, mesh, estimate):
    """The calibration holds here: the growth of the peak virtual size of a fresh process
    building the model lies below the estimate, and the estimate is not more than 3 times
    it (a limit must not refuse meshes that fit by much)."""
    from solver_core import resource_estimate as re_
    wing = REPO / "config" / "wings" / "ha145_aluminium.yaml"
    out = subprocess.run([sys.executable, "-c", _MEASURE, str(wing), kind, *map(str, mesh)],
                         capture_output=True, text=True, timeout=300,
                         env=dict(os.environ, PYTHONPATH=str(REPO)), cwd=REPO)
    assert out.returncode == 0, out.stderr
    measured = int(out.stdout.split()[-1])
    predicted = getattr(re_, estimate)(re_.grid_nodes(*mesh)).bytes
    assert measured <= predicted <= 3.0 * measured, (measured, predicted)


@pytest.mark.parametrize("old, new, field", [
    ("root_condition:\n  kind: clamped_patches\n  patches: [[0.0625, 0.1875], [0.8125, 0.9375]]",
     "root_condition:", "root_condition"),
    ("root_condition:\n  kind: clamped_patches\n  patches: [[0.0625, 0.1875], [0.8125, 0.9375]]",
     "root_condition: ~", "root_condition"),
    ("  clustering: uniform", "  clustering: null", "aero_mesh.clustering"),
])
def test_a_field_given_no_value_is_refused_not_replaced_by_its_default(tmp_path, old, new, field):
    """docs/WING_SCHEMA.md: null is no value of any field. ``root_condition:`` left empty was
    read as absent and the default (clamped) used, exit 0 (found by the fuzz campaign)."""
    path = write(tmp_path, wing_text(old, new))
    with pytest.raises(WingError) as info:
        load_wing(path)
    assert str(info.value) == (f"{path}: {field} = null: no value given: write one, or leave the "
                               "field out for its default")


def test_a_structural_mesh_with_no_thickness_at_any_node_names_the_file_and_mesh(tmp_path, capsys):
    """One chordwise division puts the nodes at the leading and trailing edges only, where the
    HA145 section has no thickness; the error said "thickness: zero everywhere" with no file."""
    from solver_core.cli import main

    path = write(tmp_path, "\n".join([
        "name: biconvex", "units: SI",
        "planform: {root_chord: 1.0, tip_chord: 0.8, semispan: 2.0, leading_edge_sweep_deg: 0}",
        "thickness: {kind: biconvex, thickness_ratio: 0.05, max_thickness_position: 0.5}",
        "material: {youngs_modulus: 7.0e10, poisson_ratio: 0.3, density: 2700}",
        "structural_mesh: {n_chord: 1, n_span: 6}", "aero_mesh: {n_chord: 4, n_span: 8}", ""]))
    assert main(["modes", str(path), "--n", "3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"flutter-core modes: error: {path}: structural_mesh 1 x 6: the thickness is "
                   "zero at every node of this mesh (a section has none at its leading and "
                   "trailing edges): use more chordwise divisions"), err


POINTED_TIP_WING = "\n".join([
    "name: w", "units: SI",
    "planform: {root_chord: 2.9000734691231838, tip_chord: 0.0, semispan: 10.267540099285078,",
    "           leading_edge_sweep_deg: 38.42242818452873}",
    "thickness: {kind: biconvex, thickness_ratio: 0.05515543822594403, max_thickness_position: 0.3333333333333333}",
    "material: {youngs_modulus: 233984961677.04364, shear_modulus: 116989907060.5665, density: 1354.4562842940913}",
    "structural_mesh: {n_chord: 1, n_span: 3}", "aero_mesh: {n_chord: 1, n_span: 5}", ""])


def test_round_off_thickness_at_a_pointed_tip_is_no_thickness(tmp_path, capsys):
    """The fuzz campaign's wing: one chordwise division of a biconvex wing with a pointed tip.
    Its nodes lie on the edges, where a biconvex section has none; round-off left 7e-17 m at
    two of them, and the eigensolver stopped with a LinAlgError traceback."""
    from solver_core.cli import main

    path = write(tmp_path, POINTED_TIP_WING)
    assert main(["modes", str(path), "--n", "3", "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"{path}: structural_mesh 1 x 3: the thickness is zero at every node of "
                        "this mesh (a section has none at its leading and trailing edges): use "
                        "more chordwise divisions"), err


def test_a_plate_model_with_no_definite_stiffness_and_mass_is_an_error_not_a_traceback(monkeypatch):
    """Whether scipy's eigh finds K + |σ|M indefinite for a plate of round-off thickness
    depends on the last bits (E = 2.30e11 or 2.34e11 Pa decide it), so the fuzz campaign's
    LinAlgError is raised here on a sound plate: solve_modes says what it means, naming the
    model, instead of letting the traceback through."""
    import numpy as np
    import scipy.linalg

    from solver_core.structure import solve_modes
    from solver_core.structure.errors import StructureInputError
    from solver_core.structure.mesh import plate_from_grid

    def indefinite(*args, **kwargs):
        raise np.linalg.LinAlgError("The leading minor of order 6 of B is not positive definite.")
    x, y = np.meshgrid(np.linspace(0.0, 1.0, 4), np.linspace(0.0, 2.0, 4))
    model = plate_from_grid(x, y, np.full((4, 4), 0.01), youngs_modulus=7e10, poisson_ratio=0.3,
                            density=2700.0, source="test plate")
    monkeypatch.setattr(scipy.linalg, "eigh", indefinite)
    with pytest.raises(StructureInputError, match=r"^test plate: the stiffness and mass "
                                                  r"matrices have no positive definite combination"):
        solve_modes(model, 3)
