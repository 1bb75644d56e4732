"""Reading and writing Q tables as ``.npz`` files without pickle (docs/QTABLE_FORMAT.md).

Layout: the arrays of :meth:`QTable.arrays` (float64), plus ``header`` — a 0-d unicode
array holding the JSON of :meth:`QTable.header` — and ``content_hash``, the sha256 of both.
Loading uses ``allow_pickle=False``, so a file that needs pickle is refused, not executed.
"""
from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from solver_core.tables.qtable import FORMAT_VERSION, QTable, TableError, content_hash_of

__all__ = ["save_table", "load_table"]

_ARRAY_NAMES = ("mach", "reduced_frequency", "Q_real", "Q_imag", "modal_mass",
                "modal_stiffness", "modal_damping", "natural_frequencies_hz")


def save_table(table: QTable, path: str | os.PathLike) -> Path:
    """Write ``table`` to ``path`` atomically (temp file in the same directory, then
    os.replace); returns the path. The file is a plain ``.npz`` with no object arrays."""
    path = Path(path)
    header = table.header()
    arrays = table.arrays()
    payload = dict(arrays)
    payload["header"] = np.array(json.dumps(header, sort_keys=True, allow_nan=False))
    payload["content_hash"] = np.array(content_hash_of(arrays, header))
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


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
