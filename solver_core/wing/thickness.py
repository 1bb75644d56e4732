"""Chordwise thickness distributions t(x, y) of thin symmetric wing sections.

Every distribution is given in terms of the streamwise distance from the leading edge
d = x − x_le(y) (m) and the local chord c(y) (m), ξ = d/c. Thickness t is the full
thickness (m); the upper surface is z_t = t/2, so the slope the thickness correction
(eqs. 20–23) needs is dz_t/dx = ½·∂t/∂x, positive ahead of the maximum thickness.

Kinds and their ``parameters`` (fractions of the local chord unless stated, SI):

plate         constant ``max_thickness`` (sheet metal) with straight bevels to zero at
              the edges; bevel streamwise width b = fraction·c + width:
              ``leading_edge_bevel``, ``trailing_edge_bevel`` (chord fractions) and
              ``leading_edge_bevel_width``, ``trailing_edge_bevel_width`` (streamwise, m);
              zero = square edge. t = t_max·min(1, d/b_le, (c − d)/b_te).
double_wedge  t = τ·c·min(ξ/ξ_m, (1 − ξ)/(1 − ξ_m)); ``thickness_ratio`` τ,
              ``max_thickness_position`` ξ_m.
hexagonal     t = τ·c·min(1, ξ/ξ_1, (1 − ξ)/(1 − ξ_2)), flat between ``flat_start`` ξ_1
              and ``flat_end`` ξ_2; ``thickness_ratio`` τ.
biconvex      parabolic arcs meeting with zero slope at ξ_m:
              t = τ·c·(1 − ((ξ − ξ_m)/ξ_m)²) ahead, τ·c·(1 − ((ξ − ξ_m)/(1 − ξ_m))²) behind
              (= 4τ·c·ξ(1 − ξ) for ξ_m = ½); ``thickness_ratio``, ``max_thickness_position``.

For the last three the thickness scales with the local chord and ``max_thickness`` is
τ·c_root. At a kink the slope returned is the mean of the two one-sided slopes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from solver_core.wing.errors import require
from solver_core.wing.ranges import MIN_CHORD_SEGMENT, range_problem

__all__ = ["ThicknessDistribution", "THICKNESS_PARAMETERS"]

#: The parameter names each kind takes (all required in a ThicknessDistribution).
THICKNESS_PARAMETERS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "plate": ("leading_edge_bevel", "trailing_edge_bevel",
              "leading_edge_bevel_width", "trailing_edge_bevel_width"),
    "double_wedge": ("thickness_ratio", "max_thickness_position"),
    "hexagonal": ("thickness_ratio", "flat_start", "flat_end"),
    "biconvex": ("thickness_ratio", "max_thickness_position"),
})


#: Ramp ratios (d/b, dimensionless) this close count as the same branch at a kink.
KINK_TOLERANCE = 1e-9


def _ramp(d, c, t_local, b_le, b_te):
    """t = t_local·min(1, d/b_le, (c − d)/b_te) and ∂t/∂x; a zero width drops its ramp.

    At ties (kinks) the slope is the mean of the slopes of the tied branches; branches
    within ``KINK_TOLERANCE`` (relative, of the ramp ratio) count as tied, so that a point
    computed on a kink by another rounding path gets the kink's value.
    """
    big = np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        r_le = np.where(b_le > 0.0, d / np.where(b_le > 0.0, b_le, 1.0), big)
        r_te = np.where(b_te > 0.0, (c - d) / np.where(b_te > 0.0, b_te, 1.0), big)
        s_le = np.where(b_le > 0.0, t_local / np.where(b_le > 0.0, b_le, 1.0), 0.0)
        s_te = np.where(b_te > 0.0, -t_local / np.where(b_te > 0.0, b_te, 1.0), 0.0)
    ratios = np.stack(np.broadcast_arrays(np.ones_like(r_le), r_le, r_te))
    slopes = np.stack(np.broadcast_arrays(np.zeros_like(s_le), s_le, s_te))
    lowest = ratios.min(axis=0)
    tied = ratios <= lowest + KINK_TOLERANCE
    slope = (slopes * tied).sum(axis=0) / tied.sum(axis=0)
    return t_local * lowest, slope


@dataclass(frozen=True)
class ThicknessDistribution:
    """Symmetric-section thickness: ``kind``, ``max_thickness`` (m) and ``parameters``."""

    kind: str
    max_thickness: float
    parameters: Mapping[str, float] = field(hash=False)

    def __post_init__(self) -> None:
        require(self.kind in THICKNESS_PARAMETERS, "thickness.kind", self.kind,
                f"must be one of {', '.join(THICKNESS_PARAMETERS)}")
        require(isinstance(self.max_thickness, (int, float)) and math.isfinite(self.max_thickness)
                and self.max_thickness > 0.0, "thickness.max_thickness", self.max_thickness,
                "must be a finite number > 0")
        expected = THICKNESS_PARAMETERS[self.kind]
        params = dict(self.parameters)
        require(set(params) == set(expected), "thickness.parameters", sorted(params),
                f"kind {self.kind!r} takes exactly {', '.join(expected)}")
        for name, value in params.items():
            require(isinstance(value, (int, float)) and math.isfinite(value),
                    f"thickness.{name}", value, "must be a finite number")
            params[name] = float(value)
        object.__setattr__(self, "max_thickness", float(self.max_thickness))
        object.__setattr__(self, "parameters", MappingProxyType(params))
        self._check_ranges(params)

    def _check_ranges(self, p: Mapping[str, float]) -> None:
        if self.kind == "plate":
            for name in THICKNESS_PARAMETERS["plate"]:
                require(p[name] >= 0.0, f"thickness.{name}", p[name], "must be >= 0")
            require(p["leading_edge_bevel"] + p["trailing_edge_bevel"] <= 1.0,
                    "thickness.trailing_edge_bevel", p["trailing_edge_bevel"],
                    "leading_edge_bevel + trailing_edge_bevel must be <= 1")
            for name in ("leading_edge_bevel", "trailing_edge_bevel"):
                require(p[name] == 0.0 or p[name] >= MIN_CHORD_SEGMENT, f"thickness.{name}",
                        p[name], f"must be 0 (no bevel) or at least {MIN_CHORD_SEGMENT:g} "
                                 "(a chord segment)")
            return
        require(0.0 < p["thickness_ratio"] < 0.5, "thickness.thickness_ratio",
                p["thickness_ratio"], "must be in (0, 0.5)")
        if self.kind == "hexagonal":
            require(0.0 < p["flat_start"] < 1.0, "thickness.flat_start", p["flat_start"],
                    "must be in (0, 1)")
            require(p["flat_start"] <= p["flat_end"] < 1.0, "thickness.flat_end",
                    p["flat_end"], "must be in [flat_start, 1)")
            require(p["flat_start"] >= MIN_CHORD_SEGMENT
                    and 1.0 - p["flat_end"] >= MIN_CHORD_SEGMENT, "thickness.flat_start",
                    p["flat_start"], f"the ramps before and after the flat top must each be "
                                     f"at least {MIN_CHORD_SEGMENT:g} of the chord")
        else:
            why = range_problem("thickness.max_thickness_position", p["max_thickness_position"])
            require(why is None, "thickness.max_thickness_position", p["max_thickness_position"],
                    why or "")

    # --- evaluation ----------------------------------------------------------------------
    def profile(self, distance_from_le, chord) -> tuple[np.ndarray, np.ndarray]:
        """(t, ∂t/∂x) at streamwise distance d from the leading edge (m) on a chord c (m).

        Arrays broadcast together; meaningful for 0 <= d <= c; both are 0 where c = 0.
        """
        d = np.asarray(distance_from_le, dtype=float)
        c = np.asarray(chord, dtype=float)
        d, c = np.broadcast_arrays(d, c)
        p = self.parameters
        safe_c = np.where(c > 0.0, c, 1.0)
        if self.kind == "plate":
            b_le = p["leading_edge_bevel"] * c + p["leading_edge_bevel_width"]
            b_te = p["trailing_edge_bevel"] * c + p["trailing_edge_bevel_width"]
            t, slope = _ramp(d, c, np.full_like(c, self.max_thickness), b_le, b_te)
        elif self.kind == "biconvex":
            tau, xm = p["thickness_ratio"], p["max_thickness_position"]
            xi = d / safe_c
            span = np.where(xi <= xm, xm, 1.0 - xm)
            u = (xi - xm) / span
            t = tau * c * (1.0 - u * u)
            slope = -2.0 * tau * u / span
        else:
            tau = p["thickness_ratio"]
            if self.kind == "double_wedge":
                front, back = p["max_thickness_position"], 1.0 - p["max_thickness_position"]
            else:
                front, back = p["flat_start"], 1.0 - p["flat_end"]
            t, slope = _ramp(d, c, tau * c, front * c, back * c)
        zero = c <= 0.0
        return np.where(zero, 0.0, t), np.where(zero, 0.0, slope)

    def kink_fractions(self, chord, root_chord: float) -> np.ndarray:
        """Chord fraction of each root kink on chords ``chord`` (m): shape (n, n_breaks).

        Column k follows the kink that is ``chord_breaks(root_chord)[k]`` at the root.
        Fraction-given kinks are the same on every chord. An absolute bevel width ends at
        (width + fraction·c)/c, which changes with the local chord; where that kink does
        not exist on a chord (chord 0, a bevel longer than the chord, or the two bevels
        overlapping so that they meet in a ridge) the entry is NaN — except the column
        of a root ridge (bevels meeting exactly at the root), which follows the ridge.
        """
        c = np.atleast_1d(np.asarray(chord, dtype=float))
        root = self.chord_breaks(root_chord)
        p = self.parameters
        out = np.broadcast_to(np.asarray(root, dtype=float), (c.size, len(root))).copy()
        if self.kind != "plate" or not root or (
                p["leading_edge_bevel_width"] == 0.0 and p["trailing_edge_bevel_width"] == 0.0):
            return out
        safe_c = np.where(c > 0.0, c, 1.0)
        b_le = p["leading_edge_bevel"] * c + p["leading_edge_bevel_width"]
        b_te = p["trailing_edge_bevel"] * c + p["trailing_edge_bevel_width"]
        le, te = b_le / safe_c, 1.0 - b_te / safe_c
        separate = (c > 0.0) & (b_le + b_te <= c)
        with np.errstate(invalid="ignore", divide="ignore"):
            ridge = np.where(c > 0.0, b_le / (b_le + b_te), np.nan)
        le_root = p["leading_edge_bevel"] + p["leading_edge_bevel_width"] / root_chord
        te_root = 1.0 - p["trailing_edge_bevel"] - p["trailing_edge_bevel_width"] / root_chord
        tracks = []
        if 0.0 < le_root < 1.0 and 0.0 < te_root < 1.0 and round(le_root, 12) == round(te_root, 12):
            tracks.append(np.where(separate, le, ridge))      # bevels meet at the root
        else:
            if 0.0 < le_root < 1.0:
                tracks.append(np.where(separate & (le < 1.0), le, np.nan))
            if 0.0 < te_root < 1.0:
                tracks.append(np.where(separate & (te > 0.0), te, np.nan))
        return np.column_stack(tracks) if tracks else out

    def chord_breaks(self, chord: float) -> tuple[float, ...]:
        """Chord fractions of the kinks of t on a chord of ``chord`` m (sorted, in (0, 1))."""
        p = self.parameters
        if self.kind == "plate":
            raw = [p["leading_edge_bevel"] + p["leading_edge_bevel_width"] / chord,
                   1.0 - p["trailing_edge_bevel"] - p["trailing_edge_bevel_width"] / chord]
        elif self.kind == "double_wedge":
            raw = [p["max_thickness_position"]]
        elif self.kind == "hexagonal":
            raw = [p["flat_start"], p["flat_end"]]
        else:
            raw = []
        return tuple(sorted({round(b, 12) for b in raw if 0.0 < b < 1.0}))

