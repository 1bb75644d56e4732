"""The paper's error study (Tables 1–3) and the Numba batched path.

References: METHOD.md §3 (independent adaptive quadrature of the error-study element:
I1 = 0.3398369, |I2| = |I3| = 2.768682e-2, I4 = 3.893867e-3), the paper's printed table
values (shown beside ours, checked for being carried verbatim), and the plain reference
path for the Numba kernel.
"""
import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest

from solver_core.cli import main
from solver_core.aero.bem.element_integrals import element_influence
from solver_core.aero.bem.influence_rows import element_influence_numba, influence_matrix_rows

METHOD_VALUES = np.array([0.3398369, 2.768682e-2, 2.768682e-2, 3.893867e-3])


@pytest.fixture(scope="module")
def study():
    out = io.StringIO()
    with redirect_stdout(out):
        status = main(["error-study", "--json"])
    assert status == 0
    return json.loads(out.getvalue())


def test_whole_element_matches_independent_quadrature(study):
    whole = study["whole_element"]
    for key in ("quadrature", "corner_formula"):
        assert np.allclose(np.abs(whole[key]), METHOD_VALUES, rtol=2e-7, atol=0)


@pytest.mark.parametrize("number", [1, 2, 3])
def test_region_sums_equal_whole_element(study, number):
    arr = next(a for a in study["arrangements"] if a["arrangement"] == number)
    regions = arr["regions"]
    assert len(regions) == (3 if number == 3 else 2)
    total = np.sum([[r[k] for k in ("I1", "I2", "I3", "I4")] for r in regions.values()], axis=0)
    whole = np.asarray(study["whole_element"]["quadrature"])
    assert np.all(np.abs(total - whole) <= 1e-6 * np.abs(whole))   # the paper: 3.5 % on I4
    # every region is a genuine piece (no empty region)
    assert all(abs(r["I1"]) > 1e-3 for r in regions.values())
    # the paper's printed values travel with ours
    assert arr["paper"]["error_percent"][3] > 3.0
    assert arr["paper"]["exact"][0] == pytest.approx(0.33984)


def test_text_output_runs():
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["error-study"]) == 0
    assert "Arrangement 3" in out.getvalue()


def test_bad_order_is_a_clear_error(capsys):
    assert main(["error-study", "--order", "2"]) == 2
    assert "--order = 2" in capsys.readouterr().err


# ------------------------------------------------------------ Numba versus reference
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
