"""planform_grid: shape, mapping onto the planform, breaks as grid lines, spacing."""
import math

import numpy as np
import pytest

from solver_core.wing import Planform, WingError, chord_fractions, planform_grid
from solver_core.wing.grid import segment_counts

SWEPT = Planform(2.0, 1.0, 3.0, math.radians(30.0))


def test_shape_and_corners():
    x, y = planform_grid(SWEPT, 8, 5)
    assert x.shape == y.shape == (6, 9)
    t30 = math.tan(math.radians(30.0))
    assert (x[0, 0], y[0, 0]) == (0.0, 0.0)
    assert x[0, -1] == pytest.approx(2.0)
    assert x[-1, 0] == pytest.approx(3.0 * t30)
    assert x[-1, -1] == pytest.approx(3.0 * t30 + 1.0)
    assert y[-1, 0] == pytest.approx(3.0)
    assert np.all(SWEPT.contains(x, y))
    # uniform: rows equally spaced in y, columns equally spaced in chord fraction
    assert np.diff(y[:, 0]) == pytest.approx(np.full(5, 0.6))
    xi = (x - SWEPT.leading_edge_x(y)) / SWEPT.chord(y)
    assert xi == pytest.approx(np.broadcast_to(np.linspace(0, 1, 9), xi.shape))


@pytest.mark.parametrize("n_chord", [3, 7, 16, 25])
def test_breaks_are_grid_lines(n_chord):
    breaks = (0.125, 0.875)
    x, y = planform_grid(SWEPT, n_chord, 4, chord_breaks=breaks, chord_spacing="cosine")
    xi = (x - SWEPT.leading_edge_x(y)) / SWEPT.chord(y)
    for b in breaks:
        assert np.min(np.abs(xi[0] - b)) < 1e-14
        column = np.argmin(np.abs(xi[0] - b))
        assert xi[:, column] == pytest.approx(np.full(5, b), abs=1e-14)
    assert np.all(np.diff(xi[0]) > 0)
    assert x.shape[1] == n_chord + 1


def test_proportional_distribution():
    assert segment_counts(16, [0.125, 0.75, 0.125]) == [2, 12, 2]
    assert segment_counts(3, [0.01, 0.98, 0.01]) == [1, 1, 1]
    assert segment_counts(10, [0.5, 0.5]) == [5, 5]
    xi = chord_fractions(16, "uniform", (0.125, 0.875))
    assert np.diff(xi) == pytest.approx(np.full(16, 1 / 16))


def test_cosine_spacing_clusters_at_segment_ends():
    xi = chord_fractions(8, "cosine")
    expected = 0.5 * (1 - np.cos(np.pi * np.arange(9) / 8))
    assert xi == pytest.approx(expected, abs=1e-15)
    x, y = planform_grid(SWEPT, 2, 4, span_spacing="cosine")
    assert y[:, 0] / 3.0 == pytest.approx(0.5 * (1 - np.cos(np.pi * np.arange(5) / 4)))


def test_delta_tip_row_collapses():
    delta = Planform(6.0, 0.0, 6.0, math.radians(45.0))
    x, y = planform_grid(delta, 4, 3)
    assert x[-1] == pytest.approx(np.full(5, 6.0))


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_chord=0), r"n_chord = 0: must be an integer >= 1"),
    (dict(n_span=2.5), r"n_span = 2.5: must be an integer >= 1"),
    (dict(chord_spacing="log"), r"chord_spacing = 'log': must be one of uniform, cosine"),
    (dict(span_spacing="tanh"), r"span_spacing = 'tanh'"),
    (dict(chord_breaks=(1.2,)), r"chord_breaks = 1.2: every break must be in \(0, 1\)"),
    (dict(n_chord=2, chord_breaks=(0.2, 0.8)), r"n_chord = 2: must be >= 3"),
])
def test_bad_arguments(kwargs, match):
    args = dict(n_chord=4, n_span=4)
    args.update(kwargs)
    with pytest.raises(WingError, match=match):
        planform_grid(SWEPT, **args)


def _segment_linearity_error(wing, x, y):
    """Largest |t(mid) - mean(t(ends))| over every grid interval along every row: zero
    (to rounding) iff no interval straddles a thickness kink, the thickness being
    piecewise linear along the chord for a plate."""
    xm = 0.5 * (x[:, 1:] + x[:, :-1])
    t = wing.thickness_at(x, y)
    tm = wing.thickness_at(xm, y[:, 1:])
    return np.max(np.abs(tm - 0.5 * (t[:, 1:] + t[:, :-1])))


def test_delta_grid_lines_follow_the_absolute_bevel():
    import pathlib
    from solver_core.wing import load_wing
    wing = load_wing(pathlib.Path(__file__).resolve().parents[1] / "config" / "wings"
                     / "delta45_magnesium.yaml")
    t_max = 0.034 * 0.0254
    x, y = planform_grid(wing.planform, 16, 24, chord_breaks=wing.chord_breaks_at)
    # the bevel ends 1/8 in normal to the LE: streamwise 0.125 in * sqrt(2) behind it
    bevel = 0.125 * 0.0254 * math.sqrt(2.0)
    chord = wing.planform.chord(y[:, 0])
    rows = chord > bevel                       # stations where the bevel ends on the chord
    assert (x[rows, 1] - wing.planform.leading_edge_x(y[rows, 0])) == pytest.approx(bevel)
    assert wing.thickness_at(x[rows, 1], y[rows, 1]) == pytest.approx(np.full(rows.sum(), t_max))
    assert _segment_linearity_error(wing, x, y) < 1e-12 * t_max
    # with the root fraction only, outboard intervals straddle the kink
    x0, y0 = planform_grid(wing.planform, 16, 24, chord_breaks=wing.chord_breaks)
    assert _segment_linearity_error(wing, x0, y0) > 0.05 * t_max
    assert np.all(np.diff(x, axis=1)[:-1] > 0)  # columns ordered on every row but the tip


def test_track_breaks_fills_and_bounds():
    from solver_core.wing.grid import track_breaks
    rows = np.array([[0.2, 0.8], [0.3, 0.7], [np.nan, np.nan], [0.6, 0.55], [0.01, 0.99]])
    out = track_breaks(rows)
    assert out[1].tolist() == [0.3, 0.7]
    assert out[2].tolist() == [0.3, 0.7]           # absent: keeps the row before
    # bounds: 3/4 of the way to the midpoint 0.5 -> 0.2 + 0.225 = 0.425 and 0.575;
    # 3/4 of the way to the edges -> 0.05 and 0.95
    assert out[3] == pytest.approx([0.425, 0.575])
    assert out[4] == pytest.approx([0.05, 0.95])
    with pytest.raises(WingError, match=r"chord_breaks = \[nan\]: the breaks at the root"):
        track_breaks(np.array([[np.nan]]))


def test_callable_breaks_shape_checked():
    with pytest.raises(WingError, match=r"chord_breaks = \(5,\): the function must return"):
        planform_grid(SWEPT, 4, 4, chord_breaks=lambda y: np.zeros(5))


def test_overlapping_absolute_bevels_on_a_clipped_delta():
    from solver_core.wing import load_wing_dict
    wing = load_wing_dict({
        "name": "clipped", "units": "SI",
        "planform": {"root_chord": 1.0, "tip_chord": 0.1, "semispan": 1.0,
                     "leading_edge_sweep_deg": 40.0},
        "thickness": {"kind": "plate", "max_thickness": 0.01,
                      "leading_edge_bevel_width": 0.2, "trailing_edge_bevel_width": 0.1,
                      "bevel_width_measured": "streamwise"},
        "material": {"youngs_modulus": 7e10, "poisson_ratio": 0.3, "density": 2700.0},
        "structural_mesh": {"n_chord": 10, "n_span": 10},
        "aero_mesh": {"n_chord": 10, "n_span": 10}})
    y = np.array([0.0, 0.5, 0.8])        # chords 1.0, 0.55, 0.28 (< 0.3: bevels overlap)
    kinks = wing.chord_breaks_at(y)
    assert kinks[0] == pytest.approx([0.2, 0.9])
    assert kinks[1] == pytest.approx([0.2 / 0.55, 1 - 0.1 / 0.55])
    assert np.isnan(kinks[2]).all()
    x, yy = planform_grid(wing.planform, 10, 10, chord_breaks=wing.chord_breaks_at)
    assert np.all(np.diff(x, axis=1) > 0)
    # no interval straddles a kink where the kinks move less than BREAK_TRAVEL toward
    # the midpoint between them (chord >= 0.45 here; at 0.37 the LE kink, at 0.54, is
    # held at 0.2 + 0.75 * (0.55 - 0.2) = 0.4625)
    ok = wing.planform.chord(yy[:, 0]) >= 0.45
    assert ok.sum() == 7
    assert _segment_linearity_error(wing, x[ok], yy[ok]) < 1e-14
