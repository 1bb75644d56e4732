"""Steady BEM against exact linear supersonic theory (METHOD.md §7 rung 2) and its kernels.

References, all from outside the code: Ackeret's 2-D plate c_l = 4/β; the rectangular wing
C_Lα = (4/β)(1 − 1/(2βA)) for βA ≥ 1 (A full-span aspect ratio; the tip Mach cones carry
half the 2-D loading on average); the delta wing with supersonic leading edges C_Lα = 4/β;
element integrals against adaptive quadrature (scipy) written separately here.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from solver_core.aero.bem.common.panels import PanelSet
from solver_core.aero.bem.mean_plane.source_influence import (_element_source, element_source_reference,
                                                             gauss_rule, source_influence_matrix)
from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
from solver_core.aero.coefficients import steady_derivatives
from solver_core.wing import (AeroMeshDensity, Material, Planform, StructuralMeshDensity,
                              ThicknessDistribution, WingDefinition)


def make_wing(root, tip, semispan, sweep_deg=0.0, *, tau=0.03, ridge=0.5, n_chord=10,
              n_span=10, span_clustering="uniform"):
    """A test wing (double-wedge section) in SI, built in code."""
    return WingDefinition(
        name="test", planform=Planform(root, tip, semispan, math.radians(sweep_deg)),
        thickness=ThicknessDistribution("double_wedge", tau * root,
                                        {"thickness_ratio": tau, "max_thickness_position": ridge}),
        material=Material(7.0e10, 0.3, 2700.0), root_condition="clamped",
        structural_mesh=StructuralMeshDensity(4, 4),
        aero_mesh=AeroMeshDensity(n_chord, n_span, "uniform", span_clustering),
        reference_chord=root)


def lift_slope(wing, mach):
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    return steady_derivatives(model, wing, mach)["CL_alpha"], model


# --- element integrals ---------------------------------------------------------------------
def _random_element(rng):
    y1 = rng.uniform(-1, 1)
    y2 = y1 + rng.uniform(0.2, 1.0)
    xf1 = rng.uniform(-1, 0)
    xf2 = xf1 + rng.uniform(-0.5, 0.5)
    return (y1, y2, xf1, xf1 + rng.uniform(0.2, 1.0), xf2, xf2 + rng.uniform(0.2, 1.0))


def _adaptive_p1(xs, ys, el, kappa, mach):
    """P1_k by nested adaptive quadrature in (u, θ), the element cut found by polygon clipping."""
    y1, y2, xf1, xa1, xf2, xa2 = el
    poly = [(xf1, y1), (xa1, y1), (xa2, y2), (xf2, y2)]

    def section(x):
        cuts = []
        for (xa, ya), (xb, yb) in zip(poly, poly[1:] + poly[:1]):
            if xa != xb and (xa - x) * (xb - x) <= 0.0:
                cuts.append(ya + (x - xa) / (xb - xa) * (yb - ya))
        return (min(cuts), max(cuts)) if len(cuts) >= 2 else None

    # Kinks of the θ-limits in u, found by sampling (independent of the kernel's formulas).
    u_a, u_b = max(0.0, xs - max(xf1, xf2, xa1, xa2)), xs - min(xf1, xf2)
    grid = np.linspace(u_a, u_b, 4001)[1:-1]

    def limits(u):
        sec = section(xs - u)
        if sec is None:
            return None
        lo, hi = max(sec[0], ys - u), min(sec[1], ys + u)
        return (math.asin((lo - ys) / u), math.asin((hi - ys) / u)) if hi > lo else None

    def local(x, y):
        t = (y - y1) / (y2 - y1)
        x_f, x_a = xf1 + t * (xf2 - xf1), xa1 + t * (xa2 - xa1)
        return (x - x_f) / (x_a - x_f), t

    return _polar_p1(xs, ys, u_a, u_b, grid, limits, local, kappa, mach)


def _polar_p1(xs, ys, u_a, u_b, grid, limits, local, kappa, mach):
    """∫ 2cos(κu cos θ)e^{−iκMu} f_k du dθ over the element part in the fore-cone, f_k the
    bilinear shape functions at local coordinates ``local(x, y) -> (s, t)``, θ-limits
    ``limits(u)`` (None where the element is not met); kinks of the limits are sampled on
    ``grid`` and passed to the outer quadrature as break points."""
    vals = np.array([sum(limits(u) or (0.0, 0.0)) for u in grid])
    curv = np.abs(np.diff(vals, 2))
    points = list(grid[1:-1][curv > 50 * np.median(curv) + 1e-12])[:40]
    out = np.zeros(4, complex)
    for k in range(4):
        def inner(u, part):
            lim = limits(u)
            if lim is None:
                return 0.0

            def g(th):
                s, t = local(xs - u, ys + u * math.sin(th))
                fk = [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t][k]
                v = 2.0 * math.cos(kappa * u * math.cos(th)) * np.exp(-1j * kappa * mach * u) * fk
                return v.real if part == 0 else v.imag
            return integrate.quad(g, *lim, epsabs=1e-14, epsrel=1e-12)[0]
        re, im = (integrate.quad(inner, u_a, u_b, args=(p,), points=points or None, limit=400,
                                 epsabs=1e-13, epsrel=1e-11)[0] for p in (0, 1))
        out[k] = re + 1j * im
    return out


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_element_source_matches_adaptive_quadrature(seed):
    rng = np.random.default_rng(seed)
    el = _random_element(rng)
    xs, ys = rng.uniform(0.5, 2.0), rng.uniform(-1.0, 1.5)
    ref = _adaptive_p1(xs, ys, el, 1.3, 1.5)
    got = element_source_reference(xs, ys, el, 1.3, 1.5, 12, 12)
    assert np.max(np.abs(got - ref)) < 1e-6 * np.max(np.abs(ref))
    default = element_source_reference(xs, ys, el, 1.3, 1.5)
    assert np.max(np.abs(default - ref)) < 2e-3 * np.max(np.abs(ref))


def test_numba_kernel_equals_plain_reference():
    rng = np.random.default_rng(7)
    tu, wu = gauss_rule(6)
    tf, wf = gauss_rule(4)
    res = np.zeros(4, complex)
    for _ in range(30):
        el = _random_element(rng)
        xs, ys = rng.uniform(-0.5, 3.0), rng.uniform(-1.5, 2.0)
        kappa = rng.uniform(0.0, 3.0)
        _element_source(xs, ys, *el, kappa, 1.4, tu, wu, tu, wu, res, False, 0.0, tf, wf)
        ref = element_source_reference(xs, ys, el, kappa, 1.4)
        assert np.allclose(res, ref, rtol=0.0, atol=1e-13)


def test_far_field_rule_agrees_with_near_rule():
    """The tensor-Gauss far-field shortcut changes the matrix by < 1e-6 relative."""
    wing = make_wing(1.0, 1.0, 1.0, n_chord=8, n_span=8)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    beta = 1.0
    mesh = model.mesh
    args = (mesh.x / beta, mesh.y, mesh.panels(beta), mesh.n_nodes, 0.7, math.sqrt(2.0))
    near, _ = source_influence_matrix(*args, far_factor=0.0)
    far, _ = source_influence_matrix(*args)
    assert np.max(np.abs(far - near)) < 1e-6 * np.max(np.abs(near))


def test_planar_source_formula_is_exact_for_uniform_upwash():
    """Φ = −(1/π)∫Ψ/R' (Puckett): uniform Ψ over the whole fore-cone gives Φ = −Ψ·X exactly."""
    panels = PanelSet([-5.0], [5.0], [0.0], [3.0], [0.0], [3.0], [[0, 1, 2, 3]])
    g, _ = source_influence_matrix(np.array([1.7]), np.array([0.3]), panels, 4, 0.0, 1.5,
                                   mirror=False)
    # (asin at ±1 turns rounding of (Y − Y*)/u into ~1e-9)
    assert g.sum().real / (2 * math.pi) == pytest.approx(1.7, rel=1e-8)


# --- 2-D, rectangular and delta wings ------------------------------------------------------
@pytest.mark.parametrize("mach", [math.sqrt(2.0), 2.0])
def test_two_dimensional_plate_sections(mach):
    beta = math.sqrt(mach * mach - 1.0)
    wing = make_wing(1.0, 1.0, 2.0, n_chord=6, n_span=8)
    res = steady_derivatives(MeanPlaneBemAeroModel(wing, thickness=False), wing, mach)
    # Stations whose strip (y ± Δy, Δy = 0.25) is outside the tip Mach cone: y + Δy < s − c/β.
    inboard = [s for s in res["sections"] if s["eta"] * 2.0 + 0.25 < 2.0 - 1.0 / beta - 1e-9]
    assert len(inboard) >= 3
    for s in inboard:
        assert s["cl_alpha"] == pytest.approx(4.0 / beta, rel=5e-3)
        # Uniform loading: centre of pressure at mid-chord, c_m about the LE = −c_l/2.
        assert s["cm_alpha"] == pytest.approx(-2.0 / beta, rel=5e-3)


@pytest.mark.parametrize("mach, aspect", [(math.sqrt(2.0), 2.0), (math.sqrt(2.0), 4.0),
                                          (2.0, 2.0), (2.0, 4.0)])
def test_rectangular_wing_lift_slope(mach, aspect):
    beta = math.sqrt(mach * mach - 1.0)
    assert beta * aspect >= 1.0
    exact = 4.0 / beta * (1.0 - 1.0 / (2.0 * beta * aspect))
    wing = make_wing(1.0, 1.0, aspect / 2.0, n_chord=8, n_span=12, span_clustering="cosine")
    cla, _ = lift_slope(wing, mach)
    assert cla == pytest.approx(exact, rel=1e-2)


def test_rectangular_wing_mesh_convergence():
    mach, aspect = math.sqrt(2.0), 2.0
    exact = 4.0 * (1.0 - 1.0 / (2.0 * aspect))
    errors = []
    for n in (6, 12, 24):
        wing = make_wing(1.0, 1.0, 1.0, n_chord=n, n_span=n, span_clustering="cosine")
        errors.append(abs(lift_slope(wing, mach)[0] / exact - 1.0))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


@pytest.mark.parametrize("mach, sweep", [(2.0, 45.0), (3.0, 60.0)])
def test_delta_wing_supersonic_leading_edge(mach, sweep):
    beta = math.sqrt(mach * mach - 1.0)
    assert beta / math.tan(math.radians(sweep)) > 1.0
    errors = []
    for n in (6, 12, 18):
        wing = make_wing(1.0, 0.0, 1.0 / math.tan(math.radians(sweep)), sweep, n_chord=n,
                         n_span=n)
        errors.append(abs(lift_slope(wing, mach)[0] * beta / 4.0 - 1.0))
    assert errors[-1] < 1e-2
    assert errors[0] > errors[1] > errors[2]


def test_diaphragm_system_is_block_triangular_and_solves_like_dense():
    wing = make_wing(1.0, 1.0, 1.0, 15.0, n_chord=8, n_span=8)
    model = MeanPlaneBemAeroModel(wing, thickness=False)
    op = model.operator(1.5, 0.4)
    system = op.system
    dense = system.matrix
    assert system.block_sizes.max() <= 16      # one block per diaphragm column
    rhs = np.random.default_rng(0).normal(size=dense.shape[0]) + 0j
    assert np.allclose(system.solve(rhs), np.linalg.solve(dense, rhs), rtol=1e-10, atol=1e-12)
    # Causality: nothing above the diagonal blocks.
    for s0, e0 in zip(system.bounds[:-1], system.bounds[1:]):
        assert np.all(dense[s0:e0, e0:] == 0.0)


@pytest.mark.parametrize("mach", [1.3, 1.2])
def test_delta_wing_subsonic_leading_edge(mach):
    """Flat delta inside its apex Mach cone (m = β cot Λ < 1): C_Lα = 2π m / (β E(√(1 − m²)))
    (Stewart 1946, E the complete elliptic integral of the second kind); the leading-edge
    diaphragm carries the upwash ahead of the edge."""
    from scipy.special import ellipe

    beta = math.sqrt(mach * mach - 1.0)
    m = beta / math.tan(math.radians(45.0))
    assert m < 1.0
    exact = 2.0 * math.pi * m / (beta * ellipe(1.0 - m * m))
    wing = make_wing(1.0, 0.0, 1.0, 45.0, n_chord=16, n_span=16)
    assert lift_slope(wing, mach)[0] == pytest.approx(exact, rel=1e-2)


def test_source_integral_agrees_with_the_general_element_integrals():
    """Cross-check against the separately written non-planar element integrals
    (solver_core.aero.bem.reference.element_integrals, eq. 13) on planar elements wholly inside the cone."""
    from solver_core.aero.bem.reference import element_integrals
    rng = np.random.default_rng(11)
    for _ in range(6):
        el = _random_element(rng)
        y1, y2, xf1, xa1, xf2, xa2 = el
        xs, ys = rng.uniform(4.0, 6.0), rng.uniform(-0.5, 0.5)
        corners = np.array([[xf1, y1, 0.0], [xa1, y1, 0.0], [xa2, y2, 0.0], [xf2, y2, 0.0]])
        for kappa in (0.0, 1.1):
            theirs = element_integrals.element_influence(corners, np.array([xs, ys, 0.0]),
                                                         S=1j * kappa, mach=1.4).P1
            mine = element_source_reference(xs, ys, el, kappa, 1.4, 12, 12)
            assert np.allclose(mine, theirs, rtol=0.0, atol=1e-9 * np.abs(theirs).max())


def test_surface_mesh_geometry():
    """Upper/lower surfaces ±t/2 of the double wedge (closed form), shared edge nodes, ridge on
    a grid line, pointed tip merged, clustering toward the edges, tip diaphragm out to the
    Mach line y = s + c_t/β."""
    from solver_core.aero.bem.common.planform import build_surface_mesh
    from solver_core.aero.bem.mean_plane.diaphragms import build_tip_diaphragm

    tau, ridge = 0.05, 0.4
    wing = make_wing(2.0, 1.0, 3.0, 10.0, tau=tau, ridge=ridge, n_chord=10, n_span=6)
    mesh = build_surface_mesh(wing)
    assert mesh.n_nodes == 11 * 7 and mesh.n_surface_elements == 2 * 60
    c = wing.planform.chord(mesh.y)
    xi = (mesh.x - wing.planform.leading_edge_x(mesh.y)) / c
    t = tau * c * np.minimum(xi / ridge, (1 - xi) / (1 - ridge))
    assert np.allclose(mesh.z_upper, t / 2, atol=1e-12) and np.allclose(mesh.z_lower, -t / 2)
    assert np.any(np.isclose(xi, ridge))
    edges = np.isclose(xi, 0.0) | np.isclose(xi, 1.0)
    assert np.allclose(mesh.z_upper[edges], 0.0, atol=1e-15)   # the surfaces meet there
    assert mesh.tip_edge.sum() == 11
    beta = 1.5
    dia = build_tip_diaphragm(mesh, beta)
    assert dia.y.max() == pytest.approx(3.0 + 1.0 / beta)
    cosine = build_surface_mesh(wing, clustering="cosine")
    d = np.diff(cosine.grid_x[0])
    assert d[0] < d[2] and d[-1] < d[-3]
    delta = build_surface_mesh(make_wing(1.0, 0.0, 1.0, 45.0, n_chord=5, n_span=4))
    assert delta.n_nodes == 6 * 4 + 1 and not delta.tip_edge.any()
    assert build_tip_diaphragm(delta, beta) is None


def _adaptive_column_p1(xs, ys, el, kappa, mach):
    """P1_k of a constant-x-sided element by nested adaptive quadrature in (u, θ)."""
    x1, x2, ylo1, yhi1, ylo2, yhi2 = el

    def limits(u):
        x = xs - u
        if not x1 <= x <= x2:
            return None
        s = (x - x1) / (x2 - x1)
        lo = max(ylo1 + s * (ylo2 - ylo1), ys - u)
        hi = min(yhi1 + s * (yhi2 - yhi1), ys + u)
        return ((math.asin(max(-1.0, (lo - ys) / u)), math.asin(min(1.0, (hi - ys) / u)))
                if hi > lo else None)

    u_a, u_b = max(0.0, xs - x2), xs - x1
    grid = np.linspace(u_a, u_b, 4001)[1:-1]
    def local(x, y):
        s = (x - x1) / (x2 - x1)
        lo, hi = ylo1 + s * (ylo2 - ylo1), yhi1 + s * (yhi2 - yhi1)
        return s, (y - lo) / (hi - lo)

    return _polar_p1(xs, ys, u_a, u_b, grid, limits, local, kappa, mach)


@pytest.mark.parametrize("seed", [4, 5])
def test_column_element_kernel_matches_adaptive_quadrature(seed):
    """The diaphragm's constant-x-sided elements (Numba kernel) against adaptive quadrature."""
    from solver_core.aero.bem.mean_plane.diaphragm_influence import _column_element_source

    rng = np.random.default_rng(seed)
    x1 = rng.uniform(-1.0, 0.0)
    x2 = x1 + rng.uniform(0.2, 1.0)
    ylo1 = rng.uniform(-1.0, 0.0)
    ylo2 = ylo1 + rng.uniform(-0.4, 0.4)
    el = (x1, x2, ylo1, ylo1 + rng.uniform(0.2, 1.0), ylo2, ylo2 + rng.uniform(0.2, 1.0))
    xs, ys = rng.uniform(0.3, 1.5), rng.uniform(-1.0, 1.0)
    ref = _adaptive_column_p1(xs, ys, el, 1.2, 1.4)
    tu, wu = gauss_rule(12)
    res = np.zeros(4, complex)
    _column_element_source(xs, ys, *el, 1.2, 1.4, tu, wu, tu, wu, res)
    assert np.max(np.abs(res - ref)) < 1e-6 * np.max(np.abs(ref))
