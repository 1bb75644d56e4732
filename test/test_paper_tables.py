"""The paper's Tables 4 and 5 end to end (wing file → modes → Q table → K and p-k).

References are the paper's printed numbers (section 5.2): the "present work" flutter
speeds 1418 and 1863 ft/s (Table 5, 15° swept wing, M = 1.3 aluminium and M = 3.0
magnesium) and 1163 and 2178 ft/s (Table 4, 45° delta, magnesium, M = 1.3 and 3.0), and
the paper's statement that thickness lowers the flutter speed. Targets: BEM + thickness
within 10 % (swept) and 15 % (delta).

Models: the BEM rows are the paper's direct BEM (solver_core.aero.bem.direct). Meshes: the
wing files' structural (16 × 24) and aerodynamic (18 × 24 for the 15° wing, 12 × 16 for the
delta) meshes, 4 modes, one Mach number per table (the case's), 7 reduced frequencies over
0 … 2.5 k_f. The full set-up of bench/paper_tables.py (6 modes, 9 k) and the mesh
convergence are in docs/PAPER_TABLES.md.
"""
from __future__ import annotations

import math

import pytest

from solver_core.units import FOOT, SLUG_PER_FT3
from solver_core.validation import PAPER_CASES, PaperTablesInputError, run_paper_tables
from solver_core.validation.paper_cases import case_k_list

SETUP = dict(n_modes=4, n_k=7, n_mach=1)
#: The paper's "present work" rows, ft/s (typed in from Tables 4 and 5, not from the module).
PAPER_PRESENT_FT_S = {"swept_m13": 1418.0, "swept_m30": 1863.0, "delta_m13": 1163.0,
                      "delta_m30": 2178.0}
TOLERANCE = {"swept_m13": 0.10, "swept_m30": 0.10, "delta_m13": 0.15, "delta_m30": 0.15}


@pytest.fixture(scope="module")
def bem_results():
    res = run_paper_tables(None, ["bem_thick", "bem_thick_fs", "bem"], ("k", "pk"), **SETUP)
    return {(r.case, r.variant, r.solver): r for r in res}


@pytest.fixture(scope="module")
def piston_results():
    res = run_paper_tables(None, ["piston1", "piston1_thick", "piston_vd_thick"], ("k", "pk"),
                           **SETUP)
    return {(r.case, r.variant, r.solver): r for r in res}


def test_case_data_are_the_papers():
    """Conditions typed in from the paper (densities in slug/ft³ → kg/m³)."""
    by_key = {c.key: c for c in PAPER_CASES}
    assert by_key["swept_m13"].density == pytest.approx(0.00049 * 515.379, rel=1e-5)
    assert by_key["delta_m30"].density == pytest.approx(0.00072 * 515.379, rel=1e-5)
    assert SLUG_PER_FT3 == pytest.approx(515.379, rel=1e-5)
    assert FOOT == pytest.approx(0.3048, rel=1e-12)
    for key, v in PAPER_PRESENT_FT_S.items():
        assert by_key[key].present_work[0] == v


def test_k_list_covers_the_papers_reduced_frequency():
    """k_f = 2π f b / V of the paper's row: 15° wing M = 1.3, b = 1.035275 in,
    2π·135·1.035275/(1418·12) = 0.05161."""
    case = next(c for c in PAPER_CASES if c.key == "swept_m13")
    b = 1.035275 * 0.0254
    assert case.paper_reduced_frequency(b) == pytest.approx(
        2 * math.pi * 135 * 1.035275 / (1418 * 12), rel=1e-9)
    ks = case_k_list(case, b, 7)
    assert ks[0] == 0.0 and ks[-1] == pytest.approx(2.5 * 0.05161, rel=1e-3)


def test_unknown_names_are_refused():
    with pytest.raises(PaperTablesInputError, match="case = 'swept_m99'"):
        run_paper_tables(["swept_m99"])
    with pytest.raises(PaperTablesInputError, match="variant = 'doublet'"):
        run_paper_tables(["swept_m13"], ["doublet"])
    with pytest.raises(PaperTablesInputError, match="solver = 'pkk'"):
        run_paper_tables(["swept_m13"], ["piston1"], ("pkk",))


def _speed_ft_s(results, case, variant, solver):
    r = results[(case, variant, solver)]
    assert r.error is None, r.error
    assert r.flutter_speed is not None, r.message
    return r.flutter_speed / 0.3048


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["k", "pk"])
@pytest.mark.parametrize("case", ["swept_m13", "swept_m30", "delta_m30"])
def test_bem_with_thickness_near_the_papers_present_work(bem_results, case, solver):
    """BEM + thickness (eq. 23 at the normal Mach number, the paper's rule)."""
    v = _speed_ft_s(bem_results, case, "bem_thick", solver)
    assert v == pytest.approx(PAPER_PRESENT_FT_S[case], rel=TOLERANCE[case])


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["k", "pk"])
def test_delta_m13_bem_with_thickness_near_the_papers_present_work(bem_results, solver):
    """45° delta at M = 1.3: the leading edge is subsonic (M cos 45° = 0.92) and eq. 23 at
    the normal Mach number is refused by the BEM; the paper still reports 1163 ft/s. The
    free-stream-Mach bracket is the remaining reading of "with thickness" (docs)."""
    refused = bem_results[("delta_m13", "bem_thick", solver)]
    assert refused.error is not None and "normal Mach number" in refused.error
    v = _speed_ft_s(bem_results, "delta_m13", "bem_thick_fs", solver)
    assert v == pytest.approx(PAPER_PRESENT_FT_S["delta_m13"], rel=TOLERANCE["delta_m13"])


@pytest.mark.slow
@pytest.mark.parametrize("case", ["swept_m13", "swept_m30", "delta_m13", "delta_m30"])
def test_thickness_lowers_the_flutter_speed(bem_results, piston_results, case):
    """The paper (Table 4 and its text): thickness is destabilizing — for BEM and piston."""
    bem_thick = "bem_thick_fs" if case == "delta_m13" else "bem_thick"
    for solver in ("k", "pk"):
        assert _speed_ft_s(bem_results, case, bem_thick, solver) < \
            _speed_ft_s(bem_results, case, "bem", solver)
        base = _speed_ft_s(piston_results, case, "piston1", solver)
        for variant in ("piston1_thick", "piston_vd_thick"):
            assert _speed_ft_s(piston_results, case, variant, solver) < base


@pytest.mark.slow
@pytest.mark.parametrize("case", ["swept_m13", "swept_m30", "delta_m13", "delta_m30"])
def test_k_method_and_pk_agree(bem_results, piston_results, case):
    """Where g = 0 the K method and p-k solve the same equation (issue 4: within 0.5 %)."""
    for results, variants in ((bem_results, ("bem_thick", "bem_thick_fs", "bem")),
                              (piston_results, ("piston1", "piston1_thick"))):
        for variant in variants:
            rk, rp = results[(case, variant, "k")], results[(case, variant, "pk")]
            if rk.error is not None:
                assert rp.error is not None
                continue
            assert rk.flutter_speed == pytest.approx(rp.flutter_speed, rel=5e-3)
            assert rk.flutter_frequency == pytest.approx(rp.flutter_frequency, rel=5e-3)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["swept_m13", "swept_m30"])
def test_bem_with_thickness_on_the_nastran_deck_modes(case):
    """The same chain on the modes of the HA145 Nastran decks (40 grids, splined to the
    aerodynamic points): BEM + thickness within 10 % of the paper's present work."""
    res = run_paper_tables([case], ["bem_thick"], ("k", "pk"), structure="deck", **SETUP)
    by_key = {(r.case, r.variant, r.solver): r for r in res}
    for solver in ("k", "pk"):
        v = _speed_ft_s(by_key, case, "bem_thick", solver)
        assert v == pytest.approx(PAPER_PRESENT_FT_S[case], rel=TOLERANCE[case])


def test_deck_structure_needs_a_deck(tmp_path):
    res = run_paper_tables(["delta_m30"], ["piston1"], ("k",), structure="deck", n_modes=4)
    assert res[0].error == "no Nastran deck for the wing of case delta_m30"
    with pytest.raises(PaperTablesInputError, match="deck = .*no such file"):
        run_paper_tables(["swept_m13"], ["piston1"], ("k",), structure="deck",
                         decks_dir=tmp_path)
    with pytest.raises(PaperTablesInputError, match="structure = 'beam'"):
        run_paper_tables(["swept_m13"], ["piston1"], structure="beam")


def test_cli_json_and_output_file(tmp_path, capsys):
    """`flutter-core paper-tables --json -o FILE`: the same SI records on stdout and in the
    file (written atomically, no temp file left), ft/s = m/s / 0.3048."""
    import json

    from solver_core.cli import main

    out = tmp_path / "results.json"
    status = main(["paper-tables", "--cases", "delta_m30", "--variants", "piston1",
                   "--solvers", "k", "pk", "--structure", "plate", "--modes", "3", "--n-k", "5",
                   "--n-mach", "1", "--json", "-o", str(out)])
    assert status == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(out.read_text())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]
    assert [r["solver"] for r in printed] == ["k", "pk"]
    for r in printed:
        assert r["case"] == "delta_m30" and r["variant"] == "piston1" and r["error"] is None
        assert r["flutter_speed_ft_s"] == pytest.approx(r["flutter_speed"] / 0.3048, rel=1e-12)
    assert main(["paper-tables", "--modes", "0"]) == 2
    assert "--modes = 0" in capsys.readouterr().err
