"""Self-tests of the independent reference solutions in solver_core/validation/exact/.

Each reference is checked against classical closed forms, limits, or a second
evaluation written along a different route (never against its own output).
"""
import math

import numpy as np
import pytest
from scipy import integrate, special

from solver_core.validation.exact.oscillating_airfoil_2d import (delta_cp, delta_cp_for_downwash, flat_plate_coefficients,
                                              kernel, kernel_constants, motion_downwash,
                                              quasi_steady_coefficients)
from solver_core.validation.exact.rectangular_wing_bending import (bending_mode, delta_cp_exact, delta_cp_strip, fig5_table,
                                                outside_tip_cone)
from solver_core.validation.exact.source_sheet import (delta_halfplanes, delta_sheet_J, edge_integral,
                                    polygon_sheet_J, potential_by_rays)
from solver_core.validation.exact.thickness_wave_drag import (conical_facet_integral, double_wedge_delta_cp,
                                           double_wedge_delta_wave_drag, wave_drag_table,
                                           wave_drag_vs_ridge)


# ---------------------------------------------------------------- source sheets

def _u_from_rays(x, eta, apex_x, n, h=2e-4):
    """d/dx of the ray-evaluated potential integral, Richardson-extrapolated central differences."""
    hp = delta_halfplanes(apex_x, n)
    kinks = [(apex_x, 0.0)]

    def d(step):
        return (potential_by_rays(x + step, eta, hp, kinks)
                - potential_by_rays(x - step, eta, hp, kinks)) / (2 * step)
    return (4 * d(h / 2) - d(h)) / 3


@pytest.mark.parametrize("n, point", [
    (2.0, (1.0, 0.3)), (2.0, (1.0, -0.2)), (2.0, (2.0, 0.1)), (2.0, (1.0, 0.8)), (2.0, (1.0, 1.5)),
    (1.0, (1.0, 0.3)), (1.0, (1.0, -0.2)), (1.0, (2.0, 0.1)), (1.0, (1.0, 0.8)),
    (0.5, (1.0, 0.3)), (0.5, (1.0, -0.2)), (0.5, (2.0, 0.1)), (0.5, (1.0, 0.4))])
def test_delta_flux_equals_derivative_of_ray_potential(n, point):
    """The closed-form boundary flux equals d/dx of the potential computed by rays
    (supersonic, sonic and subsonic edges; inside and outside the apex Mach cone)."""
    x, eta = point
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
                              epsabs=1e-10, epsrel=1e-8, limit=200)[0]
    return integrate.quad(inner, 0.0, beta, epsabs=1e-9, epsrel=1e-7, limit=200)[0]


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
                expected, rel=1e-6, abs=1e-11)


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


def test_delta_surface_cp_closed_forms():
    """Supersonic edges (M = 3, Λ = 45°, beta cot Λ = 2.83, ridge parameter 5.66 at p = 1/2):
    between the leading edge and the apex Mach cone Cp is the swept-wedge value
    2 eps / sqrt(beta² − tan²Λ); behind the supersonic ridge, outside both Mach cones,
    it is the swept-wedge value of the rear facet slope."""
    mach, tau, p = 3.0, 0.05, 0.5
    beta = math.sqrt(8.0)
    front = double_wedge_delta_cp(mach, 0.45, 0.3, 45.0, p, tau)          # |eta|/x = 1.89 > 1
    assert front == pytest.approx(2 * (tau / (2 * p)) / math.sqrt(beta ** 2 - 1.0), rel=1e-12)
    # rear-facet point seen at t = 3.6 (in 1..5.66) from the ridge apex, 1.7 (in 1..2.83) from the apex
    x, y = 0.95, 0.95 * 1.7 / beta
    rear_sweep = math.sqrt(beta ** 2 - (1 - p) ** 2)
    expected = 2 * (tau / (2 * p)) / math.sqrt(beta ** 2 - 1.0) + 2 * (-tau / (2 * p * (1 - p))) / rear_sweep
    assert double_wedge_delta_cp(mach, x, y, 45.0, p, tau) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError, match="planform"):
        double_wedge_delta_cp(mach, 0.2, 0.3)


def test_wave_drag_table_rows():
    rows = wave_drag_table(machs=(math.sqrt(2.0), 2.0))
    assert rows[0]["beta_cot_sweep"] == pytest.approx(1.0)
    assert rows[0]["CD_beta_over_tau2"] == pytest.approx(rows[0]["CD_over_tau2"])
    assert rows[1]["CD_beta_over_tau2"] == pytest.approx(rows[1]["CD_over_tau2"] * math.sqrt(3.0))
    ridge = wave_drag_vs_ridge(ridge_fractions=(0.5,))
    assert ridge[0]["CD_over_tau2"] == pytest.approx(rows[0]["CD_over_tau2"], rel=1e-12)


@pytest.mark.parametrize("kwargs, field", [
    ({"mach": 0.9}, "mach"), ({"mach": float("nan")}, "mach"), ({"sweep_deg": 90.0}, "sweep_deg"),
    ({"ridge_fraction": 1.0}, "ridge_fraction"), ({"thickness_ratio": -0.01}, "thickness_ratio"),
    ({"reference": "wetted"}, "reference")])
def test_wave_drag_rejects_bad_input(kwargs, field):
    args = {"mach": 2.0, **kwargs}
    with pytest.raises(ValueError, match=field):
        double_wedge_delta_wave_drag(**args)


# ---------------------------------------------------------------- 2-D oscillating plate


@pytest.mark.parametrize("mach, k", [(1.3, 0.2), (2.5, 0.8), (1.1, 1.5)])
def test_kernel_laplace_transform_solves_the_pde(mach, k):
    """Laplace transform in x of the surface formula, -(1/β)·∫ e^{-ps} K(s) ds, must equal the
    transformed-PDE solution -1/γ, γ² = β²p² + 2i k M² p − (kM)² (upper half-space, Re γ > 0)."""
    beta = math.sqrt(mach * mach - 1)
    for p in (0.7, 2.0):
        f = lambda s: np.exp(-p * s) * kernel(np.array([s]), mach, k)[0]  # noqa: E731
        top = 60.0 / p
        _, lam, kap = kernel_constants(mach, k)
        pts = np.linspace(0, top, int((lam + kap) * top / 3) + 2)[1:-1]
        re = integrate.quad(lambda s: f(s).real, 0, top, points=pts, limit=2000, epsabs=1e-13)[0]
        im = integrate.quad(lambda s: f(s).imag, 0, top, points=pts, limit=2000, epsabs=1e-13)[0]
        gamma = np.sqrt(beta ** 2 * p ** 2 + 2j * k * mach ** 2 * p - (k * mach) ** 2)
        assert gamma.real > 0
        assert -(re + 1j * im) / beta == pytest.approx(-1 / gamma, rel=1e-9)


@pytest.mark.parametrize("mach", [1.2, 2.0])
def test_steady_limit_is_ackeret(mach):
    """k = 0: cl_alpha = 4/β, centre of pressure at mid-chord (Ackeret 1925)."""
    beta = math.sqrt(mach * mach - 1)
    cl, cm_le = flat_plate_coefficients(mach, 0.0, "pitch", pivot=0.0)
    assert cl == pytest.approx(4 / beta, rel=1e-13)
    assert cm_le / cl == pytest.approx(-0.5, rel=1e-13)
    assert np.allclose(delta_cp(mach, 0.0, [0.1, 0.5, 0.9], "pitch"), 4 / beta, rtol=1e-13)


@pytest.mark.parametrize("mach", [1.3, 2.0])
@pytest.mark.parametrize("motion, pivot", [("pitch", 0.0), ("pitch", 0.25), ("pitch", 0.5), ("plunge", 0.0)])
def test_low_frequency_matches_hand_expansion(mach, motion, pivot):
    """First order in k of the exact theory (closed form derived by hand) — the O(k) parts
    carry the λ = kM²/β² phase and the (M² − 2) pitch-damping factor."""
    k = 1e-3
    cl, cm = flat_plate_coefficients(mach, k, motion, pivot)
    cl0, cm0 = quasi_steady_coefficients(mach, k, motion, pivot)
    for exact, first in ((cl, cl0), (cm, cm0)):
        assert abs(exact.real - first.real) < 50 * k * k
        assert abs(exact.imag - first.imag) < 50 * k ** 3 + 1e-5 * abs(first.imag)


def test_midchord_pitch_damping_changes_sign_at_sqrt2():
    """2-D supersonic pitch damping about mid-chord ∝ (M² − 2)/(M² − 1): negative below √2
    (Garrick & Rubinow 1946: one-degree-of-freedom pitch flutter)."""
    k = 0.01
    below = flat_plate_coefficients(1.38, k, "pitch", 0.5)[1].imag
    above = flat_plate_coefficients(1.45, k, "pitch", 0.5)[1].imag
    assert below > 0 > above   # Im cm > 0: moment in phase with nose-up rate, energy fed in


@pytest.mark.parametrize("motion", ["plunge", "pitch"])
def test_high_mach_tends_to_piston_theory(motion):
    """M -> inf: ΔCp -> −4 (w_a/U)/M (first-order piston theory, Lighthill 1953), error O(1/M²)."""
    k, x = 0.5, np.array([0.15, 0.6, 0.95])
    w = motion_downwash(k, motion, 0.3)(2 * x)
    errors = []
    for mach in (10.0, 20.0, 40.0):
        ratio = delta_cp(mach, k, x, motion, 0.3) / (-4 * w / mach)
        errors.append(np.max(np.abs(ratio - 1)))
        assert errors[-1] < 2.0 / mach ** 2
    assert errors[0] / errors[2] == pytest.approx(16.0, rel=0.25)


def test_high_frequency_tends_to_acoustic_pressure():
    """k -> inf at fixed M: the plate radiates plane acoustic waves, Δp = 2ρa·w on each side,
    ΔCp -> −4 (w_a/U)/M (piston theory is exact at high frequency, Ashley & Zartarian 1956)."""
    mach, x = 1.3, np.array([0.35, 0.7])
    errors = []
    for k in (12.5, 50.0, 200.0):
        ratio = delta_cp(mach, k, x, "plunge") / (-4 * 2j * k / mach)
        errors.append(np.max(np.abs(ratio - 1)))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.07


def test_quadrature_is_converged():
    for mach, k in ((1.3, 0.2), (1.05, 2.0)):
        base = flat_plate_coefficients(mach, k, "pitch", 0.25)
        fine = flat_plate_coefficients(mach, k, "pitch", 0.25, extra_nodes=80)
        assert np.allclose(base, fine, rtol=1e-11, atol=1e-12)
    # one pressure against adaptive quadrature of the same integral written directly
    mach, k, xb = 1.3, 0.6, 1.7
    beta, lam, kap = kernel_constants(mach, k)
    w = motion_downwash(k, "pitch", 0.4)

    def resp(s):
        return np.exp(-1j * lam * s) * (1j * (k - lam) * special.j0(kap * s) - kap * special.j1(kap * s))
    f = lambda xi: (w(np.array([xi]))[0] * resp(xb - xi))  # noqa: E731
    conv = (integrate.quad(lambda t: f(t).real, 0, xb, epsabs=1e-14)[0]
            + 1j * integrate.quad(lambda t: f(t).imag, 0, xb, epsabs=1e-14)[0])
    direct = -(4 / beta) * (w(np.array([xb]))[0] + conv)
    assert delta_cp_for_downwash(mach, k, np.array([xb]), w)[0] == pytest.approx(direct, rel=1e-12)


@pytest.mark.parametrize("motion", ["plunge", "pitch"])
def test_pressure_equals_bernoulli_of_the_potential(motion):
    """ΔCp = 4 (ik φ + dφ/dx̄) with φ(x̄) = −(1/β) ∫_0^x̄ w K dξ evaluated by adaptive quadrature
    and differentiated numerically (checks the K' / integration-by-parts form used)."""
    mach, k, pivot = 1.4, 0.7, 0.35
    beta = math.sqrt(mach * mach - 1)
    w = motion_downwash(k, motion, pivot)

    def phi(x):
        f = lambda xi: w(np.array([xi]))[0] * kernel(np.array([x - xi]), mach, k)[0]  # noqa: E731
        return -(integrate.quad(lambda t: f(t).real, 0, x, epsabs=1e-14, epsrel=1e-13)[0]
                 + 1j * integrate.quad(lambda t: f(t).imag, 0, x, epsabs=1e-14, epsrel=1e-13)[0]) / beta
    for x in (0.4, 1.3):
        h = 1e-3
        d1 = (phi(x + h) - phi(x - h)) / (2 * h)
        d2 = (phi(x + h / 2) - phi(x - h / 2)) / h
        dphi = (4 * d2 - d1) / 3
        expected = 4 * (1j * k * phi(x) + dphi)
        assert delta_cp(mach, k, x / 2, motion, pivot)[()] == pytest.approx(expected, rel=1e-9)


def test_moment_axis_transfer():
    cl, cm_a = flat_plate_coefficients(1.5, 0.4, "pitch", 0.3, moment_axis=0.0)
    _, cm_b = flat_plate_coefficients(1.5, 0.4, "pitch", 0.3, moment_axis=0.5)
    assert cm_b == pytest.approx(cm_a + 0.5 * cl, rel=1e-12)


@pytest.mark.parametrize("kwargs, field", [({"mach": 1.0}, "mach"), ({"k": -0.1}, "k"),
                                           ({"k": float("inf")}, "k"), ({"motion": "roll"}, "motion")])
def test_airfoil_rejects_bad_input(kwargs, field):
    args = {"mach": 1.5, "k": 0.2, "motion": "pitch", **kwargs}
    with pytest.raises(ValueError, match=field):
        flat_plate_coefficients(**args)


# ---------------------------------------------------------------- rectangular wing in bending


def test_eq35_mode_is_unit_at_tip_and_symmetric():
    assert bending_mode(1.0) == pytest.approx(0.99997, abs=1e-12)   # sum of the eq. 35 coefficients
    assert bending_mode(-0.4) == bending_mode(0.4)
    assert bending_mode(0.0) == 0.0


def test_exact_wing_with_uniform_mode_equals_two_dimensional_plunge():
    """h = 1 everywhere: the 3-D source integral (theta route, cos kernel) must give the
    2-D plunging plate (J0 route): ∫ cos(z cos θ) dθ = pi J0(z)."""
    uniform = lambda eta: np.ones_like(np.asarray(eta, dtype=float))  # noqa: E731
    for x in (0.1, 0.5, 0.9):
        exact = delta_cp_exact(1.3, 0.2, x, 0.1, 8.0, mode=uniform)
        strip = complex(delta_cp_strip(1.3, 0.2, x, 0.1, mode=uniform))
        assert exact == pytest.approx(strip, rel=1e-9)


@pytest.mark.parametrize("coeffs", [(0.3, 0.8, 0.0), (0.2, -0.5, 1.7)])
def test_exact_wing_with_quadratic_mode_matches_closed_form(coeffs):
    """h(y') = h0 + h1 (y'−y) + h2 (y'−y)²: the odd term cancels and
    ∫ sin²θ cos(z cos θ) dθ = pi J1(z)/z (Poisson), so G(s) = ik pi [h0 J0 + h2 (s/β)² J1(κs)/(κs)]."""
    c0, c1, c2 = coeffs
    mode = lambda eta: c0 + c1 * np.asarray(eta) + c2 * np.asarray(eta) ** 2  # noqa: E731
    mach, k, ar, eta = 1.5, 0.4, 6.0, 0.3
    beta = math.sqrt(mach * mach - 1)
    lam, kap = k * mach ** 2 / beta ** 2, k * mach / beta ** 2
    h0, h2 = mode(eta), c2 * (2 / ar) ** 2

    def g(s):
        z = kap * s
        j1_over_z = special.j1(z) / z if z > 0 else 0.5
        return 1j * k * math.pi * (h0 * special.j0(z) + h2 * (s / beta) ** 2 * j1_over_z)
    for x in (0.2, 0.7):
        phi = -(1 / (math.pi * beta)) * integrate.quad(lambda s: np.exp(-1j * lam * s) * g(s), 0, x,
                                                       complex_func=True, epsabs=1e-14)[0]
        expected = 4 * (1j * k * phi - (1 / (math.pi * beta)) * np.exp(-1j * lam * x) * g(x))
        assert delta_cp_exact(mach, k, x, eta, ar, mode=mode) == pytest.approx(expected, rel=1e-9)


def test_strip_theory_is_the_leading_edge_limit_of_the_exact_wing():
    """As x -> 0 the fore-cone shrinks to the local strip: the strip approximation error
    falls off quickly (eq. 35 mode, M = 1.3, k_c = 0.2, AR = 3, eta = 0.5)."""
    err = [abs(delta_cp_exact(1.3, 0.2, x, 0.5, 3.0) / complex(delta_cp_strip(1.3, 0.2, x, 0.5)) - 1)
           for x in (0.2, 0.05, 0.0125)]
    assert err[0] > err[1] > err[2] and err[2] < 2e-3


def test_exact_wing_root_kink_matches_closed_form():
    """h = |eta| at the root station: G(s) = ik (4 s/(β AR)) sin(κs)/(κs)
    (∫_0^{pi/2} sin θ cos(z cos θ) dθ = sin z / z) — checks the |eta| kink handling."""
    mach, k, ar = 1.3, 0.2, 3.0
    beta = math.sqrt(mach * mach - 1)
    lam, kap = k * mach ** 2 / beta ** 2, k * mach / beta ** 2

    def g(s):
        return 1j * k * 4 * s / (beta * ar) * (np.sinc(kap * s / math.pi))
    for x in (0.3, 0.9):
        phi = -(1 / (math.pi * beta)) * integrate.quad(lambda s: np.exp(-1j * lam * s) * g(s), 0, x,
                                                       complex_func=True, epsabs=1e-14)[0]
        expected = 4 * (1j * k * phi - (1 / (math.pi * beta)) * np.exp(-1j * lam * x) * g(x))
        assert delta_cp_exact(mach, k, x, 0.0, ar, mode=np.abs) == pytest.approx(expected, rel=1e-10)


def test_exact_wing_quadrature_is_converged():
    for x, eta in ((0.6, 0.0), (0.8, 0.15), (0.4, 0.5)):
        assert delta_cp_exact(1.3, 0.2, x, eta, 3.0) == pytest.approx(
            delta_cp_exact(1.3, 0.2, x, eta, 3.0, nodes=96), rel=1e-11)


def test_tip_cone_is_refused():
    assert outside_tip_cone(1.3, 0.3, 0.5, 3.0)
    assert not outside_tip_cone(1.3, 0.9, 0.5, 3.0)
    with pytest.raises(ValueError, match="tip Mach cone"):
        delta_cp_exact(1.3, 0.2, 0.9, 0.5, 3.0)
    with pytest.raises(ValueError, match="k_chord"):
        delta_cp_exact(1.3, -0.2, 0.1, 0.1, 3.0)


def test_fig5_table_rows_are_outside_the_tip_cone():
    rows = fig5_table(aspect_ratio=3.0, etas=(0.4,), x_over_c=(0.1, 0.5, 0.95))
    assert [r["x_over_c"] for r in rows] == [0.1, 0.5]
    assert all(-180.0 <= r["phase_deg"] <= 180.0 for r in rows)
