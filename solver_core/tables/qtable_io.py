"""Reading and writing Q tables as ``.npz`` files without pickle (docs/QTABLE_FORMAT.md).

Layout: the arrays of :meth:`QTable.arrays` (float64), plus ``header`` — a 0-d unicode
array holding the JSON of :meth:`QTable.header` — and ``content_hash``, the sha256 of both.
Loading checks every member's declared dtype and shape and the header against the format
(:mod:`.qtable_schema`) before reading any data (:mod:`.npz_members`: nothing is inflated beyond
its declared size, nothing is unpickled).
"""
from __future__ import annotations

import fcntl
import json
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from solver_core.tables.npz_members import NpzArchive
from solver_core.tables.qtable import FORMAT_VERSION, QTable, TableError, content_hash_of
from solver_core.tables.qtable_schema import (MEMBERS, check_header, check_member_dtype,
                                              check_member_shape, max_file_bytes, parse_header,
                                              table_dimensions)

__all__ = ["save_table", "load_table", "remove_stale_temps"]

_ARRAY_NAMES = ("mach", "reduced_frequency", "Q_real", "Q_imag", "modal_mass",
                "modal_stiffness", "modal_damping", "natural_frequencies_hz")


def save_table(table: QTable, path: str | os.PathLike) -> Path:
    """Write ``table`` to ``path`` atomically (temp file in the same directory, then
    os.replace); returns the path. The file is a plain ``.npz`` with no object arrays."""
    from solver_core.output_paths import check_output

    path = Path(path)
    check_output(path)      # a device, a FIFO, a directory, a missing folder: refused, not replaced
    header = table.header()
    arrays = table.arrays()
    payload = dict(arrays)
    payload["header"] = np.array(json.dumps(header, sort_keys=True, allow_nan=False))
    payload["content_hash"] = np.array(content_hash_of(arrays, header))
    directory = path.parent if str(path.parent) else Path(".")
    fh, tmp = _locked_temp(path, directory)
    try:
        with fh:
            np.savez(fh, **payload)
            fh.flush()
            os.fsync(fh.fileno())
            # mkstemp makes the file 0600; a table is read by monitors that may run as another
            # user than the precompute: the mode an ordinary file gets under the umask
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
            # replaced while still locked: a cleaner never sees this temp unlocked under its name
            os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    remove_stale_temps(path)
    return path


def _umask() -> int:
    """The process umask (read from /proc, which leaves it unchanged; 0o022 if unreadable)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    return 0o022


def _temp_pattern(path: Path) -> re.Pattern:
    """The names :func:`save_table` gives its temp files for ``path``: ``.<name>.<random>.tmp``
    (``tempfile.mkstemp``'s random part: lowercase letters, digits, underscore)."""
    return re.compile(re.escape(f".{path.name}.") + r"[a-z0-9_]+\.tmp")


def _locked_temp(path: Path, directory: Path):
    """A new temp file for ``path`` opened "wb" and held under an exclusive flock, and its name.

    The lock tells :func:`remove_stale_temps` in other processes that a live writer owns it.
    A cleaner may remove the file between its creation and the lock; then the name no longer
    leads to the locked file and a new one is made."""
    while True:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
        fh = os.fdopen(fd, "wb")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
            if os.stat(tmp).st_ino == os.fstat(fh.fileno()).st_ino:
                return fh, tmp
        except FileNotFoundError:
            pass
        except BaseException:
            fh.close()
            raise
        fh.close()


def remove_stale_temps(path: str | os.PathLike) -> list[Path]:
    """Remove the temp files a killed :func:`save_table` of ``path`` left beside it; returns them.

    Only names of this writer's own pattern for this target (``.<name>.<random>.tmp``) are
    touched, and only when no live writer holds them: each writer keeps an exclusive flock on
    its temp file until it has been renamed to ``path``, so a temp that can be locked here
    (non-blocking) belongs to a dead writer. It is removed while locked and only if its name
    still leads to the locked file. Failures (permissions, races) leave the file alone.
    (flock is advisory and per host: writers on other hosts of a network file system are not seen.)
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    pattern = _temp_pattern(path)
    removed = []
    try:
        names = [n for n in os.listdir(directory) if pattern.fullmatch(n)]
    except OSError:
        return removed
    for name in names:
        candidate = directory / name
        try:
            fd = os.open(candidate, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            if os.stat(candidate, follow_symlinks=False).st_ino == os.fstat(fd).st_ino:
                os.unlink(candidate)
                removed.append(candidate)
        except OSError:
            pass     # held by a live writer (BlockingIOError), vanished, or not ours to remove
        finally:
            os.close(fd)
    return removed


def _check_path(path: Path) -> None:
    """``path`` names an existing regular file; else say what it is, in the words of every
    other input check (:func:`solver_core.input_paths.input_problem`; nothing is opened: a
    FIFO or a device could block or never end)."""
    from solver_core.input_paths import input_problem

    why = input_problem(path)
    if why is not None:
        raise TableError(why)


def load_table(path: str | os.PathLike, *, expected_wing_hash: str | None = None) -> QTable:
    """Read a Q table written by :func:`save_table`.

    Checks, in order, each before anything larger is read (docs/QTABLE_FORMAT.md, "What
    loading checks"): the path is a regular file no larger than a table can be; it is an npz
    archive; its members are exactly those of the format; each member's .npy header (read
    without its data) has the format's dtype (no pickle) and the shape the table's dimensions
    (from ``mach``, ``reduced_frequency``, ``modal_mass``, within the format's limits) imply,
    and the zip directory's size agrees with it; the header JSON is within its size and depth
    caps and every field is valid (:mod:`.qtable_schema`); then the data are read and the
    content hash checked; then the values (finiteness, grids, modal matrices, through the
    :class:`QTable` constructor); and, when given, that ``wing_hash`` equals
    ``expected_wing_hash``. Raises :class:`TableError` naming the file and what is wrong.
    """
    path = Path(path)
    try:
        return _load(path, expected_wing_hash)
    except TableError as exc:
        raise TableError(f"Q table file {path}: {exc}") from None


def _load(path: Path, expected_wing_hash: str | None) -> QTable:
    _check_path(path)
    size = path.stat().st_size
    if size > max_file_bytes():
        raise TableError(f"{size} bytes: larger than any Q table ({max_file_bytes()} bytes at the "
                         "format's limits, docs/QTABLE_FORMAT.md)")
    try:
        archive = NpzArchive(path)
    except OSError as exc:
        raise TableError(f"cannot be read ({exc})") from None
    with archive:
        names = archive.names
        missing = [n for n in MEMBERS if n not in names]
        if missing:
            raise TableError(f"missing {', '.join(missing)}: not a Q table")
        unknown = [n for n in names if n not in MEMBERS]
        if unknown:
            raise TableError(f"member {unknown[0]!r}: not a member of a Q table (format version "
                             f"{FORMAT_VERSION}: {', '.join(MEMBERS)})")
        declared = {name: archive.declared(name) for name in MEMBERS}
        for name, dec in declared.items():
            check_member_dtype(name, dec.dtype)
        dims = table_dimensions({name: dec.shape for name, dec in declared.items()})
        for name, dec in declared.items():
            check_member_shape(name, dec.dtype, dec.shape, dims)
        header = parse_header(str(archive.read("header")[()]))
        try:
            check_header(header)
        except TableError as exc:
            raise TableError(f"header: {exc}") from None
        stored = str(archive.read("content_hash")[()])
        arrays = {name: archive.read(name) for name in _ARRAY_NAMES}   # small ones first
    actual = content_hash_of(arrays, header)
    if stored != actual:
        raise TableError(f"content_hash mismatch: stored {stored[:16]}..., "
                         f"contents give {actual[:16]}... (file altered or corrupted)")
    Q = np.empty(arrays["Q_real"].shape, dtype=complex)
    Q.real, Q.imag = arrays.pop("Q_real"), arrays.pop("Q_imag")
    try:
        table = _construct(arrays, Q, header)
    except TableError as exc:      # the constructor's own "Q table: " is the file here
        raise TableError(str(exc).removeprefix("Q table: ")) from None
    if expected_wing_hash is not None and table.wing_hash != expected_wing_hash:
        raise TableError(f"wing_hash = {table.wing_hash!r}: expected {expected_wing_hash!r} "
                         "(table built for another wing definition)")
    return table


def _construct(arrays: dict, Q: np.ndarray, header: dict) -> QTable:
    return QTable(
        mach=arrays["mach"], reduced_frequency=arrays["reduced_frequency"], Q=Q,
        modal_mass=arrays["modal_mass"], modal_stiffness=arrays["modal_stiffness"],
        modal_damping=arrays["modal_damping"], semichord_ref=header["semichord_ref"],
        natural_frequencies_hz=arrays["natural_frequencies_hz"], method=header["method"],
        thickness=header["thickness"], wing_hash=header["wing_hash"],
        code_version=header["code_version"], units=header["units"],
        description=header["description"], metadata=header["metadata"])
