"""Per-element evaluation time of the BEM element integrals (P1, P2 of eqs. 13-14).

Prints medians (microseconds per element integral) for elements wholly inside the cone
and cut by it, for the plain reference path and the Numba kernel, steady and unsteady,
at the default and the assembly orders. Run: .venv/bin/python bench/bench_bem_element_integrals.py
"""
import time

import numpy as np

from solver_core.aero.bem.reference.element_integrals import element_influence
from influence_rows import element_influence_numba
from timing import median_seconds

CORNERS = np.array([(2, 0, 0), (2, 1, 0), (2, 1, 1), (2, 0, 1)], float)
WING = np.array([(-1.0, -0.4, 0.05), (0.1, -0.5, 0.0), (0.2, 0.45, 0.1), (-0.9, 0.5, 0.12)])
CASES = {
    "inside (error-study element)": (CORNERS, np.array([4.0, 0.0, 0.0])),
    "cut (error-study element)": (CORNERS, np.array([2.45, 0.3, 0.62])),
    "inside (wing-like)": (WING, np.array([3.0, 0.1, 0.2])),
    "cut (wing-like)": (WING, np.array([0.9, 0.21, 0.38])),
}


def median_time(fn, repeat):
    """Median time of one call, µs."""
    return 1e6 * median_seconds(fn, repeat)[0]


def main():
    element_influence_numba(CORNERS, [4.0, 0, 0], S=0.5j, mach=1.5)   # compile / load cache
    print(f"{'case':32s} {'S':>5s} {'order':>7s} {'reference us':>13s} {'numba us':>10s} {'ratio':>7s}")
    for name, (C, X) in CASES.items():
        for S, M in ((0j, None), (0.8j, 1.4)):
            for order in ((8, 8), (16, 16)):
                ref = median_time(lambda: element_influence(C, X, S=S, mach=M, order=order), 15)
                nb = median_time(lambda: element_influence_numba(C, X, S=S, mach=M, order=order), 200)
                print(f"{name:32s} {abs(S):5.2f} {str(order):>7s} {ref:13.1f} {nb:10.1f} {ref / nb:7.1f}")


if __name__ == "__main__":
    main()


def batched():
    """Batched rows on a slightly cambered 20 x 20 element sheet, collocation at the nodes."""
    from influence_rows import influence_matrix_rows
    nx = ny = 20
    xs, ys = np.linspace(-2.0, 0.0, nx + 1), np.linspace(0.0, 2.0, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    Z = 0.02 * np.sin(np.pi * X / 2.0)
    nodes = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    idx = np.arange(len(nodes)).reshape(nx + 1, ny + 1)
    quads = np.array([[idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]]
                      for i in range(nx) for j in range(ny)])
    pts = nodes + np.array([0.0, 0.0, 0.01])     # just above the sheet
    influence_matrix_rows(nodes, quads, pts[:2], S=0.5j, mach=1.5)     # warm-up
    for order in ((8, 8), (16, 16)):
        t0 = time.perf_counter()
        rows = influence_matrix_rows(nodes, quads, pts, S=0.5j, mach=1.5, order=order)
        dt = time.perf_counter() - t0
        n = rows.evaluated + rows.fallback
        print(f"batched {len(pts)} points x {len(quads)} elements, order {order}: {dt:.2f} s, "
              f"{n} element integrals ({rows.fallback} by the reference path), "
              f"{1e6 * dt / max(n, 1):.1f} us each")


if __name__ == "__main__":
    batched()
