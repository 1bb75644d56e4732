"""Reading and writing Q tables as ``.npz`` files without pickle (docs/QTABLE_FORMAT.md).

Layout: the arrays of :meth:`QTable.arrays` (float64), plus ``header`` — a 0-d unicode
array holding the JSON of :meth:`QTable.header` — and ``content_hash``, the sha256 of both.
Loading uses ``allow_pickle=False``, so a file that needs pickle is refused, not executed.
"""
from __future__ import annotations

import fcntl
import json
import os
import re
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from solver_core.tables.qtable import FORMAT_VERSION, QTable, TableError, content_hash_of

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


def load_table(path: str | os.PathLike, *, expected_wing_hash: str | None = None) -> QTable:
    """Read a Q table written by :func:`save_table`.

    Checks, in order: the file is an npz archive; no member needs pickle; every array is
    present; the format version; the content hash; shapes and finiteness (through the
    :class:`QTable` constructor); and, when given, that ``wing_hash`` equals
    ``expected_wing_hash``. Raises :class:`TableError` saying exactly what is wrong.
    """
    path = Path(path)
    if not path.is_file():
        raise TableError(f"Q table file {path}: does not exist")
    try:
        archive = np.load(path, allow_pickle=False)
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise TableError(f"Q table file {path}: not a Q table (.npz) file ({exc})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise TableError(f"Q table file {path}: not a Q table (.npz archive) but a single array")
    with archive:
        members = set(archive.files)
        missing = [n for n in (*_ARRAY_NAMES, "header", "content_hash") if n not in members]
        if missing:
            raise TableError(f"Q table file {path}: missing {', '.join(missing)}: not a Q table")
        data = {}
        for name in (*_ARRAY_NAMES, "header", "content_hash"):
            try:
                data[name] = archive[name]
            except ValueError as exc:  # object arrays need pickle: refused
                raise TableError(f"Q table file {path}: member {name!r} would need pickle "
                                 f"to load; refused ({exc})") from None
            except (zipfile.BadZipFile, OSError, EOFError) as exc:
                # a damaged archive is only found when the member is read (CRC, header)
                raise TableError(f"Q table file {path}: member {name!r} is damaged: "
                                 f"not a readable Q table ({exc})") from None
    try:
        header = json.loads(str(data["header"][()]))
    except (json.JSONDecodeError, TypeError) as exc:
        raise TableError(f"Q table file {path}: header: not valid JSON ({exc})") from None
    if not isinstance(header, dict):
        raise TableError(f"Q table file {path}: header: not a JSON object")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise TableError(f"Q table file {path}: format_version = {version!r}: this code reads "
                         f"version {FORMAT_VERSION} only (docs/QTABLE_FORMAT.md)")
    arrays = {}
    for name in _ARRAY_NAMES:
        arr = data[name]
        if arr.dtype.kind not in "fiu":
            raise TableError(f"Q table file {path}: {name}: dtype {arr.dtype}: expected float64")
        arrays[name] = arr.astype(float)
    stored = str(data["content_hash"][()])
    try:
        actual = content_hash_of(arrays, header)
    except (TypeError, ValueError) as exc:
        raise TableError(f"Q table file {path}: header: cannot be hashed ({exc})") from None
    if stored != actual:
        raise TableError(f"Q table file {path}: content_hash mismatch: stored {stored[:16]}..., "
                         f"contents give {actual[:16]}... (file altered or corrupted)")
    if arrays["Q_real"].shape != arrays["Q_imag"].shape:
        raise TableError(f"Q table file {path}: Q_real shape {arrays['Q_real'].shape} != "
                         f"Q_imag shape {arrays['Q_imag'].shape}")
    try:
        table = QTable(
            mach=arrays["mach"], reduced_frequency=arrays["reduced_frequency"],
            Q=arrays["Q_real"] + 1j * arrays["Q_imag"], modal_mass=arrays["modal_mass"],
            modal_stiffness=arrays["modal_stiffness"], modal_damping=arrays["modal_damping"],
            semichord_ref=header.get("semichord_ref", float("nan")),
            natural_frequencies_hz=arrays["natural_frequencies_hz"],
            method=header.get("method", ""), thickness=header.get("thickness", False),
            wing_hash=header.get("wing_hash", ""), code_version=header.get("code_version", ""),
            units=header.get("units", ""), description=header.get("description", ""),
            metadata=header.get("metadata", {}),
        )
    except TableError as exc:
        raise TableError(f"Q table file {path}: {exc}") from None
    if expected_wing_hash is not None and table.wing_hash != expected_wing_hash:
        raise TableError(f"Q table file {path}: wing_hash = {table.wing_hash!r}: expected "
                         f"{expected_wing_hash!r} (table built for another wing definition)")
    return table
