"""Structured grids of chordwise and spanwise fractions mapped onto a planform.

A grid point (i, j) sits at span fraction η_i and chord fraction ξ_j:
y = η_i·s, x = x_le(y) + ξ_j·c(y) (docs/NOTATION.md). Chord fractions listed in
``chord_breaks`` (bevel ends, ridges: where the thickness has kinks) are always grid
lines, so that no element or panel straddles a kink.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from solver_core.wing.errors import require
from solver_core.wing.planform import Planform

__all__ = ["planform_grid", "segment_counts", "fractions"]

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


def chord_fractions(n_chord: int, chord_spacing: str = "uniform",
                    chord_breaks: Sequence[float] = ()) -> np.ndarray:
    """The n_chord + 1 chord fractions ξ of :func:`planform_grid`, breaks included."""
    n_chord = _check_count("n_chord", n_chord)
    require(chord_spacing in SPACINGS, "chord_spacing", chord_spacing,
            f"must be one of {', '.join(SPACINGS)}")
    breaks = sorted({float(b) for b in chord_breaks})
    for b in breaks:
        require(0.0 < b < 1.0, "chord_breaks", b, "every break must be in (0, 1)")
    edges = [0.0, *breaks, 1.0]
    lengths = [b - a for a, b in zip(edges[:-1], edges[1:])]
    counts = segment_counts(n_chord, lengths)
    parts = [np.array([0.0])]
    for a, b, n in zip(edges[:-1], edges[1:], counts):
        parts.append(a + (b - a) * fractions(n, chord_spacing)[1:])
    xi = np.concatenate(parts)
    xi[-1] = 1.0
    return xi


def planform_grid(planform: Planform, n_chord: int, n_span: int, *,
                  chord_spacing: str = "uniform", chord_breaks: Sequence[float] = (),
                  span_spacing: str = "uniform") -> tuple[np.ndarray, np.ndarray]:
    """Structured grid on the half-wing: ``(x, y)``, each of shape (n_span + 1, n_chord + 1), m.

    Row i is the span station y = η_i·s (η from 0 at the root to 1 at the tip), column j
    the chord fraction ξ_j (0 at the leading edge, 1 at the trailing edge). ``chord_spacing``
    and ``span_spacing`` are ``"uniform"`` or ``"cosine"`` (clustered toward both ends of
    every segment). Each fraction in ``chord_breaks`` (in (0, 1)) is a grid column; the
    n_chord intervals are shared among the segments between breaks in proportion to their
    length, at least one each. On a pointed tip (tip chord 0) the last row collapses to
    one point, and the elements there are degenerate (triangles) — the caller's business.
    """
    xi = chord_fractions(n_chord, chord_spacing, chord_breaks)
    n_span = _check_count("n_span", n_span)
    require(span_spacing in SPACINGS, "span_spacing", span_spacing,
            f"must be one of {', '.join(SPACINGS)}")
    eta = fractions(n_span, span_spacing)
    y_station = eta * planform.semispan
    x = planform.leading_edge_x(y_station)[:, None] + planform.chord(y_station)[:, None] * xi[None, :]
    y = np.broadcast_to(y_station[:, None], x.shape).copy()
    return x, y
