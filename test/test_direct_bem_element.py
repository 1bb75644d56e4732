"""Direct BEM element integrals (solver_core.aero.bem.direct.element) against independent ones.

References, none from this code: the reference path of the element integrals written by
another engineer (solver_core.aero.bem.reference.element_integrals: iterated cone-aware quadrature,
a different parametrisation and finite-part rule); the identity that the finite-part doublet
integral is the derivative of the convergent source integral with respect to the collocation
point, P2 = −N'·∇* P1 (METHOD.md §3), evaluated by central differences. The compiled
assembly loop is compared with its plain-Python twin.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.aero.bem.direct.element import element_p1_p2, gauss_legendre
from solver_core.aero.bem.reference.element_integrals import element_influence

RULE = tuple(gauss_legendre(24)) * 2


def planar(corners):
    """Plane Z = H0 + pX + qY through the corners (they are coplanar here)."""
    A = np.column_stack([np.ones(4), corners[:, 0], corners[:, 1]])
    coef, *_ = np.linalg.lstsq(A, corners[:, 2], rcond=None)
    assert np.max(np.abs(A @ coef - corners[:, 2])) < 1e-12
    return coef


def mine(corners, point, S=0j, mach=1.5, sigma=1.0, rule=RULE):
    H0, p, q = planar(corners)
    P1 = np.zeros(4, complex)
    P2 = np.zeros(4, complex)
    element_p1_p2(np.ascontiguousarray(corners[:, :2]), H0, p, q, sigma, 0, point[0], point[1],
                  point[2], complex(S), mach, *rule, P1, P2)
    return P1, P2


def random_element(rng):
    """Planar trapezoid with edges of constant Y (the wing-surface family), small slopes."""
    y1 = rng.uniform(-0.5, 0.5)
    y2 = y1 + rng.uniform(0.1, 0.4)
    xf1 = rng.uniform(-0.2, 0.2)
    xf2 = xf1 + rng.uniform(-0.1, 0.1)
    xa1 = xf1 + rng.uniform(0.1, 0.4)
    xa2 = xf2 + rng.uniform(0.1, 0.4)
    p, q, h0 = rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)
    xy = np.array([[xf1, y1], [xa1, y1], [xa2, y2], [xf2, y2]])
    return np.column_stack([xy, h0 + p * xy[:, 0] + q * xy[:, 1]])


def fd_doublet(corners, point, S, mach, h=1e-5):
    """−N'·∇* P1 by central differences (N = (a1 × a2)/|a1 × a2|, N' = (−N_X, N_Y, N_Z))."""
    H0, p, q = planar(corners)
    n = np.array([-p, -q, 1.0]) / math.sqrt(1 + p * p + q * q)
    n_conormal = np.array([-n[0], n[1], n[2]])
    grad = []
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        grad.append((mine(corners, point + e, S, mach)[0] - mine(corners, point - e, S, mach)[0])
                    / (2 * h))
    return -np.einsum("i,ik->k", n_conormal, np.array(grad))


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("S", [0j, 0.8j])
def test_source_and_doublet_match_the_reference_path(seed, S):
    """Collocation points well clear of the element (inside or cutting the cone): P1 and P2
    agree with the independent reference path to 1e-6 of their size."""
    rng = np.random.default_rng(seed)
    C = random_element(rng)
    centre = C.mean(axis=0)
    point = centre + np.array([rng.uniform(0.2, 0.8), rng.uniform(-0.2, 0.2),
                               rng.choice([-1, 1]) * rng.uniform(0.1, 0.3)])
    ref = element_influence(C, point, S=S, mach=1.5)
    P1, P2 = mine(C, point, S)
    assert ref.inside in ("inside", "cut")
    assert np.abs(P1 - ref.P1).max() <= 1e-6 * np.abs(ref.P1).max()
    assert np.abs(P2 - ref.P2).max() <= 1e-6 * np.abs(ref.P2).max()


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("height", [0.3, 0.03, 0.005])
def test_doublet_is_the_normal_derivative_of_the_source(seed, height):
    """P2 = −N'·∇*P1 for points close above/below the element, down to 1/60 of its size
    (the opposite wing surface seen from a collocation point at distance t)."""
    rng = np.random.default_rng(100 + seed)
    C = random_element(rng)
    H0, p, q = planar(C)
    x = C[:, 0].max() + rng.uniform(0.0, 0.2)
    y = rng.uniform(C[:, 1].min(), C[:, 1].max())
    sign = rng.choice([-1.0, 1.0])
    point = np.array([x, y, H0 + p * x + q * y + sign * height])
    S = 0.5j
    P1, P2 = mine(C, point, S)
    fd = fd_doublet(C, point, S, 1.5)
    assert np.abs(P2 - fd).max() <= 2e-6 * np.abs(fd).max()


def test_near_field_is_where_the_reference_path_loses_accuracy():
    """Measured, for the report: 0.015 below a cut element the reference path's P2 misses the
    finite-difference value by several per cent, this module's by < 1e-6."""
    C = np.array([[0, 0, 0], [0.1, 0, 0.01], [0.12, 0.1, 0.01], [0.02, 0.1, 0.0]], float)
    point = np.array([0.15, 0.05, 0.0])
    fd = fd_doublet(C, point, 0j, 1.3)
    P2 = mine(C, point, 0j, 1.3)[1]
    ref = element_influence(C, point, S=0j, mach=1.3).P2
    scale = np.abs(fd).max()
    assert np.abs(P2 - fd).max() < 1e-6 * scale
    assert np.abs(ref - fd).max() > 1e-2 * scale


def test_tip_face_family_matches_the_reference_path():
    """A vertical element (plane Y = const, edges of constant X: the tip-face family) in the
    frame (X, W = Z, H = Y) against the reference path in (X, Y, Z)."""
    xs = [0.0, 0.2]
    z_lo, z_hi = [-0.01, -0.02], [0.01, 0.02]
    C3 = np.array([[xs[0], 1.0, z_lo[0]], [xs[1], 1.0, z_lo[1]], [xs[1], 1.0, z_hi[1]],
                   [xs[0], 1.0, z_hi[0]]])
    xw = np.array([[xs[0], z_lo[0]], [xs[1], z_lo[1]], [xs[1], z_hi[1]], [xs[0], z_hi[0]]])
    for point, S in [((0.9, 0.8, 0.01), 0j), ((0.5, 0.9, 0.0), 0.6j), ((0.35, 0.95, 0.005), 0j)]:
        P1 = np.zeros(4, complex)
        P2 = np.zeros(4, complex)
        # a1 × a2 = X × Z = −Y for these corners: the reference normal is −Y, so sigma = −1
        element_p1_p2(xw, 1.0, 0.0, 0.0, -1.0, 1, point[0], point[2], point[1], complex(S), 1.5,
                      *RULE, P1, P2)
        ref = element_influence(C3, np.array(point), S=S, mach=1.5)
        assert np.abs(P1 - ref.P1).max() <= 1e-6 * np.abs(ref.P1).max()
        assert np.abs(P2 - ref.P2).max() <= 1e-5 * np.abs(ref.P2).max()


@pytest.mark.parametrize("options", [{}, {"conormal_term": True, "convective_coefficient": 0.5}])
def test_compiled_assembly_matches_the_plain_loop(options):
    """The compiled loop against its plain twin, with the default formulation and with the
    conormal term on and another convective coefficient (the two options assembled here)."""
    from solver_core.aero.bem.direct import DirectBemFormulation, influence
    from solver_core.aero.bem.direct.surface import build_closed_surface
    from test_direct_bem_steady import make_wing
    wing = make_wing(1.0, 0.6, tau=0.04, n_chord=3, n_span=2)
    surface = build_closed_surface(wing)
    S = 0.4j
    formulation = DirectBemFormulation(**options)
    fast = influence.assemble(surface, 1.6, S, formulation=formulation)
    old = dict(influence.RULES), influence.FAR_RATIO
    try:
        # the twin uses the near rule everywhere: switch the mid and far tiers off
        influence.RULES["mid"] = influence.RULES["near"]
        influence.FAR_RATIO = 1e9
        fast_same = influence.assemble(surface, 1.6, S, formulation=formulation)
    finally:
        influence.RULES.update(old[0])
        influence.FAR_RATIO = old[1]
    slow = influence.assemble_reference(surface, 1.6, S, formulation=formulation)
    for a, b in zip(fast_same[:3], slow[:3]):
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()
    # the lower-order mid and far tiers (measured 6e-5 / 4e-4 of max |P2| / |B| on the
    # ha145 wing against 24 × 24 rules; docs/DIRECT_BEM.md §8)
    for a, b in zip(fast[:3], slow[:3]):
        assert np.abs(a - b).max() <= 1e-3 * np.abs(b).max()


@pytest.mark.parametrize("seed", range(4))
def test_far_tensor_rule_matches_the_cone_aware_rule(seed):
    """Element wholly inside the cone, > 4 sizes away: the plain 4 × 4 tensor rule of the
    far tier against the cone-aware rule, 1e-4 of the integrals' size."""
    from solver_core.aero.bem.direct.element import element_p1_p2_far
    rng = np.random.default_rng(300 + seed)
    C = random_element(rng)
    H0, p, q = planar(C)
    point = C.mean(axis=0) + np.array([rng.uniform(2.5, 4.0), rng.uniform(-0.3, 0.3),
                                       rng.uniform(-0.3, 0.3)])
    P1, P2 = mine(C, point, 0.7j)
    F1 = np.zeros(4, complex)
    F2 = np.zeros(4, complex)
    g, w = gauss_legendre(4)
    element_p1_p2_far(np.ascontiguousarray(C[:, :2]), H0, p, q, 1.0, 0, *point, 0.7j, 1.5, g, w,
                      F1, F2)
    assert np.abs(F1 - P1).max() <= 1e-4 * np.abs(P1).max()
    assert np.abs(F2 - P2).max() <= 1e-4 * np.abs(P2).max()


@pytest.mark.parametrize("case", ["rectangle", "swept", "delta"])
def test_closed_surface_doublet_sums_to_the_interior_free_term(case):
    """Green's identity for the body's interior (Φ ≡ 1 there, Ψ' = 0): at S = 0 the
    doublet integrals over the closed, mirrored surface sum to −4π E_int = −2π at every
    smooth collocation point (all but the leading-edge nodes, whose cone is empty, and the
    root crease of swept wings). Includes a cone through a tip-face edge at its vertex
    (the 15° wing, node (1.034, 0.75): 0.879 before that degenerate case was handled). Tests
    the element integrals incl. the opposite surface at distance t, the tip face and the
    mirror image together."""
    from solver_core.aero.bem.direct import influence
    from solver_core.aero.bem.direct.surface import build_closed_surface
    from test_direct_bem_steady import make_wing
    wing = {"rectangle": make_wing(1.0, 0.8, tau=0.03, n_chord=6, n_span=4),
            "swept": make_wing(1.0, 1.0, sweep_deg=15.0, tau=0.02, n_chord=6, n_span=4),
            "delta": make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=0.05, n_chord=6,
                               n_span=6)}[case]
    surface = build_closed_surface(wing)
    rowsum = influence.assemble(surface, 2.0, 0j)[3]
    le = np.isin(surface.plan_node, surface.plan.node_of[:, 0])
    # a swept or delta half wing and its mirror image meet at y = 0 in a crease (the
    # bevel faces tilt spanwise): not smooth there (measured sums −2π·0.9966 for the 15°
    # wing, −2π·0.968 for the 5 % delta, i.e. E_int ≠ ½ on the crease)
    crease = (surface.nodes[:, 1] == 0.0) if case != "rectangle" else np.zeros_like(le)
    smooth = ~le & ~crease
    assert np.max(np.abs(rowsum[smooth] / (-2.0 * math.pi) - 1.0)) < 1e-4
    assert np.all(np.abs(rowsum[le]) < 1e-12)
