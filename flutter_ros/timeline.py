"""The monitor's answers in a replayed output bag as a timeline (rows, text table, plot).

One row per answer, from the typed answers (FlutterMargin on /flutter/status, one per
answer) joined with the inputs of the same bag time (the altitude is not in the answer);
where the monitor also published that sample's margin status on /diagnostics (about once
a second, and at every change of level or table) the row has its message and every key
of it as well (lowest damping, matched point, ...)."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from flutter_ros.bags import DIAGNOSTIC_ARRAY, FLUTTER_MARGIN, decode, read_bag
from solver_core.fileio import atomic_write
from flutter_ros.diagnostics import is_margin_status, level_name, status_values
from flutter_ros.monitor_core import LEVEL_NAMES
from flutter_ros.stamps import stamp_ns

__all__ = ["Row", "read_timeline", "format_timeline", "plot_timeline"]


@dataclass(frozen=True)
class Row:
    """One monitor answer: bag time (s), level, message ('' when the sample's status was
    not published on /diagnostics) and its values: ``input_mach``, ``input_density``,
    ``input_altitude``, ``sample``, ``trusted`` and the trusted ones of margin,
    margin_is_lower_bound, flutter_speed, flutter_frequency, critical_mode,
    divergence_speed, true_airspeed — plus every key of the status when there is one."""

    time: float
    level: str
    message: str
    values: dict[str, Any]

    def get(self, key: str) -> Optional[float]:
        value = self.values.get(key)
        return None if value is None or isinstance(value, str) else float(value)


def read_timeline(bag: str | os.PathLike) -> list[Row]:
    """Every answer of the monitor in ``bag`` (FlutterMargin on /flutter/status), in order."""
    messages = read_bag(bag)
    inputs: dict[str, dict[int, float]] = {}
    statuses: dict[tuple[int, int], Any] = {}     # (stamp ns, sample) -> margin status
    for m in messages:
        if m.topic.startswith("/air_data/"):
            inputs.setdefault(m.topic.rsplit("/", 1)[1], {})[m.timestamp] = decode(m).data
        elif m.topic == "/diagnostics" and m.msgtype == DIAGNOSTIC_ARRAY:
            diag = decode(m)
            for status in diag.status:
                values = status_values(status)
                if is_margin_status(status.name) and "sample" in values:
                    statuses.setdefault((stamp_ns(diag.header.stamp), values["sample"]),
                                        status)
    rows = []
    for m in messages:
        if m.topic != "/flutter/status" or m.msgtype != FLUTTER_MARGIN:
            continue
        a = decode(m)
        stamp = stamp_ns(a.header.stamp)
        values: dict[str, Any] = {"sample": int(a.sample), "trusted": bool(a.trusted)}
        for name in ("mach", "density", "altitude"):
            given = inputs.get(name, {}).get(stamp)
            if given is not None:
                values[f"input_{name}"] = float(given)
        for name in ("margin", "flutter_speed", "flutter_frequency", "divergence_speed",
                     "true_airspeed"):
            value = float(getattr(a, name))
            if not math.isnan(value):
                values[name] = value
        if a.trusted and "margin" in values:
            values["margin_is_lower_bound"] = bool(a.margin_is_lower_bound)
        if a.critical_mode >= 0:
            values["critical_mode"] = int(a.critical_mode)
        status = statuses.get((stamp, int(a.sample)))
        message = ""
        if status is not None and level_name(status.level) == LEVEL_NAMES[a.level]:
            values.update(status_values(status))
            message = status.message
        rows.append(Row(m.timestamp * 1e-9, LEVEL_NAMES[a.level], message, values))
    return rows


def _cell(value: Optional[float], fmt: str) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, fmt)


def format_timeline(rows: list[Row], every: int = 1) -> str:
    """A readable table: time, Mach, altitude, margin, flutter frequency, level, message."""
    lines = [f"{'t [s]':>7} {'Mach':>6} {'alt [m]':>8} {'margin':>8} {'f_f [Hz]':>9} "
             f"{'level':<6} message"]
    for i, r in enumerate(rows):
        if i % every and i != len(rows) - 1 and (i == 0 or rows[i - 1].level == r.level):
            continue
        lines.append(f"{r.time:7.2f} {_cell(r.get('input_mach'), '6.3f')} "
                     f"{_cell(r.get('input_altitude'), '8.0f')} {_cell(r.get('margin'), '8.4f')} "
                     f"{_cell(r.get('flutter_frequency'), '9.2f')} {r.level:<6} {r.message}")
    return "\n".join(lines)


def plot_timeline(rows: list[Row], path: str | os.PathLike, title: str = "") -> Path:
    """PNG of margin and flutter frequency over the flight, levels shaded (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"OK": "#d8f0d8", "WARN": "#fff0b0", "ERROR": "#f8c8c8", "STALE": "#d8d8e8"}
    t = [r.time for r in rows]
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    for ax in (ax1, ax2):
        for i, r in enumerate(rows):
            right = t[i + 1] if i + 1 < len(rows) else t[i] + (t[i] - t[i - 1] if i else 0.1)
            ax.axvspan(t[i], right, color=colours[r.level], lw=0)
    nan = float("nan")
    ax1.plot(t, [r.get("margin") if r.get("margin") is not None else nan for r in rows],
             "k.-", ms=3, label="margin V_f/V - 1")
    # the matched point is in the margin statuses only (about one a second)
    ax1.plot(t, [r.get("matched_margin") if r.get("matched_margin") is not None else nan
                 for r in rows], "b.", ms=4, label="matched-point margin")
    ax1.axhline(0.15, color="orange", lw=1, ls=":", label="warning 0.15")
    ax1.axhline(0.0, color="red", lw=1, ls=":")
    ax1.set_ylabel("margin")
    ax1.legend(loc="best", fontsize=8)
    ax2.plot(t, [r.get("flutter_frequency") if r.get("flutter_frequency") is not None else nan
                 for r in rows], "m.-", ms=3)
    ax2.set_ylabel("flutter frequency [Hz]")
    ax2.set_xlabel("bag time [s]  (shading: OK green, WARN yellow, ERROR red, STALE grey)")
    if title:
        import textwrap

        ax1.set_title("\n".join(textwrap.wrap(title, 95)), fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    finally:
        plt.close(fig)
    return path
