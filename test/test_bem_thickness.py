"""Thickness: wave drag of the linear source solution and the eq. 23 pressure factor.

References from outside the code: the 2-D double wedge C_d = 4(t/c)²/β (Ackeret); the wave
drag of the double-wedge delta wing of the paper's Fig. 4 (45° sweep, M = √2) from a
separate direct evaluation of the linear-theory source integral written here (thickness
sources σ = dz_t/dx constant on the two facets of each half wing, no solve, nested adaptive
quadrature, C_p by finite differences); the eq. 23 bracket against Van Dyke's second-order
piston coefficients of the piston module (written separately, METHOD.md §4).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
from solver_core.aero.coefficients import steady_derivatives
from solver_core.aero.piston import piston_coefficients
from solver_core.aero.thickness import (MIN_NORMAL_MACH, ThicknessInputError,
                                        thickness_coefficient, thickness_factor)
from test_bem_steady import make_wing  # noqa: E402 (test dir is on sys.path)


@pytest.mark.parametrize("mach, tau, ridge", [(math.sqrt(2.0), 0.04, 0.5), (2.5, 0.03, 0.3)])
def test_two_dimensional_double_wedge_drag(mach, tau, ridge):
    beta = math.sqrt(mach * mach - 1.0)
    wing = make_wing(1.0, 1.0, 2.0, tau=tau, ridge=ridge, n_chord=10, n_span=4)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    phi = model.thickness_potential(mach)
    mesh = model.mesh
    row = mesh.node_of[0]                       # the root station: outside the tip Mach cone
    x = mesh.grid_x[0]
    x_mid = 0.5 * (x[1:] + x[:-1])
    cp = -2.0 * np.diff(phi[row]) / np.diff(x)
    g = wing.half_thickness_slope_x(x_mid, 0.0 * x_mid)
    cd = 2.0 * np.sum(cp * g * np.diff(x))
    # Ackeret: C_d = (2/β) ∮ slope² = 4 τ² / β · (1/(4ξ_m(1 − ξ_m)))·... for the general ridge:
    exact = (2.0 / beta) * 2.0 * ((tau / (2 * ridge)) ** 2 * ridge
                                  + (tau / (2 * (1 - ridge))) ** 2 * (1 - ridge))
    if ridge == 0.5:
        assert exact == pytest.approx(4 * tau ** 2 / beta)
    assert cd == pytest.approx(exact, rel=1e-2)


# --- independent evaluation of the delta wing's thickness wave drag ------------------------
def _facets(ridge):
    """The two facets of the half delta (root chord 1, 45° LE, unswept TE), slopes per τ."""
    # Ridge line from (ridge, 0) to the tip (1, 1); LE x = y; TE x = 1.
    front = [(0.0, 0.0), (ridge, 0.0), (1.0, 1.0)]
    rear = [(ridge, 0.0), (1.0, 0.0), (1.0, 1.0)]
    return [(front, 0.5 / ridge), (rear, -0.5 / (1.0 - ridge))]


def _theta_measure(poly, xs, ys, u):
    """Measure of θ with (xs − u, ys + u sin θ) inside the convex polygon (β = 1)."""
    x = xs - u
    cuts = []
    for (xa, ya), (xb, yb) in zip(poly, poly[1:] + poly[:1]):
        if xa != xb and min(xa, xb) <= x <= max(xa, xb):
            cuts.append(ya + (x - xa) / (xb - xa) * (yb - ya))
        elif xa == xb == x:
            cuts += [ya, yb]
    if len(cuts) < 2:
        return 0.0
    lo, hi = max(min(cuts), ys - u), min(max(cuts), ys + u)
    if hi <= lo:
        return 0.0
    return math.asin(min(1.0, (hi - ys) / u)) - math.asin(max(-1.0, (lo - ys) / u))


def _source_potential(xs, ys, ridge):
    """Φ_s = −(1/π) Σ σ ∫∫ dX dY / R' over both half wings (β = 1), σ per unit τ."""
    total = 0.0
    for poly, sigma in _facets(ridge):
        for image in (1.0, -1.0):
            p = [(x, image * y) for x, y in poly]
            kinks = {xs - x for x, _ in p}
            for (xa, ya), (xb, yb) in zip(p, p[1:] + p[:1]):
                for sign in (1.0, -1.0):       # the cone X* − X = ±(Y − Y*) meets the edge
                    den = (xb - xa) + sign * (yb - ya)
                    if den != 0.0:
                        r = (xs - xa - sign * (ya - ys)) / den
                        if 0.0 < r < 1.0:
                            kinks.add(xs - (xa + r * (xb - xa)))
            pts = sorted(k for k in kinks if k > 0.0)
            if not pts:
                continue
            total += sigma * integrate.quad(lambda u: _theta_measure(p, xs, ys, u), 0.0, pts[-1],
                                            points=pts[:-1] or None, limit=200,
                                            epsabs=1e-11, epsrel=1e-9)[0]
    return -total / math.pi


def _delta_drag_independent(ridge):
    """C_D / τ² of the double-wedge delta (half-wing area ½), both surfaces.

    D/q = 2 ∫ C_p σ dA with C_p = −2 ∂Φ/∂x and σ constant on each facet, so the x-integral is
    exact: D/q = −4 Σ_facets σ ∫ [Φ(aft edge) − Φ(fore edge)] dy, with Φ = 0 on the (sonic)
    leading edge. Φ is continuous, so this 1-D integral converges fast (no derivatives).
    """
    (_, s_f), (_, s_r) = _facets(ridge)

    def integrand(y):
        phi_ridge = _source_potential(ridge + (1.0 - ridge) * y, y, ridge)
        phi_te = _source_potential(1.0, y, ridge)
        return s_f * phi_ridge + s_r * (phi_te - phi_ridge)

    value = integrate.quad(integrand, 0.0, 1.0, points=[1.0 - ridge], limit=200,
                           epsabs=1e-7, epsrel=1e-6)[0]
    return -4.0 * value / 0.5


@pytest.mark.slow
def test_delta_wing_thickness_drag_fig4_against_direct_source_integral():
    """Fig. 4 wing (45° delta, double wedge, ridge at half chord, M = √2: a sonic LE)."""
    mach, tau, ridge = math.sqrt(2.0), 0.03, 0.5
    reference = _delta_drag_independent(ridge) * tau ** 2
    # The sources are constant on each facet and the facets are unions of elements, so the
    # only mesh dependence left is quadrature: tight agreement on coarse and fine meshes
    # (the paper used 250 elements).
    for n in (8, 16):
        wing = make_wing(1.0, 0.0, 1.0, 45.0, tau=tau, ridge=ridge, n_chord=n, n_span=n)
        cd = steady_derivatives(MeanPlaneBemAeroModel(wing, thickness=False), wing, mach)["CD_thickness"]
        assert cd == pytest.approx(reference, rel=1e-3)


# --- eq. 23 factor ---------------------------------------------------------------------------
@pytest.mark.parametrize("mach", [1.3, 2.0, 3.0])
def test_thickness_factor_equals_van_dyke_piston_ratio(mach):
    c1, c2, _ = piston_coefficients(mach, van_dyke=True)
    g = np.array([-0.05, 0.0, 0.02, 0.08])
    assert np.allclose(thickness_factor(mach, g), (c1 + 2 * c2 * mach * g) / c1, rtol=1e-12)


def test_thickness_factor_uses_normal_mach_and_refuses_subsonic_edges():
    sweep = math.radians(45.0)
    assert thickness_coefficient(3.0, sweep=sweep) == pytest.approx(
        thickness_coefficient(3.0 * math.cos(sweep)))
    with pytest.raises(ThicknessInputError, match="0.919"):
        thickness_coefficient(1.3, sweep=sweep)
    with pytest.raises(ThicknessInputError, match=str(MIN_NORMAL_MACH)):
        thickness_coefficient(1.02)


def test_thickness_factor_moves_centre_of_pressure_forward():
    """2-D double wedge: F = 1 ± Kτ/(2·½) on the facets; c_l unchanged, c_m(LE) = −(2/β)(1 + Kτ/2)
    ... computed here in closed form from the uniform Ackeret loading 4/β times F."""
    mach, tau = 2.0, 0.04
    beta = math.sqrt(3.0)
    coef = thickness_coefficient(mach)
    g = tau / 2 / 0.5
    cl_exact = 4 / beta * 0.5 * ((1 + coef * g) + (1 - coef * g))
    cm_exact = -4 / beta * ((1 + coef * g) * 0.125 + (1 - coef * g) * 0.375)
    wing = make_wing(1.0, 1.0, 2.0, tau=tau, n_chord=8, n_span=4)
    res = steady_derivatives(MeanPlaneBemAeroModel(wing, thickness=True), wing, mach)
    root = res["sections"][0]
    assert root["cl_alpha"] == pytest.approx(cl_exact, rel=5e-3)
    assert root["cm_alpha"] == pytest.approx(cm_exact, rel=5e-3)
