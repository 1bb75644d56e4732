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
