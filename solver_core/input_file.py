"""Reading a user's input file whole, bounded: a regular file of at most ``max_bytes`` bytes.

What this guards against: a directory, a device (``/dev/zero`` never ends), a FIFO (opening
it blocks until a writer comes) or a file far larger than its kind ever is (a wing file is
a few kB; a 50 MB one took 140 s and 3.5 GB of memory before the YAML parser failed). The
file is inspected with ``os.stat`` before it is opened, so a FIFO is never opened, and at
most ``max_bytes + 1`` bytes are read, so a file that grows after the check is refused too.
Every refusal is one :class:`InputFileError` line naming the file and what it is.
"""
from __future__ import annotations

import os
import stat

from solver_core.errors import InputError

__all__ = ["InputFileError", "require_regular_file", "read_input_bytes", "read_input_text",
           "describe_size"]


class InputFileError(InputError):
    """An input file cannot be read as one: missing, not a regular file, too large, not text."""

    def __init__(self, message: str, *, source: str = "") -> None:
        super().__init__(message)
        self.source = source


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISSOCK, "a socket"))


def describe_size(n_bytes: float) -> str:
    """``n_bytes`` as a short binary-prefixed size: 1048576 -> "1 MiB", 1536 -> "1.5 KiB"."""
    value = float(n_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(value) < 1024.0 or unit == "PiB":
            return f"{value:.3g} {unit}"
        value /= 1024.0
    raise AssertionError("unreachable")


def require_regular_file(path: str | os.PathLike, *, what: str) -> os.stat_result:
    """``os.stat`` of ``path`` when it is an existing regular file; otherwise
    :class:`InputFileError` saying what it is ("<path>: is a directory, not a wing file",
    "<path>: wing file not found"). ``what`` names the kind of file expected."""
    source = os.fspath(path)
    try:
        info = os.stat(source)
    except FileNotFoundError:
        raise InputFileError(f"{source}: {what} not found", source=source) from None
    except OSError as exc:
        raise InputFileError(f"{source}: cannot read the {what}: {exc.strerror or exc}",
                             source=source) from None
    for test, kind in _KINDS:
        if test(info.st_mode):
            raise InputFileError(f"{source}: is {kind}, not a {what}", source=source)
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"{source}: is not a regular file, not a {what}", source=source)
    return info


def read_input_bytes(path: str | os.PathLike, *, max_bytes: int, what: str) -> bytes:
    """The bytes of the regular file ``path``, refused above ``max_bytes``.

    ``what`` names the kind of file in messages ("wing file"). Raises
    :class:`InputFileError` "<path>: is a directory, not a <what>" and the like.
    """
    source = os.fspath(path)
    info = require_regular_file(source, what=what)
    if info.st_size > max_bytes:
        raise InputFileError(
            f"{source}: is {info.st_size} bytes ({describe_size(info.st_size)}); a {what} is "
            f"refused above {max_bytes} bytes ({describe_size(max_bytes)})", source=source)
    try:
        with open(source, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise InputFileError(f"{source}: cannot read the {what}: {exc.strerror or exc}",
                             source=source) from None
    if len(data) > max_bytes:
        raise InputFileError(f"{source}: grew beyond {max_bytes} bytes while being read; a "
                             f"{what} is refused above {describe_size(max_bytes)}", source=source)
    return data


def read_input_text(path: str | os.PathLike, *, max_bytes: int, what: str) -> str:
    """:func:`read_input_bytes` decoded as UTF-8 (a leading byte-order mark is dropped)."""
    data = read_input_bytes(path, max_bytes=max_bytes, what=what)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        source = os.fspath(path)
        raise InputFileError(f"{source}: not a UTF-8 text file (byte {exc.start})",
                             source=source) from None
