"""The result record of a flutter solution (all SI: m/s, Hz)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

__all__ = ["FlutterResult"]


@dataclass
class FlutterResult:
    """Flutter and divergence of one table at one Mach number and density.

    ``flutter_speed`` (m/s true airspeed) is None when no root's damping crosses zero (K
    method: reaches g_s) inside ``speed_range`` (lo, hi) m/s; ``critical_mode`` is the index of
    the tracked root (in-vacuo mode order, increasing frequency); ``divergence_speed`` (m/s)
    is the lowest static divergence speed inside the range, or None. ``converged`` is False
    when something prevented a trustworthy answer; ``message`` says what. ``warm_start``
    says whether :func:`update_flutter` answered by Newton from a previous point.
    ``state`` holds all p-k roots at the flutter point (for warm starts), not serialised.
    """

    flutter_speed: float | None
    flutter_frequency: float | None
    critical_mode: int | None
    reduced_frequency: float | None
    divergence_speed: float | None
    converged: bool
    iterations: int
    residual: float
    speed_range: tuple[float, float]
    message: str
    method: str = "pk"
    mach: float = float("nan")
    density: float = float("nan")
    structural_damping: float = 0.0
    warm_start: bool = False
    #: largest damping of the other roots at their humps below V_f and at V_f (None: none)
    other_modes_max_damping: float | None = None
    #: {root: [lowest, highest] swept speed m/s} where a root could not be evaluated (k outside
    #: the table, not converged, non-oscillatory) below the answer; None when not computed
    unevaluated_roots: dict | None = None
    #: (Mach, density) of the last full search behind this result (warm starts keep it)
    search_point: tuple[float, float] | None = None
    state: Any = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (the CLI contract keys first), without ``state``."""
        d = asdict(self)
        d.pop("state")
        d["speed_range"] = [float(x) for x in self.speed_range]
        if self.unevaluated_roots is not None:
            d["unevaluated_roots"] = {str(k): [float(x) for x in v] for k, v in self.unevaluated_roots.items()}
        if self.search_point is not None:
            d["search_point"] = [float(x) for x in self.search_point]
        for key, value in d.items():
            if isinstance(value, (np.floating, np.integer)):
                d[key] = value.item()
        return d
