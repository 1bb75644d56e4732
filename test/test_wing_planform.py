"""Planform geometry against closed-form trapezoid formulas and the ha145 deck's GRIDs."""
import math
import pathlib

import numpy as np
import pytest

from solver_core.wing import Planform, WingError, load_wing

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config" / "wings"
INCH = 0.0254


def test_trapezoid_area_aspect_ratio_and_edges():
    cr, ct, s, sweep = 3.0, 1.0, 4.0, math.radians(30.0)
    p = Planform(cr, ct, s, sweep)
    assert p.area == pytest.approx(0.5 * (3.0 + 1.0) * 4.0, rel=1e-15)
    assert p.aspect_ratio == pytest.approx(8.0**2 / 16.0, rel=1e-15)
    assert p.leading_edge_x(s) == pytest.approx(4.0 * math.tan(math.radians(30.0)))
    assert p.trailing_edge_x(s) == pytest.approx(4.0 / math.sqrt(3.0) + 1.0)
    assert p.trailing_edge_x(0.0) == pytest.approx(3.0)
    assert p.chord(2.0) == pytest.approx(2.0)
    # TE sweep: tan = (x_te(s) - x_te(0)) / s
    assert math.tan(p.trailing_edge_sweep) == pytest.approx((4.0 / math.sqrt(3.0) - 2.0) / 4.0)
    # MAC of a trapezoid, lambda = 1/3: (2/3) c_r (1 + l + l^2)/(1 + l) = 2 * (13/9)/(4/3)
    assert p.mean_aerodynamic_chord == pytest.approx(2.0 * 13.0 / 12.0)


def test_vectorised_shapes():
    p = Planform(2.0, 1.0, 3.0, 0.2)
    y = np.linspace(0.0, 3.0, 7).reshape(7, 1)
    assert p.chord(y).shape == (7, 1)
    assert p.contains(np.zeros((1, 5)), y).shape == (7, 5)


def test_delta_area_is_half_root_chord_times_semispan():
    p = Planform(6.0, 0.0, 6.0, math.radians(45.0))
    assert p.area == pytest.approx(6.0 * 6.0 / 2.0)
    assert p.aspect_ratio == pytest.approx(4.0)
    assert p.chord(6.0) == pytest.approx(0.0, abs=1e-15)
    assert p.trailing_edge_sweep == pytest.approx(0.0, abs=1e-15)  # unswept TE
    assert p.mean_aerodynamic_chord == pytest.approx(4.0)  # 2/3 c_r


def test_clipped_delta():
    p = Planform(4.0, 1.0, 3.0, math.radians(45.0))
    assert p.area == pytest.approx(7.5)
    assert p.trailing_edge_x(3.0) == pytest.approx(4.0)  # 3 + 1: unswept TE
    assert p.trailing_edge_sweep == pytest.approx(0.0, abs=1e-15)


def test_contains_closed_region():
    p = Planform(2.0, 1.0, 2.0, math.radians(45.0))
    x = np.array([0.0, 2.0, 3.0, 1.0, -0.01, 1.5, 2.5, 2.9])
    y = np.array([0.0, 0.0, 2.0, 0.5, 0.0, 2.01, 1.0, 1.9])
    # points: LE root, TE root, TE tip, interior, ahead of LE, beyond tip, interior,
    # behind TE at y = 1.9 (x_te = 1.9 + 2 - 0.95 = 2.95 -> 2.9 is inside)
    expected = [True, True, True, True, False, False, True, True]
    assert p.contains(x, y).tolist() == expected
    assert not p.contains(2.96, 1.9)


def test_ha145_edges_match_the_nastran_deck_grids():
    """LE and 1/8-chord GRID positions of the deck (README geometry, independent of us)."""
    wing = load_wing(CONFIG / "ha145_aluminium.yaml")
    p = wing.planform
    # deck GRID 8 (LE, tip) 1.48044 5.5251; GRID 16 (1/8 chord, tip) 1.73926 5.5251;
    # GRID 9 (1/8 chord, root) .258819 0.0
    assert p.leading_edge_x(5.5251 * INCH) / INCH == pytest.approx(1.48044, abs=1e-5)
    assert (p.leading_edge_x(5.5251 * INCH) + p.chord(5.5251 * INCH) / 8) / INCH == \
        pytest.approx(1.73926, abs=1e-5)
    assert p.chord(0.0) / 8 / INCH == pytest.approx(0.258819, abs=1e-6)
    # 2.0 in normal to the LE -> 2 / cos 15 deg streamwise
    assert p.root_chord == pytest.approx(2.0 / math.cos(math.radians(15.0)) * INCH, rel=2e-6)
    # paper section 5.2: AR = 5.35 (their rounding of 2 s / c = 5.337)
    assert p.aspect_ratio == pytest.approx(5.35, abs=0.015)
    assert p.tip_chord == p.root_chord


def test_delta45_bundled_geometry():
    wing = load_wing(CONFIG / "delta45_magnesium.yaml")
    p = wing.planform
    assert p.root_chord == pytest.approx(6.0 * INCH, rel=1e-14)
    assert p.semispan == pytest.approx(6.0 * INCH, rel=1e-14)
    assert p.area == pytest.approx(18.0 * INCH**2, rel=1e-14)
    assert p.leading_edge_x(p.semispan) == pytest.approx(6.0 * INCH, rel=1e-14)
    assert wing.reference_chord == pytest.approx(6.0 * INCH, rel=1e-14)


@pytest.mark.parametrize("kwargs, field", [
    (dict(root_chord=0.0), "root_chord"),
    (dict(tip_chord=-1.0), "tip_chord"),
    (dict(semispan=-2.0), "semispan"),
    (dict(leading_edge_sweep=math.pi / 2), "leading_edge_sweep"),
    (dict(root_chord=float("nan")), "root_chord"),
])
def test_constructor_rejects_bad_values(kwargs, field):
    args = dict(root_chord=1.0, tip_chord=0.5, semispan=2.0, leading_edge_sweep=0.3)
    args.update(kwargs)
    with pytest.raises(WingError, match=rf"planform\.{field} = "):
        Planform(**args)
