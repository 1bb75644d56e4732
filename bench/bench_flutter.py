"""Speed of the flutter solvers on interpolated tables of 6, 10 and 20 modes.

    .venv/bin/python bench/bench_flutter.py [--repeat N]

Case: a simply supported square panel in first-order piston theory (sin modes m = 1..n,
flow on one side, aerodynamic damping kept), tabulated over 3 Mach x 11 k and interpolated
(cubic in k, in Mach on beta*Q), solved at M = 5 off the grid (M = 5.1, so the Mach spline
is exercised). Timings are medians after compilation; the baseline is plain numpy in the same run:

  (a) p-k of all roots at one speed (0.8 V_f), from the solution at a speed 1 % lower:
      numba Newton continuation  vs  numpy classical eigenvalue iteration (same start);
  (b) full flutter-speed search from nothing (sweep + MAC tracking + brentq):
      find_flutter (numba)  vs  the same search with the numpy classical p-k at every speed;
  (c) update of a known flutter point after dM = +0.01, drho/rho = +1 %:
      update_flutter (Newton on g = 0)  vs  a fresh numpy search.
Targets for 10 modes: (a) <= 2 ms, (b) <= 20 ms, (c) <= 0.5 ms.
"""
from __future__ import annotations

import os

# one BLAS thread: these matrices are tiny, and threads only contend (set before numpy loads)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402

import numpy as np
from scipy.optimize import brentq

from solver_core.flutter import PkSolver, find_flutter, update_flutter
from solver_core.flutter.eigen_iteration import pk_roots_eigen
from solver_core.flutter.pk import PkState, pk_damping
from solver_core.flutter.tracking import match_modes
from solver_core.tables import QTable, QTableInterpolator
from solver_core.validation.exact import dowell_panel
from timing import median_seconds

SIDE, THICK, YOUNG, POISSON, RHO_PLATE = 1.0, 0.002, 70e9, 0.3, 2700.0
MACH, DENSITY = 5.1, 0.3
SPEEDS = (100.0, 2000.0)   # searched range, m/s


def panel_table(n: int) -> QTable:
    """Dowell's panel (solver_core/validation/exact/dowell_panel.py) over 3 Mach × 13 k, ``n`` modes."""
    return dowell_panel.panel_table(n, [4.0, 5.0, 6.0], np.linspace(0.0, 12.0, 13), side=SIDE,
                                    thick=THICK, young=YOUNG, poisson=POISSON,
                                    rho_plate=RHO_PLATE)


def median_ms(fn, repeat):
    """Median time of one call after a warm-up call, ms."""
    return 1e3 * median_seconds(fn, repeat, warmup=True)[0]


def numpy_roots(solver, speed, prev):
    """Classical p-k in numpy at ``speed`` from ``prev`` (PkState), re-paired by MAC."""
    s, k, it, st, vec = pk_roots_eigen(solver.M, solver.B, solver.K, solver.structural_damping,
                                       solver.slice, solver.density, solver.semichord, speed,
                                       prev.s if prev is not None else solver.structural_start()[0])
    state = PkState(speed, s, k, pk_damping(s), np.abs(s.imag) / (2 * np.pi), st, it, vec)
    if prev is not None:
        order, _ = match_modes(prev.vectors, vec)
        state = state.permuted(order)
    return state


def numpy_search(interp, mach, rho, n_speeds=30):
    """The same flutter search as find_flutter, with the numpy classical p-k at every speed."""
    solver = PkSolver(interp, mach, rho, use_numba=False)
    lo, hi = SPEEDS
    prev = numpy_roots(solver, lo, None)
    for speed in np.geomspace(lo, hi, n_speeds)[1:]:
        cur = numpy_roots(solver, speed, prev)
        ok = (prev.status == 0) & (cur.status == 0)
        if np.any(ok & (prev.damping < 0) & (cur.damping >= 0)):
            a = prev
            return brentq(lambda v: np.nanmax(numpy_roots(solver, v, a).damping), a.speed, speed, rtol=1e-9)
        prev = cur
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    print(f"{'modes':>5} | {'(a) pk one speed':>28} | {'(b) full search':>28} | {'(c) warm update':>28} | V_f m/s")
    print(f"{'':>5} | {'numba  numpy  ratio (ms)':>28} | {'numba  numpy  ratio (ms)':>28} | "
          f"{'newton numpy  ratio (ms)':>28} |")
    for n in (6, 10, 20):
        interp = QTableInterpolator(panel_table(n))
        res = find_flutter(interp, MACH, DENSITY, speed_range=SPEEDS)
        v = res.flutter_speed
        solver = PkSolver(interp, MACH, DENSITY)
        v_a = 0.8 * v
        below = solver.roots(0.99 * v_a, previous=solver.roots(0.9 * v_a, previous=solver.roots(0.5 * v_a)))
        a_numba = median_ms(lambda: solver.roots(v_a, previous=below), args.repeat)
        a_numpy = median_ms(lambda: numpy_roots(solver, v_a, below), args.repeat)
        b_numba = median_ms(lambda: find_flutter(interp, MACH, DENSITY, speed_range=SPEEDS), args.repeat)
        b_numpy = median_ms(lambda: numpy_search(interp, MACH, DENSITY), max(3, args.repeat // 3))
        v_numpy = numpy_search(interp, MACH, DENSITY)
        upd = update_flutter(interp, MACH + 0.01, DENSITY * 1.01, previous=res)
        c_newton = median_ms(lambda: update_flutter(interp, MACH + 0.01, DENSITY * 1.01, previous=res),
                             args.repeat)
        c_numpy = median_ms(lambda: numpy_search(interp, MACH + 0.01, DENSITY * 1.01), max(3, args.repeat // 3))
        v_check = numpy_search(interp, MACH + 0.01, DENSITY * 1.01)
        print(f"{n:>5} | {a_numba:6.3f} {a_numpy:7.3f} {a_numpy / a_numba:6.1f}x      | "
              f"{b_numba:6.2f} {b_numpy:7.2f} {b_numpy / b_numba:6.1f}x      | "
              f"{c_newton:6.3f} {c_numpy:7.2f} {c_numpy / c_newton:6.0f}x      | "
              f"{v:.2f} (numpy {v_numpy:.2f}); update {upd.flutter_speed:.3f} "
              f"(numpy {v_check:.3f}, warm={upd.warm_start}) {upd.message[:60]}")


if __name__ == "__main__":
    main()
