"""Oscillatory BEM (eqs. 9–11, 19, 31) against independent unsteady references.

References: the 2-D oscillating supersonic airfoil (Garrick & Rubinow 1946; in Miles' form
φ(x) = −(U/β)∫₀ˣ (w_a/U)(ξ) J0(a(x−ξ)) e^{−ib(x−ξ)} dξ, a = Mω/(β²U), b = M²ω/(β²U)),
evaluated here by scipy quadrature with scipy's Bessel J0; the steady derivatives (low-k
limit); first-order piston theory Δp = −(4q/M) w_a/U at high Mach (Ashley & Zartarian).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, special

from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
from solver_core.aero.bem.common.forces import row_lifting_pressure
from solver_core.aero.coefficients import oscillatory_coefficients, steady_derivatives
from test_bem_steady import make_wing  # noqa: E402 (test dir is on sys.path)


def _garrick_rubinow_plunge(x, mach, omega_over_u, h):
    """(Φ_upper = φ/U, ΔC_p) at chord positions x (m) of a 2-D plate plunging z = h e^{iωt}."""
    beta = math.sqrt(mach * mach - 1.0)
    a = mach * omega_over_u / beta ** 2
    b = mach * mach * omega_over_u / beta ** 2
    psi = 1j * omega_over_u * h                       # w_a / U on the upper surface

    def g(s):
        return special.j0(a * s) * np.exp(-1j * b * s)

    phi, dcp = [], []
    for xv in np.atleast_1d(x):
        re = integrate.quad(lambda s: g(s).real, 0.0, xv, epsabs=1e-13)[0]
        im = integrate.quad(lambda s: g(s).imag, 0.0, xv, epsabs=1e-13)[0]
        int_g = re + 1j * im
        p = -psi / beta * int_g
        dphidx = -psi / beta * g(xv)
        phi.append(p)
        dcp.append(4.0 * (1j * omega_over_u * p + dphidx))
    return np.array(phi), np.array(dcp)


@pytest.mark.parametrize("mach, k", [(1.3, 0.2), (2.0, 1.0)])
def test_plunging_wing_inboard_equals_two_dimensional_theory(mach, k):
    c, b = 1.0, 0.5
    beta = math.sqrt(mach * mach - 1.0)
    wing = make_wing(c, c, 2.0 * c / beta, n_chord=20, n_span=4)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    n = model.points.shape[0]
    h = 0.01
    phi = model.potential(mach, k, b, np.full(n, h), np.zeros(n))[:, 0]
    mesh = model.mesh
    root = mesh.node_of[0]
    x = mesh.grid_x[0]
    ref_phi, _ = _garrick_rubinow_plunge(x[1:], mach, k / b, h)
    assert np.allclose(phi[root][1:], ref_phi, rtol=0, atol=2e-5 * np.abs(ref_phi).max())
    y, x_mid, dcp = row_lifting_pressure(mesh, phi, k / b)
    _, ref_dcp = _garrick_rubinow_plunge(x_mid[0], mach, k / b, h)
    assert np.max(np.abs(dcp[0] - ref_dcp)) < 1e-2 * np.abs(ref_dcp).max()


def test_low_frequency_limit_equals_steady_derivatives():
    mach = 1.6
    wing = make_wing(1.0, 1.0, 1.2, 15.0, n_chord=8, n_span=8)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    steady = steady_derivatives(model, wing, mach)
    k = 1e-4
    pitch = oscillatory_coefficients(model, wing, mach, k, "pitch", 0.0)
    assert pitch["CL"].real == pytest.approx(steady["CL_alpha"], rel=1e-6)
    assert pitch["CM"].real == pytest.approx(steady["CM_alpha"], rel=1e-6)
    # Plunge h = c_ref is an incidence −i ω h / U = −2ik at low k.
    plunge = oscillatory_coefficients(model, wing, mach, k, "plunge")
    assert plunge["CL"] / (-2j * k) == pytest.approx(steady["CL_alpha"], rel=1e-3)
    for s_osc, s_st in zip(pitch["sections"], steady["sections"]):
        assert s_osc["cl"].real == pytest.approx(s_st["cl_alpha"], rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("k", [0.1, 0.5])
def test_high_mach_approaches_piston_theory(k):
    """2-D sections at M = 5, 8, 12 against Δp = −(4q/M) w_a/U: the gap shrinks like
    M/β − 1 ≈ 1/(2M²), the difference between linear theory and first-order piston theory."""
    c, b = 1.0, 0.5
    gaps = []
    for mach in (5.0, 8.0, 12.0):
        beta = math.sqrt(mach * mach - 1.0)
        wing = make_wing(c, c, 1.5, n_chord=12, n_span=3)
        model = MeanPlaneBemAeroModel(wing, thickness=False)
        res = oscillatory_coefficients(model, wing, mach, k, "pitch", 0.0)
        cl = res["sections"][0]["cl"]
        # Pitch about the LE: w_a/U = −1 − i(k/b)x; c_l = (4/M)(1 + i(k/b)c/2).
        cl_piston = 4.0 / mach * (1.0 + 1j * (k / b) * c / 2.0)
        gap = abs(cl / cl_piston - 1.0)
        assert gap < 1.5 * (mach / beta - 1.0) + 2e-3
        gaps.append(gap)
    assert gaps[0] > gaps[1] > gaps[2]


def test_constant_kernel_option_differs_at_high_k_and_not_at_low_k():
    """The paper's eq. 12 (K1 frozen per element) against the exact kernel: equal at k → 0,
    worse against the 2-D reference at k = 1 on the same mesh."""
    mach, c, b = 1.3, 1.0, 0.5
    beta = math.sqrt(mach * mach - 1.0)
    wing = make_wing(c, c, 2.0 / beta, n_chord=10, n_span=4)
    errs = {}
    for kernel in ("exact", "constant"):
        model = MeanPlaneBemAeroModel(wing, thickness=False, kernel=kernel)
        n = model.points.shape[0]
        phi = model.potential(mach, 1.0, b, np.full(n, 0.01), np.zeros(n))[:, 0]
        root = model.mesh.node_of[0]
        ref, _ = _garrick_rubinow_plunge(model.mesh.grid_x[0][1:], mach, 1.0 / b, 0.01)
        errs[kernel] = np.abs(phi[root][1:] - ref).max() / np.abs(ref).max()
        steady = steady_derivatives(model, wing, mach)["CL_alpha"]
        errs[kernel + "_steady"] = steady
    assert errs["exact_steady"] == pytest.approx(errs["constant_steady"], rel=1e-12)
    assert errs["exact"] < 1e-4
    assert errs["constant"] > 10 * errs["exact"]


def test_fig5_bending_mode_near_leading_edge_equals_local_strip_theory():
    """Paper's Fig. 5 case (rectangular wing, A = 3, eq. 35 bending mode, M = 1.3, k = ωb/U
    = 0.2): at the first chord segment of each station the fore-cone is narrow (β x ≈ 0.04 c),
    so ΔC_p equals the 2-D oscillating-plate value for the local amplitude."""
    mach, k, c, b = 1.3, 0.2, 1.0, 0.5
    wing = make_wing(c, c, 1.5 * c, n_chord=20, n_span=10)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    eta = model.points[:, 1] / 1.5
    coeffs = (0.18043, 1.70255, -1.13688, 0.25387)
    z = b * sum(a * eta ** (p + 1) for p, a in enumerate(coeffs))
    phi = model.potential(mach, k, b, z, np.zeros_like(z))[:, 0]
    ys, x_mid, dcp = row_lifting_pressure(model.mesh, phi, k / b)
    for j in (2, 5, 8):                                   # η = 0.2, 0.5, 0.8
        h = b * sum(a * (ys[j] / 1.5) ** (p + 1) for p, a in enumerate(coeffs))
        _, ref = _garrick_rubinow_plunge(x_mid[j][:1], mach, k / b, h)
        assert abs(dcp[j][0] / ref[0] - 1.0) < 2e-2
