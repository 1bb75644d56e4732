"""The numbers behind a V-g / V-f diagram (``flutter-core vg``): speeds, tracked roots, axis limits.

Default speeds (no ``speed_range``): from V_lo = b·ω_min/k_max, where the lowest in-vacuo mode
sits at the table's highest reduced frequency (below it every root's k is above the table),
to V_hi = b·ω_max/k_max, where the highest mode does (from there on every mode is inside
the table): the speeds over which the table's reduced frequencies come to span the modes'
frequencies. When the first instability that the flutter search finds over its own default
range (:func:`find_flutter`: flutter or divergence) lies above V_hi, V_hi is raised to
INSTABILITY_MARGIN times that speed, so that the crossing and the branch past it are drawn.
(With one elastic mode V_lo = V_hi, and V_hi is the flutter search's own upper speed.)

Damping axis: the tracked g over those speeds, clipped to DAMPING_BAND = [−0.5, 0.3] and
always with g = 0 inside; a root whose frequency falls towards 0 reaches g ≈ −48 (HA145B's
root 3 near 1900 m/s), which would squash the crossing into one pixel. Frequency axis: 0 to the largest tracked frequency.
Both are padded by AXIS_PAD of their span.
"""
from __future__ import annotations

from solver_core.defaults import MAX_N_SPEEDS

from dataclasses import dataclass

import numpy as np

from solver_core.errors import InputError
from solver_core.flutter.flutter_point import find_flutter
from solver_core.flutter.modal_system import ModalSystem, as_interpolator
from solver_core.flutter.pk import PkSolver
from solver_core.flutter.result import FlutterResult
from solver_core.flutter.speed_range import check_speed_range, default_speed_range
from solver_core.flutter.sweep import pk_sweep

__all__ = ["VgDiagram", "vg_diagram", "table_speed_span", "vg_speed_range", "damping_limits",
           "frequency_limits", "DAMPING_BAND", "INSTABILITY_MARGIN", "AXIS_PAD"]

#: Band (dimensionless g) the damping axis is clipped to.
DAMPING_BAND = (-0.5, 0.3)
#: Top of the default speeds relative to a first instability above the table's span.
INSTABILITY_MARGIN = 1.2
#: Padding of each axis, as a fraction of its span.
AXIS_PAD = 0.05


@dataclass
class VgDiagram:
    """Tracked p-k roots over ``speeds`` (m/s): ``damping`` g and ``frequency_hz`` (n_speeds, n),
    NaN where a root was not evaluated; the axis limits to draw them with; the flutter search
    result (``flutter``) and a phrase saying where the speeds came from (``speed_source``)."""

    speeds: np.ndarray
    damping: np.ndarray
    frequency_hz: np.ndarray
    speed_range: tuple[float, float]
    damping_limits: tuple[float, float]
    frequency_limits: tuple[float, float]
    flutter: FlutterResult
    speed_source: str


def table_speed_span(solver: ModalSystem) -> tuple[float, float]:
    """(b·ω_min/k_max, b·ω_max/k_max) m/s over the elastic (ω > 0) in-vacuo modes."""
    omega = np.abs(solver.structural_start()[0].imag)
    omega = omega[omega > 0]
    if omega.size == 0:
        raise InputError("vg: modal_stiffness has no elastic (nonzero-frequency) mode: no speeds to derive")
    k_max = float(solver.slice.k_grid[-1])
    return float(solver.semichord * omega.min() / k_max), float(solver.semichord * omega.max() / k_max)


def vg_speed_range(solver: ModalSystem, first_instability: float | None) -> tuple[tuple[float, float], str]:
    """Default (lo, hi) m/s of the diagram (module docstring) and where hi came from."""
    lo, hi = table_speed_span(solver)
    source = "b·ω_min/k_max .. b·ω_max/k_max of the table"
    if not hi > lo:
        hi = max(default_speed_range(solver)[1], lo * (1 + AXIS_PAD))
        source = "b·ω/k_max of the table's one elastic mode .. the flutter search's top"
    if first_instability is not None and INSTABILITY_MARGIN * first_instability > hi:
        hi = INSTABILITY_MARGIN * first_instability
        source = (f"b·ω_min/k_max of the table .. {INSTABILITY_MARGIN:g} × the first instability "
                  f"({first_instability:.4g} m/s)")
    return (lo, hi), source


def damping_limits(damping: np.ndarray) -> tuple[float, float]:
    """Damping axis: the finite g clipped to DAMPING_BAND, 0 included, padded."""
    g = np.asarray(damping, dtype=float)
    g = g[np.isfinite(g)]
    lo = max(DAMPING_BAND[0], min(float(g.min()), 0.0)) if g.size else DAMPING_BAND[0]
    hi = min(DAMPING_BAND[1], max(float(g.max()), 0.0)) if g.size else DAMPING_BAND[1]
    if not hi > lo:
        # every root exactly neutral: show the whole band rather than a zero-height axis
        lo, hi = DAMPING_BAND
    pad = AXIS_PAD * (hi - lo)
    return lo - pad, hi + pad


def frequency_limits(frequency_hz: np.ndarray) -> tuple[float, float]:
    """Frequency axis (Hz): 0 to the largest finite tracked frequency, padded."""
    f = np.asarray(frequency_hz, dtype=float)
    f = f[np.isfinite(f)]
    top = float(f.max()) if f.size and f.max() > 0 else 1.0
    return 0.0, (1 + AXIS_PAD) * top


def _first_instability(res: FlutterResult) -> float | None:
    speeds = [v for v in (res.flutter_speed, res.divergence_speed) if v is not None]
    return min(speeds) if speeds else None


def vg_diagram(source, mach: float, density: float, *, structural_damping: float = 0.0,
               speed_range=None, n_speeds: int = 80) -> VgDiagram:
    """p-k roots tracked (MAC) over ``n_speeds`` equally spaced speeds and the axis limits.

    ``speed_range`` (lo, hi) m/s is both the diagram's speeds and the flutter search range;
    without it the flutter search uses its own default range (as ``flutter-core flutter``)
    and the speeds follow the module docstring.
    """
    n_speeds = int(n_speeds)
    if not 2 <= n_speeds <= MAX_N_SPEEDS:
        raise InputError(f"vg: n_speeds = {n_speeds}: must be from 2 to {MAX_N_SPEEDS}")
    interp = as_interpolator(source)
    solver = PkSolver(interp, mach, density, structural_damping=structural_damping)
    if speed_range is None:
        flutter = find_flutter(interp, mach, density, structural_damping=structural_damping)
        (lo, hi), speed_source = vg_speed_range(solver, _first_instability(flutter))
    else:
        lo, hi = check_speed_range(speed_range)
        flutter = find_flutter(interp, mach, density, structural_damping=structural_damping,
                               speed_range=(lo, hi))
        speed_source = "given"
    speeds = np.linspace(lo, hi, n_speeds)
    states = pk_sweep(solver, speeds)
    ok = np.array([s.status == 0 for s in states])
    g = np.where(ok, np.array([s.damping for s in states]), np.nan)
    f = np.where(ok, np.array([s.frequency_hz for s in states]), np.nan)
    return VgDiagram(speeds, g, f, (float(lo), float(hi)), damping_limits(g), frequency_limits(f),
                     flutter, speed_source)
