"""Input paths checked before they are opened: a readable regular file of bounded size.

``Path.is_file()`` is False for a directory, a device, a FIFO, a broken name and a file that
does not exist alike, so "not found" used to be said of all of them; and opening a device or a
FIFO to read it can block or never end (the zero device). :func:`check_input_file` says which
it is, before anything is opened.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from solver_core.errors import InputError

__all__ = ["check_input_file"]


def _kind(mode: int) -> str | None:
    """What a non-regular file is, in a user's words (None for a regular file)."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory, not a file"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "is a device, not a regular file"
    if stat.S_ISFIFO(mode):
        return "is a FIFO (named pipe), not a regular file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not a regular file"
    return "is not a regular file"


def check_input_file(path: str | os.PathLike, what: str, *, max_bytes: int | None = None,
                     error: type[InputError] = InputError) -> Path:
    """``path`` as a :class:`Path` when it names a readable regular file (symbolic links
    followed) of at most ``max_bytes`` bytes; otherwise raise ``error`` with
    ``"<what> <path>: <reason>"``: not found, is a directory, is a device / FIFO / socket,
    cannot be read (permission), too large. Opens nothing."""
    label = f"{what} {str(path)!r}"
    try:
        info = os.stat(path)
    except ValueError:                      # an embedded NUL character
        raise error(f"{label}: not a usable file name (contains a NUL character)") from None
    except FileNotFoundError:
        raise error(f"{label}: not found") from None
    except NotADirectoryError:
        raise error(f"{label}: not found (a folder on the way is a file)") from None
    except OSError as exc:
        reason = {errno.ENAMETOOLONG: "file name too long", errno.ELOOP: "symbolic links loop",
                  errno.EACCES: "permission denied"}.get(exc.errno, exc.strerror or type(exc).__name__)
        raise error(f"{label}: cannot be read ({reason})") from None
    kind = _kind(info.st_mode)
    if kind is not None:
        raise error(f"{label}: {kind}")
    if not os.access(path, os.R_OK):
        raise error(f"{label}: cannot be read (permission denied)")
    if max_bytes is not None and info.st_size > max_bytes:
        raise error(f"{label}: {info.st_size} bytes, more than the {max_bytes} this reader accepts")
    return Path(path)
