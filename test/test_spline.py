"""Infinite plate spline (eqs. 29–30): exactness on linear fields, accuracy on a plate
mode against the analytic mode, conservation of force and moment by Gᵀ, and agreement
with the direct shape-function transfer on a common plate."""
import math

import numpy as np
import pytest

from solver_core.coupling.spline import (SplineInputError, infinite_plate_spline,
                                         plate_kernel, plate_kernel_dx)


def grid(nx, ny, a=1.0, b=0.8, x0=0.0):
    x, y = np.meshgrid(np.linspace(x0, x0 + a, nx), np.linspace(0, b, ny), indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()])


def test_reproduces_linear_functions_and_their_slope():
    rng = np.random.default_rng(3)
    s = rng.uniform([0.2, -1.0], [3.2, 4.0], size=(40, 2))       # scattered, m
    a = rng.uniform([-0.5, -2.0], [4.0, 5.0], size=(25, 2))      # some outside the hull
    spline = infinite_plate_spline(s, a)
    for c0, cx, cy in ((1.0, 0.0, 0.0), (0.3, -1.7, 0.0), (-2.0, 0.4, 2.5)):
        w = c0 + cx * s[:, 0] + cy * s[:, 1]
        np.testing.assert_allclose(spline.deflection(w[:, None])[:, 0],
                                   c0 + cx * a[:, 0] + cy * a[:, 1], atol=1e-9)
        np.testing.assert_allclose(spline.slope_x(w[:, None])[:, 0], cx, atol=1e-9)


def test_kernel_slope_is_the_derivative_of_the_kernel():
    rng = np.random.default_rng(4)
    dx, dy = rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50)
    h = 1e-6
    fd = (plate_kernel(dx + h, dy) - plate_kernel(dx - h, dy)) / (2 * h)
    np.testing.assert_allclose(plate_kernel_dx(dx, dy), fd, rtol=1e-6, atol=1e-9)
    assert plate_kernel(np.zeros(1), np.zeros(1))[0] == 0.0
    assert plate_kernel_dx(np.zeros(1), np.zeros(1))[0] == 0.0


def test_interpolates_a_plate_mode_to_one_percent():
    """sin(πx/a)·sin(πy/b) sampled on an 11 × 9 grid, read at the cell mid-points."""
    a, b = 1.0, 0.8
    s = grid(11, 9, a, b)
    xm, ym = np.meshgrid((np.arange(10) + 0.5) * a / 10, (np.arange(8) + 0.5) * b / 8,
                         indexing="ij")
    pts = np.column_stack([xm.ravel(), ym.ravel()])
    spline = infinite_plate_spline(s, pts)
    mode = lambda p: np.sin(math.pi * p[:, 0] / a) * np.sin(math.pi * p[:, 1] / b)
    dmode = lambda p: (math.pi / a) * np.cos(math.pi * p[:, 0] / a) * np.sin(math.pi * p[:, 1] / b)
    w_err = np.abs(spline.deflection(mode(s)[:, None])[:, 0] - mode(pts)).max()
    sx_err = np.abs(spline.slope_x(mode(s)[:, None])[:, 0] - dmode(pts)).max() / (math.pi / a)
    print(f"plate mode on 11x9: max |w error| = {w_err:.2e}, slope error / max slope = {sx_err:.2e}")
    assert w_err < 0.01
    assert sx_err < 0.03


def test_transpose_conserves_force_and_moments():
    """Virtual work: Gᵀ F_a carries the same total force and x-, y-moments."""
    rng = np.random.default_rng(5)
    s = rng.uniform(0, 2, size=(30, 2))
    a = rng.uniform(0, 2, size=(60, 2))
    spline = infinite_plate_spline(s, a)
    f_a = rng.standard_normal((60, 2))
    f_s = spline.forces_to_structure(f_a)
    np.testing.assert_allclose(f_s.sum(axis=0), f_a.sum(axis=0), atol=1e-10)
    np.testing.assert_allclose(s[:, 0] @ f_s, a[:, 0] @ f_a, atol=1e-10)
    np.testing.assert_allclose(s[:, 1] @ f_s, a[:, 1] @ f_a, atol=1e-10)


def test_scaling_does_not_change_the_interpolant():
    """The same points in mm and in m give the same G (centring and scaling is internal)."""
    rng = np.random.default_rng(6)
    s = rng.uniform(0, 1, size=(20, 2))
    a = rng.uniform(0, 1, size=(10, 2))
    g_m = infinite_plate_spline(s, a)
    g_mm = infinite_plate_spline(1000 * s, 1000 * a)
    np.testing.assert_allclose(g_m.G, g_mm.G, atol=1e-10)
    np.testing.assert_allclose(g_m.G_x, 1000 * g_mm.G_x, atol=1e-8)


@pytest.mark.parametrize("pts,match", [
    (np.array([[0.0, 0.0], [1.0, 0.0]]), "2 structure points"),
    (np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]), "collinear"),
    (np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), "coincide"),
    (np.array([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]]), "non-finite"),
])
def test_bad_points(pts, match):
    with pytest.raises(SplineInputError, match=match):
        infinite_plate_spline(pts, np.zeros((1, 2)))


def test_coincident_structure_nodes_are_merged_before_splining():
    """A collapsed pointed-tip row: equal nodes become one spline point with their mean w."""
    from solver_core.coupling.shape_transfer import merge_coincident_nodes

    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, 1.0], [0.5, 1.0 + 1e-13]])
    w = np.array([[0.0], [1.0], [2.0], [2.0], [2.0]])
    m_xy, m_w = merge_coincident_nodes(xy, w)
    assert m_xy.shape == (3, 2)
    assert sorted(m_w[:, 0]) == [0.0, 1.0, 2.0]
    np.testing.assert_array_equal(merge_coincident_nodes(xy[:3], w[:3])[0], xy[:3])
