"""Thickness distributions at points whose values follow from the section geometry."""
import copy
import math
import pathlib

import numpy as np
import pytest

from solver_core.wing import ThicknessDistribution, WingError, load_wing, load_wing_dict

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config" / "wings"
INCH = 0.0254

BASE = {
    "name": "test",
    "units": "SI",
    "planform": {"root_chord": 2.0, "tip_chord": 1.0, "semispan": 3.0,
                 "leading_edge_sweep_deg": 30.0},
    "thickness": {"kind": "plate", "max_thickness": 0.01},
    "material": {"youngs_modulus": 70e9, "poisson_ratio": 0.3, "density": 2700.0},
    "structural_mesh": {"n_chord": 4, "n_span": 4},
    "aero_mesh": {"n_chord": 4, "n_span": 4},
}


def wing_with(thickness, **planform):
    data = copy.deepcopy(BASE)
    data["thickness"] = thickness
    data["planform"].update(planform)
    return load_wing_dict(data)


def chord_point(wing, xi, y):
    p = wing.planform
    return p.leading_edge_x(y) + xi * p.chord(y), y


def test_ha145_plate_with_bevels():
    wing = load_wing(CONFIG / "ha145_aluminium.yaml")
    c = 2.07055 * INCH
    t_max = 0.041 * INCH
    for y in (0.0, 2.0 * INCH, 5.5251 * INCH):
        t = lambda xi: float(wing.thickness_at(*chord_point(wing, xi, y)))
        assert t(0.0) == 0.0
        assert t(1.0) == pytest.approx(0.0, abs=1e-12 * INCH)
        assert t(1 / 16) == pytest.approx(t_max / 2, rel=1e-9)   # half-way up the bevel
        assert t(1 / 8) == pytest.approx(t_max, rel=1e-9)        # bevel end
        assert t(0.5) == pytest.approx(t_max, rel=1e-12)
        assert t(15 / 16) == pytest.approx(t_max / 2, rel=1e-9)
        slope = lambda xi: float(wing.thickness_slope_x(*chord_point(wing, xi, y)))
        assert slope(0.05) == pytest.approx(t_max / (c / 8), rel=1e-6)   # 0.041 * 8 / 2.07055
        assert slope(0.5) == 0.0
        assert slope(0.95) == pytest.approx(-t_max / (c / 8), rel=1e-6)
        assert slope(1 / 8) == pytest.approx(0.5 * t_max / (c / 8), rel=1e-6)  # kink: mean
        half = float(wing.half_thickness_slope_x(*chord_point(wing, 0.05, y)))
        assert half == pytest.approx(0.5 * t_max / (c / 8), rel=1e-6)
    assert wing.chord_breaks == pytest.approx((0.125, 0.875))


def test_delta45_absolute_leading_edge_bevel():
    wing = load_wing(CONFIG / "delta45_magnesium.yaml")
    t_max = 0.034 * INCH
    bevel_streamwise = 0.125 * INCH / math.cos(math.radians(45.0))
    assert float(wing.thickness_at(bevel_streamwise, 0.0)) == pytest.approx(t_max, rel=1e-9)
    assert float(wing.thickness_at(bevel_streamwise / 2, 0.0)) == pytest.approx(t_max / 2,
                                                                               rel=1e-9)
    assert float(wing.thickness_slope_x(0.3 * bevel_streamwise, 0.0)) == \
        pytest.approx(t_max / bevel_streamwise, rel=1e-9)
    # square trailing edge: full thickness at the root TE
    assert float(wing.thickness_at(6.0 * INCH, 0.0)) == pytest.approx(t_max)
    # a point 1/16 in from the LE measured normal to it (unit normal (cos45, -sin45))
    y0 = 2.0 * INCH
    n = 0.0625 * INCH / math.sqrt(2.0)
    assert float(wing.thickness_at(y0 + n, y0 - n)) == pytest.approx(t_max / 2, rel=1e-9)
    # near the pointed tip the chord (0.1 in) is shorter than the bevel: the ramp is cut off
    y = 5.9 * INCH
    assert float(wing.thickness_at(6.0 * INCH, y)) == pytest.approx(
        t_max * 0.1 * INCH / bevel_streamwise, rel=1e-9)
    assert wing.chord_breaks == pytest.approx((bevel_streamwise / (6.0 * INCH),))


def test_outside_the_planform_is_zero():
    wing = wing_with({"kind": "plate", "max_thickness": 0.01})
    x = np.array([-0.1, 1.0, 1.0, 5.0])
    y = np.array([0.0, -0.1, 3.1, 1.0])
    assert wing.thickness_at(x, y).tolist() == [0.0] * 4
    assert wing.thickness_slope_x(x, y).tolist() == [0.0] * 4


def test_double_wedge_scales_with_local_chord():
    wing = wing_with({"kind": "double_wedge", "thickness_ratio": 0.05,
                      "max_thickness_position": 0.4})
    assert wing.thickness.max_thickness == pytest.approx(0.05 * 2.0)
    for y in (0.0, 1.5, 2.9):
        c = 2.0 - y / 3.0
        assert float(wing.thickness_at(*chord_point(wing, 0.4, y))) == pytest.approx(0.05 * c)
        assert float(wing.thickness_at(*chord_point(wing, 0.2, y))) == pytest.approx(0.025 * c)
        assert float(wing.thickness_at(*chord_point(wing, 0.7, y))) == pytest.approx(0.025 * c)
        assert float(wing.thickness_slope_x(*chord_point(wing, 0.1, y))) == \
            pytest.approx(0.05 / 0.4)
        assert float(wing.thickness_slope_x(*chord_point(wing, 0.9, y))) == \
            pytest.approx(-0.05 / 0.6)
    assert wing.chord_breaks == pytest.approx((0.4,))


def test_hexagonal_flat_top():
    wing = wing_with({"kind": "hexagonal", "thickness_ratio": 0.04, "flat_start": 0.2,
                      "flat_end": 0.7})
    t = lambda xi: float(wing.thickness_at(*chord_point(wing, xi, 0.0)))
    assert t(0.1) == pytest.approx(0.04 * 2.0 * 0.5)
    assert t(0.45) == pytest.approx(0.08)
    assert t(0.85) == pytest.approx(0.08 * 0.5)
    s = lambda xi: float(wing.thickness_slope_x(*chord_point(wing, xi, 0.0)))
    assert s(0.1) == pytest.approx(0.04 / 0.2)
    assert s(0.5) == 0.0
    assert s(0.8) == pytest.approx(-0.04 / 0.3)
    assert wing.chord_breaks == pytest.approx((0.2, 0.7))


def test_biconvex_parabolic_arc():
    wing = wing_with({"kind": "biconvex", "thickness_ratio": 0.03})
    c = 2.0
    for xi in (0.0, 0.1, 0.5, 0.8, 1.0):
        expected = 4.0 * 0.03 * c * xi * (1.0 - xi)
        assert float(wing.thickness_at(*chord_point(wing, xi, 0.0))) == \
            pytest.approx(expected, abs=1e-15)
        # d/dx [4 tau c xi (1 - xi)] = 4 tau (1 - 2 xi)
        assert float(wing.thickness_slope_x(*chord_point(wing, xi, 0.0))) == \
            pytest.approx(4.0 * 0.03 * (1.0 - 2.0 * xi), abs=1e-15)
    assert wing.chord_breaks == ()


def test_slope_signs_positive_ahead_of_maximum():
    for thickness in ({"kind": "biconvex", "thickness_ratio": 0.03,
                       "max_thickness_position": 0.35},
                      {"kind": "double_wedge", "thickness_ratio": 0.03},
                      {"kind": "plate", "max_thickness": 0.01, "leading_edge_bevel": 0.2,
                       "trailing_edge_bevel": 0.3}):
        wing = wing_with(thickness)
        xi = np.linspace(0.01, 0.99, 99)
        x, y = chord_point(wing, xi, 1.0)
        t = wing.thickness_at(x, y)
        slope = wing.thickness_slope_x(x, y)
        xi_max = xi[np.argmax(t)]
        assert np.all(slope[xi < xi_max - 0.02] > 0)
        assert np.all(slope[xi > xi_max + 0.02] <= 0)
        assert np.any(slope[xi > xi_max + 0.02] < 0)


def test_slopes_agree_with_central_differences():
    for thickness in ({"kind": "biconvex", "thickness_ratio": 0.03,
                       "max_thickness_position": 0.35},
                      {"kind": "plate", "max_thickness": 0.01, "leading_edge_bevel_width": 0.1,
                       "trailing_edge_bevel": 0.1}):
        wing = wing_with(thickness)
        rng = np.random.default_rng(3)
        y = rng.uniform(0.0, 3.0, 50)
        x = wing.planform.leading_edge_x(y) + rng.uniform(0.02, 0.98, 50) * wing.planform.chord(y)
        h = 1e-6
        fd = (wing.thickness_at(x + h, y) - wing.thickness_at(x - h, y)) / (2 * h)
        # points within h of a kink would mix branches; there are none with this seed
        assert wing.thickness_slope_x(x, y) == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_direct_construction_checks_parameters():
    with pytest.raises(WingError, match=r"thickness\.kind = 'wedge'"):
        ThicknessDistribution("wedge", 0.01, {})
    with pytest.raises(WingError, match=r"thickness\.parameters"):
        ThicknessDistribution("biconvex", 0.01, {"thickness_ratio": 0.02})
    with pytest.raises(WingError, match=r"thickness\.max_thickness = -0\.01"):
        ThicknessDistribution("biconvex", -0.01,
                              {"thickness_ratio": 0.02, "max_thickness_position": 0.5})


@pytest.mark.parametrize("kind, parameters, message", [
    ("plate", {"leading_edge_bevel": 0.0, "trailing_edge_bevel": 5e-324,
               "leading_edge_bevel_width": 0.0, "trailing_edge_bevel_width": 0.0},
     r"thickness\.trailing_edge_bevel = 5e-324: must be 0 \(no bevel\) or at least 0\.001"),
    ("hexagonal", {"thickness_ratio": 0.03, "flat_start": 1e-20, "flat_end": 0.5},
     r"thickness\.flat_start = 1e-20: the ramps before and after the flat top"),
])
def test_direct_construction_refuses_ramps_narrower_than_a_chord_segment(kind, parameters,
                                                                         message):
    """A definition built in code keeps the loader's rule: 5e-324 of the chord made the
    ramp's slope t / length overflow."""
    with pytest.raises(WingError, match=message):
        ThicknessDistribution(kind, 0.01, parameters)
