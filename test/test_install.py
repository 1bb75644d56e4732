"""A non-editable install (``pip install .``) carries everything the package needs.

The tracked files are copied to a fresh folder (nothing of the work tree beside them), built
and installed with pip into a prefix of their own, and run from an empty working directory,
so that only what the install carries can be found: the wings, the params files, the bundled
table and the Nastran decks under ``<prefix>/share/flutter_ros``. (A ``--prefix`` install lays
files out as a fresh venv's ``pip install .`` does; the dependencies come from this venv.)
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    source = base / "src"
    names = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True,
                           check=True).stdout.decode().split("\0")
    for name in filter(None, names):
        if (REPO / name).is_file():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, source / name)
    prefix = base / "prefix"
    result = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index",
                             "--no-build-isolation", "--disable-pip-version-check", "-q",
                             "--prefix", str(prefix), str(source)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    site = Path(sysconfig.get_path("purelib", vars={"base": str(prefix),
                                                     "platbase": str(prefix)}))
    env = dict(os.environ, PYTHONPATH=str(site))
    shutil.rmtree(source)     # the install must not lean on the copy it was built from
    work = base / "work"
    work.mkdir()
    return prefix, site, env, work


def run(args, env, cwd, timeout=300):
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def test_the_installed_code_runs_from_the_install(installed):
    prefix, site, env, work = installed
    code = ("import solver_core, flutter_ros; from solver_core.resources import share_root; "
            "print(solver_core.__file__); print(flutter_ros.__file__); print(share_root())")
    out = run([sys.executable, "-c", code], env, work)
    assert out.returncode == 0, out.stderr
    core, ros, share = out.stdout.split()
    assert Path(core).is_relative_to(site) and Path(ros).is_relative_to(site)
    assert Path(share) == prefix / "share" / "flutter_ros"
    for name in ("config/monitor.yaml", "config/precompute.yaml", "config/wings/ha145_aluminium.yaml",
                 "config/flights/monitor_replay.yaml", "data/tables/ha145_aluminium_bem.npz",
                 "data/nastran/ha145_15deg_swept_wing/ha145_structure_aluminium.bdf",
                 "data/nastran/ha145b_bah_wing/ha145b.op4"):
        assert (Path(share) / name).is_file(), name


def test_paper_tables_runs_from_the_installed_package(installed):
    """`flutter-core paper-tables` finds the wing files and the HA145 Nastran deck in the
    install (a reduced run: piston theory, one Mach number, 4 modes)."""
    prefix, site, env, work = installed
    exe = prefix / "bin" / "flutter-core"
    out = run([str(exe), "paper-tables", "--cases", "swept_m13", "--variants", "piston1",
               "--solvers", "pk", "--structure", "deck", "plate", "--modes", "4", "--n-k", "5",
               "--n-mach", "1", "--json"], env, work)
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert {r["structure"] for r in rows} == {"deck", "plate"}
    for row in rows:
        assert row["error"] is None and row["flutter_speed"] > 0, row
    assert "ha145_structure_aluminium.bdf: modes" in out.stderr


def test_the_installed_flutter_command_answers_on_the_bundled_table(installed):
    prefix, site, env, work = installed
    table = prefix / "share/flutter_ros/data/tables/ha145_aluminium_bem.npz"
    out = run([str(prefix / "bin" / "flutter-core"), "flutter", str(table), "--mach", "2.0",
               "--density", "0.25", "--json"], env, work)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["n_modes"] == 10
