"""The package-fingerprinted Numba cache (solver_core.numba_cache).

Numba's own cache stamps a kernel with its defining file only (numba issue #1833): a
kernel that calls an njit function of another module keeps the old machine code after that
module is edited. These tests build a two-module package in a temporary directory, run it
in fresh interpreters before and after editing the callee, and check which value comes
back, with solver_core's ``njit`` and with Numba's plain one.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from solver_core import numba_cache
from solver_core.numba_cache import KEEP_ENTRIES, entry_directory, package_fingerprint

REPO = Path(__file__).resolve().parent.parent

CALLEE = "from numba import njit\n\n\n@njit\ndef increment():\n    return {value}\n"
CALLER = ("from {jit} import njit\n\nfrom kpkg.callee import increment\n\n\n"
          "@njit(cache=True)\ndef total(x):\n    return x + increment()\n")
RUN = ("import kpkg.caller as c\n"
       "print(c.total(1.0), sum(c.total.stats.cache_hits.values()), c.total.stats.cache_path)\n")


def write_package(where: Path, jit: str, value: str = "1.0") -> Path:
    """kpkg/{__init__,callee,caller}.py under ``where``; returns the package directory."""
    package = where / "kpkg"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "callee.py").write_text(CALLEE.format(value=value))
    (package / "caller.py").write_text(CALLER.format(jit=jit))
    return package


def run_kernel(where: Path, **env_changes) -> tuple[float, int, str]:
    """(total(1.0), cache hits, cache path) from a fresh interpreter importing kpkg from
    ``where``; ``env_changes`` set (None: removed) in its environment."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(where), str(REPO)])
    # no .pyc: an edit within the same second and of the same size would otherwise be
    # missed by Python itself, whatever Numba does
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    for key, value in env_changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = str(value)
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    value, hits, path = out.stdout.split()
    return float(value), int(hits), path


def test_editing_the_called_module_recompiles_the_caller(tmp_path):
    package = write_package(tmp_path / "tree", "solver_core.numba_cache")
    cache = tmp_path / "cache"
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (2.0, 0)   # compiled
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (2.0, 1)   # from cache
    (package / "callee.py").write_text(CALLEE.format(value="20.0"))
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (21.0, 0)
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (21.0, 1)


def test_a_kernel_module_run_with_dash_m_is_fingerprinted_with_its_package(tmp_path):
    package = write_package(tmp_path / "tree", "solver_core.numba_cache")
    (package / "script.py").write_text(CALLER.format(jit="solver_core.numba_cache") +
                                       "\n\nif __name__ == '__main__':\n    print(total(1.0))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONDONTWRITEBYTECODE="1",
               PYTHONPATH=os.pathsep.join([str(tmp_path / "tree"), str(REPO)]))

    def run():
        out = subprocess.run([sys.executable, "-m", "kpkg.script"], env=env, capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return float(out.stdout)

    assert run() == 2.0
    (package / "callee.py").write_text(CALLEE.format(value="20.0"))
    assert run() == 21.0
    assert list((tmp_path / "cache" / f"kpkg-{package_fingerprint(package)}").glob("script.*.nbi"))


def test_plain_numba_cache_returns_the_old_callee(tmp_path):
    """The failure the fingerprint removes (numba #1833), reproduced with numba.njit: if
    this starts failing, Numba tracks dependencies itself."""
    package = write_package(tmp_path / "tree", "numba")
    cache = tmp_path / "cache"
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (2.0, 0)
    (package / "callee.py").write_text(CALLEE.format(value="20.0"))
    assert run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=cache)[:2] == (2.0, 1)   # stale


def test_trees_with_the_same_sources_share_the_user_cache(tmp_path):
    """A second copy of the package elsewhere (an install tree) loads what the first
    compiled: the directory is named by content, under $XDG_CACHE_HOME."""
    first = write_package(tmp_path / "source", "solver_core.numba_cache")
    second = write_package(tmp_path / "install", "solver_core.numba_cache")
    xdg = tmp_path / "xdg"
    fingerprint = package_fingerprint(first)
    assert package_fingerprint(second) == fingerprint
    value, hits, path = run_kernel(tmp_path / "source", NUMBA_CACHE_DIR=None, XDG_CACHE_HOME=xdg)
    assert (value, hits) == (2.0, 0)
    assert Path(path) == xdg / "solver_core" / "numba" / f"kpkg-{fingerprint}"
    assert list(Path(path).glob("caller.total-*.nbi"))
    assert run_kernel(tmp_path / "install", NUMBA_CACHE_DIR=None, XDG_CACHE_HOME=xdg)[:2] == (2.0, 1)


def test_unwritable_user_cache_falls_back_to_the_tree(tmp_path):
    package = write_package(tmp_path / "tree", "solver_core.numba_cache")
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    value, hits, path = run_kernel(tmp_path / "tree", NUMBA_CACHE_DIR=None,
                                   XDG_CACHE_HOME=blocker / "below")
    assert (value, hits) == (2.0, 0)
    assert Path(path) == package / "__pycache__" / "numba" / f"kpkg-{package_fingerprint(package)}"


def test_fingerprint_follows_every_source_file_and_nothing_else(tmp_path):
    package = write_package(tmp_path / "a", "solver_core.numba_cache")
    seen = {package_fingerprint.__wrapped__(package)}
    (package / "__pycache__").mkdir()
    (package / "__pycache__" / "callee.py").write_text("ignored")
    (package / "notes.txt").write_text("not a source")
    assert package_fingerprint.__wrapped__(package) in seen
    (package / "callee.py").write_text(CALLEE.format(value="1.5"))
    seen.add(package_fingerprint.__wrapped__(package))
    (package / "sub").mkdir()
    (package / "sub" / "__init__.py").write_text("")
    seen.add(package_fingerprint.__wrapped__(package))
    (package / "sub" / "__init__.py").rename(package / "sub" / "other.py")
    seen.add(package_fingerprint.__wrapped__(package))
    assert len(seen) == 4
    assert all(re.fullmatch("[0-9a-f]{16}", f) for f in seen)


def test_a_base_keeps_the_most_recently_used_entries(tmp_path, monkeypatch):
    package = write_package(tmp_path / "tree", "solver_core.numba_cache")
    base = tmp_path / "cache"
    old = []
    for i in range(KEEP_ENTRIES + 4):
        entry = base / f"kpkg-{i:016x}"
        entry.mkdir(parents=True)
        os.utime(entry, (1_000_000 + i, 1_000_000 + i))
        old.append(entry)
    others = [base / "other-0000000000000000", base / "kpkg-not-a-fingerprint"]
    for entry in others:
        entry.mkdir()
        os.utime(entry, (1, 1))
    monkeypatch.setattr(numba_cache.numba.config, "CACHE_DIR", str(base))
    entry_directory.cache_clear()
    try:
        new = entry_directory(package)
    finally:
        entry_directory.cache_clear()
    assert new == base / f"kpkg-{package_fingerprint(package)}" and new.is_dir()
    kept = sorted(p for p in base.glob("kpkg-*") if re.fullmatch(r"kpkg-[0-9a-f]{16}", p.name))
    assert kept == sorted(old[-(KEEP_ENTRIES - 1):] + [new])
    assert all(p.is_dir() for p in others)


def test_clean_removes_the_entry_and_numbas_in_tree_files(tmp_path, monkeypatch):
    package = write_package(tmp_path / "tree", "solver_core.numba_cache")
    stock = package / "__pycache__"
    stock.mkdir()
    for name in ("caller.total-6.py311.nbi", "caller.total-6.py311.1.nbc", "caller.cpython-311.pyc"):
        (stock / name).write_text("x")
    monkeypatch.setattr(numba_cache.numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    entry_directory.cache_clear()
    try:
        entry = entry_directory(package)
    finally:
        entry_directory.cache_clear()
    (entry / "caller.total-6.py311.nbi").write_text("x")
    directories, files = numba_cache.clean(package)
    assert directories == [entry] and files == 2
    assert not entry.exists()
    assert [p.name for p in stock.iterdir()] == ["caller.cpython-311.pyc"]


def test_njit_refuses_a_signature():
    with pytest.raises(TypeError, match="signature 'float64\\(float64\\)' not supported"):
        numba_cache.njit("float64(float64)")


def _package_modules():
    import importlib
    import pkgutil

    import solver_core

    names = [m.name for m in pkgutil.walk_packages(solver_core.__path__, "solver_core.")]
    return [importlib.import_module(n) for n in names if not n.endswith("__main__")]


def test_every_cached_kernel_of_the_package_uses_the_fingerprint():
    """Every ``cache=True`` kernel of solver_core (counted in the source text) is a
    dispatcher whose cache is the fingerprinted one, in the entry of the current sources."""
    from numba.core.dispatcher import Dispatcher

    from solver_core.numba_cache import FingerprintedCache, package_root

    decorated = sum(len(re.findall(r"^@njit\(.*cache=True", p.read_text(), re.M))
                    for p in (REPO / "solver_core").rglob("*.py"))
    # a floor, so that a regex matching nothing cannot pass (28 kernels once; 21 since the
    # reference path's Numba port, 9 kernels, moved to bench/influence_rows.py)
    assert decorated >= 20
    kernels = {}
    for module in _package_modules():
        for value in vars(module).values():
            if isinstance(value, Dispatcher) and value.py_func.__module__ == module.__name__:
                kernels[f"{module.__name__}.{value.py_func.__name__}"] = value
    cached = {name: k for name, k in kernels.items() if type(k._cache).__name__ != "NullCache"}
    assert len(cached) == decorated, sorted(cached)
    root = package_root("solver_core")
    entry = entry_directory(root)
    for name, kernel in cached.items():
        assert isinstance(kernel._cache, FingerprintedCache), name
        assert Path(kernel.stats.cache_path).is_relative_to(entry), name
    assert Path(kernels["solver_core.flutter.pk_newton.pk_newton_kernel"].stats.cache_path) == \
        entry / "flutter"
