"""Numba's on-disk kernel cache keyed on the source of the whole package, not of one file.

Numba (up to 0.68 at least; numba issue #1833) stamps a cached kernel with the content of
the file that defines it and nothing else. A kernel that calls ``njit`` functions of other
modules has them compiled into its own machine code, so after an edit of one of those
modules the old code keeps running from the cache, silently. The ``njit`` of this module
is ``numba.njit``; with ``cache=True`` the kernel's cache is instead

- **stamped** with the fingerprint of the kernel's top-level package
  (:func:`package_fingerprint`: every ``.py`` file of it, path and content, and the
  Python, Numba and NumPy versions), so that an edit anywhere in the package invalidates
  every kernel of the package, and
- **kept** in a directory named by that fingerprint,
  ``<base>/<package>-<fingerprint>/<subpackage path>/`` (Numba's ``.nbi`` index and
  ``.nbc`` files inside), where ``<base>`` is the first writable of

  1. ``$NUMBA_CACHE_DIR`` when set (Numba's own redirect, honoured);
  2. the user cache, ``$XDG_CACHE_HOME/solver_core/numba`` (default
     ``~/.cache/solver_core/numba``): every tree with the same sources shares one
     compilation — a colcon install tree, or a read-only installed package, uses what
     ``make venv`` compiled in the source tree;
  3. ``<package>/__pycache__/numba`` (Numba's in-tree place);
  4. a temporary directory removed when the process ends (always fresh, never reused).

A base keeps the :data:`KEEP_ENTRIES` most recently used fingerprints of a package and
removes older ones when it makes a new one (``make clean`` removes the current one and
Numba's plain in-tree files). The fingerprint costs one read of the package's sources per
process (about 0.5 MB for solver_core, a few milliseconds). What it does not cover: njit
functions of *another* top-level package called by a kernel, and data files read at import
into globals that a kernel freezes as constants. ``python -m solver_core.numba_cache``
prints the fingerprint and the cache directory of solver_core; ``--clean`` removes it.
"""
from __future__ import annotations

import argparse
import atexit
import functools
import hashlib
import inspect
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Optional

import numba
import numpy
from numba.core.caching import CompileResultCacheImpl, FunctionCache, _CacheLocator

__all__ = ["njit", "package_fingerprint", "package_root", "cache_bases", "entry_directory",
           "clean", "FingerprintedCache", "PackageFingerprintLocator", "KEEP_ENTRIES"]

#: Fingerprint directories of one package kept in a base (the most recently used ones).
KEEP_ENTRIES = 16

#: Length of the fingerprint (hex digits of a sha256) in directory names.
_DIGITS = 16


def package_root(module_name: str) -> Optional[Path]:
    """Directory of the top-level package of ``module_name`` (its ``__init__.py``'s
    directory), or the module file itself for a module outside any package; None when the
    module has no file (built-in, namespace package, interactive). A module run with
    ``python -m`` (``__main__``) counts as the module it was found as."""
    if module_name == "__main__":
        spec = getattr(sys.modules.get("__main__"), "__spec__", None)
        module_name = getattr(spec, "name", None) or module_name
    top = sys.modules.get(module_name.partition(".")[0])
    file = getattr(top, "__file__", None)
    if not file:
        return None
    # absolute but not resolved: in a colcon --symlink-install tree the files are links
    # into the source tree, and the kernel files are named by their unresolved paths
    path = Path(os.path.abspath(file))
    return path.parent if path.name == "__init__.py" else path


def _source_files(root: Path) -> list[tuple[str, Path]]:
    """(path relative to ``root`` with '/', path) of every ``.py`` file under ``root``,
    sorted; ``__pycache__`` and hidden directories skipped, symlinked directories followed
    once (a colcon --symlink-install tree)."""
    if root.is_file():
        return [(root.name, root)]
    found, seen = [], set()
    for here, dirs, files in os.walk(root, followlinks=True):
        real = os.path.realpath(here)
        if real in seen:
            dirs[:] = []
            continue
        seen.add(real)
        dirs[:] = [d for d in dirs if d != "__pycache__" and not d.startswith(".")]
        for name in files:
            if name.endswith(".py"):
                path = Path(here, name)
                found.append((path.relative_to(root).as_posix(), path))
    return sorted(found)


@functools.lru_cache(maxsize=None)
def package_fingerprint(root: Path) -> str:
    """Hex fingerprint of the sources under ``root`` (a package directory or one module
    file): sha256 over each ``.py`` file's relative path and bytes, and the Python, Numba
    and NumPy versions; the first :data:`_DIGITS` hex digits. Equal for two copies of the
    same sources anywhere; computed once per process."""
    digest = hashlib.sha256()
    for part in (sys.implementation.cache_tag, numba.__version__, numpy.__version__):
        digest.update(part.encode() + b"\0")
    for relative, path in _source_files(Path(root)):
        data = path.read_bytes()
        digest.update(f"{relative}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()[:_DIGITS]


def cache_bases(root: Path) -> list[Path]:
    """The candidate base directories for the package at ``root``, in order of preference
    (module docstring); the temporary fallback is not among them."""
    bases = []
    if numba.config.CACHE_DIR:
        bases.append(Path(numba.config.CACHE_DIR))
    user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    bases.append(Path(user, "solver_core", "numba"))
    bases.append((root.parent if root.is_file() else root) / "__pycache__" / "numba")
    return bases


def _entry_name(root: Path) -> str:
    name = root.stem if root.is_file() else root.name
    return f"{name}-{package_fingerprint(root)}"


def _writable(directory: Path) -> bool:
    """Make ``directory`` (and parents) and check that a file can be created in it."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=directory).close()
        return True
    except OSError:
        return False


def _prune(base: Path, keep: Path) -> None:
    """Remove all but the KEEP_ENTRIES most recently used entries of keep's package in
    ``base`` (a process still using a removed one just recompiles into it)."""
    package = keep.name.rpartition("-")[0]
    entry_name = re.compile(re.escape(package) + f"-[0-9a-f]{{{_DIGITS}}}")
    entries = []
    for path in base.glob(f"{package}-*"):
        if path != keep and entry_name.fullmatch(path.name) and path.is_dir():
            try:
                entries.append((path.stat().st_mtime, path))
            except OSError:
                pass
    entries.sort(reverse=True)
    for _, path in entries[KEEP_ENTRIES - 1:]:
        shutil.rmtree(path, ignore_errors=True)


@functools.lru_cache(maxsize=None)
def entry_directory(root: Path) -> Path:
    """The fingerprint directory the kernels of the package at ``root`` are cached in for
    this process: ``<first writable base>/<package>-<fingerprint>``, created, marked used
    (mtime), older entries pruned when it is new; a temporary directory when no base is
    writable."""
    name = _entry_name(root)
    for base in cache_bases(root):
        entry = base / name
        new = not entry.is_dir()
        if not _writable(entry):
            continue
        try:
            os.utime(entry)
        except OSError:
            pass
        if new:
            _prune(base, entry)
        return entry
    scratch = Path(tempfile.mkdtemp(prefix=f"{name}-"))
    atexit.register(shutil.rmtree, scratch, True)
    return scratch


class PackageFingerprintLocator(_CacheLocator):
    """Numba cache locator of a kernel: the fingerprint directory of its package (plus the
    kernel's subpackage path), stamped with the package fingerprint."""

    def __init__(self, py_func, py_file: str, root: Path):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._stamp = package_fingerprint(root)
        entry = entry_directory(root)
        where = Path(os.path.abspath(py_file)).parent
        if root.is_file():
            self._cache_path = str(entry)
        elif where.is_relative_to(root):
            self._cache_path = str(entry.joinpath(*where.relative_to(root).parts))
        else:
            # a kernel file outside its package's directory (unusual): Numba's own
            # path-derived subdirectory keeps same-named modules apart
            self._cache_path = str(entry / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        root = package_root(py_func.__module__)
        if root is None or not os.path.exists(py_file):
            return None
        locator = cls(py_func, py_file, root)
        try:
            locator.ensure_cache_path()
        except OSError:
            return None
        return locator


class _FingerprintedCacheImpl(CompileResultCacheImpl):
    """Numba's CompileResult cache with PackageFingerprintLocator as its only locator
    (neither Numba's list of locators nor NUMBA_CACHE_LOCATOR_CLASSES is consulted)."""

    def __init__(self, py_func):
        # CacheImpl.__init__ without its search through the locator classes
        self._lineno = py_func.__code__.co_firstlineno
        source = inspect.getfile(py_func)
        self._locator = PackageFingerprintLocator.from_function(py_func, source)
        if self._locator is None:
            raise OSError(f"no cache directory for {py_func.__qualname__} ({source})")
        module = os.path.splitext(os.path.basename(source))[0]
        self._filename_base = self.get_filename_base(f"{module}.{py_func.__qualname__}",
                                                     getattr(sys, "abiflags", ""))


class FingerprintedCache(FunctionCache):
    """The cache of every ``cache=True`` kernel made by :func:`njit`."""

    _impl_class = _FingerprintedCacheImpl


def njit(function=None, **options):
    """``numba.njit`` with the package-fingerprinted cache when ``cache=True``.

    Used as ``@njit(cache=True, parallel=True)`` or ``@njit``; no signatures (kernels
    compile lazily for the types they are called with). A kernel whose source file cannot
    be found, or that has no cache directory at all, runs uncached rather than from a
    cache that could be stale."""
    if function is not None and not callable(function):
        raise TypeError(f"solver_core.numba_cache.njit: signature {function!r} not supported: "
                        "kernels compile lazily for the types they are called with")
    cache = bool(options.pop("cache", False))

    def decorate(func):
        dispatcher = numba.njit(**options)(func)
        if cache:
            if not hasattr(dispatcher, "_cache"):
                raise RuntimeError(f"numba {numba.__version__}: a Dispatcher has no _cache; "
                                   "solver_core.numba_cache needs updating for this Numba")
            try:
                dispatcher._cache = FingerprintedCache(dispatcher.py_func)
            except OSError:
                pass     # no source file or no directory: compiled afresh by each process
        return dispatcher

    return decorate(function) if function is not None else decorate


def clean(root: Path) -> tuple[list[Path], int]:
    """Remove the current fingerprint directory of the package at ``root`` from every base,
    and Numba's plain in-tree cache files (``__pycache__/*.nbi``, ``*.nbc``) under it;
    returns the directories removed and the number of in-tree files removed."""
    name = _entry_name(root)
    directories = [base / name for base in cache_bases(root) if (base / name).is_dir()]
    for directory in directories:
        shutil.rmtree(directory, ignore_errors=True)
    files = 0
    if root.is_dir():
        for pattern in ("*.nbi", "*.nbc"):
            for path in root.rglob(f"__pycache__/{pattern}"):
                path.unlink(missing_ok=True)
                files += 1
    return directories, files


def main(argv=None) -> int:
    """``python -m solver_core.numba_cache [--clean]``: print (or remove) the kernel cache
    directory of solver_core's current sources."""
    parser = argparse.ArgumentParser(
        prog="python -m solver_core.numba_cache",
        description="Print the fingerprint and the kernel cache directory of solver_core.")
    parser.add_argument("--clean", action="store_true",
                        help="remove the cache of the current sources and Numba's in-tree files")
    args = parser.parse_args(argv)
    import solver_core

    root = package_root(solver_core.__name__)
    if args.clean:
        directories, files = clean(root)
        for directory in directories:
            print(f"removed {directory}")
        print(f"removed {files} in-tree Numba cache files")
        return 0
    print(f"solver_core {package_fingerprint(root)} {entry_directory(root)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
