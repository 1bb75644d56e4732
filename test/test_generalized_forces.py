"""Generalized forces with first-order piston theory on simply supported plate modes
against the closed-form integrals, by both transfer routes.

Modes φ_mn = sin(mπx/a)·sin(nπy/b) on [0, a] × [0, b]. With Δp_j/q = −(4/M)(∂φ_j/∂x +
i(k/b_r)φ_j) (no thickness, both surfaces), Q_ij = ∫ φ_i Δp_j/q dA is, for i = (m, n),
j = (r, s), by sin A cos B = ½[sin(A+B) + sin(A−B)]:

    Q_ij = −(4/M)·[ m·r·b/(m² − r²) if m + r odd else 0 ]·δ_ns − i(k/b_r)(4/M)(ab/4)·δ_ij.
"""
import math

import numpy as np
import pytest

from solver_core.validation.exact.piston_sine_modes import piston_q_sine_modes
from solver_core.validation.exact.piston_sine_modes import sin_modes as reference_sin_modes
from solver_core.aero.piston import PistonAeroModel, structured_quads
from solver_core.coupling.generalized_forces import generalized_forces
from solver_core.coupling.shape_transfer import (CouplingInputError, ModesAtPoints,
                                                 modes_at_points)

A, B = 1.0, 0.8
MODES = [(1, 1), (2, 1), (3, 1), (4, 1), (1, 2), (2, 2)]


def plate_nodes(n_x, n_y):
    """Nodes with index i·(n_y+1) + j (the piston model's structured ordering)."""
    x, y = np.meshgrid(np.linspace(0, A, n_x + 1), np.linspace(0, B, n_y + 1), indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()]), structured_quads(n_x, n_y)


def sin_modes(xy):
    return reference_sin_modes(xy, MODES, A, B)


def closed_form(mach, k, b_ref):
    return piston_q_sine_modes(mach, k, b_ref, MODES, A, B)


def piston_on_plate(n_x=40, n_y=32):
    xy, quads = plate_nodes(n_x, n_y)
    return PistonAeroModel(node_xy=xy, quads=quads, thickness=False)


@pytest.mark.parametrize("mach,k", [(2.0, 0.0), (3.0, 0.5), (1.5, 1.2)])
def test_piston_sin_modes_exact_shapes(mach, k):
    """Bilinear interpolation of w_a: second-order convergence to the closed form,
    max error 1.5 % of max |Q| on 40 × 32 elements (the (4,1)–(3,1) entry, 10
    elements per half wave), and Richardson-extrapolated error under 0.1 %."""
    ref = closed_form(mach, k, 0.5)
    q = {}
    for n in (20, 40):
        model = piston_on_plate(n, int(0.8 * n))
        w, s = sin_modes(model.points)
        q[n] = generalized_forces(model, ModesAtPoints(w, s), mach, k, 0.5)
    err = {n: np.abs(q[n] - ref).max() / np.abs(ref).max() for n in q}
    order = math.log2(err[20] / err[40])
    extrapolated = np.abs((4 * q[40] - q[20]) / 3 - ref).max() / np.abs(ref).max()
    print(f"M={mach} k={k}: error 20x16 {err[20]:.2e}, 40x32 {err[40]:.2e}, order {order:.2f},"
          f" extrapolated {extrapolated:.1e}")
    assert err[40] < 0.015
    assert 1.9 < order < 2.1
    assert extrapolated < 1e-3


class AnalyticPlateModes:
    """A structural model on the same plate whose nodal data are the exact sin modes;
    ``sample`` is the exact mode, so the spline route is checked against the truth."""

    def __init__(self, n_x, n_y):
        xy, _ = plate_nodes(n_x, n_y)
        self.node_xyz = np.column_stack([xy, np.zeros(len(xy))])
        self.displacement, self.slope_x = sin_modes(xy)

    def sample(self, x, y):
        w, s = sin_modes(np.column_stack([x, y]))
        return type("S", (), {"deflection": w, "slope_x": s, "slope_y": None})


def test_piston_sin_modes_through_the_spline():
    """Structure on a 16 × 12 grid, aero on 40 × 32: eq. 29–30 route to the closed form."""
    model = piston_on_plate()
    structure = AnalyticPlateModes(16, 12)
    modes = modes_at_points(structure, model.points, transfer="spline")
    ref = closed_form(2.0, 0.4, 0.5)
    q = generalized_forces(model, modes, 2.0, 0.4, 0.5)
    err = np.abs(q - ref).max() / np.abs(ref).max()
    print(f"spline route: max |Q − closed form| / max |Q| = {err:.2e}")
    assert err < 0.02
    direct = generalized_forces(model, modes_at_points(structure, model.points,
                                                       transfer="direct"), 2.0, 0.4, 0.5)
    assert np.abs(direct - ref).max() / np.abs(ref).max() < 0.015


def test_spline_and_direct_shape_functions_agree_on_a_plate_model():
    """A ModalModel on bilinear quads with the sin modes as nodal data: its own
    shape-function sampling and the spline through its nodes converge to each other
    (both are O(h²) in w; the spline's slope error is largest near the edges)."""
    from solver_core.structure.modal import ModalModel

    rng = np.random.default_rng(7)
    pts = rng.uniform([0.02, 0.02], [A - 0.02, B - 0.02], size=(200, 2))
    diff = {}
    for n_x, n_y in ((20, 16), (40, 32)):
        xy, quads = plate_nodes(n_x, n_y)
        w, s = sin_modes(xy)
        n = len(MODES)
        modal = ModalModel(frequencies_hz=np.arange(1.0, n + 1), modal_mass=np.eye(n),
                           modal_stiffness=np.eye(n),
                           node_xyz=np.column_stack([xy, np.zeros(len(xy))]),
                           displacement=w, slope_x=s, slope_y=np.zeros_like(s), elements=quads)
        by_spline = modes_at_points(modal, pts, transfer="spline")
        by_shape = modes_at_points(modal, pts, transfer="direct")
        diff[n_x] = (np.abs(by_spline.deflection - by_shape.deflection).max(),
                     (np.abs(by_spline.slope_x - by_shape.slope_x).max(axis=0)
                      / np.abs(s).max(axis=0)).max())
        print(f"{n_x}x{n_y}: spline vs shape functions |dw| max {diff[n_x][0]:.2e}, "
              f"slope max rel {diff[n_x][1]:.2e}")
    assert diff[40][0] < 0.015 and diff[40][1] < 0.035
    assert diff[20][0] > 3 * diff[40][0]


def test_mismatched_mode_arrays_are_refused():
    model = piston_on_plate(4, 4)
    with pytest.raises(CouplingInputError, match="mode arrays"):
        generalized_forces(model, ModesAtPoints(np.ones((3, 2)), np.ones((3, 2))), 2.0, 0.1, 0.5)
    with pytest.raises(CouplingInputError, match="transfer = 'nearest'"):
        modes_at_points(AnalyticPlateModes(4, 4), model.points, transfer="nearest")
    with pytest.raises(CouplingInputError, match="n_modes = 9"):
        modes_at_points(AnalyticPlateModes(4, 4), model.points, n_modes=9)


def test_downwash_of_eq_31():
    """w_a/U = ∂w/∂x + (iω/U)w with ω/U = k/b: plunge h gives i(k/b)h, pitch θ about x_p
    (w = −θ(x − x_p)) gives −θ − i(k/b)θ(x − x_p)."""
    from solver_core.coupling.shape_transfer import downwash_over_speed

    x = np.linspace(0.0, 1.0, 5)
    k, b, xp = 0.4, 0.5, 0.25
    modes = ModesAtPoints(np.column_stack([np.ones(5), -(x - xp)]),
                          np.column_stack([np.zeros(5), -np.ones(5)]))
    wa = downwash_over_speed(modes, k, b)
    np.testing.assert_allclose(wa[:, 0], 1j * k / b)
    np.testing.assert_allclose(wa[:, 1], -1 - 1j * (k / b) * (x - xp))
