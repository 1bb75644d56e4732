"""Mode-shape sampling and slope signs.

pyfe3d's plate has displacements u + z r_y, v − z r_x (quad4.pyx docstring), so the
shear-free (thin-plate) state has ∂w/∂x = −r_y and ∂w/∂y = r_x; the tests check the
stored slopes against finite differences of the deflection itself."""
import numpy as np
import pytest

from solver_core.structure import SamplingError, StructureInputError, load_modes, save_modes, solve_modes
from solver_core.structure.mesh import plate_from_grid
from solver_core.structure.modal import ModalModel


@pytest.fixture(scope="module")
def swept_modes():
    # a 20 deg swept, tapered plate, 1 mm thick aluminium, clamped at y = 0
    n_chord, n_span = 12, 18
    xi, eta = np.meshgrid(np.linspace(0, 1, n_chord + 1), np.linspace(0, 1, n_span + 1))
    y = 0.5 * eta
    chord = 0.3 - 0.1 * eta
    x = np.tan(np.radians(20)) * y + chord * xi
    model = plate_from_grid(x, y, np.full(x.shape, 1e-3), youngs_modulus=70e9,
                            poisson_ratio=0.33, density=2700.0)
    return solve_modes(model, 4), x, y


def test_sample_at_nodes_equals_nodal_values(swept_modes):
    modes, _, _ = swept_modes
    s = modes.sample(modes.node_xyz[:, 0], modes.node_xyz[:, 1])
    assert np.allclose(s.deflection, modes.displacement, atol=1e-12 * np.abs(modes.displacement).max())
    assert np.allclose(s.slope_x, modes.slope_x, atol=1e-12 * np.abs(modes.slope_x).max())
    assert np.allclose(s.slope_y, modes.slope_y, atol=1e-12 * np.abs(modes.slope_y).max())


def test_slopes_match_finite_differences_of_w(swept_modes):
    modes, x, y = swept_modes
    # element centres away from the outline
    xc = 0.25 * (x[:-1, :-1] + x[1:, :-1] + x[:-1, 1:] + x[1:, 1:])[1:-1, 1:-1].ravel()
    yc = 0.25 * (y[:-1, :-1] + y[1:, :-1] + y[:-1, 1:] + y[1:, 1:])[1:-1, 1:-1].ravel()
    h = 1e-4
    dwdx = (modes.sample(xc + h, yc).deflection - modes.sample(xc - h, yc).deflection) / (2 * h)
    dwdy = (modes.sample(xc, yc + h).deflection - modes.sample(xc, yc - h).deflection) / (2 * h)
    s = modes.sample(xc, yc)
    for fd, slope in ((dwdx, s.slope_x), (dwdy, s.slope_y)):
        for k in range(modes.n_modes):
            scale = np.abs(fd[:, k]).max()
            # same sign and size: at element centres the thin-plate (shear-free)
            # rotations equal the slope of the bilinear w (measured: within 0.16 % of
            # the peak); a sign error would show as a 200 % difference
            assert np.corrcoef(fd[:, k], slope[:, k])[0, 1] > 0.999
            assert np.abs(fd[:, k] - slope[:, k]).max() < 0.01 * scale


def test_point_outside_is_a_clear_error(swept_modes):
    modes, _, _ = swept_modes
    with pytest.raises(SamplingError, match=r"point 1 \(x = 5.0 m, y = 0.1 m\) lies outside"):
        modes.sample([0.1, 5.0], [0.1, 0.1])
    with pytest.raises(SamplingError, match=r"outside the structure"):
        modes.sample([0.05], [-0.01])


def test_save_and_load_round_trip(tmp_path, swept_modes):
    modes, _, _ = swept_modes
    path = tmp_path / "modes.npz"
    save_modes(modes, path)
    assert [p.name for p in tmp_path.iterdir()] == ["modes.npz"]       # no temp file left
    back = load_modes(path)
    assert isinstance(back, ModalModel) and back.source == modes.source
    for name in ("frequencies_hz", "modal_mass", "displacement", "slope_x", "slope_y", "elements"):
        assert np.array_equal(getattr(back, name), getattr(modes, name))
    (tmp_path / "other.npz").write_bytes(b"not an npz")
    with pytest.raises(StructureInputError, match=r"other.npz.*not a modes .npz file"):
        load_modes(tmp_path / "other.npz")
    with pytest.raises(StructureInputError, match=r"not found"):
        load_modes(tmp_path / "absent.npz")


def test_bad_mode_count_and_thickness():
    s = np.linspace(0, 0.1, 3)
    x, y = np.meshgrid(s, s)
    with pytest.raises(StructureInputError, match=r"thickness: zero everywhere"):
        plate_from_grid(x, y, np.zeros(x.shape), youngs_modulus=1e9, poisson_ratio=0.3, density=1.0)
    with pytest.raises(StructureInputError, match=r"thickness = -0.001 m"):
        plate_from_grid(x, y, np.full(x.shape, -1e-3), youngs_modulus=1e9, poisson_ratio=0.3, density=1.0)
    model = plate_from_grid(x, y, np.full(x.shape, 1e-3), youngs_modulus=1e9, poisson_ratio=0.3, density=1.0)
    with pytest.raises(StructureInputError, match=r"n_modes = 0"):
        solve_modes(model, 0)
    with pytest.raises(StructureInputError, match=r"n_modes = 50: the model has only"):
        solve_modes(model, 50)


def test_linear_fields_are_reproduced_at_random_points():
    # bilinear (and linear-triangle) interpolation reproduces a + b x + c y exactly on
    # any element shape; checks the point location and the inverse bilinear map
    from solver_core.structure.sampling import interpolate, locate_points
    rng = np.random.default_rng(3)
    n = 6
    s = np.linspace(0.0, 1.0, n + 1)
    x, y = np.meshgrid(s, s)
    x = x + 0.25 / n * np.sin(2 * np.pi * x) * np.sin(np.pi * y)
    y = y + 0.25 / n * np.sin(np.pi * x) * np.sin(2 * np.pi * y) + 0.3 * x
    node = np.arange(x.size).reshape(x.shape)
    quads = np.stack([node[:-1, :-1], node[:-1, 1:], node[1:, 1:], node[1:, :-1]], -1).reshape(-1, 4)
    # split one column of quads into triangles
    tris = [[q[0], q[1], q[2], -1] for q in quads[::n]] + [[q[0], q[2], q[3], -1] for q in quads[::n]]
    elements = np.vstack([np.delete(quads, np.s_[::n], axis=0), tris])
    xy = np.column_stack([x.ravel(), y.ravel()])
    field = np.column_stack([1.0 + 2.0 * xy[:, 0] - 3.0 * xy[:, 1], xy[:, 0]])
    # random points: random natural coordinates in random elements
    e = rng.integers(0, len(quads), 300)
    xi, eta = rng.uniform(-1, 1, (2, 300))
    sx, se = np.array([-1, 1, 1, -1.0]), np.array([-1, -1, 1, 1.0])
    shape = 0.25 * (1 + sx * xi[:, None]) * (1 + se * eta[:, None])
    points = np.einsum("pi,pik->pk", shape, xy[quads[e]])
    index, weights = locate_points(xy, elements, points)
    assert np.allclose(weights.sum(axis=1), 1.0)
    values = interpolate(elements, index, weights, field)
    expected = np.column_stack([1.0 + 2.0 * points[:, 0] - 3.0 * points[:, 1], points[:, 0]])
    assert np.allclose(values, expected, atol=1e-10)
