"""Reading the members of an ``.npz`` archive with their sizes known before any data is inflated.

``numpy.load(path)[name]`` decompresses a member whole before anything about it can be
checked: a 3 MB archive whose member inflates to 3 GiB is read into memory first. Here
:meth:`NpzArchive.declared` reads only a member's ``.npy`` header (dtype, shape, order: a few
hundred bytes) and checks that the zip directory's uncompressed size is exactly what that
header implies; the caller checks dtype and shape against what it expects, and only then
:meth:`NpzArchive.read` reads the data — which ``zipfile`` never inflates beyond the size
the directory declares. Nothing is unpickled (``allow_pickle=False``; an object dtype is
reported by :meth:`declared`, never read).

Errors are :class:`~solver_core.tables.qtable_schema.TableError` naming the member (the
caller adds the file).
"""
from __future__ import annotations

import math
import os
import struct
import zipfile
from dataclasses import dataclass

import numpy as np

from solver_core.tables.qtable_schema import TableError

__all__ = ["NpzArchive", "Declared"]

#: What reading a damaged or foreign archive raises from zipfile and numpy.lib.format
#: (a bad CRC, a local header that differs from the directory, an unsupported or encrypted
#: entry (NotImplementedError, RuntimeError), a short stream, a malformed .npy header).
_READ_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, ValueError,
                NotImplementedError, RuntimeError, struct.error)
_NPY_MAGIC = b"\x93NUMPY"


@dataclass(frozen=True)
class Declared:
    """What a member's ``.npy`` header declares: ``dtype``, ``shape``, ``fortran_order``,
    and the bytes of its header and of its data (the data as shape × itemsize)."""

    name: str
    dtype: np.dtype
    shape: tuple[int, ...]
    fortran_order: bool
    header_bytes: int
    data_bytes: int


class NpzArchive:
    """An ``.npz`` file opened for bounded reading (a context manager).

    Opening reads the zip directory only; a file that is a single ``.npy`` array or not a
    zip archive is refused. :attr:`names` are the member names without ``.npy``, each once.
    """

    def __init__(self, path: str | os.PathLike):
        with open(path, "rb") as fh:
            start = fh.read(len(_NPY_MAGIC))
        if start == _NPY_MAGIC:
            raise TableError("not a Q table (.npz archive) but a single array (.npy)")
        try:
            self._zip = zipfile.ZipFile(path)
        except _READ_ERRORS as exc:
            raise TableError(f"not a Q table (.npz) file ({exc})") from None
        infos = {}
        try:
            for info in self._zip.infolist():
                name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
                if name in infos:
                    raise TableError(f"member {name!r} appears twice in the archive: refused")
                infos[name] = info
        except BaseException:
            self._zip.close()
            raise
        self._infos = infos

    def __enter__(self) -> "NpzArchive":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._zip.close()

    @property
    def names(self) -> list[str]:
        """Member names (without ``.npy``), in archive order."""
        return list(self._infos)

    def declared(self, name: str) -> Declared:
        """Member ``name``'s dtype and shape from its ``.npy`` header, without its data.

        Refuses a member that is not a ``.npy`` array, and one whose uncompressed size in the
        zip directory differs from its header's size plus shape × itemsize (data declared
        larger or smaller than the array: damaged, or built to inflate)."""
        info = self._infos[name]
        if not info.filename.endswith(".npy"):
            raise TableError(f"member {info.filename!r}: not a .npy array")
        try:
            with self._zip.open(info) as fh:
                version = np.lib.format.read_magic(fh)
                if version == (1, 0):
                    shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
                elif version == (2, 0):
                    shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
                else:
                    raise TableError(f"member {name}: .npy format version {version}: "
                                     "only 1.0 and 2.0 hold plain arrays")
                header_bytes = fh.tell()
        except TableError:
            raise
        except _READ_ERRORS as exc:
            raise TableError(f"member {name!r} is damaged: its .npy header cannot be read "
                             f"({exc})") from None
        shape = tuple(int(d) for d in shape)
        data_bytes = math.prod(shape) * dtype.itemsize
        if not dtype.hasobject and info.file_size != header_bytes + data_bytes:
            raise TableError(
                f"member {name}: {info.file_size} bytes uncompressed in the zip directory, but its "
                f".npy header (dtype {dtype.str}, shape {shape}) implies {header_bytes + data_bytes}: "
                "damaged, or built to inflate; refused unread")
        return Declared(name, dtype, shape, bool(fortran), header_bytes, data_bytes)

    def read(self, name: str) -> np.ndarray:
        """Member ``name``'s array (no pickle). Call after :meth:`declared` has been checked:
        this allocates the declared shape."""
        try:
            with self._zip.open(self._infos[name]) as fh:
                return np.lib.format.read_array(fh, allow_pickle=False)
        except _READ_ERRORS as exc:
            # a damaged archive is only found when the member is read (CRC, local header)
            raise TableError(f"member {name!r} is damaged: not a readable Q table ({exc})") from None
