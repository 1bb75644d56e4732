"""The habits that keep the tree healthy are switched on: the linter's rule set catches the
defects it is there for, markers are strict, and every test has a time limit."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_every_test_has_a_time_limit_and_markers_are_strict(request):
    assert float(request.config.getini("timeout")) > 0
    assert request.config.option.strict_markers or "--strict-markers" in \
        request.config.getini("addopts")


def test_the_linter_catches_a_duplicate_import_and_an_undefined_name(tmp_path):
    """The defect ruff would have caught in aero/bem/model.py (an import written twice), an
    undefined name and a mutable default argument, with the repository's own ruff.toml."""
    sample = tmp_path / "sample.py"
    sample.write_text("import math\nimport math\n\n\ndef f(x=[]):\n    return math.pi + y\n")
    ruff = Path(sys.executable).parent / "ruff"
    out = subprocess.run([str(ruff), "check", "--config", str(REPO / "ruff.toml"),
                          "--no-cache", "--output-format", "concise", str(sample)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    for code in ("F811", "F821", "B006"):
        assert code in out.stdout, out.stdout


def test_the_tree_is_clean_under_the_linter():
    ruff = Path(sys.executable).parent / "ruff"
    out = subprocess.run([str(ruff), "check", "--no-cache", "."], cwd=REPO, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
