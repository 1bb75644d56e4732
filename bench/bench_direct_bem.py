"""Direct-BEM speed: assembly and solve for one (M, k) on the 15° swept wing at M = 1.3.

    .venv/bin/python bench/bench_direct_bem.py [--repeat N] [--k K] [--skip-reference]

For the closed surface (upper + lower + tip face) of config/wings/ha145_aluminium.yaml at
about 500, 1000, 2000 and 4000 surface elements: median wall time of the assembly of P2 and
B (eq. 18, Numba kernels warm, both halves of the mirrored wing) by the path the model uses
(:func:`influence_k.assemble_frequencies`, here with one k) and, once, by the one-S reference
path (:func:`influence.assemble`, what every assembly used before issue 12); of the block
factorisation and of one solve (block forward substitution for one motion), the largest
diagonal block, the fitted growth exponents (time ∝ N^p, N surface nodes), and, as the
baseline measured in the same run, a dense LU solve of the same matrix (O(N³)). The load
average is printed with the figures. Targets: 2000 elements ≤ 1.5 s incl. the solve
(issue 12; < 10 s before); solve growth no faster than N².
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np
import scipy.linalg as la

from solver_core.aero.bem.direct.influence import assemble
from solver_core.aero.bem.direct.influence_k import assemble_frequencies
from solver_core.aero.bem.direct.surface import build_closed_surface
from solver_core.aero.bem.direct.system import DirectSystem
from solver_core.wing import load_wing
from timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]
#: (n_chord, n_span) -> ~500, 1000, 2000, 4000 surface elements
MESHES = ((12, 20), (16, 31), (24, 41), (34, 58))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--k", type=float, default=0.2, help="reduced frequency on b_ref")
    ap.add_argument("--skip-reference", action="store_true",
                    help="do not time the one-S reference assembly")
    args = ap.parse_args()
    wing = load_wing(ROOT / "config/wings/ha145_aluminium.yaml")
    mach = 1.3
    b = 0.5 * wing.reference_chord
    s = (args.k / b) * mach / math.sqrt(mach * mach - 1.0)
    small = build_closed_surface(wing, 3, 2)
    assemble_frequencies(small, mach, [s])                    # compile / load the cache
    assemble(small, mach, 1j * s)
    rows = []
    for nc, ns in MESHES:
        surface = build_closed_surface(wing, nc, ns)
        t_asm, (P2, B, _, _) = median_seconds(lambda: assemble_frequencies(surface, mach, [s]),
                                              args.repeat)
        P2, B = P2[0], B[0]
        t_ref = (float("nan") if args.skip_reference else
                 median_seconds(lambda: assemble(surface, mach, 1j * s), 1)[0])
        t_fac, system = median_seconds(lambda: DirectSystem(surface, P2), args.repeat)
        rhs = B @ (1j * (args.k / b) * np.ones(surface.plan.n_nodes))
        t_sol, _ = median_seconds(lambda: system.solve(rhs), max(args.repeat, 5))
        A = np.diag(np.full(surface.n_nodes, 2 * math.pi) + 0j) - P2
        t_lu, _ = median_seconds(lambda: la.lu_solve(la.lu_factor(A), rhs), args.repeat)
        rows.append((surface.n_elements, surface.n_nodes, t_asm, t_ref, t_fac, t_sol, t_lu,
                     int(system.block_sizes.max()), os.getloadavg()[0]))
    print(f"direct BEM, {wing.name}, M = {mach}, k = {args.k} (one (M, k)), median of "
          f"{args.repeat} (reference assembly: one run)")
    print(f"{'elements':>8} {'nodes':>6} {'assembly s':>11} {'reference s':>12} {'factor s':>9} "
          f"{'solve s':>9} {'total s':>8} {'dense LU s':>11} {'max block':>9} {'load':>5}")
    for n_el, n, ta, tr, tf, ts, tl, mb, ld in rows:
        print(f"{n_el:8d} {n:6d} {ta:11.3f} {tr:12.3f} {tf:9.3f} {ts:9.4f} {ta + tf + ts:8.2f} "
              f"{tl:11.3f} {mb:9d} {ld:5.2f}")
    n = np.log([r[1] for r in rows])
    for name, col in (("assembly", 2), ("reference assembly", 3), ("factor", 4), ("solve", 5),
                      ("dense LU", 6)):
        values = np.array([r[col] for r in rows])
        if np.all(np.isfinite(values)):
            p = np.polyfit(n, np.log(values), 1)[0]
            print(f"growth exponent (time ∝ N^p), {name}: p = {p:.2f}")
    print("load average at the end: " + " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
