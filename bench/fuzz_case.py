"""One fuzz case of the command line: the files it needs, the command, what must hold after it.

A :class:`Case` is plain data (so it can travel between processes and be saved as a
reproducer): the nodes of a small sandbox tree (regular files, directories, symbolic and
hard links, FIFOs, character devices), the ``flutter-core`` argument vector, run with the
sandbox's ``work/`` folder as working directory, the checker that judges a successful run,
and the documented rule the input breaks when it must be refused.

Sandbox layout (every path of a case is relative to its root)::

    in/       the inputs (a run must leave every byte and mtime of them as it was)
    work/     the working directory of the command; outputs go here unless a case says not
    outside/  unrelated files (victims of a writer following a link or a ``../``)

:func:`snapshot` records the tree before a run and :func:`tree_changes` says, after it,
what changed other than the case's declared outputs.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
from dataclasses import asdict, dataclass, field
from pathlib import Path

__all__ = ["Node", "Case", "materialize", "snapshot", "tree_changes", "save_reproducer",
           "load_reproducer", "case_relative", "resolve", "FOLDERS", "ROOT"]

FOLDERS = ("in", "work", "outside")
#: stands for the sandbox's absolute path in a case's arguments
ROOT = "{root}"
#: Files larger than this are compared by size and mtime only (hashing them costs time).
HASH_LIMIT = 64 << 20


@dataclass
class Node:
    """One entry of the sandbox. ``kind``: file | dir | symlink | hardlink | fifo | chardev.

    file: ``data`` followed by ``pad`` repeated ``repeat`` times (large files without large
    recipes);
    symlink: ``target`` is the link text; hardlink: ``target`` the case path of an earlier
    file; chardev: ``device`` (major, minor) — (1, 3) null, (1, 5) zero, (1, 7) full.
    ``input``: an input of the command (the report says "destroyed" when one changes).
    """

    path: str
    kind: str = "file"
    data: bytes = b""
    pad: bytes = b""
    repeat: int = 0
    target: str = ""
    device: tuple = ()
    input: bool = True


@dataclass
class Case:
    """A command line over a sandbox. ``check`` names the checker of a successful run
    (:mod:`fuzz_checks`) and ``params`` its parameters; ``expect_error`` the documented rule
    the input breaks (then exit 0 is a wrong answer); ``outputs`` the paths (as given, from
    ``work/``) the command may create or replace."""

    kind: str
    label: str
    argv: list
    nodes: list = field(default_factory=list)
    check: str = ""
    params: dict = field(default_factory=dict)
    expect_error: str = ""
    outputs: list = field(default_factory=list)

    def to_json(self) -> dict:
        d = asdict(self)
        d["nodes"] = [_node_json(n) for n in self.nodes]
        return d

    @classmethod
    def from_json(cls, d: dict) -> "Case":
        d = dict(d)
        d["nodes"] = [Node(**{**n, "data": bytes.fromhex(n.get("data", "")),
                              "pad": bytes.fromhex(n.get("pad", "")),
                              "device": tuple(n.get("device", ()))}) for n in d["nodes"]]
        return cls(**d)


def _node_json(node: Node) -> dict:
    d = asdict(node)
    d["data"] = node.data.hex()
    d["pad"] = node.pad.hex()
    d["device"] = list(node.device)
    return d


def materialize(case: Case, root: Path) -> Path:
    """Create the sandbox of ``case`` under the new folder ``root``; returns ``root/work``."""
    root = Path(root)
    for name in FOLDERS:
        (root / name).mkdir(parents=True, exist_ok=True)
    for node in case.nodes:
        path = root / node.path
        path.parent.mkdir(parents=True, exist_ok=True)
        if node.kind == "file":
            with open(path, "wb") as fh:
                fh.write(node.data)
                for _ in range(max(node.repeat, 0)):
                    fh.write(node.pad)
        elif node.kind == "dir":
            path.mkdir(exist_ok=True)
        elif node.kind == "symlink":
            os.symlink(node.target, path)
        elif node.kind == "hardlink":
            os.link(root / node.target, path)
        elif node.kind == "fifo":
            os.mkfifo(path)
        elif node.kind == "chardev":
            os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(*node.device))
        else:
            raise ValueError(f"node kind {node.kind!r}")
    return root / "work"


def _digest(path: Path, size: int) -> str:
    if size > HASH_LIMIT:
        return ""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def snapshot(root: Path) -> dict:
    """{case path: state} of every entry under ``root`` (links not followed): kind, and for
    a regular file size, mtime (ns) and sha256; for a link its text; for a device its
    numbers. Directories are listed by existence only (their mtime follows their entries)."""
    root = Path(root)
    state = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(folder) / name
            rel = path.relative_to(root).as_posix()
            info = os.lstat(path)
            mode = info.st_mode
            if stat.S_ISDIR(mode):
                state[rel] = ("dir",)
            elif stat.S_ISLNK(mode):
                state[rel] = ("symlink", os.readlink(path))
            elif stat.S_ISREG(mode):
                state[rel] = ("file", info.st_size, info.st_mtime_ns, _digest(path, info.st_size))
            elif stat.S_ISCHR(mode):
                state[rel] = ("chardev", os.major(info.st_rdev), os.minor(info.st_rdev))
            elif stat.S_ISFIFO(mode):
                state[rel] = ("fifo",)
            else:
                state[rel] = ("other", stat.S_IFMT(mode))
    return state


def case_relative(path: str) -> str:
    """A path as given in a case's argument (from work/, or under ``{root}``) as a case path."""
    if path.startswith(ROOT + "/"):
        return os.path.normpath(path[len(ROOT) + 1:])
    return os.path.normpath(os.path.join("work", path)) if path else "work"


def resolve(path: str, root: Path) -> str:
    """An argument with ``{root}`` replaced by the sandbox's absolute path."""
    return path.replace(ROOT, str(root))


def _allowed(case: Case, before: dict) -> set:
    """Case paths an output of ``case`` may change: the output entry itself (as written,
    from work/), the folders leading to it that did not exist, and, when that entry was a
    symbolic link, what the link leads to, unless that is an input. Paths that leave the
    sandbox are never allowed."""
    inputs = {n.path for n in case.nodes if n.input}
    allowed = set()
    for out in case.outputs:
        rel = case_relative(out)
        parent = os.path.dirname(rel)
        while parent and parent not in before and not parent.startswith(".."):
            allowed.add(parent)
            parent = os.path.dirname(parent)
        hops = 0
        while rel not in inputs and not rel.startswith("..") and hops < 8:
            allowed.add(rel)
            entry = before.get(rel)
            if not entry or entry[0] != "symlink":
                break
            rel = os.path.normpath(os.path.join(os.path.dirname(rel), entry[1]))
            hops += 1
    return allowed


def tree_changes(case: Case, before: dict, after: dict) -> list:
    """What changed between two snapshots besides the case's outputs, one phrase each:
    ``input in/wing.yaml: changed`` (an input), ``created work/.t.npz.x.tmp``, ... ."""
    inputs = {n.path for n in case.nodes if n.input}
    allowed = _allowed(case, before)
    problems = []
    for rel in sorted(set(before) | set(after)):
        if rel in allowed:
            continue
        old, new = before.get(rel), after.get(rel)
        if old == new:
            continue
        what = "input " if rel in inputs else ""
        if old is None:
            problems.append(f"created {rel}")
        elif new is None:
            problems.append(f"{what}{rel}: removed")
        elif old[0] == "dir" and new[0] == "dir":
            continue
        else:
            problems.append(f"{what}{rel}: changed ({_difference(old, new)})")
    return problems


def _difference(old: tuple, new: tuple) -> str:
    if old[0] != new[0]:
        return f"{old[0]} became {new[0]}"
    if old[0] == "file":
        parts = []
        if old[1] != new[1]:
            parts.append(f"size {old[1]} -> {new[1]}")
        if old[3] != new[3]:
            parts.append("bytes")
        if old[2] != new[2]:
            parts.append("mtime")
        return ", ".join(parts)
    return f"{old[1:]} -> {new[1:]}"


def save_reproducer(folder: Path, case: Case, outcome: str, detail: str, log: str = "") -> Path:
    """Write ``case`` as a reproducer folder (``case.json``, ``README.txt``, the regular
    input files under ``files/``) atomically: built beside ``folder`` under a temporary
    name, then renamed. Returns ``folder``."""
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = folder.parent / f".{folder.name}.partial"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    (tmp / "case.json").write_text(json.dumps(case.to_json(), indent=1) + "\n")
    for node in case.nodes:
        if node.kind == "file" and not node.repeat and len(node.data) <= (1 << 20):
            target = tmp / "files" / node.path
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(node.data)
    special = [f"  {n.path}: {n.kind} {n.target or n.device or ''}".rstrip()
               + (f" (case.json: data, then pad {n.repeat} times)" if n.kind == "file" else "")
               for n in case.nodes if n.kind != "file" or n.repeat or len(n.data) > (1 << 20)]
    readme = [f"outcome: {outcome}", f"kind: {case.kind}", f"case: {case.label}",
              f"detail: {detail}", "",
              "run (working directory: work/ of a sandbox holding in/, work/, outside/):",
              "  flutter-core " + " ".join(_quote(a) for a in case.argv), ""]
    if case.expect_error:
        readme += [f"the input breaks: {case.expect_error}", ""]
    if special:
        readme += ["nodes that are not plain files (made by the replay):"] + special + [""]
    readme += ["replay: python bench/fuzz_inputs.py --replay <this folder>", ""]
    if log:
        readme += ["output of the run:", log.rstrip(), ""]
    (tmp / "README.txt").write_text("\n".join(readme))
    if folder.exists():
        shutil.rmtree(folder)
    os.rename(tmp, folder)
    return folder


def load_reproducer(folder: Path) -> Case:
    """The :class:`Case` saved by :func:`save_reproducer` in ``folder``."""
    return Case.from_json(json.loads((Path(folder) / "case.json").read_text()))


def _quote(arg: str) -> str:
    import shlex

    return shlex.quote(arg)
