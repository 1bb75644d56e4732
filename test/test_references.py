"""Self-tests of the independent reference solutions in test/reference/.

Each reference is checked against classical closed forms, limits, or a second
evaluation written along a different route (never against its own output).
"""
import math

import numpy as np
import pytest
from scipy import integrate

from reference.source_sheet import (delta_halfplanes, delta_sheet_J, edge_integral,
                                    polygon_sheet_J, potential_by_rays)
from reference.thickness_wave_drag import (conical_facet_integral, double_wedge_delta_wave_drag,
                                           wave_drag_table)


# ---------------------------------------------------------------- source sheets

def _u_from_rays(x, eta, apex_x, n, h=2e-4):
    """d/dx of the ray-evaluated potential integral, Richardson-extrapolated central differences."""
    hp = delta_halfplanes(apex_x, n)
    kinks = [(apex_x, 0.0)]

    def d(step):
        return (potential_by_rays(x + step, eta, hp, kinks)
                - potential_by_rays(x - step, eta, hp, kinks)) / (2 * step)
    return (4 * d(h / 2) - d(h)) / 3


@pytest.mark.parametrize("n", [2.0, 1.0, 0.5])
@pytest.mark.parametrize("point", [(1.0, 0.3), (1.0, -0.2), (2.0, 0.1), (1.0, 0.8)])
def test_delta_flux_equals_derivative_of_ray_potential(n, point):
    """The closed-form boundary flux equals d/dx of the potential computed by rays."""
    x, eta = point
    if abs(eta) > n * x - 0.05:
        pytest.skip("too close to or outside the source edge for a finite-difference check")
    assert delta_sheet_J(x, eta, 0.0, n) == pytest.approx(_u_from_rays(x, eta, 0.0, n), rel=2e-7)


def test_two_dimensional_constant_is_ackeret():
    """Unswept leading edge: J = pi, so Cp = (2 eps/(pi beta)) J = 2 eps/beta (Ackeret 1925)."""
    rect = [(0.0, -50.0), (3.0, -50.0), (3.0, 50.0), (0.0, 50.0)]
    for x, eta in [(0.5, 0.0), (2.9, 10.0), (1.0, -3.0)]:
        assert polygon_sheet_J(x, eta, rect) == pytest.approx(math.pi, rel=1e-14)


def test_rectangular_tip_region_closed_form():
    """Inside the tip Mach cone of a streamwise tip at eta_s:
    J = pi/2 + arcsin((eta_s - eta)/x) (Jones & Cohen 1960, rectangular-wing tip)."""
    eta_s = 2.0
    rect = [(0.0, -50.0), (3.0, -50.0), (3.0, eta_s), (0.0, eta_s)]
    for x, eta in [(1.0, 1.5), (2.0, 0.5), (0.5, 1.9)]:
        expected = math.pi / 2 + math.asin((eta_s - eta) / x)
        assert polygon_sheet_J(x, eta, rect) == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("n", [1.2, 2.0, 5.0])
def test_swept_wedge_region_closed_form(n):
    """Between a supersonic edge and the apex Mach cone the flow is that of an infinite
    swept wedge: Cp = 2 eps / sqrt(beta² - tan²Λ), i.e. J = pi n / sqrt(n² - 1)."""
    for t in np.linspace(1.0 + 1e-9, n - 1e-9, 7):
        assert delta_sheet_J(1.0, t, 0.0, n) == pytest.approx(math.pi * n / math.sqrt(n * n - 1), rel=1e-13)


def test_sheet_flux_is_conical_and_mirror_symmetric():
    for n in (0.6, 1.0, 1.7):
        for t in (0.1, 0.5, 0.9):
            base = delta_sheet_J(1.0, t, 0.0, n)
            assert delta_sheet_J(3.7, 3.7 * t, 0.0, n) == pytest.approx(base, rel=1e-13)
            assert delta_sheet_J(1.0, -t, 0.0, n) == pytest.approx(base, rel=1e-13)


def test_edge_on_field_line_is_refused():
    with pytest.raises(ValueError, match="subsonic edge"):
        # field point (2, 1) lies on the line x' = 2 (eta' - 1)/0.5 ... of slope 2 through it
        edge_integral(2.0, 1.0, 0.0, 0.0, 2.0, 0.0, 1.0)


# ---------------------------------------------------------------- wave drag

def _facet_integral_cartesian(kind, p, beta, apex_x, n):
    """∬ J dx deta over a facet of the tan Λ = 1 delta, iterated Cartesian quadrature."""
    def x_range(e):
        return (e / beta, p + (1 - p) * e / beta) if kind == "front" else (p + (1 - p) * e / beta, 1.0)

    def inner(e):
        a, b = x_range(e)
        a = max(a, apex_x)
        if b <= a:
            return 0.0
        pts = [apex_x + e / t for t in (1.0, n) if a < apex_x + e / t < b]
        return integrate.quad(lambda x: delta_sheet_J(x, e, apex_x, n), a, b, points=pts or None,
                              epsabs=1e-11, epsrel=1e-9, limit=200)[0]
    return integrate.quad(inner, 0.0, beta, epsabs=1e-10, epsrel=1e-8, limit=200)[0]


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("mach, p", [(2.0, 0.5), (1.1, 0.6), (math.sqrt(2.0), 0.3)])
def test_conical_reduction_equals_cartesian_quadrature(mach, p):
    """The 1-D conical area integrals equal plain iterated 2-D quadrature of the pressure."""
    beta = math.sqrt(mach * mach - 1)
    facets = {"front": [[0, 0], [p, 0], [1, beta]], "rear": [[p, 0], [1, 0], [1, beta]]}
    for kind, facet in facets.items():
        for apex_x, n in ((0.0, beta), (p, beta / (1 - p))):
            n = 1.0 if abs(n - 1) < 1e-12 else n
            expected = _facet_integral_cartesian(kind, p, beta, apex_x, n)
            assert conical_facet_integral(np.array(facet, float), apex_x, n) == pytest.approx(
                expected, rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("p", [0.5, 0.3])
def test_wave_drag_tends_to_two_dimensional_double_wedge(p):
    """For beta cot Λ >> 1 almost all the wing sees swept 2-D flow with vanishing sweep
    effect: C_D beta / tau² -> 1/(p(1-p)), the Ackeret double wedge (4 at p = 1/2)."""
    beta = 60.0
    cd = double_wedge_delta_wave_drag(math.sqrt(1 + beta * beta), 45.0, p, 0.05)
    assert cd * beta / 0.05 ** 2 == pytest.approx(1.0 / (p * (1 - p)), rel=2e-3)


def test_wave_drag_scales_with_thickness_squared_and_similarity_law():
    """Linear theory: C_D ∝ tau², and C_D beta depends on beta cot Λ only."""
    m = math.sqrt(2.0)
    assert double_wedge_delta_wave_drag(m, 45, 0.5, 0.10) == pytest.approx(
        4 * double_wedge_delta_wave_drag(m, 45, 0.5, 0.05), rel=1e-12)
    # beta cot Λ = 0.8 reached with two different (M, Λ)
    b1, b2 = 0.8, 1.6
    lam2 = math.degrees(math.atan(b2 / 0.8))
    cd1 = double_wedge_delta_wave_drag(math.sqrt(1 + b1 * b1), 45.0, 0.4, 0.05) * b1
    cd2 = double_wedge_delta_wave_drag(math.sqrt(1 + b2 * b2), lam2, 0.4, 0.05) * b2
    assert cd1 == pytest.approx(cd2, rel=1e-9)


def test_sonic_leading_edge_is_the_limit_of_both_sides():
    """At M = sqrt 2, Λ = 45° the leading edge is sonic; the value there is the limit
    from sub- and supersonic edges, approached like sqrt(1 - beta cot Λ) from the
    subsonic side and linearly from the supersonic side."""
    def f(n):
        return double_wedge_delta_wave_drag(math.sqrt(1 + n * n), 45.0, 0.5, 1.0) * n
    sonic = f(1.0)
    for side, ratio in ((-1, 10.0), (1, 100.0)):
        gap_4, gap_6 = abs(f(1 + side * 1e-4) - sonic), abs(f(1 + side * 1e-6) - sonic)
        assert gap_6 < 0.01 * sonic
        assert gap_4 / gap_6 == pytest.approx(ratio, rel=0.5)


def _reversed_delta_drag(mach, p, tau):
    """C_D of the same wing in reversed flow (flat base forward, apex aft), by the
    general polygon source flux and iterated 2-D quadrature; tan Λ = 1, c0 = 1."""
    beta = math.sqrt(mach * mach - 1)
    es = beta                                   # tip eta (semispan 1)
    f_front, f_rear = tau / (2 * (1 - p)), -tau / (2 * p)
    xr = 1.0 - p                                # ridge vertex on the root
    wing = [(0.0, -es), (1.0, 0.0), (0.0, es)]
    front = [(0.0, -es), (xr, 0.0), (0.0, es)]

    def cp(x, e):
        return 2 / (math.pi * beta) * (f_rear * polygon_sheet_J(x, e, wing)
                                       + (f_front - f_rear) * polygon_sheet_J(x, e, front))

    def inner(e):
        x_ridge, x_te = xr * (1 - e / es), 1 - e / es
        pts = sorted({x for x in (es - e, xr + e) if 0 < x < x_te} - {x_ridge})
        total = 0.0
        for a, b, fx in ((0.0, x_ridge, f_front), (x_ridge, x_te, f_rear)):
            inside = [q for q in pts if a < q < b]
            total += fx * integrate.quad(lambda x: cp(x, e), a, b, points=inside or None,
                                         epsabs=1e-11, epsrel=1e-9, limit=200)[0]
        return total
    pts = [es - xr] if 0 < es - xr < es else None
    half = integrate.quad(inner, 0.0, es, points=pts, epsabs=1e-10, epsrel=1e-8, limit=200)[0] / beta
    return 2 * half / 0.5


@pytest.mark.slow
@pytest.mark.parametrize("mach, p", [(math.sqrt(2.0), 0.5), (1.6, 0.3)])
def test_wave_drag_equals_reversed_flow_drag(mach, p):
    """Flow-reversal theorem of linear theory (Ursell & Ward 1950; Jones 1951): the
    thickness wave drag is the same in forward and reversed flow. The reversed wing is
    computed along a different route: finite polygon sheets, Cartesian quadrature."""
    assert double_wedge_delta_wave_drag(mach, 45.0, p, 0.05) == pytest.approx(
        _reversed_delta_drag(mach, p, 0.05), rel=1e-5)


def test_wave_drag_table_rows():
    rows = wave_drag_table(machs=(math.sqrt(2.0), 2.0))
    assert rows[0]["beta_cot_sweep"] == pytest.approx(1.0)
    assert rows[0]["CD_beta_over_tau2"] == pytest.approx(rows[0]["CD_over_tau2"])
    assert rows[1]["CD_beta_over_tau2"] == pytest.approx(rows[1]["CD_over_tau2"] * math.sqrt(3.0))


@pytest.mark.parametrize("kwargs, field", [
    ({"mach": 0.9}, "mach"), ({"mach": float("nan")}, "mach"), ({"sweep_deg": 90.0}, "sweep_deg"),
    ({"ridge_fraction": 1.0}, "ridge_fraction"), ({"thickness_ratio": -0.01}, "thickness_ratio"),
    ({"reference": "wetted"}, "reference")])
def test_wave_drag_rejects_bad_input(kwargs, field):
    args = {"mach": 2.0, **kwargs}
    with pytest.raises(ValueError, match=field):
        double_wedge_delta_wave_drag(**args)
