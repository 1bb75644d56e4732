"""Direct BEM, steady flow, against exact linear supersonic theory (METHOD.md §7 rungs 2–3).

The lift comes out of the full solve on the upper AND lower surfaces of the real thickness
with the doublet (eq. 14) terms: no mean-plane shortcut. References, all from outside the
code: Ackeret's 2-D plate, ΔC_p = 4α/β, and double wedge, C_p = ±2θ/β, C_d = 4(t/c)²/β;
the rectangular wing C_Lα = (4/β)(1 − 1/(2βA)) (βA ≥ 1, A the full-span aspect ratio);
the delta wing with supersonic leading edges, C_Lα = 4/β; the double-wedge delta of the
paper's Fig. 4 (solver_core/validation/exact/thickness_wave_drag.py, independent conical-flow evaluation).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.validation.exact.thickness_wave_drag import double_wedge_delta_wave_drag
from solver_core.aero.bem.direct.model import DirectBemAeroModel
from solver_core.aero.coefficients import steady_derivatives, thickness_drag_coefficient
from solver_core.wing import (AeroMeshDensity, Material, Planform, StructuralMeshDensity,
                              ThicknessDistribution, WingDefinition)


def make_wing(root, semispan, tip=None, sweep_deg=0.0, *, tau=0.03, ridge=0.5, n_chord=10,
              n_span=10):
    """Double-wedge test wing in SI, built in code."""
    return WingDefinition(
        name="test", planform=Planform(root, root if tip is None else tip, semispan,
                                       math.radians(sweep_deg)),
        thickness=ThicknessDistribution("double_wedge", tau * root,
                                        {"thickness_ratio": tau, "max_thickness_position": ridge}),
        material=Material(7.0e10, 0.3, 2700.0), root_condition="clamped",
        structural_mesh=StructuralMeshDensity(4, 4),
        aero_mesh=AeroMeshDensity(n_chord, n_span, "uniform", "uniform"),
        reference_chord=root)


def root_row(model, phi):
    """x (n+1,), Φ_upper, Φ_lower (n+1,) along the root chord (a 2-D section when the tip
    Mach cone does not reach it)."""
    plan = model.surface.plan
    row = plan.node_of[0]
    return plan.x[row], phi[row], phi[plan.n_nodes + row]


def pitch_potential(model, mach):
    plan = model.surface.plan
    w = -(plan.x - 0.0)
    return model.potential(mach, 0.0, 0.5, w[:, None], -np.ones((plan.n_nodes, 1)))[:, 0]


@pytest.mark.parametrize("mach", [1.5, 2.0])
def test_two_dimensional_plate_lift(mach):
    """Root section of a wide wing (outside the tip cones): ΔC_p β/(4α) = 1 within 0.5 % on
    every element, from upper and lower potentials of the thick (4 %) wing."""
    beta = math.sqrt(mach * mach - 1)
    wing = make_wing(1.0, 3.0, tau=0.04, n_chord=10, n_span=3)
    model = DirectBemAeroModel(wing, thickness=False)
    x, up, lo = root_row(model, pitch_potential(model, mach))
    dcp = 2.0 * np.diff((up - lo).real) / np.diff(x)
    assert np.max(np.abs(dcp * beta / 4.0 - 1.0)) < 5e-3
    cl = np.sum(dcp * np.diff(x))
    assert cl == pytest.approx(4.0 / beta, rel=5e-3)


@pytest.mark.parametrize("mach", [1.5, 2.0])
def test_two_dimensional_double_wedge(mach):
    """Thickness problem, root section: C_p = +2θ/β on the front faces, −2θ/β on the rear,
    each surface, within 0.5 %; section wave drag c_d = 4(t/c)²/β within 1 %."""
    beta = math.sqrt(mach * mach - 1)
    tau = 0.04
    wing = make_wing(1.0, 3.0, tau=tau, n_chord=10, n_span=3)
    model = DirectBemAeroModel(wing, thickness=False)
    x, up, lo = root_row(model, model.thickness_potential(mach))
    theta = np.where(0.5 * (x[1:] + x[:-1]) < 0.5, tau, -tau)     # half-angle of each face
    for phi in (up, lo):
        cp = -2.0 * np.diff(phi) / np.diff(x)
        assert np.max(np.abs(cp * beta / (2.0 * theta) - 1.0)) < 5e-3
        cd_face = np.sum(cp * theta * np.diff(x))
        assert 2.0 * cd_face == pytest.approx(4.0 * tau ** 2 / beta, rel=1e-2)


def _rect_error(mach, semispan, n_chord, n_span):
    beta = math.sqrt(mach * mach - 1)
    aspect = 2.0 * semispan
    wing = make_wing(1.0, semispan, tau=0.05, n_chord=n_chord, n_span=n_span)
    cla = steady_derivatives(DirectBemAeroModel(wing, thickness=False), wing, mach)["CL_alpha"]
    return cla / ((4.0 / beta) * (1.0 - 1.0 / (2.0 * beta * aspect))) - 1.0


@pytest.mark.slow
@pytest.mark.parametrize("mach, semispan", [(2.0, 1.0), (2.0, 2.0), (1.5, 1.0), (1.5, 2.0)])
def test_rectangular_wing_lift_slope(mach, semispan):
    """C_Lα = (4/β)(1 − 1/(2βA)) within 1 % (two aspect ratios, two Mach numbers), and the
    error of a mesh twice as coarse is larger (mesh convergence). 5 % thick. Measured
    (24 × 9s / 12 × 4.5s): M = 2, A = 2: −0.20 / −2.26 %; A = 4: −0.09 / −0.78 %;
    M = 1.5, A = 2: +0.32 / −1.36 %; A = 4: +0.16 / −0.35 %."""
    fine = _rect_error(mach, semispan, 24, int(9 * semispan))
    coarse = _rect_error(mach, semispan, 12, max(3, int(4.5 * semispan)))
    assert abs(fine) < 1e-2
    assert abs(fine) < abs(coarse)


@pytest.mark.parametrize("tau", [0.10, 0.03, 0.01, 0.005])
def test_thin_delta_wing_lift_slope_does_not_depend_on_thickness(tau):
    """The thin-body limit (docs/DIRECT_BEM.md §3): on the real surfaces the lift rests on
    the doublet near field of the opposite surface, which a collocation point on a spanwise
    kink of the bilinear potential gets wrong by O(h·log(h/t)). Supersonic-LE delta (M = 2,
    Λ = 45°), 8 × 8, C_Lα = 4/β within 1 % at 10 % down to 0.5 % thickness (measured with
    midspan points 0.68, 0.65, 0.76, 0.88 %; with points on the node lines −3.1, −6.5,
    −9.5, −11.2 %)."""
    beta = math.sqrt(3.0)
    wing = make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=tau, n_chord=8, n_span=8)
    cla = steady_derivatives(DirectBemAeroModel(wing, thickness=False), wing, 2.0)["CL_alpha"]
    assert abs(cla / (4.0 / beta) - 1.0) < 1e-2


@pytest.mark.parametrize("tau", [0.03, 0.01])
def test_thin_rectangular_wing_tip(tau):
    """A streamwise tip on a thin wing: rectangle M = 2, A = 2, 8 × 6, C_Lα against
    (4/β)(1 − 1/(2βA)) within 1 % at 3 % and 1 % thickness (measured −0.47, −0.55 %; without
    the tip-edge closure Φ_u = Φ_l of system.tip_edge_rows: +4.7 %; with neither it nor the
    midspan points: −0.84, −2.7 %). And the potential jump at the tip edge, zero in linear
    theory, is held there."""
    beta = math.sqrt(3.0)
    wing = make_wing(1.0, 1.0, tau=tau, n_chord=8, n_span=6)
    model = DirectBemAeroModel(wing, thickness=False)
    cla = steady_derivatives(model, wing, 2.0)["CL_alpha"]
    assert abs(cla / ((4.0 / beta) * (1.0 - 1.0 / (2.0 * beta * 2.0))) - 1.0) < 1e-2
    phi = pitch_potential(model, 2.0)
    plan = model.surface.plan
    tip = plan.node_of[-1, 1:-1]
    jump_tip = np.abs(phi[tip] - phi[plan.n_nodes + tip])
    root = plan.node_of[0, 1:-1]
    assert np.all(jump_tip < 1e-10 * np.abs(phi[root] - phi[plan.n_nodes + root]).max())


@pytest.mark.slow
def test_delta_wing_lift_slope_converges():
    """Delta wing with supersonic leading edges (M = 2, Λ = 45°, β cot Λ = 1.73):
    C_Lα → 4/β within 1 %. Measured error (5 % thick): +0.39, +0.27, +0.15 % at 12, 16, 24
    elements per chord and semispan (before the midspan collocation points: −1.6 % at 16,
    −0.74 % at 24); checked here at 12 and 24."""
    mach = 2.0
    beta = math.sqrt(3.0)
    errs = []
    for n in (12, 24):
        wing = make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=0.05, n_chord=n, n_span=n)
        cla = steady_derivatives(DirectBemAeroModel(wing, thickness=False), wing, mach)["CL_alpha"]
        errs.append(cla / (4.0 / beta) - 1.0)
    assert abs(errs[1]) < 0.6 * abs(errs[0])
    assert abs(errs[1]) < 1e-2


@pytest.mark.parametrize("mach", [1.3, 1.2])
def test_delta_wing_subsonic_leading_edge(mach):
    """Delta inside its apex Mach cone (Λ = 45°, m = β cot Λ < 1): C_Lα = 2π m /
    (β E(√(1 − m²))) (Stewart 1946). The closed surface needs no diaphragm: the upper and
    lower leading-edge nodes coincide and their two equations force Φ_u = Φ_l there (their
    integrals are the same). Measured (3 % thick) at M = 1.3: −2.63, −1.74, −1.44, −1.05 % at
    8, 12, 16, 24 elements per chord and semispan (1 % thick: −2.57 … −1.08 %); M = 1.2:
    −2.00, −1.39 % at 8, 12. Asserted at 12: within 2.5 %, and smaller than at 8."""
    from scipy.special import ellipe

    beta = math.sqrt(mach * mach - 1.0)
    m = beta / math.tan(math.radians(45.0))
    assert m < 1.0
    exact = 2.0 * math.pi * m / (beta * ellipe(1.0 - m * m))
    errs = []
    for n in (8, 12):
        wing = make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=0.03, n_chord=n, n_span=n)
        cla = steady_derivatives(DirectBemAeroModel(wing, thickness=False), wing, mach)["CL_alpha"]
        errs.append(cla / exact - 1.0)
    assert abs(errs[1]) < 2.5e-2
    assert abs(errs[1]) < abs(errs[0])


def test_double_wedge_delta_wave_drag_fig4():
    """The paper's Fig. 4 case (45° double-wedge delta, M = √2, ridge at mid-chord): thickness
    wave drag within 2 % of the independent conical-flow evaluation."""
    mach = math.sqrt(2.0)
    tau = 0.05
    wing = make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=tau, n_chord=12, n_span=12)
    cd = thickness_drag_coefficient(DirectBemAeroModel(wing, thickness=False), wing, mach)
    assert cd == pytest.approx(double_wedge_delta_wave_drag(mach, 45.0, 0.5, tau), rel=2e-2)
