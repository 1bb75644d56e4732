"""bench/influence_rows.py, the Numba port of the reference element integrals that
bench/bench_bem_element_integrals.py times against them: the same values as the plain
reference path (solver_core/aero/bem/reference/element_integrals.py), element by element
and scattered into influence rows. bench/ is put on sys.path (as test_fuzz_inputs does);
bench/ imports nothing from here.
"""
import sys
from pathlib import Path

import numpy as np

from solver_core.aero.bem.reference.element_integrals import element_influence

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from influence_rows import element_influence_numba, influence_matrix_rows  # noqa: E402


def _random_element(rng):
    base = rng.uniform(-1, 1, 3)
    e1, e2 = rng.normal(size=3), rng.normal(size=3)
    C = np.array([base, base + e1, base + e1 + e2, base + e2]) * 0.5
    C += rng.normal(0, 0.05, (4, 3))
    return C


def test_numba_kernel_equals_reference_on_random_elements():
    rng = np.random.default_rng(5)
    done = 0
    for _ in range(40):
        C = _random_element(rng)
        X = C.mean(axis=0) + np.array([rng.uniform(0.2, 1.5), *rng.normal(0, 0.4, 2)])
        for S, M in ((0j, None), (0.8j, 1.4)):
            try:
                ref = element_influence(C, X, S=S, mach=M, order=(16, 16))
            except Exception:       # Mach-inclined random draw
                break
            P1, P2, status = element_influence_numba(C, X, S=S, mach=M, order=(16, 16))
            if status == 2:
                continue
            if status == 0:
                assert not np.any(ref.P1) and not np.any(ref.P2)
                continue
            scale = max(np.abs(ref.P1).max(), np.abs(ref.P2).max())
            assert np.abs(P1 - ref.P1).max() <= 1e-10 * scale
            assert np.abs(P2 - ref.P2).max() <= 1e-10 * scale
            done += 1
    assert done >= 20


def test_influence_rows_scatter_element_integrals():
    # two flat elements sharing an edge, collocation points at the nodes and off the surface
    nodes = np.array([(-2, -1, 0), (0, -1, 0), (0, 0, 0), (-2, 0, 0), (-2, 1, 0), (0, 1, 0)], float)
    nodes[:, 2] += 0.05 * nodes[:, 0] * nodes[:, 1]          # a little warp
    quads = np.array([[0, 1, 2, 3], [3, 2, 5, 4]])
    pts = np.array([(0.0, 0.0, 0.0), (1.0, 0.2, 0.3), (0.5, -0.4, -0.2)])
    S, M = 0.6j, 1.5
    rows = influence_matrix_rows(nodes, quads, pts, S=S, mach=M, order=(16, 16))
    src = np.zeros((3, 6), complex)
    dbl = np.zeros((3, 6), complex)
    for i, X in enumerate(pts):
        for q in quads:
            res = element_influence(nodes[q], X, S=S, mach=M, order=(16, 16))
            src[i, q] += res.P1
            dbl[i, q] += res.P2
    assert np.allclose(rows.source, src, rtol=0, atol=1e-9 * np.abs(src).max())
    assert np.allclose(rows.doublet, dbl, rtol=0, atol=1e-9 * np.abs(dbl).max())
    assert rows.evaluated + rows.fallback >= 4
