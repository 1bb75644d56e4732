"""When the monitor's margin status goes out on /diagnostics (no ROS).

ROS tools expect ``/diagnostics`` at about 1 Hz (diagnostic_updater's default period); the
per-sample answers go on the typed ``flutter/status`` topic and the Float64 topics. The
margin status of an answer is therefore published (:meth:`DiagnosticsPeriod.due`):

- at once when its level differs from the last one published, when the table that
  answered changed (its content hash), and for the first answer;
- otherwise when ``period`` s of the node clock (the answer's time, so bag time on a
  replay: a lockstep replay stays deterministic) have passed since the last one
  published, or the clock went back;
- ``period`` 0: every answer (the monitor before issue 18).

:meth:`DiagnosticsPeriod.repeat_due` is the heartbeat for the quiet times when no answer
comes at all (inputs silent with a long ``stale_timeout``, only incomplete samples): a
wall-clock timer of the node repeats the latest status when nothing went out for
``period`` s of a monotonic clock. Times are integer ns.
"""
from __future__ import annotations

from typing import Optional

from flutter_ros.stamps import seconds_to_ns

__all__ = ["DiagnosticsPeriod"]


class DiagnosticsPeriod:
    """Decides which answers' statuses go out on /diagnostics; ``period`` in s (0: all)."""

    def __init__(self, period: float):
        if not period >= 0.0:
            raise ValueError(f"diagnostics_period = {period!r} s: must be >= 0")
        self.period_ns = seconds_to_ns(period, "diagnostics_period")
        self._level: Optional[int] = None
        self._table: Optional[str] = None
        self._time_ns: Optional[int] = None     # node clock of the last status published
        self._wall_ns: Optional[int] = None     # monotonic clock of the same

    def due(self, time_ns: int, level: int, table_hash: Optional[str]) -> bool:
        """True when the status of an answer made at ``time_ns`` (node clock, int ns) with
        ``level`` by the table ``table_hash`` is to be published now."""
        if self.period_ns == 0 or self._time_ns is None:
            return True
        if level != self._level or table_hash != self._table:
            return True
        return time_ns < self._time_ns or time_ns - self._time_ns >= self.period_ns

    def published(self, time_ns: int, level: int, table_hash: Optional[str],
                  wall_ns: int) -> None:
        """Record a status published at node time ``time_ns`` and monotonic ``wall_ns``."""
        self._time_ns, self._level, self._table = time_ns, level, table_hash
        self._wall_ns = wall_ns

    def repeat_due(self, wall_ns: int) -> bool:
        """True when a status was published before and none for ``period`` s of the
        monotonic clock up to ``wall_ns``: time to repeat the latest one."""
        if self.period_ns == 0 or self._wall_ns is None:
            return False
        return wall_ns - self._wall_ns >= self.period_ns
