"""Direct-BEM speed: assembly and solve for one (M, k) on the 15° swept wing at M = 1.3.

    .venv/bin/python bench/bench_direct_bem.py [--repeat N] [--k K]

For the closed surface (upper + lower + tip face) of config/wings/ha145_aluminium.yaml at
about 500, 1000 and 2000 surface elements: median wall time of the assembly of P2 and B
(eq. 18, Numba kernels warm, both halves of the mirrored wing), of the block factorisation
and of one solve (block forward substitution for one motion), the largest diagonal block,
the fitted growth exponents (time ∝ N^p), and, as the baseline measured in the same run, a
dense LU solve of the same matrix (O(N³)). Target: 2000 elements < 10 s incl. the solve;
solve growth no faster than N².
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import scipy.linalg as la

from solver_core.aero.bem.direct.influence import assemble
from solver_core.aero.bem.direct.surface import build_closed_surface
from solver_core.aero.bem.direct.system import DirectSystem
from solver_core.wing import load_wing
from timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]
MESHES = ((12, 20), (16, 31), (24, 41))     # (n_chord, n_span) -> ~500, 1000, 2000 elements


_median = median_seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--k", type=float, default=0.2, help="reduced frequency on b_ref")
    args = ap.parse_args()
    wing = load_wing(ROOT / "config/wings/ha145_aluminium.yaml")
    mach = 1.3
    b = 0.5 * wing.reference_chord
    S = 1j * (args.k / b) * mach / math.sqrt(mach * mach - 1.0)
    small = build_closed_surface(wing, 3, 2)
    assemble(small, mach, S)                                  # compile / load the cache
    rows = []
    for nc, ns in MESHES:
        surface = build_closed_surface(wing, nc, ns)
        t_asm, (P2, B, _, _) = _median(lambda: assemble(surface, mach, S), args.repeat)
        t_fac, system = _median(lambda: DirectSystem(surface, P2), args.repeat)
        rhs = B @ (1j * (args.k / b) * np.ones(surface.plan.n_nodes))
        t_sol, _ = _median(lambda: system.solve(rhs), max(args.repeat, 5))
        A = np.diag(np.full(surface.n_nodes, 2 * math.pi) + 0j) - P2
        t_lu, _ = _median(lambda: la.lu_solve(la.lu_factor(A), rhs), args.repeat)
        rows.append((surface.n_elements, surface.n_nodes, t_asm, t_fac, t_sol, t_lu,
                     int(system.block_sizes.max())))
    print(f"direct BEM, {wing.name}, M = {mach}, k = {args.k} (one (M, k)), median of "
          f"{args.repeat}")
    print(f"{'elements':>8} {'nodes':>6} {'assembly s':>11} {'factor s':>9} {'solve s':>9} "
          f"{'total s':>8} {'dense LU s':>11} {'max block':>9}")
    for n_el, n, ta, tf, ts, tl, mb in rows:
        print(f"{n_el:8d} {n:6d} {ta:11.3f} {tf:9.3f} {ts:9.4f} {ta + tf + ts:8.2f} "
              f"{tl:11.3f} {mb:9d}")
    n = np.log([r[1] for r in rows])
    for name, col in (("assembly", 2), ("factor", 3), ("solve", 4), ("dense LU", 5)):
        p = np.polyfit(n, np.log([r[col] for r in rows]), 1)[0]
        print(f"growth exponent (time ∝ N^p), {name}: p = {p:.2f}")


if __name__ == "__main__":
    main()
