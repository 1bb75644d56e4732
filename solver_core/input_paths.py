"""What an input path names, said before it is opened: a missing path, a directory, a device.

``Path.is_file()`` is False for a missing path, a directory, a device and a FIFO alike, so
every one of them used to be reported as "not found"; and opening a FIFO blocks until a
writer comes, a device may never end. :func:`check_input` looks with ``os.stat`` only and
says which it is; :func:`file_kind` names a non-regular file for the output guard
(:mod:`solver_core.output_paths`) too.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from solver_core.errors import InputError

__all__ = ["InputPathError", "FILE", "BAG", "file_kind", "input_problem", "check_input"]

#: What an input must be: a regular file, or a rosbag2 (a directory, or a single storage
#: file such as ``.mcap``, which rosbags reads too).
FILE, BAG = "file", "bag"


class InputPathError(InputError):
    """An input path names nothing, or something that is not the kind of file expected."""


def file_kind(mode: int) -> str | None:
    """What a file of ``st_mode`` ``mode`` is, in a user's words ("a directory", "a
    character device", "a FIFO (named pipe)", ...); None for a regular file."""
    for test, kind in ((stat.S_ISREG, None), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a regular file"


def os_reason(exc: OSError) -> str:
    """A short reason for an ``OSError`` of a path look-up or write."""
    return {errno.ENAMETOOLONG: "file name too long", errno.ELOOP: "symbolic links loop",
            errno.EACCES: "permission denied", errno.ENOTDIR: "a directory on the way is a file",
            }.get(exc.errno, exc.strerror or type(exc).__name__)


def input_problem(path: str | os.PathLike, *, kind: str = FILE) -> str | None:
    """Why ``path`` is no input of ``kind`` (:data:`FILE`: a regular file; :data:`BAG`: a
    directory or a regular file), symbolic links followed: "not found", "is a directory, not
    a regular file", "is a FIFO (named pipe), not a regular file", ...; None when it is one.
    Opens nothing."""
    try:
        mode = os.stat(path).st_mode
    except ValueError:                                  # an embedded NUL character
        return "not a usable file name (contains a NUL character)"
    except FileNotFoundError:
        return "not found"
    except OSError as exc:
        return f"cannot be read ({os_reason(exc)})"
    what = file_kind(mode)
    if what is None or (kind == BAG and what == "a directory"):
        return None
    expected = ("a rosbag2 directory or storage file" if kind == BAG else "a regular file")
    return f"is {what}, not {expected}" if what != "not a regular file" else f"is {what}"


def check_input(path: str | os.PathLike, *, label: str, kind: str = FILE) -> Path:
    """``path`` as a :class:`Path` when it names an input of ``kind``; else
    :class:`InputPathError` "``<label> '<path>'``: <why>" (:func:`input_problem`)."""
    why = input_problem(path, kind=kind)
    if why is not None:
        raise InputPathError(f"{label} {os.fspath(path)!r}: {why}")
    return Path(path)
