"""One set of defaults: the nodes' built-in parameter defaults, the shipped params files and
the command line start from the same flutter settings, and give the same answer for the same
table, Mach number and density.

The reference for "the same answer" is the other entry point, not a number of the code's:
`flutter-core flutter` with its defaults against the monitor's solver with the node's defaults
and against the same solver configured from config/monitor.yaml.
"""
from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from solver_core.strict_yaml import parse_yaml

from solver_core import defaults
from solver_core.flutter.atmosphere import standard_atmosphere

REPO = Path(__file__).resolve().parents[1]


def params_file(name: str, node: str) -> dict:
    data = parse_yaml((REPO / "config" / name).read_text(), name)   # the strict reader
    return data["/**"]["ros__parameters"]      # the key of every node name (issue 16)


def node_defaults(module: str) -> dict:
    specs = __import__(f"flutter_ros.{module}", fromlist=["PARAMETERS"]).PARAMETERS
    return {s.name: s.default for s in specs}


def test_monitor_params_file_equals_the_node_defaults():
    """Every parameter of config/monitor.yaml is the node's built-in default, except
    table_path: the node alone waits for an announcement (a silent default wing would be
    dangerous), the shipped file names the bundled table so an install answers at once."""
    shipped = params_file("monitor.yaml", "monitor")
    built_in = node_defaults("monitor_node")
    # accepted_table_hashes: its default, the empty list (any table), has no YAML spelling
    # rcl's parser takes; the shipped file leaves it out (a comment there names it)
    assert set(shipped) == set(built_in) - {"accepted_table_hashes"}
    differing = {k for k in shipped if shipped[k] != built_in[k]}
    assert differing == {"table_path"}
    assert built_in["table_path"] == "" and shipped["table_path"].endswith(".npz")


def test_precompute_params_file_equals_the_node_defaults():
    shipped = params_file("precompute.yaml", "precompute")
    assert shipped == node_defaults("precompute_node")


def test_flutter_settings_come_from_one_place():
    monitor = node_defaults("monitor_node")
    assert monitor["structural_damping"] == defaults.STRUCTURAL_DAMPING
    assert (monitor["speed_min"], monitor["speed_max"]) == (defaults.SPEED_MIN, defaults.SPEED_MAX)
    assert monitor["flutter_method"] == defaults.FLUTTER_METHOD
    assert node_defaults("precompute_node")["n_modes"] == defaults.N_MODES
    from solver_core.cli import build_parser

    parser = build_parser()
    for argv in (["flutter", "t.npz", "--mach", "2", "--density", "1"],
                 ["matched", "t.npz", "--altitude", "1000"],
                 ["qtable", "w.yaml", "--mach", "2", "--k", "0", "1", "-o", "t.npz"],
                 ["vg", "t.npz", "--mach", "2", "--density", "1"]):
        args = parser.parse_args(argv)
        if hasattr(args, "damping"):
            assert args.damping == defaults.STRUCTURAL_DAMPING
        if args.command in ("flutter", "matched"):     # qtable's --method is the aero method
            assert args.method == defaults.FLUTTER_METHOD
        if getattr(args, "speed_range", None) is not None:
            assert list(args.speed_range) == [defaults.SPEED_MIN, defaults.SPEED_MAX]
        if hasattr(args, "modes"):
            assert args.modes == defaults.N_MODES
    from flutter_ros.make_flights import DEFAULT_TABLE, DEFAULT_TABLE_REQUEST
    from solver_core.tables import load_table

    assert DEFAULT_TABLE_REQUEST().n_modes == load_table(DEFAULT_TABLE).n_modes == defaults.N_MODES


def cli_flutter(table, mach, density):
    out = subprocess.run([sys.executable, "-m", "solver_core", "flutter", str(table), "--mach",
                          repr(mach), "--density", repr(density), "--json"],
                         capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


#: Points of the bundled accel_12km flight (Mach, altitude m) on both sides of the WARN level
FLIGHT_POINTS = [(1.3, 12400.0), (2.0, 12400.0), (2.6, 12400.0)]


@pytest.mark.parametrize("mach, altitude", FLIGHT_POINTS)
def test_cli_and_monitor_give_the_same_answer(mach, altitude):
    """The CLI with its defaults, the monitor's solver with the node's built-in defaults and
    the same solver set from config/monitor.yaml agree on flutter speed and frequency."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.table_solver import TableSolver

    _, _, density, _ = standard_atmosphere(altitude)
    cli = cli_flutter(DEFAULT_TABLE, mach, density)
    built_in = node_defaults("monitor_node")
    shipped = params_file("monitor.yaml", "monitor")
    for p in (built_in, shipped):
        solver = TableSolver(DEFAULT_TABLE, method=p["flutter_method"],
                             structural_damping=p["structural_damping"],
                             speed_range=(p["speed_min"], p["speed_max"]))
        res = solver.flutter(mach, density)
        assert cli["flutter_speed"] is not None and res.flutter_speed is not None
        assert res.flutter_speed == pytest.approx(cli["flutter_speed"], rel=1e-9)
        assert res.flutter_frequency == pytest.approx(cli["flutter_frequency"], rel=1e-9)
    assert cli["n_modes"] == defaults.N_MODES
    # the mode count is reported with its check: V_f of the 8 lowest modes against the 10
    fewer = TableSolver(DEFAULT_TABLE, method=shipped["flutter_method"],
                        structural_damping=shipped["structural_damping"],
                        speed_range=(shipped["speed_min"], shipped["speed_max"]))
    from solver_core.flutter import find_flutter
    from solver_core.tables import QTableInterpolator

    eight = find_flutter(QTableInterpolator(fewer.table.lowest_modes(8)), mach, density,
                         structural_damping=shipped["structural_damping"],
                         speed_range=(shipped["speed_min"], shipped["speed_max"]))
    assert cli["truncation_change"] == pytest.approx(
        eight.flutter_speed / cli["flutter_speed"] - 1.0, rel=1e-9)
    assert abs(cli["truncation_change"]) < 0.05


def test_readme_example_reproduces_a_monitor_answer():
    """The README's `flutter-core flutter` example on the bundled table gives the flutter
    speed behind the monitor's margin at the same Mach number and altitude, and the README's
    margin is V_f / (M a) - 1 of that speed."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.monitor_core import MonitorCore, MonitorSettings
    from flutter_ros.table_solver import TableSolver

    text = (REPO / "README.md").read_text()
    example = re.search(r"`flutter-core flutter (\S+) --mach (\S+) --density (\S+) --json`", text)
    assert example, "README example missing"
    table, mach, density = example.group(1), float(example.group(2)), float(example.group(3))
    assert (REPO / table).resolve() == DEFAULT_TABLE.resolve()
    altitude = float(re.search(r"altitude (\d+) m", text[example.end():]).group(1))
    assert standard_atmosphere(altitude)[2] == pytest.approx(density, rel=1e-3)
    cli = cli_flutter(REPO / table, mach, density)
    p = node_defaults("monitor_node")
    core = MonitorCore(TableSolver(DEFAULT_TABLE, structural_damping=p["structural_damping"],
                                   speed_range=(p["speed_min"], p["speed_max"])),
                       MonitorSettings(matched_point=False), standard_atmosphere, start_time=0.0)
    answer = None
    for name, value in (("density", density), ("altitude", altitude), ("mach", mach)):
        answer = core.on_input(name, value, 1.0) or answer
    assert answer is not None and answer.margin is not None
    speed = mach * standard_atmosphere(altitude)[3]
    assert answer.margin == pytest.approx(cli["flutter_speed"] / speed - 1.0, rel=1e-9)
    stated = re.search(r"margin ([0-9.]+)", text[example.end():example.end() + 800])
    assert stated and float(stated.group(1)) == pytest.approx(answer.margin, abs=0.0051)
    assert math.isfinite(cli["flutter_frequency"])
