"""The one output-path guard: where a command may write, decided before any work starts.

Every command that writes a file (the ``flutter-core`` subcommands, ``flutter-replay``, the
precompute node, the demo, ``make_flights``) calls :func:`check_output` with the paths it
reads, before it computes anything, and the writers themselves (``atomic_write``,
``save_table``, ``write_bag``) call it again just before they write. It refuses, whatever
options are given (``--overwrite`` included):

- an output that is an input, under any name: the same resolved path or the same inode and
  device (a hard link, a symbolic link, ``./bags/../bags/IN``); for directories (bags) also
  an output inside an input or an input inside the output;
- an existing target that is not a regular file (a device, a FIFO, a socket, a directory):
  ``os.replace`` would put a regular file in its place (as root, ``-o /dev/full`` replaced
  the device). A bag output may replace only an existing rosbag2 directory;
- a name that cannot be one (``''``, ``.``, ``..``, a trailing ``/``, a NUL character, a name
  too long), a parent that does not exist or is not a directory, and a directory where no
  file can be created (read-only or pseudo file systems such as ``/proc`` and ``/sys``,
  permissions): found by creating and removing the temporary file the writers use
  (``.<name>.<random>.tmp``), so whatever would fail the write fails here first.

Each refusal is one :class:`OutputPathError` line "``<label> = '<path>'``: <reason>".
"""
from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path
from typing import Iterable, Mapping

from solver_core.errors import InputError
from solver_core.input_paths import BAG, FILE, file_kind, os_reason

__all__ = ["OutputPathError", "check_output", "FILE", "BAG"]


class OutputPathError(InputError):
    """An output path may not be written; ``reason`` is the message without the
    ``<label> = '<path>': `` head (for callers that name the path their own way)."""

    def __init__(self, message: str, reason: str = ""):
        super().__init__(message)
        self.reason = reason or message


def _stat(path: Path) -> os.stat_result | None:
    try:
        return os.stat(path)
    except (OSError, ValueError):
        return None


def _chain(path: Path) -> list[os.stat_result]:
    """``os.stat`` of ``path`` and of each of its parents that exist (links followed)."""
    out = []
    for p in (path, *path.parents):
        st = _stat(p)
        if st is not None:
            out.append(st)
    return out


def _overlap(target: Path, others: Iterable[tuple[str, str | os.PathLike]]) -> str | None:
    """How ``target`` collides with one of ``others`` ((role, path) pairs: "the input",
    "the --csv output"): it is that file, lies inside it or contains it, compared by inode
    and device along both parent chains; None if it collides with none."""
    real = Path(os.path.realpath(target))
    target_chain = _chain(real)
    target_st = _stat(real)
    for role, given in others:
        other = Path(os.path.realpath(given))
        other_st = _stat(other)
        name = f"{role} {os.fspath(given)!r}"
        if other_st is None:
            if real == other:        # two outputs not written yet
                return f"is {name}"
            continue                 # nothing there to destroy; its reader says what is wrong
        if target_st is not None and os.path.samestat(target_st, other_st) or real == other:
            return f"is {name}" + ("" if real == other else " (the same file under another name)")
        if any(os.path.samestat(st, other_st) for st in target_chain):
            return f"lies inside {name}"
        if target_st is not None and any(os.path.samestat(target_st, st) for st in _chain(other)):
            return f"contains {name}"
    return None


def _probe(directory: Path, name: str) -> str | None:
    """Why no file named like the writers' temporary file for ``name`` can be created in
    ``directory``, or None (the probe file is removed at once and the directory's times put
    back, so a command refused later leaves nothing changed)."""
    times = os.stat(directory)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            return ("file name too long (the temporary file written first, "
                    ".<name>.<random>.tmp, is 14 characters longer)")
        # ENOENT in a directory that exists: a pseudo file system (/proc) that makes no files
        why = ("the file system accepts no new files" if exc.errno == errno.ENOENT
               else os_reason(exc))
        return f"no file can be created in {directory} ({why})"
    os.close(fd)
    os.unlink(tmp)
    try:
        os.utime(directory, ns=(times.st_atime_ns, times.st_mtime_ns))
    except OSError:
        pass                     # not the directory's owner: its mtime shows the probe
    return None


def check_output(path: str | os.PathLike, *, label: str = "output",
                 inputs: Iterable[str | os.PathLike | None] = (),
                 outputs: Mapping[str, str | os.PathLike | None] | None = None, kind: str = FILE,
                 create_within: str | os.PathLike | None = None,
                 expand_user: bool = False) -> Path:
    """The path to write ``path`` to (absolute; the directory part resolved, the name not:
    an existing symbolic link there is replaced, not written through), if it may be written.

    ``inputs``: the paths the command reads; ``outputs``: the command's other outputs by
    label (``{"--csv": "v.csv"}``), which must differ from this one (None values are
    skipped in both); ``kind``
    :data:`FILE` (a file replaced atomically) or :data:`BAG` (a rosbag2 directory);
    ``create_within``: missing parent directories are allowed when they lie inside this
    directory (the caller creates them), otherwise the parent must exist;
    ``expand_user``: expand a leading ``~``. Raises :class:`OutputPathError` (see the
    module docstring for what is refused).
    """
    text = os.fspath(path)

    def bad(why: str) -> OutputPathError:
        return OutputPathError(f"{label} = {text!r}: {why}", why)

    if "\x00" in text:
        raise bad("must not contain a NUL character")
    try:
        given = Path(text).expanduser() if expand_user else Path(text)
    except RuntimeError as exc:         # ~user of an unknown user
        raise bad(f"cannot expand '~': {exc}") from None
    # a bag is a directory, so OUT/ names it; a file name ending in / names none
    if not text.strip() or given.name in ("", ".", "..") or kind == FILE and text.endswith(os.sep):
        raise bad("not a file name")
    try:
        target = given.parent.resolve() / given.name
    except (RuntimeError, OSError) as exc:     # a symlink loop in the directory part
        raise bad(f"directory cannot be resolved: {exc}") from None
    collision = _overlap(target, [("the input", p) for p in inputs if p is not None])
    if collision:
        raise bad(f"{collision}: an output never replaces an input")
    collision = _overlap(target, [(f"the {name} output", p) for name, p in (outputs or {}).items()
                                  if p is not None])
    if collision:
        raise bad(f"{collision}: two outputs of one command must be different files")
    try:
        mode = os.stat(target).st_mode
    except (FileNotFoundError, NotADirectoryError):
        mode = None     # a new path, a dangling symbolic link, or a parent that is a file (below)
    except OSError as exc:
        raise bad(f"cannot be used: {os_reason(exc)}") from None
    what = None if mode is None else file_kind(mode)
    if kind == BAG and mode is not None:
        if what != "a directory":
            raise bad(f"is {what or 'a regular file'}, not a rosbag2 directory: only a bag "
                      "is replaced by a bag")
        if not (target / "metadata.yaml").is_file():
            raise bad("is a directory but not a rosbag2 (no metadata.yaml): only a bag is "
                      "replaced by a bag")
    elif what == "a directory":
        raise bad("is a directory (give a file name)")
    elif what is not None:
        raise bad(f"is {what}: an output is written only to a regular file or a new path")
    parent = target.parent
    existing = parent
    while _stat(existing) is None and existing != existing.parent:
        existing = existing.parent
    if existing != parent:
        root = Path(create_within).resolve() if create_within is not None else None
        if root is None or not parent.is_relative_to(root):
            where = ("" if root is None else f"; missing directories are created only inside "
                     f"the working directory ({root}), so create it first or choose an "
                     "existing one")
            raise bad(f"directory {parent} does not exist{where}")
    if not existing.is_dir():
        raise bad(f"{existing} is not a directory")
    if existing == parent and not os.path.isdir(given.parent):
        # 'x/../t.npz' resolves without x, but the system call that writes needs x
        raise bad(f"directory {given.parent} does not exist")
    problem = _probe(existing, given.name)
    if problem:
        raise bad(problem)
    return target
