"""Atomic file writes: a temporary file in the target's directory, then ``os.replace``.

A reader never sees a half-written file, and a failed or interrupted write leaves the
previous file in place (Q tables have their own locked variant in
:mod:`solver_core.tables.qtable_io`, whose temp files other processes may clean up).
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

__all__ = ["atomic_write"]


def atomic_write(path: str | os.PathLike, write: Callable[[str], object]) -> Path:
    """Call ``write(tmp)`` to fill a new temporary file beside ``path``, then rename it to
    ``path``; on any failure the temporary file is removed and the error re-raised.
    ``write`` must not infer a format from the name (it ends in ``.tmp``). Returns ``path``.
    A ``path`` :func:`solver_core.output_paths.check_output`
    refuses (not a regular file, no such directory, ...) raises its ``OutputPathError``."""
    from solver_core.output_paths import check_output

    # the guard again at the moment of writing: os.replace would put a regular file in the
    # place of a device, a FIFO or a directory (the commands ran it first, with their inputs)
    path = Path(path)
    check_output(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
