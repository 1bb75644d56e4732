"""Plate elements and natural modes against plate theory (references from outside the code).

Cantilever square plate, ν = 0.3: λ = ω a² √(ρh/D), converged values 3.471, 8.507,
21.29, 27.20, 30.96 (Leissa, NASA SP-160, Table 4.53; Ritz upper bounds 3.4917,
8.5246, 21.429, 27.331, 31.111).
"""
import numpy as np
import pytest

from solver_core.structure.mesh import plate_from_grid
from solver_core.structure.mitc4_shear import shear_stiffness, shear_stiffness_reference
from solver_core.structure.modes import solve_modes
from solver_core.structure.section import shell_property, thickness_moments

LEISSA = np.array([3.471, 8.507, 21.29, 27.20, 30.96])
E, NU, RHO, H, A = 70e9, 0.3, 2700.0, 1e-3, 1.0
D = E * H**3 / (12 * (1 - NU**2))


def square_plate_lambda(n: int) -> np.ndarray:
    s = np.linspace(0.0, A, n + 1)
    x, y = np.meshgrid(s, s)                     # rows: span stations, clamped at y = 0
    model = plate_from_grid(x, y, np.full(x.shape, H), youngs_modulus=E, poisson_ratio=NU,
                            density=RHO)
    return solve_modes(model, 5).omega * A**2 * np.sqrt(RHO * H / D)


def test_cantilever_square_plate_converges_to_leissa():
    errors = []
    for n in (8, 16, 24):
        errors.append(np.abs(square_plate_lambda(n) / LEISSA - 1.0))
    errors = np.array(errors)
    # measured: max error 3.6 % (8x8), 0.89 % (16x16), 0.38 % (24x24)
    assert np.all(np.diff(errors, axis=0) < 0), errors          # every mode improves
    assert errors[-1].max() < 0.01, errors[-1]
    # the element converges from above like an FE upper bound: well inside Leissa's
    # Ritz bounds is not required, only not below the converged values by > 0.1 %
    assert (errors[-1] > -1e-3).all()


@pytest.mark.slow
def test_cantilever_square_plate_fine_mesh():
    lam = square_plate_lambda(32)
    assert np.abs(lam / LEISSA - 1.0).max() < 0.0025, lam   # measured 0.20 %


def test_thickness_moments_closed_form():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    # bevel element t = s (s across the element): <t> = 1/2, <t^3> = 1/4
    assert thickness_moments(square, [0, 0, 1, 1]) == pytest.approx((0.5, 0.25), rel=1e-14)
    # a skewed trapezoid: compare with a brute-force midpoint rule of the bilinear field
    quad = np.array([[0, 0], [2.0, 0], [1.6, 1.0], [0.3, 1.2]])
    t = np.array([1.0, 0.2, 0.7, 0.0])
    n = 400
    g = (np.arange(n) + 0.5) / n * 2 - 1
    xi, eta = np.meshgrid(g, g)
    sx, se = np.array([-1, 1, 1, -1.0]), np.array([-1, -1, 1, 1.0])
    shape = 0.25 * (1 + sx[:, None, None] * xi) * (1 + se[:, None, None] * eta)
    dxi = 0.25 * sx[:, None, None] * (1 + se[:, None, None] * eta)
    deta = 0.25 * se[:, None, None] * (1 + sx[:, None, None] * xi)
    jac = (np.tensordot(quad[:, 0], dxi, 1) * np.tensordot(quad[:, 1], deta, 1)
           - np.tensordot(quad[:, 1], dxi, 1) * np.tensordot(quad[:, 0], deta, 1))
    tg = np.tensordot(t, shape, 1)
    expected = ((jac * tg).sum() / jac.sum(), (jac * tg**3).sum() / jac.sum())
    assert thickness_moments(quad, t) == pytest.approx(expected, rel=1e-5)
    # linear triangle t = (1, 0, 0): <t> = 1/3, <t^3> = 1/10 (∫L1^3 dA = A/10)
    assert thickness_moments(square[:3], [1.0, 0, 0]) == pytest.approx((1 / 3, 0.1))


def test_shell_property_uses_integrated_cube():
    prop = shell_property(0.5e-3, 0.25e-9, E, NU, RHO)
    assert prop.D11 == pytest.approx(E * 0.25e-9 / (12 * (1 - NU**2)), rel=1e-12)
    assert prop.A11 == pytest.approx(E * 0.5e-3 / (1 - NU**2), rel=1e-12)
    assert prop.intrho == pytest.approx(RHO * 0.5e-3)
    assert prop.intrhoz2 == pytest.approx(RHO * 0.25e-9 / 12)


def test_mitc4_kernel_matches_reference_on_random_quads():
    rng = np.random.default_rng(7)
    base = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    for _ in range(20):
        xy = base * rng.uniform(0.2, 3.0, 2) + 0.15 * rng.standard_normal((4, 2))
        rigidity = rng.uniform(1e3, 1e7)
        ref = shear_stiffness_reference(xy, rigidity)
        assert np.allclose(shear_stiffness(xy, rigidity), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_mitc4_rigid_motions_have_no_shear_energy_and_hourglass_has():
    xy = np.array([[0, 0], [1.3, 0.1], [1.1, 0.9], [-0.2, 1.0]])
    k = shear_stiffness(xy, 1.0)
    scale = np.abs(k).max()
    translation = np.tile([1.0, 0, 0], 4)
    # rotation about x: w = y, r_x = 1 (w,y - r_x = 0); about y: w = x, r_y = -1
    about_x = np.ravel([[y, 1.0, 0.0] for x, y in xy])
    about_y = np.ravel([[x, 0.0, -1.0] for x, y in xy])
    for u in (translation, about_x, about_y):
        assert abs(u @ k @ u) < 1e-12 * scale
    hourglass = np.tile([1.0, 0, 0], 4) * np.repeat([1.0, -1.0, 1.0, -1.0], 3)
    assert hourglass @ k @ hourglass > 0.1 * scale


def test_symmetric_matrices_and_mass_normalisation():
    s = np.linspace(0.0, 0.3, 5)
    x, y = np.meshgrid(s, s)
    model = plate_from_grid(x, y, np.full(x.shape, 2e-3), youngs_modulus=E, poisson_ratio=NU,
                            density=RHO)
    modes = solve_modes(model, 4, include_membrane=True)
    assert np.allclose(modes.modal_mass, np.eye(4), atol=1e-10)
    assert np.allclose(modes.modal_stiffness, np.diag(modes.omega**2), rtol=1e-8,
                       atol=1e-8 * modes.omega.max() ** 2)
    # the transverse-only solve of a flat plate gives the same bending modes
    bending = solve_modes(model, 4)
    assert np.allclose(bending.frequencies_hz, modes.frequencies_hz, rtol=1e-9)


def test_distorted_mesh_still_converges_to_leissa():
    # interior nodes moved by up to 30 % of the spacing (boundary kept): general
    # quadrilaterals, not parallelograms, through the MITC4 and section integrals
    n = 16
    s = np.linspace(0.0, A, n + 1)
    x, y = np.meshgrid(s, s)
    amplitude = 0.3 * A / n
    xd = x + amplitude * np.sin(2 * np.pi * x) * np.sin(np.pi * y)
    yd = y + amplitude * np.sin(np.pi * x) * np.sin(2 * np.pi * y)
    model = plate_from_grid(xd, yd, np.full(x.shape, H), youngs_modulus=E, poisson_ratio=NU,
                            density=RHO)
    lam = solve_modes(model, 5).omega * A**2 * np.sqrt(RHO * H / D)
    assert np.abs(lam / LEISSA - 1).max() < 0.01, lam          # measured 0.88 %


def test_modes_are_bit_reproducible():
    """Two solves of the same model give identical arrays (ARPACK is started from a fixed
    vector), so a rebuilt Q table keeps its content hash, the table's identity."""
    from solver_core.structure import build_plate_model, solve_modes
    from solver_core.wing import load_wing

    wing = load_wing("config/wings/ha145_aluminium.yaml")
    first = solve_modes(build_plate_model(wing), 4)
    second = solve_modes(build_plate_model(wing), 4)
    assert np.array_equal(first.frequencies_hz, second.frequencies_hz)
    assert np.array_equal(first.modal_stiffness, second.modal_stiffness)
    assert np.array_equal(first.displacement, second.displacement)
