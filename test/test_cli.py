"""The flutter-core dispatcher: every subcommand has --help, user errors never give a traceback,
and the library imports without ROS."""
import subprocess
import sys

import pytest

import solver_core
from solver_core import cli
from solver_core.errors import InputError


def _subcommands():
    return [m.COMMAND for m in cli._command_modules()]


def test_top_level_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in _subcommands():
        assert name in out


@pytest.mark.parametrize("name", _subcommands())
def test_every_subcommand_has_help(name, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([name, "--help"])
    assert exc.value.code == 0
    assert "usage: flutter-core " + name in capsys.readouterr().out


def test_user_error_is_one_line_and_status_2(monkeypatch, capsys):
    import argparse

    def failing_parser():
        parser = argparse.ArgumentParser(prog="flutter-core")
        sub = parser.add_subparsers(dest="command")
        p = sub.add_parser("boom")

        def run(args):
            raise InputError("wing.yaml: planform.semispan = -1: must be > 0")

        p.set_defaults(_run=run)
        return parser

    monkeypatch.setattr(cli, "build_parser", failing_parser)
    assert cli.main(["boom"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "flutter-core boom: error: wing.yaml: planform.semispan = -1: must be > 0"


def test_json_conversion_of_complex_and_non_finite():
    import numpy as np

    assert cli.to_jsonable({"CL": 1 + 2j, "x": np.float64(np.nan), "a": np.arange(2)}) == {
        "CL": [1.0, 2.0], "x": None, "a": [0, 1]}


def test_solver_core_imports_without_ros():
    """Import every solver_core module in a fresh interpreter; rclpy must never be pulled in."""
    code = (
        "import importlib, pkgutil, sys, solver_core\n"
        "for m in pkgutil.walk_packages(solver_core.__path__, 'solver_core.'):\n"
        "    if m.name != 'solver_core.__main__': importlib.import_module(m.name)\n"
        "bad = [n for n in sys.modules if n.split('.')[0] in ('rclpy', 'rosidl_runtime_py', 'std_msgs')]\n"
        "print(bad); sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_python_dash_m_entry_point():
    proc = subprocess.run([sys.executable, "-m", "solver_core", "--version"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == f"flutter-core {solver_core.__version__}"
