"""The paper's error study (Tables 1–3, solver_core/validation/error_study.py).

References: METHOD.md §3 (independent adaptive quadrature of the error-study element:
I1 = 0.3398369, |I2| = |I3| = 2.768682e-2, I4 = 3.893867e-3) and the paper's printed table
values (shown beside ours, checked for being carried verbatim).
"""
import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest

from solver_core.cli import main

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
