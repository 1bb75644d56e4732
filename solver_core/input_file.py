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

from solver_core.errors import InputError

__all__ = ["InputFileError", "require_regular_file", "read_input_bytes", "read_input_text",
           "describe_size"]


class InputFileError(InputError):
    """An input file cannot be read as one: missing, not a regular file, too large, not text."""

    def __init__(self, message: str, *, source: str = "") -> None:
        super().__init__(message)
        self.source = source


def describe_size(n_bytes: float) -> str:
    """``n_bytes`` as a short binary-prefixed size: 1048576 -> "1 MiB", 1536 -> "1.5 KiB"."""
    value = float(n_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        # below 999.5 so that rounding to three figures never prints "1.02e+03 MiB"
        if abs(value) < 999.5 or unit == "PiB":
            return f"{value:.3g} {unit}"
        value /= 1024.0
    raise AssertionError("unreachable")


def require_regular_file(path: str | os.PathLike, *, what: str) -> os.stat_result:
    """``os.stat`` of ``path`` when it is an existing regular file; otherwise
    :class:`InputFileError` saying what it is, in the words of every other input check
    (:func:`solver_core.input_paths.check_input`: "wing file '<path>': is a directory, not a
    regular file", "wing file '<path>': not found"). ``what`` names the kind of file expected."""
    from solver_core.input_paths import InputPathError, check_input

    source = os.fspath(path)
    try:
        check_input(source, label=what)
        return os.stat(source)
    except InputPathError as exc:
        raise InputFileError(str(exc), source=source) from None
    except OSError as exc:
        raise InputFileError(f"{what} {source!r}: cannot be read ({exc.strerror or exc})",
                             source=source) from None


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
