"""Warm-up of the fuzz pool's fork server: imported by it (``set_forkserver_preload``), this
module runs one small valid case of every command once, so that each worker forked from the
server starts with the product imported and its compiled kernels loaded (a cold first
``modes`` or ``import-nastran`` takes 1-2 s, a warm one 20 ms). Nothing here is judged; a
failure only leaves the workers cold.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from fuzz_bdf import TINY_DECK
from fuzz_case import Case, Node, materialize
from fuzz_op4 import TINY_OP4, TINY_OP4_ARGS
from fuzz_run import run_in_process
from fuzz_wing import TINY_WING_YAML

__all__ = ["WARM_UP"]

#: one argument vector per command, over in/wing.yaml, in/deck.bdf, in/t.op4, in/t.npz
WARM_UP = (
    ["modes", "../in/wing.yaml", "--n", "2", "--json"],
    ["modes", "../in/deck.bdf", "--n", "2", "--json"],
    ["steady", "../in/wing.yaml", "--mach", "2", "--method", "piston", "--json"],
    ["aero", "../in/wing.yaml", "--mach", "2", "--k", "0.1", "--motion", "pitch", "--method", "piston", "--json"],
    ["import-nastran", "../in/t.op4", *TINY_OP4_ARGS, "-o", "out.npz"],
    ["flutter", "../in/t.npz", "--mach", "2", "--density", "0.5", "--json"],
    ["flutter", "../in/t.npz", "--mach", "2", "--density", "0.5", "--method", "k", "--json"],
    ["matched", "../in/t.npz", "--altitude", "5000", "--json"],
    ["vg", "../in/t.npz", "--mach", "2", "--density", "0.5", "--csv", "v.csv", "--plot", "v.png", "--n-speeds", "4"],
    ["qtable", "../in/wing.yaml", "--mach", "1.5", "2", "--k", "0", "0.2", "--method", "piston", "--modes", "2",
     "--quiet", "-o", "q.npz"],
)


def warm_up() -> None:
    from fuzz_npz import base_table, inflating_table
    from solver_core.cli import main

    nodes = [Node("in/wing.yaml", data=TINY_WING_YAML), Node("in/deck.bdf", data=TINY_DECK),
             Node("in/t.op4", data=TINY_OP4), Node("in/t.npz", data=base_table(3, 0, 0)[1])]
    inflating_table()
    with tempfile.TemporaryDirectory(prefix="fuzz-warm-") as tmp:
        for i, argv in enumerate(WARM_UP):
            try:
                work = materialize(Case(kind="warm", label="warm-up", argv=[], nodes=nodes), Path(tmp) / str(i))
                run_in_process(argv, work, main)
            except Exception:   # noqa: BLE001 - a failed warm-up only leaves workers cold
                pass


warm_up()
