"""Calibration of solver_core.resource_estimate: peak memory and wall time of the structural
model, each aerodynamic model and the spline, measured on a few meshes, one fresh process each.

    PYTHONPATH=. .venv/bin/python bench/bench_resources.py [KIND ...]

KIND is structure, direct, mean-plane, piston, spline (default: all). One line per case:
kind, mesh, the count the estimate uses (nodes), peak-RSS growth over the process after its
imports and a warm-up on the smallest mesh (MiB), wall time (s). The fits in
solver_core/resource_estimate.py come from these lines (docs/RELIABILITY.md gives them).
"""
from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WING = ROOT / "config" / "wings" / "ha145_aluminium.yaml"

CASES = {
    "structure": [(8, 12), (16, 24), (32, 48), (48, 72), (64, 96)],
    "direct": [(6, 8), (12, 16), (18, 24), (24, 32)],
    "mean-plane": [(12, 16), (18, 24), (30, 40), (40, 54)],
    "piston": [(50, 50), (100, 100), (200, 200), (400, 400)],
    "spline": [(16, 24), (32, 48), (48, 72), (64, 96)],
}


def _rss_mib() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS")


def _one(kind: str, nc: int, ns: int) -> dict:
    """Run one case in this process (called in a child)."""
    from solver_core.wing import load_wing

    wing = load_wing(WING)

    def work(nc, ns):
        if kind == "structure":
            from solver_core.structure import build_plate_model, solve_modes
            model = build_plate_model(wing, n_chord=nc, n_span=ns)
            solve_modes(model, 10)
            return model.n_nodes
        if kind == "spline":
            import numpy as np

            from solver_core.coupling.spline import infinite_plate_spline
            from solver_core.structure import build_plate_model
            model = build_plate_model(wing, n_chord=nc, n_span=ns)
            aero = np.column_stack([np.linspace(0.001, 0.05, 475), np.linspace(0.001, 0.13, 475)])
            infinite_plate_spline(model.node_xyz[:, :2], aero)
            return model.n_nodes
        from solver_core.coupling.table_builder import make_aero_model
        method = "piston" if kind == "piston" else "bem"
        options = {} if kind == "piston" else {"formulation": kind}
        model = make_aero_model(wing, method, True, n_chord=nc, n_span=ns, **options)
        if kind == "piston":
            model.pressure_matrix(2.0)
        else:
            model.operator(2.0, 0.5 / (0.5 * wing.reference_chord))
        return int(model.points.shape[0])

    work(*CASES[kind][0])                      # imports, numba caches, first-call costs
    base = _rss_mib()
    start = time.perf_counter()
    nodes = work(nc, ns)
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"kind": kind, "mesh": [nc, ns], "nodes": nodes, "peak_mib": peak - base,
            "seconds": seconds}


def main(kinds) -> None:
    for kind in kinds:
        for nc, ns in CASES[kind]:
            out = subprocess.run([sys.executable, __file__, "--one", kind, str(nc), str(ns)],
                                 capture_output=True, text=True, cwd=ROOT)
            if out.returncode != 0:
                print(kind, nc, ns, "failed:", out.stderr.strip().splitlines()[-1:], flush=True)
                continue
            row = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"{kind:10s} {nc:4d} x {ns:<4d} nodes {row['nodes']:7d}  peak +"
                  f"{row['peak_mib']:9.1f} MiB  {row['seconds']:8.2f} s", flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--one"]:
        print(json.dumps(_one(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))))
    else:
        main(sys.argv[1:] or list(CASES))
