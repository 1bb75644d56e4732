"""Piston theory against hand-written closed forms (module docstring of aero/piston.py).

Every reference below is written from the formulas Δp = −(4q/M)·B·w_a/U with
B = C1 + 2C2·M·g + 3C3·M²(g² + α²), or from eq. 22 of the paper, evaluated by hand
for the stated numbers; none is produced by the code under test.
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad

from solver_core.aero.model import AeroModel
from solver_core.aero.piston import (PistonAeroModel, PistonInputError, piston_Q0_Q1,
                                     piston_coefficients, pressure_bracket)
from solver_core.errors import InputError


def fake_wing(root_chord=1.0, tip_chord=1.0, semispan=2.0, sweep_tan=0.0, n_chord=8,
              n_span=6, slope=None):
    """A duck-typed wing exposing only what the piston model reads."""
    plan = SimpleNamespace(
        semispan=semispan,
        leading_edge_x=lambda y: sweep_tan * y,
        chord=lambda y: root_chord + (tip_chord - root_chord) * y / semispan)
    return SimpleNamespace(
        planform=plan, chord_breaks=(),
        aero_mesh=SimpleNamespace(n_chord=n_chord, n_span=n_span, clustering="uniform",
                                  span_clustering="uniform"),
        half_thickness_slope_x=slope or (lambda x, y: np.zeros_like(np.asarray(x, float))))


def totals(model, force, pivot_x):
    """Lift/q (m²) and nose-up moment/q about x = pivot_x (m³) of nodal forces."""
    x = model.points[:, 0]
    return force.sum(axis=0), -((x - pivot_x)[:, None] * force).sum(axis=0)


def test_coefficients_by_hand():
    assert piston_coefficients(2.0) == pytest.approx((1.0, 0.6, 0.2))
    # Van Dyke at M = 2: β² = 3, C1 = 2/√3, C2 = (16·2.4 − 12)/(4·9) = 26.4/36
    assert piston_coefficients(2.0, van_dyke=True) == pytest.approx(
        (2.0 / math.sqrt(3.0), 26.4 / 36.0, 0.2), rel=1e-14)


def test_model_satisfies_the_contract():
    model = PistonAeroModel(fake_wing())
    assert isinstance(model, AeroModel)
    assert model.method == "piston" and model.thickness is True
    assert model.points.shape == (9 * 7, 2)


@pytest.mark.parametrize("name,area_in2", [("delta45_magnesium", 18.0),
                                           ("ha145_aluminium", 2.07055 * 5.5251)])
def test_bundled_wings_plunge_lift_is_the_planform_area(name, area_in2):
    """Plunge of a real wing file: lift/q = −(4/M)·iν·S with S from the stated geometry
    (delta: 6 in root chord, 6 in semispan, pointed tip; swept wing: chord × semispan)."""
    from pathlib import Path

    from solver_core.wing import load_wing
    wing = load_wing(Path(__file__).parents[1] / "config" / "wings" / f"{name}.yaml")
    model = PistonAeroModel(wing, thickness=True)
    n = model.points.shape[0]
    assert n == (wing.aero_mesh.n_chord + 1) * (wing.aero_mesh.n_span + 1)
    flat = PistonAeroModel(wing, thickness=False)
    f0 = flat.force_per_dynamic_pressure(2.0, 0.2, 0.05, np.ones((n, 1)), np.zeros((n, 1)))
    assert f0.sum() == pytest.approx(-(4 / 2.0) * 1j * (0.2 / 0.05) * area_in2 * 0.0254**2,
                                     rel=1e-9)


def test_bevelled_plate_thickness_terms_in_plunge():
    """15° wing: 0.041 in plate bevelled to zero over the first and last eighth of the
    2.07055 in chord, semispan 5.5251 in (the file's comments). The bevel slopes ±g,
    g = 0.0205/(2.07055/8), cancel in the linear term (order 1 lift = flat lift); the
    third-order term adds 3C3M²·∫∫g² dA = 3C3M²·2g²·(c/8)·s to the area."""
    from pathlib import Path

    from solver_core.wing import load_wing
    wing = load_wing(Path(__file__).parents[1] / "config" / "wings" / "ha145_aluminium.yaml")
    inch2 = 0.0254**2
    c, s, mach, nu = 2.07055, 5.5251, 2.0, 4.0
    g = 0.0205 / (c / 8)
    for order, extra in ((1, 0.0), (3, 3 * 0.2 * mach**2 * 2 * g * g * (c / 8) * s)):
        model = PistonAeroModel(wing, order=order)
        n = model.points.shape[0]
        f = model.force_per_dynamic_pressure(mach, 0.2, 0.05, np.ones((n, 1)), np.zeros((n, 1)))
        assert f.sum() == pytest.approx(-(4 / mach) * 1j * nu * (c * s + extra) * inch2,
                                        rel=1e-6), order


@pytest.mark.parametrize("tip_chord,sweep_tan", [(1.0, 0.0), (0.4, 0.7)])
def test_rigid_plunge_and_pitch_first_order(tip_chord, sweep_tan):
    """Δp/q = −(4/M)(∂w/∂x + i(k/b)w): lift and moment are integrals of linear
    functions over the planform, which the bilinear grid integrates exactly."""
    s, mach, k, b, pivot = 2.0, 2.5, 0.3, 0.5, 0.35
    model = PistonAeroModel(fake_wing(tip_chord=tip_chord, sweep_tan=sweep_tan, semispan=s),
                            thickness=False)
    x = model.points[:, 0]
    le = lambda y: sweep_tan * y
    c = lambda y: 1.0 + (tip_chord - 1.0) * y / s
    area = quad(c, 0, s)[0]
    first = quad(lambda y: ((le(y) + c(y) - pivot) ** 2 - (le(y) - pivot) ** 2) / 2, 0, s)[0]
    second = quad(lambda y: ((le(y) + c(y) - pivot) ** 3 - (le(y) - pivot) ** 3) / 3, 0, s)[0]
    nu = k / b
    # plunge h = 1 m (up): w_a/U = iν
    plunge = model.force_per_dynamic_pressure(mach, k, b, np.ones((len(x), 1)),
                                              np.zeros((len(x), 1)))
    lift, moment = totals(model, plunge, pivot)
    assert lift[0] == pytest.approx(-(4 / mach) * 1j * nu * area, rel=1e-12)
    assert moment[0] == pytest.approx((4 / mach) * 1j * nu * first, rel=1e-12)
    # pitch θ = 1 rad nose up about pivot: w = −(x − x_p), w_a/U = −1 − iν(x − x_p)
    pitch = model.force_per_dynamic_pressure(mach, k, b, -(x - pivot)[:, None],
                                             -np.ones((len(x), 1)))
    lift, moment = totals(model, pitch, pivot)
    assert lift[0] == pytest.approx((4 / mach) * (area + 1j * nu * first), rel=1e-12)
    assert moment[0] == pytest.approx(-(4 / mach) * (first + 1j * nu * second), rel=1e-12)


def test_third_order_and_van_dyke_brackets_on_a_wedge():
    """Constant thickness slope g: the plunge force is −(4/M)·B·iν·area, B by hand."""
    g, alpha, k, b = 0.05, 0.02, 0.2, 0.5
    wing = fake_wing(slope=lambda x, y: np.full(np.shape(x), g))
    area = 2.0
    cases = [
        # plain, order 3, M = 3: 1 + 2·0.6·3·0.05 + 3·0.2·9·(0.0025 + 0.0004)
        (dict(order=3), 3.0, 1.0 + 0.18 + 5.4 * 0.0029),
        # plain, order 1, M = 3: 1 + 0.18
        (dict(order=1), 3.0, 1.18),
        # Van Dyke, order 1, M = 3: β = √8, C1 = 3/√8, C2 = (81·2.4 − 32)/256
        (dict(order=1, van_dyke=True), 3.0, 3 / math.sqrt(8) + 2 * (162.4 / 256) * 3 * g),
        # Van Dyke, order 3, M = 3: + 3·(2.4/12)·9·(g² + α²)
        (dict(order=3, van_dyke=True), 3.0,
         3 / math.sqrt(8) + 2 * (162.4 / 256) * 3 * g + 5.4 * 0.0029),
        # no thickness, order 3: only the incidence term survives: 1 + 5.4·α²
        (dict(order=3, thickness=False), 3.0, 1.0 + 5.4 * 0.0004),
    ]
    for opts, mach, bracket in cases:
        model = PistonAeroModel(wing, incidence=alpha, **opts)
        n = model.points.shape[0]
        force = model.force_per_dynamic_pressure(mach, k, b, np.ones((n, 1)), np.zeros((n, 1)))
        assert force.sum() == pytest.approx(-(4 / mach) * bracket * 1j * (k / b) * area,
                                            rel=1e-12), opts
        assert pressure_bracket(mach, np.array([g]), incidence=alpha, **opts)[0] == \
            pytest.approx(bracket, rel=1e-14)


def test_van_dyke_first_order_is_the_papers_thickness_factor():
    """Eq. 22: C_p = (2/β)[1 + (M⁴(γ+1) − 4β²)/(2β³)·dz_t/dx]·w_a/U per surface."""
    for mach in (1.3, 2.0, 3.0):
        beta = math.sqrt(mach**2 - 1)
        for g in (-0.04, 0.03):
            factor = 1 + (mach**4 * 2.4 - 4 * beta**2) / (2 * beta**3) * g
            bracket = pressure_bracket(mach, np.array([g]), van_dyke=True, order=1)[0]
            # Δp/q = −(4/M)B w_a/U must be twice the one-surface −(2/β)·factor·w_a/U
            assert (4 / mach) * bracket == pytest.approx(2 * (2 / beta) * factor, rel=1e-13)


def test_double_wedge_thickness_lowers_pitch_stability():
    """Rectangular double wedge, t/c = τ: g = +τ ahead of mid-chord, −τ behind. Steady
    pitch θ about mid-chord: Δp/q = (4θ/M)(1 ± e), e = 2C2·M·τ, so the nose-up moment is
    (4θ/M)(e/4)c²·s > 0 (destabilising); without thickness it vanishes."""
    tau, mach, c, s = 0.06, 2.0, 1.0, 2.0
    wedge = lambda x, y: np.where(np.asarray(x) < 0.5 * c, tau, -tau)
    model = PistonAeroModel(fake_wing(slope=wedge, n_chord=10), order=1)
    flat = PistonAeroModel(fake_wing(slope=wedge, n_chord=10), thickness=False)
    for m, e in ((model, 2 * 0.6 * mach * tau), (flat, 0.0)):
        x = m.points[:, 0]
        n = len(x)
        f = m.force_per_dynamic_pressure(mach, 0.0, 0.5, -(x - 0.5 * c)[:, None],
                                         -np.ones((n, 1)))
        lift, moment = totals(m, f, 0.5 * c)
        assert lift[0].real == pytest.approx((4 / mach) * c * s, rel=1e-12)
        assert moment[0].real == pytest.approx((4 / mach) * (e / 4) * c**2 * s, abs=1e-12)
        if e > 0:
            assert moment[0].real > 0       # nose-up moment grows with α: less stable


def test_upper_surface_only_is_the_panel_flutter_load():
    """One wetted side, Van Dyke first order: Δp = −(2q/β)·w_a/U (Dowell's panel load)."""
    mach, k, b = 2.0, 0.4, 0.5
    model = PistonAeroModel(fake_wing(), thickness=False, van_dyke=True, surfaces="upper")
    n = model.points.shape[0]
    f = model.force_per_dynamic_pressure(mach, k, b, np.ones((n, 1)), np.zeros((n, 1)))
    assert f.sum() == pytest.approx(-(2 / math.sqrt(3)) * 1j * (k / b) * 2.0, rel=1e-12)


def test_q0_q1_split_reproduces_the_forces():
    rng = np.random.default_rng(1)
    model = PistonAeroModel(fake_wing(slope=lambda x, y: 0.03 * (1 - 2 * np.asarray(x))),
                            order=3, van_dyke=True)
    n = model.points.shape[0]
    w, sl = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    q0, q1 = piston_Q0_Q1(model, 2.2, 0.5, w, sl)
    for k in (0.0, 0.3, 1.7):
        q = w.T @ model.force_per_dynamic_pressure(2.2, k, 0.5, w, sl)
        np.testing.assert_allclose(q, q0 + 1j * k * q1, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kwargs,match", [
    (dict(mach=0.9), "mach = 0.9"), (dict(mach=float("nan")), "mach = nan"),
    (dict(k=-0.1), "reduced_frequency = -0.1"), (dict(b=0.0), "semichord_ref = 0.0")])
def test_bad_flight_input(kwargs, match):
    model = PistonAeroModel(fake_wing())
    n = model.points.shape[0]
    args = dict(mach=2.0, k=0.1, b=0.5) | kwargs
    with pytest.raises(InputError, match=match):
        model.force_per_dynamic_pressure(args["mach"], args["k"], args["b"],
                                         np.ones((n, 1)), np.zeros((n, 1)))


def test_bad_options_and_shapes():
    with pytest.raises(PistonInputError, match="order = 2"):
        PistonAeroModel(fake_wing(), order=2)
    with pytest.raises(PistonInputError, match="surfaces = 'lower'"):
        PistonAeroModel(fake_wing(), surfaces="lower")
    with pytest.raises(PistonInputError, match="mach = 1.01"):
        piston_coefficients(1.01, van_dyke=True)
    model = PistonAeroModel(fake_wing())
    with pytest.raises(PistonInputError, match="deflection shape"):
        model.force_per_dynamic_pressure(2.0, 0.1, 0.5, np.ones((3, 1)), np.ones((3, 1)))


@pytest.mark.parametrize("value", [None, "2.0", True])
def test_non_numbers_are_refused_with_the_field_named(value):
    model = PistonAeroModel(fake_wing())
    n = model.points.shape[0]
    w = np.ones((n, 1))
    with pytest.raises(PistonInputError, match="mach"):
        model.force_per_dynamic_pressure(value, 0.1, 0.5, w, w)
    with pytest.raises(PistonInputError, match="reduced_frequency"):
        model.force_per_dynamic_pressure(2.0, value, 0.5, w, w)
    with pytest.raises(PistonInputError, match="semichord_ref"):
        model.force_per_dynamic_pressure(2.0, 0.1, value, w, w)
