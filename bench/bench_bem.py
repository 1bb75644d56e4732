"""BEM speed: assembly and solve for one (M, k) on the 15° swept wing at M = 1.3.

    .venv/bin/python bench/bench_bem.py [--repeat N]

Prints, at about 500, 1000 and 2000 surface elements (upper + lower), the median wall time of
the assembly (influence matrices and block factorisation, Numba kernels warm) and of the
solve (block forward substitution, pressure and nodal forces for one motion), the fitted
growth exponents, and for comparison a dense O(N³) LU solve of the same diaphragm system.
Target: 2000 elements under 10 s including the solve; solve growth no faster than N².
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import scipy.linalg as la

from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
from solver_core.wing import load_wing
from timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]
MESHES = ((10, 25), (16, 32), (20, 50))     # (n_chord, n_span): 500, 1024, 2000 elements


_median = median_seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    wing = load_wing(ROOT / "config/wings/ha145_aluminium.yaml")
    mach, k = 1.3, 0.2
    b = 0.5 * wing.reference_chord
    MeanPlaneBemAeroModel(wing, n_chord=4, n_span=4).operator(mach, k / b)   # JIT warm-up
    rows = []
    print(f"15 deg swept wing (ha145), M = {mach}, k = {k} (b = c_ref/2); medians of {args.repeat}")
    print(f"{'elements':>9} {'unknowns':>9} {'diaphragm':>9} {'assembly s':>11} {'solve s':>9} "
          f"{'total s':>8} {'max block':>9} {'dense LU s':>10}")
    for nc, ns in MESHES:
        model = MeanPlaneBemAeroModel(wing, n_chord=nc, n_span=ns)
        n = model.points.shape[0]
        w = np.full(n, 0.01 * b)
        wx = np.zeros(n)

        def assemble():
            model._ops.clear()
            return model.operator(mach, k / b)

        t_asm, op = _median(assemble, args.repeat)
        t_sol, _ = _median(lambda: model.force_per_dynamic_pressure(mach, k, b, w, wx),
                           args.repeat)
        if op.system is not None:
            dense = op.system.matrix
            rhs = np.ones(dense.shape[0], complex)
            t_dense, _ = _median(lambda: la.lu_solve(la.lu_factor(dense), rhs), args.repeat)
            max_block = int(op.system.block_sizes.max())
        else:
            t_dense, max_block = float("nan"), 0
        n_el = model.mesh.n_surface_elements
        rows.append((n_el, t_asm, t_sol))
        print(f"{n_el:9d} {op.free_w.size + op.n_d:9d} {op.n_d:9d} {t_asm:11.3f} {t_sol:9.4f} "
              f"{t_asm + t_sol:8.3f} {max_block:9d} {t_dense:10.4f}")
    n_el = np.log([r[0] for r in rows])
    for name, col in (("assembly", 1), ("solve", 2)):
        slope = np.polyfit(n_el, np.log([r[col] for r in rows]), 1)[0]
        print(f"growth exponent of {name}: {slope:.2f}")


if __name__ == "__main__":
    main()
