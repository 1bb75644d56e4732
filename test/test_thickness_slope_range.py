"""Thickness slopes past the range of the pressure series are refused, never solved.

Both thickness corrections are the first terms of a series in (Mach factor) · dz/dx: piston
theory's bracket B = 1 + ((γ+1)/2)·M·g (order 1; Ashley & Zartarian 1956) and the eq. 23
bracket 1 + (M⁴(γ+1) − 4β²)/(2β³)·g (Van Dyke 1953). On an aft slope g < 0 steep enough for
either to reach zero, the pressure a motion raises changes sign: the fuzz campaign (run 5)
found a pointed-tip plate with a chord-fraction bevel (slope growing without bound toward the
tip) whose piston theory answered negative outboard lift slopes with exit 0.

The wing here is a rectangular plate, 1 m chord, 0.05 m thick, bevels 0.1 m wide at both
edges: dz/dx = ±0.025/0.1 = ±0.25 exactly; the thresholds below are the closed forms."""
from __future__ import annotations

import pytest

from solver_core.aero.piston import PistonAeroModel, PistonInputError
from solver_core.aero.thickness import ThicknessInputError, wing_pressure_factor
from solver_core.wing import load_wing

GAMMA = 1.4
SLOPE = 0.25

WING = """name: bevelled_plate
units: SI
planform: {root_chord: 1.0, tip_chord: 1.0, semispan: 2.0, leading_edge_sweep_deg: 0.0}
thickness: {kind: plate, max_thickness: 0.05, leading_edge_bevel_width: 0.1,
            trailing_edge_bevel_width: 0.1}
material: {youngs_modulus: 7.0e10, poisson_ratio: 0.3, density: 2700.0}
structural_mesh: {n_chord: 4, n_span: 4}
aero_mesh: {n_chord: 10, n_span: 4}
"""


@pytest.fixture(scope="module")
def wing(tmp_path_factory):
    path = tmp_path_factory.mktemp("wing") / "bevelled_plate.yaml"
    path.write_text(WING)
    return load_wing(path)


def test_the_wing_has_the_slope_the_test_assumes(wing):
    model = PistonAeroModel(wing)
    assert model.slope_range == pytest.approx((-SLOPE, SLOPE), rel=1e-12)


def test_first_order_piston_theory_is_refused_past_the_mach_where_its_bracket_is_zero(wing):
    mach_zero = 2.0 / ((GAMMA + 1.0) * SLOPE)       # 1 + ((γ+1)/2)·M·(−g) = 0: M = 3.333
    model = PistonAeroModel(wing, order=1)
    model.pressure_matrix(0.98 * mach_zero)
    with pytest.raises(PistonInputError, match=r"Mach 3\.4 \(order 1\).*dz/dx = -0\.25.*<= 0"):
        model.pressure_matrix(3.4)


def test_third_order_piston_theory_keeps_its_bracket_positive(wing):
    """1 + 1.2Mg + 0.6M²g² has a negative discriminant (1.44 − 2.4 < 0): positive at any g."""
    PistonAeroModel(wing, order=3).pressure_matrix(10.0)


def test_the_steady_command_says_why(tmp_path, capsys):
    from solver_core.cli import main

    path = tmp_path / "w.yaml"
    path.write_text(WING)
    assert main(["steady", str(path), "--mach", "3.4", "--method", "piston", "--json"]) == 2
    err = capsys.readouterr().err
    assert "piston theory at Mach 3.4" in err and "Traceback" not in err


def _eq23_coefficient(mach):
    beta2 = mach * mach - 1.0
    return (mach**4 * (GAMMA + 1.0) - 4.0 * beta2) / (2.0 * beta2**1.5)


def test_the_eq23_bracket_is_refused_where_it_reaches_zero(wing):
    import numpy as np

    # closed form: 1 − 0.25·c(M); c(1.3) = 3.57 (bracket 0.107), c(1.2) = 5.51 (−0.378)
    assert 1.0 - SLOPE * _eq23_coefficient(1.3) > 0.0 > 1.0 - SLOPE * _eq23_coefficient(1.2)
    x = np.array([[0.05, 0.5, 0.95]])           # on the LE bevel, the flat, the TE bevel
    y = np.full_like(x, 1.0)
    f = wing_pressure_factor(wing, 1.3)(x, y)
    assert f.ravel() == pytest.approx([1.0 + SLOPE * _eq23_coefficient(1.3), 1.0,
                                       1.0 - SLOPE * _eq23_coefficient(1.3)], rel=1e-12)
    with pytest.raises(ThicknessInputError, match=r"Mach 1\.2: the eq\. 23 bracket .* <= 0 "
                                                  r"where the half-thickness slope dz/dx = -0\.25"):
        wing_pressure_factor(wing, 1.2)(x, y)


def test_a_pointed_tip_with_a_chord_fraction_bevel_is_refused_not_answered(tmp_path, capsys):
    """Run 5's reproducer, in SI: the bevel's slope t/(2·fraction·c) grows without bound as the
    chord goes to zero at the tip."""
    from solver_core.cli import main

    path = tmp_path / "delta.yaml"
    path.write_text(WING.replace("tip_chord: 1.0", "tip_chord: 0.0")
                    .replace("leading_edge_sweep_deg: 0.0", "leading_edge_sweep_deg: 45.0")
                    .replace("leading_edge_bevel_width: 0.1,\n            trailing_edge_bevel_width: 0.1",
                             "trailing_edge_bevel: 0.15"))
    assert main(["steady", str(path), "--mach", "2", "--method", "piston", "--json"]) == 2
    err = capsys.readouterr().err
    assert "pressure bracket B" in err and "Traceback" not in err
