"""Element integrals P1, P2 of the supersonic BEM against references from outside the code.

References: METHOD.md §3 values of the paper's error-study element (independent adaptive
quadrature), scipy adaptive quadrature written here (cubature, and quad with algebraic
end-point weights on the cut lines of a perpendicular element), finite differences of that source integral for the
finite-part doublet integral, closed-form wedge integrals for the collocation point on
its own element, and the physics of the retarded time for the Laplace variable.
"""
import math

import numpy as np
import pytest
from scipy.integrate import cubature, quad

from solver_core.errors import InputError
from solver_core.aero.bem.reference.element_integrals import element_influence
from solver_core.aero.bem.reference.finite_part import steady_doublet_moments
from solver_core.aero.bem.common.kernels import laplace_variable

SIG1 = np.array([-1.0, 1.0, 1.0, -1.0])
SIG2 = np.array([-1.0, -1.0, 1.0, 1.0])


# ---------------------------------------------------------------- test-side geometry
def bilinear(corners, t, v):
    """Point, a1, a2 of the bilinear element at (ξ1, ξ2) = (t, v), written independently."""
    f = (1 + SIG1 * t) * (1 + SIG2 * v) / 4
    dft = SIG1 * (1 + SIG2 * v) / 4
    dfv = (1 + SIG1 * t) * SIG2 / 4
    return f, f @ corners, dft @ corners, dfv @ corners


def hyp(R):
    return R[0] ** 2 - R[1] ** 2 - R[2] ** 2


def reference_inside(corners, X, S=0j, M=0.0):
    """(P1, P2) by scipy's adaptive cubature of the eq. 7 kernel (element wholly in the cone)."""
    corners = np.asarray(corners, float)

    def integrand(pts):
        t, v = pts[:, 0], pts[:, 1]
        f = (1 + SIG1[None] * t[:, None]) * (1 + SIG2[None] * v[:, None]) / 4      # (p, 4)
        P = f @ corners
        a1 = (SIG1[None] * (1 + SIG2[None] * v[:, None]) / 4) @ corners
        a2 = ((1 + SIG1[None] * t[:, None]) * SIG2[None] / 4) @ corners
        n = np.cross(a1, a2)
        area = np.linalg.norm(n, axis=1)
        N = n / area[:, None]
        R = P - X

        # eq. 4 form: ∂/∂N'[e^{−SΘ±}/R'] = e^{−SΘ±}[(N·R)/R'³ − S (∂Θ±/∂N')/R'],
        # ∂Θ±/∂N' = M N_X ∓ (N·R)/R'  (Θ± = M(X* − X) ± R', ∂R'/∂N' = −(N·R)/R')
        Rp = np.sqrt(R[:, 0] ** 2 - R[:, 1] ** 2 - R[:, 2] ** 2)
        NR = np.einsum("ij,ij->i", N, R)
        th = M * (-R[:, 0])
        g = 0.0
        dg = 0.0
        for sgn in (1.0, -1.0):
            e = np.exp(-S * (th + sgn * Rp))
            g = g + e / Rp
            dg = dg + e * (NR / Rp ** 3 - S * (M * N[:, 0] - sgn * NR / Rp) / Rp)
        g = g * area
        dg = dg * area
        out = np.concatenate([f * g[:, None], f * dg[:, None]], axis=1)
        return np.concatenate([out.real, out.imag], axis=1)

    res = cubature(integrand, [-1.0, -1.0], [1.0, 1.0], rtol=1e-12, atol=1e-13,
                   max_subdivisions=20000)
    c = res.estimate[:8] + 1j * res.estimate[8:]
    return c[:4], c[4:]


def random_inside_element(rng, planar=False):
    """A random (warped unless planar) element and a collocation point whose fore-cone holds it."""
    while True:
        base = rng.uniform(-1, 1, 3)
        e1 = rng.normal(size=3)
        e2 = rng.normal(size=3)
        size = rng.uniform(0.3, 1.0)
        C = np.array([base, base + size * e1, base + size * (e1 + e2), base + size * e2])
        if not planar:
            C = C + rng.normal(0, 0.1 * size, (4, 3))
        n = np.cross(C[1] - C[0], C[3] - C[0])
        n /= np.linalg.norm(n)
        if abs(hyp(n)) < 0.2:
            continue
        centre = C.mean(axis=0)
        X = centre + np.array([rng.uniform(1.5, 4.0), rng.normal(0, 0.3), rng.normal(0, 0.3)])
        R = C - X
        if np.all(R[:, 0] < 0) and np.all(R[:, 0] ** 2 - R[:, 1] ** 2 - R[:, 2] ** 2 > 0.05):
            return C, X


def rel_err(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))


# ---------------------------------------------------------------- 1. error-study element
ERROR_STUDY = np.array([(2, 0, 0), (2, 1, 0), (2, 1, 1), (2, 0, 1)], float)


def test_error_study_element_corner_formula_and_quadrature():
    # the paper's element lies in the aft cone of the origin; reflect X (R' is even in ΔX)
    C = ERROR_STUDY * np.array([-1, 1, 1])
    P2 = element_influence(C, np.zeros(3)).P2 / 2          # steady: K2 = 2
    quad_I = np.array([P2.sum(), SIG1 @ P2, SIG2 @ P2, (SIG1 * SIG2) @ P2]).real
    corner_I = steady_doublet_moments(C, np.zeros(3))
    # METHOD.md §3: I1 = 0.3398369 (corner formula = adaptive quadrature),
    # |I2| = |I3| = 2.768682e-2, I4 = 3.893867e-3 (magnitudes: signs follow the orientation)
    expected = np.array([0.3398369, 2.768682e-2, 2.768682e-2, 3.893867e-3])
    half_last_digit = np.array([6e-8, 6e-9, 6e-9, 6e-10])
    for values in (quad_I, corner_I):
        assert np.all(np.abs(np.abs(values) - expected) <= half_last_digit)
    assert rel_err(quad_I, corner_I) < 1e-10


def test_corner_formula_matches_quadrature_on_warped_elements():
    rng = np.random.default_rng(7)
    for _ in range(3):
        C, X = random_inside_element(rng)
        P2 = element_influence(C, X).P2.real / 2
        q = np.array([P2.sum(), SIG1 @ P2, SIG2 @ P2, (SIG1 * SIG2) @ P2])
        assert rel_err(steady_doublet_moments(C, X), q) < 1e-9


# ---------------------------------------------------------------- 2. random inside elements
@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("S, M", [(0j, 0.0), (1.3j, 1.6)])
def test_inside_elements_against_scipy_adaptive(seed, S, M):
    rng = np.random.default_rng(seed)
    C, X = random_inside_element(rng)
    ref1, ref2 = reference_inside(C, X, S, M)
    res = element_influence(C, X, S=S, mach=M if M else None)
    assert res.inside == "inside"
    assert rel_err(res.P1, ref1) < 1e-8
    assert rel_err(res.P2, ref2) < 1e-8


def test_constant_kernel_is_eq12_and_differs_from_exact():
    rng = np.random.default_rng(3)
    C, X = random_inside_element(rng)
    steady1, steady2 = reference_inside(C, X)          # = 2 × ∫ f/R', 2 × FP∫ f ∂(1/R')/∂N'
    M = 1.5
    centre = C.mean(axis=0) - X
    for k in (0.5, 2.0):
        S = laplace_variable(M, k)
        res = element_influence(C, X, S=S, mach=M, kernel="constant")
        r = np.sqrt(complex(hyp(centre)))
        K1 = 2 * np.cosh(S * r) * np.exp(S * M * centre[0])
        K2 = (2 * np.cosh(S * r) - 2 * S * r * np.sinh(S * r)) * np.exp(S * M * centre[0])
        assert rel_err(res.P1, K1 * steady1 / 2) < 1e-9
        assert rel_err(res.P2, K2 * steady2 / 2) < 1e-9
        exact = element_influence(C, X, S=S, mach=M)
        assert rel_err(res.P1, exact.P1) > 1e-4     # the approximation is visible at k ≥ 0.5


# ---------------------------------------------------------------- 3. cut elements
def _planar_wing_like():
    xy = np.array([(-1.0, -0.4), (0.1, -0.5), (0.2, 0.45), (-0.9, 0.5)])
    z = 0.05 + 0.08 * xy[:, 0] + 0.06 * xy[:, 1]        # a tilted plane (N_X != 0)
    return np.column_stack([xy, z])


WING = _planar_wing_like()
CUT_CASES = [
    # (corners, collocation, S, M): planar elements cut by the cone
    (ERROR_STUDY, np.array([2.77, 0.13, 0.21]), 0j, 0.0),             # superinclined, corner cut
    (ERROR_STUDY, np.array([2.45, 0.30, 0.62]), 0j, 0.0),             # cone circle crossing 3 edges
    (WING, np.array([0.5, 0.21, 0.38]), 0j, 0.0),                      # wing-like, subinclined
    (WING, np.array([0.6, 0.0, 0.45]), 0.9j, 1.4),                    # same, unsteady
    (WING, np.array([0.25, -0.1, 0.2]), 0.5j, 2.0),                    # cone apex close above
]


def reference_cut_source_perpendicular(X):
    """Steady P1/2 = ∫ f_k/R' over the error-study element (plane X = 2, Y, Z ∈ [0, 1]) cut
    by the cone: lines Z = const, the chord |Y − Y*| < d(Z) handled by quad's algebraic
    end-point weights (weight='alg'), outer quad with the chord end-points as breaks."""
    a = X[0] - 2.0
    out = np.zeros(4)
    for k in range(4):
        def inner(z):
            d2 = a * a - (z - X[2]) ** 2
            if d2 <= 0:
                return 0.0
            d = math.sqrt(d2)
            lo, hi = max(0.0, X[1] - d), min(1.0, X[1] + d)
            if hi <= lo:
                return 0.0
            wl = -0.5 if lo == X[1] - d else 0.0
            wh = -0.5 if hi == X[1] + d else 0.0

            def g(y):
                f = (1 + SIG1[k] * (2 * y - 1)) * (1 + SIG2[k] * (2 * z - 1)) / 4
                left = (y - (X[1] - d)) if wl == 0 else 1.0
                right = ((X[1] + d) - y) if wh == 0 else 1.0
                return f * (left * right) ** -0.5

            return quad(g, lo, hi, weight="alg", wvar=(wl, wh), epsabs=1e-14, epsrel=1e-12,
                        limit=200)[0]
        pts = [p for p in (X[2] - a, X[2] + a, X[2] - (X[1] - 0.0), X[2] + X[1]) if 0 < p < 1]
        out[k] = quad(inner, 0, 1, points=pts or None, epsabs=1e-13, epsrel=1e-11, limit=200)[0]
    return out


@pytest.mark.parametrize("case", [0, 1])
def test_cut_element_source_against_scipy(case):
    """P1 on cut elements against scipy quad with algebraic end-point weights."""
    C, X, S, M = CUT_CASES[case]
    res = element_influence(C, X)
    assert res.inside == "cut"
    assert rel_err(res.P1 / 2, reference_cut_source_perpendicular(X)) < 1e-8


@pytest.mark.parametrize("case", range(len(CUT_CASES)))
def test_cut_element_finite_part_against_derivative_of_source(case):
    """P2(X*) = d/dh P1(X* + h m) at h = 0 with m = (N_X, −N_Y, −N_Z) = −N'.

    (P1's kernel depends on X − X* only, and P2's is its complete conormal derivative
    N'·∇_X, so moving X* along −N' differentiates P1 into P2 — also for S ≠ 0.) The
    source integral P1 has no finite part (weakly singular only; it is checked against
    scipy in test_cut_element_source_against_scipy); Richardson-extrapolated central
    differences of it test the finite-part machinery of P2.
    """
    C, X, S, M = CUT_CASES[case]
    C = np.asarray(C, float)
    n = np.cross(C[1] - C[0], C[3] - C[0])
    N = n / np.linalg.norm(n)
    m = np.array([N[0], -N[1], -N[2]])
    mach = M if M else None
    res = element_influence(C, X, S=S, mach=mach, order=(24, 24))
    assert res.inside == "cut"
    P1 = lambda Y: element_influence(C, Y, S=S, mach=mach, order=(24, 24)).P1  # noqa: E731
    h = 2e-3
    d1 = (P1(X + h * m) - P1(X - h * m)) / (2 * h)
    d2 = (P1(X + h / 2 * m) - P1(X - h / 2 * m)) / h
    fd = (4 * d2 - d1) / 3
    assert rel_err(res.P2, fd) < 1e-7


def test_cut_element_converges_with_order():
    C, X, _, _ = CUT_CASES[1]
    a = element_influence(C, X, order=(12, 12))
    b = element_influence(C, X, order=(28, 28))
    assert rel_err(a.P2, b.P2) < 1e-9 and rel_err(a.P1, b.P1) < 1e-10


# ---------------------------------------------------------------- 4. unsteady kernels
def test_small_S_limit_is_twice_the_steady_integrals():
    rng = np.random.default_rng(11)
    C, X = random_inside_element(rng)
    steady = element_influence(C, X)
    small = element_influence(C, X, S=1e-9j, mach=2.0)
    assert rel_err(small.P1, steady.P1) < 1e-8 and rel_err(small.P2, steady.P2) < 1e-8
    ref1, ref2 = reference_inside(C, X)       # eq. 7 kernel at S = 0: both exponentials = 1
    assert rel_err(steady.P1, ref1) < 1e-8
    assert rel_err(steady.P2, ref2) < 1e-8


def test_laplace_variable_is_the_retarded_time_of_sound():
    """e^{−SΘ±} must equal e^{−iωτ±}, τ± = d/(U ∓ a) the time sound needs to come from a
    point d upstream (with and against the stream), for PG variables on any length l."""
    M, a, l, b_ref, omega, d = 1.7, 340.0, 0.37, 0.5, 55.0, 0.8
    U = M * a
    beta = math.sqrt(M * M - 1)
    k = omega * b_ref / U
    S = laplace_variable(M, k, length_over_bref=l / b_ref)
    assert S == pytest.approx(1j * (omega * l / U) * M / beta)
    dX = d / (beta * l)                     # X* − X > 0, directly upstream: R' = dX
    for sign, speed in ((+1, U - a), (-1, U + a)):
        theta = M * dX + sign * dX
        assert np.exp(-S * theta) == pytest.approx(np.exp(-1j * omega * d / speed), rel=1e-12)


def test_exact_versus_constant_kernel_difference_grows_with_k():
    """Measured on a wing-like element one chord upstream (values printed for the report)."""
    C = np.array([(-1.0, -0.25, 0.0), (-0.75, -0.25, 0.0), (-0.75, 0.0, 0.0), (-1.0, 0.0, 0.0)])
    X = np.array([0.0, 0.0, 0.02])
    M = 1.3
    diffs = []
    for k in (0.1, 0.5, 1.0, 2.0):
        S = laplace_variable(M, k)
        ex = element_influence(C, X, S=S, mach=M)
        co = element_influence(C, X, S=S, mach=M, kernel="constant")
        diffs.append(rel_err(co.P1, ex.P1))
    print("constant-vs-exact kernel, P1 relative difference at k = 0.1, 0.5, 1, 2:", diffs)
    # eq. 12 is fine at low k and wrong by tens of percent at k ~ 1-2 on this element
    assert diffs[0] < 2e-2 and diffs[0] < diffs[1] and min(diffs[2:]) > 0.1


# ---------------------------------------------------------------- degenerate cases
FLAT = np.array([(-2.0, -1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 0.0), (-2.0, 0.0, 0.0)])


def test_collocation_point_at_own_corner_closed_form():
    # fore Mach wedge from the corner (0, 0): ∫∫ dX dY / R' = ∫0^2 min(π/2, asin(1/u)) du
    exact = math.pi / 2 + (2 * math.pi / 6 + math.log(2 + math.sqrt(3)) - math.pi / 2)
    res = element_influence(FLAT, FLAT[2])
    assert res.P1.sum().real / 2 == pytest.approx(exact, rel=1e-9)
    assert np.all(np.abs(res.P2) < 1e-12)      # flat: R·N = 0


def test_collocation_point_mid_edge_closed_form():
    # wedge from (0, −0.5): π/2 + 2 ∫_{0.5}^{2} asin(0.5/u) du
    F = lambda u: u * math.asin(0.5 / u) + 0.5 * math.log(u + math.sqrt(u * u - 0.25))  # noqa
    exact = math.pi * 0.5 + 2 * (F(2.0) - F(0.5))
    res = element_influence(FLAT, np.array([0.0, -0.5, 0.0]))
    assert res.P1.sum().real / 2 == pytest.approx(exact, rel=1e-9)


def test_corner_on_the_cone_is_continuous():
    x0 = 2 + math.hypot(0.8, 0.7)              # corner (2, 1, 1) exactly on the cone
    on = element_influence(ERROR_STUDY, [x0, 0.2, 0.3]).P2
    off = element_influence(ERROR_STUDY, [x0 - 1e-9, 0.2, 0.3]).P2
    assert rel_err(on, off) < 1e-6


def test_bad_input_raises_clear_errors():
    with pytest.raises(InputError, match="Mach-inclined"):
        element_influence([(0, 0, 0), (1, 0, 1), (1, 1, 1), (0, 1, 0)], [3, 0.5, 0.5])
    with pytest.raises(InputError, match="shape"):
        element_influence(np.zeros((3, 3)), [0, 0, 0])
    with pytest.raises(InputError, match="finite"):
        element_influence(FLAT, [np.nan, 0, 0])
    with pytest.raises(InputError, match="degenerate"):
        element_influence([(0, 0, 0), (1, 0, 0), (1, 0, 0), (0, 0, 0)], [3, 0, 0])
    with pytest.raises(InputError, match="kernel"):
        element_influence(FLAT, [1, 0, 0], kernel="cubic")
    with pytest.raises(InputError, match="mach"):
        element_influence(FLAT, [1, 0, 0], S=0.5j)
    with pytest.raises(InputError, match="mach"):
        laplace_variable(0.9, 0.1)
    with pytest.raises(InputError, match="reduced_frequency"):
        laplace_variable(1.5, -0.1)


def test_element_outside_the_cone_is_zero():
    res = element_influence(FLAT, np.array([-5.0, 0.0, 0.0]))
    assert res.inside == "outside" and not np.any(res.P1) and not np.any(res.P2)


def test_edge_tangent_to_the_cone_returns_the_mean_of_both_sides():
    # cone circle (centre (0.1, 0.2), radius 0.9 on the plane X = 2) touches the edge Y = 1
    X = np.array([2.9, 0.1, 0.2])
    at = element_influence(ERROR_STUDY, X).P2
    up = element_influence(ERROR_STUDY, X + [1e-6, 0, 0]).P2
    down = element_influence(ERROR_STUDY, X - [1e-6, 0, 0]).P2
    jump = np.max(np.abs(up - down))
    assert jump > 1.0                                  # P2 really jumps here
    assert np.max(np.abs(at - 0.5 * (up + down))) < 1e-4 * jump
