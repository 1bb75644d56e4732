"""Fuzz cases of file paths: every writer of ``flutter-core`` with a hostile output path,
and readers with a hostile input path, inside the sandbox (nothing outside it is named).

Writers: ``modes --write-modes``, ``import-nastran -o``, ``qtable -o`` (piston theory, two
modes), ``vg --csv`` (and ``--plot``). Hostile outputs: '', '.', '..', an existing folder,
a name with a trailing '/', a missing parent, a parent that is a file, the input itself
(by '../in/...', by an absolute path, through a symbolic link, as a hard link), a link to
an unrelated file, a dangling link, a link loop, a FIFO, the null, zero and full character
devices, a name or a path too long, odd characters. Hostile inputs: a folder, a FIFO, the
zero and null devices, a dangling link, a link loop, a trailing '/', '', too long a name.

What must hold is checked for every case (:func:`fuzz_case.tree_changes`): the inputs'
bytes and mtimes unchanged, nothing created or changed but the output. Writing over an
input, and an input that cannot be a file, must be refused (``expect_error``).
"""
from __future__ import annotations

from hypothesis import strategies as st

from fuzz_case import ROOT, Case, Node
from fuzz_op4 import TINY_OP4, TINY_OP4_ARGS
from fuzz_wing import TINY_WING_YAML

__all__ = ["path_cases"]


def _writer(name: str, out: str, npz_bytes: bytes):
    """(argv, input nodes, checker, params) of writer ``name`` writing ``out``."""
    if name == "modes":
        return (["modes", "../in/wing.yaml", "--n", "2", "--json", "--write-modes", out],
                [Node("in/wing.yaml", data=TINY_WING_YAML)], "modes", {"n": 2, "modes_file": out})
    if name == "import-nastran":
        return (["import-nastran", "../in/t.op4", *TINY_OP4_ARGS, "-o", out],
                [Node("in/t.op4", data=TINY_OP4)], "table", {"table": out})
    if name == "qtable":
        return (["qtable", "../in/wing.yaml", "--mach", "1.5", "2.0", "--k", "0", "0.2", "--method",
                 "piston", "--modes", "2", "--quiet", "-o", out],
                [Node("in/wing.yaml", data=TINY_WING_YAML)], "table", {"table": out})
    if name == "vg":
        return (["vg", "../in/t.npz", "--mach", "1.2", "--density", "1.2", "--csv", out, "--n-speeds", "8"],
                [Node("in/t.npz", data=npz_bytes)], "vg", {"csv": out})
    return (["vg", "../in/t.npz", "--mach", "1.2", "--density", "1.2", "--plot", out, "--n-speeds", "8"],
            [Node("in/t.npz", data=npz_bytes)], "vg", {"png": out})


#: the plot draws a figure (about a second) before it writes: drawn 1 time in 25
WRITERS = ("import-nastran", "modes", "vg", "qtable") * 6 + ("vg_plot",)
#: hostile outputs: (name, output as given, extra nodes, rule broken or "")
OUTPUTS = ("plain", "empty", "dot", "dotdot", "folder", "slash", "no_parent", "file_parent", "input",
           "input_abs", "input_dotted", "link_input", "hard_input", "link_victim", "dangling", "loop",
           "link_folder", "fifo", "null", "zero", "full", "long_name", "long_path", "odd", "new_in_input_folder",
           "root_abs", "victim_abs")


def _output(which: str, ext: str, input_path: str):
    """(output, extra nodes, rule broken or "") for the hostile output ``which``."""
    victim = Node(f"outside/victim{ext}", data=b"an unrelated file\n", input=False)
    if which == "plain":
        return f"out{ext}", [], ""
    if which == "empty":
        return "", [], "output '': not a file name"
    if which == "dot":
        return ".", [], "output '.': a folder"
    if which == "dotdot":
        return "..", [], "output '..': a folder"
    if which == "folder":
        return "sub", [Node("work/sub", kind="dir", input=False)], "output sub: a folder"
    if which == "slash":
        return f"out{ext}/", [], ""
    if which == "no_parent":
        return f"nope/out{ext}", [], ""
    if which == "file_parent":
        return f"file.txt/out{ext}", [Node("work/file.txt", data=b"x\n", input=False)], \
            "output under a file"
    if which == "input":
        return f"../{input_path}", [], "the output is the input"
    if which == "input_abs":
        return f"{ROOT}/{input_path}", [], "the output is the input"
    if which == "input_dotted":
        return f"./../work/../{input_path}", [], "the output is the input"
    if which == "link_input":
        return f"link{ext}", [Node(f"work/link{ext}", kind="symlink", target=f"../{input_path}", input=False)], ""
    if which == "hard_input":
        return f"hard{ext}", [Node(f"work/hard{ext}", kind="hardlink", target=input_path, input=False)], ""
    if which == "link_victim":
        return f"link{ext}", [victim, Node(f"work/link{ext}", kind="symlink", target=f"../outside/victim{ext}",
                                           input=False)], ""
    if which == "dangling":
        return f"link{ext}", [Node(f"work/link{ext}", kind="symlink", target=f"../outside/new{ext}", input=False)], ""
    if which == "loop":
        return f"loop{ext}", [Node(f"work/loop{ext}", kind="symlink", target=f"loop{ext}", input=False)], ""
    if which == "link_folder":
        return "dlink", [Node("work/dlink", kind="symlink", target="../outside", input=False)], ""
    if which == "fifo":
        return f"fifo{ext}", [Node(f"work/fifo{ext}", kind="fifo", input=False)], ""
    if which in ("null", "zero", "full"):
        device = {"null": (1, 3), "zero": (1, 5), "full": (1, 7)}[which]
        return f"{which}{ext}", [Node(f"work/{which}{ext}", kind="chardev", device=device, input=False)], ""
    if which == "long_name":
        return "x" * 300 + ext, [], "output name longer than 255 bytes"
    if which == "long_path":
        return "a/" * 2100 + f"o{ext}", [], "output path longer than the system's limit"
    if which == "odd":
        return f" sp ace\nnew-line ü{ext}", [], ""
    if which == "new_in_input_folder":
        return f"../in/new{ext}", [], ""
    if which == "root_abs":
        return f"{ROOT}/work", [], "output: a folder"
    return f"{ROOT}/outside/victim{ext}", [victim], ""


#: hostile inputs: (name, nodes, argument)
INPUTS = ("folder", "fifo", "zero", "null", "dangling", "loop", "slash", "empty", "long", "dir_link")


def _input(which: str, name: str):
    """(argument, nodes) of a hostile input in place of ``in/name``."""
    if which == "folder":
        return f"../in/{name}", [Node(f"in/{name}", kind="dir")]
    if which == "fifo":
        return f"../in/{name}", [Node(f"in/{name}", kind="fifo")]
    if which in ("zero", "null"):
        return f"../in/{name}", [Node(f"in/{name}", kind="chardev", device=(1, 5) if which == "zero" else (1, 3))]
    if which == "dangling":
        return f"../in/{name}", [Node(f"in/{name}", kind="symlink", target="gone")]
    if which == "loop":
        return f"../in/{name}", [Node(f"in/{name}", kind="symlink", target=name)]
    if which == "slash":
        return f"../in/{name}/", [Node(f"in/{name}", data=b"x: 1\n")]
    if which == "empty":
        return "", []
    if which == "long":
        return "../in/" + "y" * 300 + name, []
    return f"../in/{name}", [Node("in/real", kind="dir"), Node(f"in/{name}", kind="symlink", target="real")]


@st.composite
def path_cases(draw) -> Case:
    """A writer with a hostile output path, or a reader with a hostile input path."""
    from fuzz_npz import base_table

    npz = base_table(2, 0, 0)[1]
    if draw(st.integers(0, 3)) < 3:
        writer = draw(st.sampled_from(WRITERS))
        ext = {"vg": ".csv", "vg_plot": ".png"}.get(writer, ".npz")
        which = draw(st.sampled_from(OUTPUTS))
        input_path = {"vg": "in/t.npz", "vg_plot": "in/t.npz", "import-nastran": "in/t.op4"}.get(writer, "in/wing.yaml")
        out, extra, rule = _output(which, ext, input_path)
        argv, nodes, check, params = _writer(writer, out, npz)
        return Case(kind="paths", label=f"{writer} -o {which}: {out[:60]!r}", argv=argv, nodes=nodes + extra,
                    check=check, params=params, expect_error=rule, outputs=[out])
    reader = draw(st.sampled_from(("wing", "deck", "op4", "table")))
    which = draw(st.sampled_from(INPUTS))
    name = {"wing": "wing.yaml", "deck": "deck.bdf", "op4": "t.op4", "table": "t.npz"}[reader]
    arg, nodes = _input(which, name)
    if reader == "wing":
        argv, check, params = ["modes", arg, "--n", "2", "--json"], "modes", {"n": 2}
    elif reader == "deck":
        argv, check, params = ["modes", arg, "--n", "2", "--json"], "modes", {"n": 2}
    elif reader == "op4":
        argv, check, params = ["import-nastran", arg, *TINY_OP4_ARGS, "-o", "out.npz"], "table", {"table": "out.npz"}
    else:
        argv, check, params = ["flutter", arg, "--mach", "1.2", "--density", "1.2", "--json"], "flutter", {}
    outputs = ["out.npz"] if reader == "op4" else []
    return Case(kind="paths", label=f"{reader} input {which}: {arg[:60]!r}", argv=argv, nodes=nodes, check=check,
                params=params, expect_error=f"input {which}: not a readable file", outputs=outputs)

