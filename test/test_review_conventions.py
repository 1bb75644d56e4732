"""Independent review of the aeroelastic chain's conventions (docs/REVIEW_CONVENTIONS.md).

Every reference value here is derived in the test's docstring or computed by code written
here, separately from solver_core: the piston polynomial itself, the Prandtl–Meyer isentropic
compression, closed-form integrals of rigid motions, the exact state-space eigenvalues of a
quasi-steady typical section, and a hand-written OUTPUT4 reader and p-k for HA145B in the
deck's own lbf-in-s units. Conventions pinned (docs/NOTATION.md): w up, e^{iωt},
w_a = U ∂w/∂x + iωw, Δp = p_lower − p_upper (up), f = q·Q·ξ, Q[i, j] = ∫Δp_j w_i dA / q,
k = ω b / V with b = c_ref / 2, p-k damping g = 2 Re s / Im s (< 0 stable).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from reference_data import HA145B_OP4, require
from scipy.optimize import brentq

from solver_core.aero.piston import (PistonAeroModel, piston_coefficients, pressure_bracket,
                                     structured_quads)
from solver_core.aero.thickness import thickness_coefficient
from solver_core.coupling.generalized_forces import generalized_forces
from solver_core.coupling.shape_transfer import ModesAtPoints
from solver_core.flutter import find_flutter, modal_damping_at
from solver_core.tables import QTable

GAMMA = 1.4
HA145B = HA145B_OP4


# --- piston theory ------------------------------------------------------------------------

def _piston_pressure(eps, c1, c2, c3, rho, a):
    """p − p∞ = ρa²(C1ε + C2ε² + C3ε³) (Ashley & Zartarian), ε = v_n/a."""
    return rho * a * a * (c1 * eps + c2 * eps**2 + c3 * eps**3)


@pytest.mark.parametrize("mach", [1.8, 3.0, 5.0])
@pytest.mark.parametrize("g, alpha", [(0.0, 0.0), (0.04, 0.0), (-0.03, 0.02), (0.05, -0.01)])
@pytest.mark.parametrize("van_dyke", [False, True])
def test_piston_bracket_is_the_derivative_of_the_piston_polynomial(mach, g, alpha, van_dyke):
    """B of Δp = −(4q/M)·B·w_a/U against a central difference of the nonlinear polynomial.

    Derivation (independent of piston.py): upper surface z_u = z_t + w − αx, lower
    z_l = −z_t + w − αx, slope of z_t = g. The normal velocity into the fluid is
    (∂t + U∂x) z_u = U(g − α) + w_a on the upper surface and −(∂t + U∂x) z_l = U(g + α) − w_a
    on the lower one. Δp(w_a) = p(ε_l) − p(ε_u); B = −(M/(4q))·U·dΔp/dw_a at w_a = 0,
    by central differences made exact for a cubic by one Richardson step.
    With C3 = 0 the derivative is the order-1 bracket C1 + 2C2Mg (the α terms cancel).
    """
    rho, a = 0.7, 320.0
    U = mach * a
    q = 0.5 * rho * U * U
    c1, c2, c3 = (1.0, (GAMMA + 1) / 4, (GAMMA + 1) / 12)
    if van_dyke:
        beta2 = mach * mach - 1
        c1, c2 = mach / math.sqrt(beta2), (mach**4 * (GAMMA + 1) - 4 * beta2) / (4 * beta2**2)

    def delta_p(w_a, cubic):
        e_u = (U * (g - alpha) + w_a) / a
        e_l = (U * (g + alpha) - w_a) / a
        k3 = c3 if cubic else 0.0
        return _piston_pressure(e_l, c1, c2, k3, rho, a) - _piston_pressure(e_u, c1, c2, k3, rho, a)

    h = 1e-3 * U
    for order, cubic in ((1, False), (3, True)):
        d1, d2 = ((delta_p(t, cubic) - delta_p(-t, cubic)) / (2 * t) for t in (h, 2 * h))
        # Δp is a cubic in w_a: the Richardson combination removes the h² error exactly
        reference = -(mach / (4 * q)) * U * (4 * d1 - d2) / 3
        got = pressure_bracket(mach, np.array([g]), order=order, van_dyke=van_dyke,
                               incidence=alpha if order == 3 else 0.0)[0]
        assert got == pytest.approx(reference, rel=1e-9, abs=1e-12)


def _prandtl_meyer(m):
    gp, gm = GAMMA + 1, GAMMA - 1
    return (math.sqrt(gp / gm) * math.atan(math.sqrt(gm / gp * (m * m - 1)))
            - math.atan(math.sqrt(m * m - 1)))


def _isentropic_cp(mach, theta):
    """Exact Cp of a surface turned by θ into a uniform stream (Prandtl–Meyer; to second
    order in θ a shock gives the same, Busemann)."""
    nu = _prandtl_meyer(mach) - theta
    m2 = brentq(lambda m: _prandtl_meyer(m) - nu, 1.0 + 1e-12, 50.0, xtol=1e-15, rtol=1e-15)
    ratio = ((1 + 0.5 * (GAMMA - 1) * mach**2) / (1 + 0.5 * (GAMMA - 1) * m2**2)) ** (GAMMA / (GAMMA - 1))
    return (ratio - 1) * 2 / (GAMMA * mach * mach)


def _second_order_coefficients(mach):
    """(K1, K2) of Cp = K1 θ + K2 θ² + O(θ³) from the exact isentropic Cp."""
    def diffs(t):
        cp_p, cp_0, cp_m = (_isentropic_cp(mach, th) for th in (t, 0.0, -t))
        return (cp_p - cp_m) / (2 * t), (cp_p - 2 * cp_0 + cp_m) / (2 * t * t)
    (a1, a2), (b1, b2) = diffs(1e-3), diffs(2e-3)
    return (4 * a1 - b1) / 3, (4 * a2 - b2) / 3


@pytest.mark.parametrize("mach", [1.3, 2.0, 3.0])
def test_van_dyke_coefficients_and_eq23_factor_from_prandtl_meyer(mach):
    """Second-order supersonic pressure Cp = K1 θ + K2 θ² from the exact isentropic turn.

    K1, K2 by central differences of the exact Prandtl–Meyer Cp (θ = ±1e-3, ±2e-3, one
    Richardson step). Then:
    piston form p − p∞ = ρa²(C1 Mθ + C2 M²θ²) gives Cp = 2C1θ/M + 2C2θ², so the Van Dyke
    C1 = M K1/2 and C2 = K2/2; and the eq. 20–23 factor is (dCp/dθ at θ = g)/K1 =
    1 + (2K2/K1)·g, so its coefficient is 2K2/K1. Busemann's closed form K1 = 2/β,
    K2 = ((γ+1)M⁴ − 4β²)/(2β⁴) is not used here: the numbers come from gas dynamics.
    """
    k1, k2 = _second_order_coefficients(mach)
    c1, c2, c3 = piston_coefficients(mach, van_dyke=True)
    assert c1 == pytest.approx(mach * k1 / 2, rel=1e-7)
    assert c2 == pytest.approx(k2 / 2, rel=1e-5)
    assert c3 == pytest.approx((GAMMA + 1) / 12)
    assert thickness_coefficient(mach) == pytest.approx(2 * k2 / k1, rel=1e-5)
    # a positive slope (ahead of the maximum thickness) raises the lifting pressure there:
    # the centre of pressure moves forward, which is why thickness lowers V_f (paper §3.2)
    assert thickness_coefficient(mach) > 0


def test_eq23_factor_uses_the_normal_mach_number():
    """Paper after eq. 23: swept wings take the factor at M_n = M cos Λ. Reference: the
    Prandtl–Meyer coefficient 2K2/K1 of the previous test evaluated at M_n. (The slope that
    multiplies it stays the streamwise one in solver_core; see REVIEW_CONVENTIONS.md §B3.)"""
    mach, sweep = 2.4, math.radians(35.0)
    k1, k2 = _second_order_coefficients(mach * math.cos(sweep))
    ref = 2 * k2 / k1
    assert thickness_coefficient(mach, sweep=sweep) == pytest.approx(ref, rel=1e-5)


# --- rigid motions through the coupling -----------------------------------------------------

CHORD, SPAN, PIVOT = 0.6, 0.45, 0.25       # m; pitch axis at x = PIVOT


def _plate_grid(n_chord=6, n_span=5):
    x, y = np.meshgrid(np.linspace(0, CHORD, n_chord + 1), np.linspace(0, SPAN, n_span + 1),
                       indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()]), structured_quads(n_chord, n_span)


def _rigid_modes(points):
    """Heave h (w = 1) and nose-up pitch θ about x = PIVOT (w = −(x − PIVOT), ∂w/∂x = −1)."""
    x = points[:, 0]
    return ModesAtPoints(np.column_stack([np.ones_like(x), -(x - PIVOT)]),
                         np.column_stack([np.zeros_like(x), -np.ones_like(x)]))


@pytest.mark.parametrize("mach, k", [(2.0, 0.0), (3.0, 0.4)])
def test_rigid_plate_piston_Q_closed_form_and_signs(mach, k):
    """First-order piston theory on a flat rectangular plate c × s, rigid heave and pitch.

    Δp/q = −(4/M)(∂w/∂x + i(k/b)w), b = c/2, Q[i, j] = ∫Δp_j w_i dA / q. Integrals of
    polynomials of degree ≤ 2 in x over the plate (bilinear elements reproduce the linear
    w exactly; the 3-point Gauss rule integrates the products exactly):
      Q[h, θ] = (4/M)·S                       lift up for nose-up pitch
      Q[θ, θ] = −(4/M)·s·∫(x − e)dx           nose-down moment (centre of pressure aft of e)
      Q[h, h] = −i(k/b)(4/M)·S                heave damping
      Q[θ, h] = +i(k/b)(4/M)·s·∫(x − e)dx
      Q[θ, θ] += −i(k/b)(4/M)·s·∫(x − e)²dx
      Q[h, θ] += +i(k/b)(4/M)·s·∫(x − e)dx
    """
    pts, quads = _plate_grid()
    model = PistonAeroModel(node_xy=pts, quads=quads, thickness=False, order=1)
    b = CHORD / 2
    Q = generalized_forces(model, _rigid_modes(pts), mach, k, b)
    S = CHORD * SPAN
    i1 = SPAN * (CHORD**2 / 2 - PIVOT * CHORD)
    i2 = SPAN * ((CHORD - PIVOT) ** 3 + PIVOT**3) / 3
    kb = k / b
    ref = (4 / mach) * np.array([[-1j * kb * S, S + 1j * kb * i1],
                                 [1j * kb * i1, -i1 - 1j * kb * i2]])
    np.testing.assert_allclose(Q, ref, rtol=1e-12, atol=1e-14)


@pytest.fixture(scope="module")
def bem_rect():
    from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
    from solver_core.wing import load_wing_dict
    wing = load_wing_dict({
        "name": "review_plate", "units": {"length": "m", "stress": "Pa", "density": "kg/m^3"},
        "planform": {"root_chord": CHORD, "tip_chord": CHORD, "semispan": SPAN,
                     "leading_edge_sweep_deg": 0.0},
        "thickness": {"kind": "plate", "max_thickness": 0.002},
        "material": {"youngs_modulus": 7.0e10, "poisson_ratio": 0.3, "density": 2700.0},
        "structural_mesh": {"n_chord": 4, "n_span": 4},
        "aero_mesh": {"n_chord": 10, "n_span": 8},
    })
    return MeanPlaneBemAeroModel(wing, thickness=False, n_chord=10, n_span=8)


def test_bem_rigid_motions_sign_and_reduced_frequency_convention(bem_rect):
    """BEM rigid heave and pitch: signs, steady lift and the k = ω b/V, b = c/2 convention.

    Steady lift: rectangular wing, supersonic edges, linear theory
    C_Lα = (4/β)(1 − 1/(2βA)) with A = 2s/c the full-span aspect ratio (βA ≥ 1), so
    Q[h, θ](k = 0) = C_Lα·S (nose-up pitch lifts). Convention: for any linear model, heave
    w = 1 has w_a/U = i k/b uniform on the wing, the same downwash as a pitch of −i k/b
    radians at small k, so Im Q[h, h] → −(k/b)·Q[h, θ](0) as k → 0. A wrong b (c instead
    of c/2) or a wrong sign of iω would show as a factor 2 or a sign here.
    """
    mach, b = 2.0, CHORD / 2
    beta = math.sqrt(mach * mach - 1)
    modes = _rigid_modes(bem_rect.points)
    q0 = generalized_forces(bem_rect, modes, mach, 0.0, b)
    aspect = 2 * SPAN / CHORD
    cla = 4 / beta * (1 - 1 / (2 * beta * aspect))
    assert q0[0, 1].real == pytest.approx(cla * CHORD * SPAN, rel=0.03)
    assert q0[1, 1].real < 0                       # nose-down moment about the 0.42c axis
    k = 0.02
    qk = generalized_forces(bem_rect, modes, mach, k, b)
    assert qk[0, 0].imag == pytest.approx(-(k / b) * q0[0, 1].real, rel=5e-3)
    assert qk[0, 0].imag < 0                       # heave is damped


# --- p-k and K on an exactly solvable section -----------------------------------------------

def _section(mach, e=0.32):
    """Pitch-plunge section of chord c, pivot e (m), heave h and nose-up pitch θ, first-order
    piston theory per unit span: Q0, Q1 with Q(k) = Q0 + ik Q1 (closed forms of the rigid
    plate test above with s = 1), mass and stiffness (kg, kg·m², N/m, N·m)."""
    c, xcg, m, r2 = 0.8, e + 0.06, 22.0, 0.05
    b = c / 2
    i1 = c * c / 2 - e * c
    i2 = ((c - e) ** 3 + e**3) / 3
    Q0 = (4 / mach) * np.array([[0.0, c], [0.0, -i1]])
    Q1 = (4 / (mach * b)) * np.array([[-c, i1], [i1, -i2]])
    s_th = -m * (xcg - e)
    i_th = m * (r2 + (xcg - e) ** 2)
    M = np.array([[m, s_th], [s_th, i_th]])
    K = np.diag([m * (2 * np.pi * 6.0) ** 2, i_th * (2 * np.pi * 11.0) ** 2])
    return b, M, K, Q0, Q1


def _state_space_roots(M, B, K, Q0, Q1, rho, b, V):
    """Exact roots s of [M s² + (B − q(b/V)Q1) s + K − qQ0] ξ = 0: first-order piston theory
    is quasi-steady, f = q(Q0 + (s b/V) Q1) ξ for any complex s (ik = s b/V)."""
    q = 0.5 * rho * V * V
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-Minv @ (K - q * Q0), -Minv @ (B - q * (b / V) * Q1)]])
    lam = np.linalg.eigvals(A)
    return np.sort_complex(lam[lam.imag > 0])


def _section_table(mach, B, e=0.32):
    b, M, K, Q0, Q1 = _section(mach, e)
    ks = np.linspace(0.0, 3.0, 13)
    Q = np.array([[Q0 + 1j * k * Q1 for k in ks]])
    fn = np.sqrt(np.linalg.eigvalsh(np.linalg.solve(np.linalg.cholesky(M), np.linalg.solve(
        np.linalg.cholesky(M), K).T))) / (2 * np.pi)
    return QTable(np.array([mach]), ks, Q, M, K, B, b, np.sort(fn), "piston", False)


@pytest.mark.parametrize("B_scale", [0.0, 1.0])
def test_pk_roots_equal_the_exact_state_space_roots(B_scale):
    """For quasi-steady aerodynamics the p-k equation of pk.py,
    [M s² + (B − (ρbV/2)Q^I/k) s + K − qQ^R] ξ = 0 with Q^I/k = Q1, Q^R = Q0, is exact for
    every s, so its roots must be the state-space eigenvalues, and its damping
    g = 2 Re s / Im s (< 0 damped). Viscous B = diag(20 N·s/m, 0.4 N·m·s) when scaled in."""
    mach, rho = 3.0, 0.5
    B = B_scale * np.diag([20.0, 0.4])
    table = _section_table(mach, B)
    b, M, K, Q0, Q1 = _section(mach)
    for V in (80.0, 200.0, 320.0):
        exact = _state_space_roots(M, B, K, Q0, Q1, rho, b, V)
        state = modal_damping_at(table, mach, rho, V)
        got = np.sort_complex(state.s)
        np.testing.assert_allclose(got, exact, rtol=1e-6)
        np.testing.assert_allclose(np.sort(state.damping), np.sort(2 * exact.real / exact.imag),
                                   rtol=1e-5, atol=1e-9)


def _exact_flutter(mach, rho, B):
    """Lowest V where the largest Re s of the exact roots crosses zero from below (fine
    scan, then brentq): (V_f m/s, f_f Hz)."""
    b, M, K, Q0, Q1 = _section(mach)
    growth = lambda V: _state_space_roots(M, B, K, Q0, Q1, rho, b, V).real.max()  # noqa: E731
    Vs = np.linspace(5.0, 1500.0, 400)
    gr = np.array([growth(v) for v in Vs])
    i = int(np.flatnonzero((gr[:-1] < 0) & (gr[1:] >= 0))[0])
    v_f = brentq(growth, Vs[i], Vs[i + 1], xtol=1e-12, rtol=1e-14)
    roots = _state_space_roots(M, B, K, Q0, Q1, rho, b, v_f)
    return v_f, roots[np.argmax(roots.real)].imag / (2 * np.pi)


@pytest.mark.parametrize("mach, rho", [(3.0, 0.5), (2.0, 0.25)])
def test_flutter_speed_pk_and_k_against_exact_roots(mach, rho):
    """p-k and K (g_s = 0, B = 0: both exact at the neutral point) against the exact
    state-space neutral point; p-k also with viscous modal damping B (the K method of
    kmethod.py does not take B, REVIEW_CONVENTIONS.md §A3)."""
    zero = np.zeros((2, 2))
    v_ref, f_ref = _exact_flutter(mach, rho, zero)
    table = _section_table(mach, zero)
    for method in ("pk", "k"):
        res = find_flutter(table, mach, rho, method=method, speed_range=(20.0, 1200.0))
        assert res.flutter_speed == pytest.approx(v_ref, rel=1e-6), method
        assert res.flutter_frequency == pytest.approx(f_ref, rel=1e-6), method
        assert res.reduced_frequency == pytest.approx(2 * np.pi * f_ref * _section(mach)[0] / v_ref,
                                                      rel=1e-6)
    B = np.diag([20.0, 0.4])
    v_b, f_b = _exact_flutter(mach, rho, B)
    res = find_flutter(_section_table(mach, B), mach, rho, speed_range=(20.0, 1200.0))
    assert res.flutter_speed == pytest.approx(v_b, rel=1e-6)
    assert res.flutter_frequency == pytest.approx(f_b, rel=1e-6)
    assert v_b > v_ref


@pytest.mark.parametrize("g_s", [0.03, 0.1])
def test_structural_damping_is_hysteretic_at_the_neutral_point(g_s):
    """With structural damping g_s (= 2ζ, NOTATION.md) the neutral point of both p-k and K
    solves det[(1 + i g_s)K − ω²M − qQ0 − iω(ρVb/2)Q1] = 0 (harmonic motion, force
    q(Q0 + ikQ1)ξ, kω b/V·q = ωρVb/2). Reference: that complex determinant solved here for
    the two reals (V, ω) by Newton (scipy fsolve) from the exact g_s = 0 neutral point."""
    from scipy.optimize import fsolve
    mach, rho = 3.0, 0.5
    b, M, K, Q0, Q1 = _section(mach)
    v0, f0 = _exact_flutter(mach, rho, np.zeros((2, 2)))

    def residual(x):
        V, om = x[0] * v0, x[1] * 2 * np.pi * f0
        d = np.linalg.det((1 + 1j * g_s) * K - om**2 * M - 0.5 * rho * V * V * Q0
                          - 1j * om * (rho * V * b / 2) * Q1) / np.linalg.det(K)
        return [d.real, d.imag]
    x, info, ok, _ = fsolve(residual, [1.0, 1.0], full_output=True, xtol=1e-13)
    assert ok == 1
    v_ref, f_ref = x[0] * v0, x[1] * f0
    table = _section_table(mach, np.zeros((2, 2)))
    for method in ("pk", "k"):
        res = find_flutter(table, mach, rho, method=method, structural_damping=g_s,
                           speed_range=(20.0, 1200.0))
        assert res.flutter_speed == pytest.approx(v_ref, rel=1e-6), method
        assert res.flutter_frequency == pytest.approx(f_ref, rel=1e-6), method
    assert v_ref > v0                              # damping raises the flutter speed


def test_divergence_speed_of_a_section_pivoted_behind_the_centre_of_pressure():
    """Pivot e = 0.6 c, behind the piston-theory centre of pressure (mid-chord). With
    Q0 = (4/M)[[0, c], [0, −I1]] upper triangular and K diagonal,
    det(K − qQ0) = K_hh (K_θθ + q(4/M)I1), I1 = c²/2 − e c < 0, so the one divergence
    pressure is q_d = −K_θθ M/(4 I1) and V_d = √(2 q_d/ρ) (a real root at s = 0)."""
    mach, rho, c = 3.0, 0.5, 0.8
    e = 0.6 * c
    b, M, K, Q0, Q1 = _section(mach, e)
    i1 = c * c / 2 - e * c
    v_d = math.sqrt(2 * (-K[1, 1] * mach / (4 * i1)) / rho)
    res = find_flutter(_section_table(mach, np.zeros((2, 2)), e), mach, rho,
                       speed_range=(20.0, 3.0 * v_d))
    assert res.divergence_speed == pytest.approx(v_d, rel=1e-9)
    # pivot ahead of the centre of pressure: no divergence at any speed
    fwd = find_flutter(_section_table(mach, np.zeros((2, 2))), mach, rho, speed_range=(20.0, 5000.0))
    assert fwd.divergence_speed is None


# --- HA145B: own OUTPUT4 reader and own p-k in lbf-in-s ------------------------------------

def _read_op4_ascii(path):
    """Minimal reader of ASCII OUTPUT4 (1P,5E16.9): header ncol nrow form type name; then
    records 'icol irow nw' + nw values (complex: re, im pairs); icol > ncol ends a matrix.
    Stored column-major, matrix[irow−1 : …, icol−1]."""
    lines = Path(path).read_text().splitlines()
    out, i = {}, 0
    while i < len(lines):
        head = lines[i]
        ncol, nrow, _form, typ = (int(head[8 * j:8 * j + 8]) for j in range(4))
        name = head[32:40].strip()
        i += 1
        cplx = typ in (3, 4)
        A = np.zeros((nrow, ncol), complex if cplx else float)
        while True:
            col, row, nw = (int(v) for v in lines[i].split())
            i += 1
            vals = []
            while len(vals) < nw:
                line = lines[i]
                vals += [float(line[j:j + 16]) for j in range(0, len(line), 16) if line[j:j + 16].strip()]
                i += 1
            if col > ncol:
                break
            v = np.array(vals)
            if cplx:
                v = v[0::2] + 1j * v[1::2]
            A[row - 1:row - 1 + v.size, col - 1] = v
        out[name] = A
    return out


#: HA145B deck data (README of the benchmark): MKAERO1 k list, REFC (in), density (lbf·s²/in⁴)
HA_K = np.array([1e-6, 1e-3, 0.05, 0.1, 0.2, 0.5, 1.0])
HA_REFC, HA_RHO = 131.232, 1.1468e-7
IN, LBF = 0.0254, 4.4482216152605


def _ha145b_own_pk():
    """Flutter of HA145B in the deck's units, by a p-k written here: Nastran's form
    [M p² + (B − ρc̄V Q^I/(4k)) p + K − qQ^R] u = 0, Q linear in k (Q^R and Q^I/k), roots
    iterated from the in-vacuo frequencies to |Δk| < 1e-9, sweep of V (in/s) until a
    root's g = 2 Re p/Im p turns ≥ 0, bisection. Returns (V_f in/s, f_f Hz, V_div in/s)."""
    m = _read_op4_ascii(HA145B)
    K, M, QL = m["KHH"], m["MHH"], m["QHHL"]
    n = K.shape[0]
    Q = np.stack([QL[:, j * n:(j + 1) * n] for j in range(HA_K.size)])
    b = HA_REFC / 2
    qr, qik = Q.real, Q.imag / HA_K[:, None, None]
    om0 = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    Minv = np.linalg.inv(M)

    def interp(table, k):
        j = int(np.clip(np.searchsorted(HA_K, k) - 1, 0, HA_K.size - 2))
        t = (k - HA_K[j]) / (HA_K[j + 1] - HA_K[j])
        return (1 - t) * table[j] + t * table[j + 1]

    def roots(V):
        q = 0.5 * HA_RHO * V * V
        s_all = []
        for r in range(n):
            s = 1j * om0[r]
            k = b * om0[r] / V
            if k > HA_K[-1]:
                s_all.append(np.nan)      # outside the table: not evaluated
                continue
            for _ in range(100):
                A = np.block([[np.zeros((n, n)), np.eye(n)],
                              [-Minv @ (K - q * interp(qr, k)),
                               Minv @ (0.5 * HA_RHO * b * V * interp(qik, k))]])
                lam = np.linalg.eigvals(A)
                lam = lam[lam.imag > 0]
                s = lam[np.argmin(np.abs(lam - s))]
                k_new = b * s.imag / V
                if abs(k_new - k) < 1e-9:
                    break
                k = min(max(k_new, HA_K[0]), HA_K[-1])
            s_all.append(s)
        s = np.array(s_all, complex)
        return 2 * s.real / s.imag, s.imag / (2 * np.pi)

    Vs = np.linspace(6000.0, 16000.0, 21)
    prev = roots(Vs[0])[0]
    for lo, hi in zip(Vs[:-1], Vs[1:]):
        g = roots(hi)[0]
        hit = np.flatnonzero((prev < 0) & (g >= 0))
        if hit.size:
            r = int(hit[0])
            v = brentq(lambda v: roots(v)[0][r], lo, hi, xtol=1e-6)
            v_f, f_f = v, roots(v)[1][r]
            break
        prev = g
    mu = np.linalg.eigvals(np.linalg.solve(K, Q[0].real))
    mu = mu[(np.abs(mu.imag) < 1e-6 * np.abs(mu)) & (mu.real > 0)].real
    v_div = np.sqrt(2 / (HA_RHO * mu.max()))
    return v_f, f_f, v_div


@pytest.fixture(scope="module")
def ha145b():
    require(HA145B)
    from solver_core.tables.nastran_op4 import import_op4
    table = import_op4(HA145B, reduced_frequencies=HA_K, mach=(0.0,), reference_chord=HA_REFC)
    return table, _ha145b_own_pk()


def test_ha145b_import_units_and_flutter_speed(ha145b):
    """V_f, f_f and V_div of the imported (SI) table against the p-k in lbf-in-s units:
    1 in/s = 0.0254 m/s; density 1.1468e-7 lbf·s²/in⁴ × 4.44822/0.0254⁴ = 1.22557 kg/m³.
    (Own figures: V_f = 12709.5 in/s = 322.82 m/s at 3.0865 Hz, root 1; V_div = 502.1 m/s.)"""
    table, (v_f, f_f, v_div) = ha145b
    rho_si = HA_RHO * LBF / IN**4
    assert table.semichord_ref == pytest.approx(HA_REFC / 2 * IN, rel=1e-12)
    # Nastran's QHH has the sign of f = +qQξ: each mode alone is aerodynamically damped,
    # i.e. Im Q_ii < 0 for k > 0 (as Im Q[h, h] = −(k/b)(4/M)S in piston theory above)
    assert np.all(np.diagonal(table.Q[0, 2:], axis1=1, axis2=2).imag < 0)
    for method in ("pk", "k"):
        res = find_flutter(table, 0.0, rho_si, method=method)
        assert res.flutter_speed == pytest.approx(v_f * IN, rel=2e-5), method
        assert res.divergence_speed == pytest.approx(v_div * IN, rel=1e-6), method
    assert find_flutter(table, 0.0, rho_si, method="k").flutter_frequency == pytest.approx(f_f, rel=1e-4)


def test_ha145b_pk_reports_the_crossing_root(ha145b):
    """The p-k flutter frequency and mode are those of the root that crosses (3.0865 Hz,
    root 1, from the own p-k), not of a root whose k left the table (REVIEW_CONVENTIONS.md
    §A1: before e767ddb it reported root 7, 32.66 Hz, k = 1.06 outside the table)."""
    table, (v_f, f_f, _) = ha145b
    res = find_flutter(table, 0.0, HA_RHO * LBF / IN**4, method="pk")
    assert res.flutter_frequency == pytest.approx(f_f, rel=1e-4)
    assert res.critical_mode == 1
    assert res.reduced_frequency <= HA_K[-1]


def test_roots_outside_the_table_report_no_damping(ha145b):
    """At 100 m/s modes 3..9 of HA145B need k > 1 (the table's top): their damping is
    unknown and must not be reported as a number (NaN), least of all as g = 0, which the
    monitor would read as an undamped mode (REVIEW_CONVENTIONS.md §A2, fixed in e767ddb)."""
    table, _ = ha145b
    state = modal_damping_at(table, 0.0, HA_RHO * LBF / IN**4, 100.0)
    outside = state.status != 0
    assert outside.any()
    assert np.all(np.isnan(state.damping[outside]))
