"""Structured grids of chordwise and spanwise fractions mapped onto a planform.

A grid point (i, j) sits at span fraction η_i and chord fraction ξ_j:
y = η_i·s, x = x_le(y) + ξ_j·c(y) (docs/NOTATION.md). Chord fractions listed in
``chord_breaks`` (bevel ends, ridges: where the thickness has kinks) are always grid
lines, so that no element or panel straddles a kink.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from solver_core.wing.errors import require
from solver_core.wing.planform import Planform

__all__ = ["planform_grid", "chord_fractions", "segment_counts", "fractions", "track_breaks"]

SPACINGS = ("uniform", "cosine")


def fractions(n: int, spacing: str) -> np.ndarray:
    """n + 1 points from 0 to 1: uniform, or cosine-clustered toward both ends."""
    t = np.linspace(0.0, 1.0, n + 1)
    if spacing == "cosine":
        t = 0.5 * (1.0 - np.cos(math.pi * t))
        t[0], t[-1] = 0.0, 1.0
    return t


def segment_counts(n_total: int, lengths: Sequence[float]) -> list[int]:
    """Split ``n_total`` intervals among segments in proportion to ``lengths``, >= 1 each.

    Largest-remainder rounding of the proportional shares, then every segment raised to
    at least one interval (taken from the most over-served segments), so the counts sum
    to ``n_total`` (which must be >= the number of segments). Exact shares are kept:
    16 intervals over 1/8, 3/4, 1/8 give 2, 12, 2.
    """
    n_seg = len(lengths)
    require(n_total >= n_seg, "n_chord", n_total,
            f"must be >= {n_seg}, the number of chord segments between the breaks")
    total = float(sum(lengths))
    ideal = [n_total * length / total for length in lengths]
    counts = [int(math.floor(v + 1e-9)) for v in ideal]
    for k in sorted(range(n_seg), key=lambda k: (counts[k] - ideal[k], k))[:n_total - sum(counts)]:
        counts[k] += 1
    for k in range(n_seg):
        if counts[k] == 0:
            counts[k] = 1
            donors = [j for j in range(n_seg) if counts[j] > 1]
            donor = max(donors, key=lambda j: (counts[j] - ideal[j], -j))
            counts[donor] -= 1
    return counts


def _check_count(name: str, value) -> int:
    require(isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 1,
            name, value, "must be an integer >= 1")
    return int(value)


def _check_breaks(breaks) -> list[float]:
    breaks = sorted({float(b) for b in breaks})
    for b in breaks:
        require(math.isfinite(b) and 0.0 < b < 1.0, "chord_breaks", b,
                "every break must be in (0, 1)")
    return breaks


def chord_fractions(n_chord: int, chord_spacing: str = "uniform",
                    chord_breaks: Sequence[float] = ()) -> np.ndarray:
    """The n_chord + 1 chord fractions ξ of :func:`planform_grid`, breaks included."""
    n_chord = _check_count("n_chord", n_chord)
    require(chord_spacing in SPACINGS, "chord_spacing", chord_spacing,
            f"must be one of {', '.join(SPACINGS)}")
    return _row_fractions(n_chord, chord_spacing, _check_breaks(chord_breaks))[0]


def _row_fractions(n_chord: int, spacing: str, root: list[float],
                   rows: np.ndarray | None = None) -> np.ndarray:
    """ξ of every row, (n_rows, n_chord + 1): segment counts from the ``root`` breaks,
    segment ends from ``rows`` (n_rows, n_breaks) when given, else the root breaks."""
    edges = [0.0, *root, 1.0]
    counts = segment_counts(n_chord, [b - a for a, b in zip(edges[:-1], edges[1:])])
    if rows is None:
        rows = np.asarray([root], dtype=float).reshape(1, len(root))
    n_rows = rows.shape[0]
    ends = np.column_stack([np.zeros(n_rows), rows, np.ones(n_rows)])
    parts = [np.zeros((n_rows, 1))]
    for k, n in enumerate(counts):
        t = fractions(n, spacing)[1:]
        a, b = ends[:, k:k + 1], ends[:, k + 1:k + 2]
        parts.append(a + (b - a) * t[None, :])
    xi = np.concatenate(parts, axis=1)
    xi[:, -1] = 1.0
    return xi


#: How far a tracked kink may move from its root fraction along the span: this share of
#: the way to a fixed edge (0 or 1), or to the midpoint with a neighbouring break, so that
#: every segment keeps at least a quarter of its root width.
BREAK_TRAVEL = 0.75


def track_breaks(rows: np.ndarray) -> np.ndarray:
    """Per-row break fractions (n_rows, n_breaks), row 0 the root, made fit for a grid.

    NaN (a kink that does not exist on that row) takes the value of the row before; then
    each break is kept within :data:`BREAK_TRAVEL` of the way from its root value toward
    its neighbours, so breaks never cross and no segment collapses.
    """
    rows = np.array(rows, dtype=float)
    root = rows[0]
    require(np.all(np.isfinite(root)), "chord_breaks", root.tolist(),
            "the breaks at the root (first row) must all be given")
    _check_breaks(root)
    require(np.all(np.diff(root) > 0.0), "chord_breaks", root.tolist(),
            "root breaks must be strictly increasing")
    for i in range(1, rows.shape[0]):
        gap = np.isnan(rows[i])
        rows[i, gap] = rows[i - 1, gap]
    edges = [0.0, *root.tolist(), 1.0]
    n_b = root.size
    for k in range(n_b):
        left, r, right = edges[k], edges[k + 1], edges[k + 2]
        low_target = left if k == 0 else 0.5 * (left + r)
        high_target = right if k == n_b - 1 else 0.5 * (r + right)
        rows[:, k] = np.clip(rows[:, k], r - BREAK_TRAVEL * (r - low_target),
                             r + BREAK_TRAVEL * (high_target - r))
    return rows


def planform_grid(planform: Planform, n_chord: int, n_span: int, *,
                  chord_spacing: str = "uniform",
                  chord_breaks: Sequence[float] | Callable[[np.ndarray], np.ndarray] = (),
                  span_spacing: str = "uniform") -> tuple[np.ndarray, np.ndarray]:
    """Structured grid on the half-wing: ``(x, y)``, each of shape (n_span + 1, n_chord + 1), m.

    Row i is the span station y = η_i·s (η from 0 at the root to 1 at the tip), column j
    the chord fraction ξ_j (0 at the leading edge, 1 at the trailing edge). ``chord_spacing``
    and ``span_spacing`` are ``"uniform"`` or ``"cosine"`` (clustered toward both ends of
    every segment). Each fraction in ``chord_breaks`` (in (0, 1)) is a grid column; the
    n_chord intervals are shared among the segments between breaks in proportion to their
    length, at least one each.

    ``chord_breaks`` may instead be a function of the station y (m, shape (n,)) returning
    (n, n_breaks) fractions with NaN where a kink is absent, e.g.
    ``WingDefinition.chord_breaks_at``: the grid lines then follow kinks that are not at a
    constant fraction (absolute bevel widths on a tapered wing); the counts come from the
    root row, and :func:`track_breaks` keeps the lines ordered where a kink vanishes.

    On a pointed tip (tip chord 0) the last row collapses to one point, and the elements
    there are degenerate (triangles) — the caller's business.
    """
    n_chord = _check_count("n_chord", n_chord)
    n_span = _check_count("n_span", n_span)
    require(chord_spacing in SPACINGS, "chord_spacing", chord_spacing,
            f"must be one of {', '.join(SPACINGS)}")
    require(span_spacing in SPACINGS, "span_spacing", span_spacing,
            f"must be one of {', '.join(SPACINGS)}")
    y_station = fractions(n_span, span_spacing) * planform.semispan
    if callable(chord_breaks):
        rows = np.asarray(chord_breaks(y_station), dtype=float)
        require(rows.ndim == 2 and rows.shape[0] == y_station.size, "chord_breaks",
                rows.shape, f"the function must return shape ({y_station.size}, n_breaks)")
        rows = track_breaks(rows)
        xi = _row_fractions(n_chord, chord_spacing, rows[0].tolist(), rows)
    else:
        xi = _row_fractions(n_chord, chord_spacing, _check_breaks(chord_breaks))
    x = planform.leading_edge_x(y_station)[:, None] + planform.chord(y_station)[:, None] * xi
    y = np.broadcast_to(y_station[:, None], x.shape).copy()
    return x, y
