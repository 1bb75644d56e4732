"""A status repeated from a background thread while the node's own thread is busy.

The monitor warms up its table (tens of seconds when the compiled kernels are not cached
yet) in its only thread, where no timer can run. :class:`StatusBeat` publishes a message on
entering its ``with`` block (in the caller's thread, so it precedes whatever the block
publishes) and then every ``period`` seconds from a daemon thread for as long as the block
runs, so that a listener that joins meanwhile hears why there is no answer yet. On leaving
the block the thread is joined: nothing is published after it.
"""
from __future__ import annotations

import threading
from typing import Callable

__all__ = ["StatusBeat"]


class StatusBeat:
    """``with StatusBeat(publish, period):`` calls ``publish()`` on entering, then every
    ``period`` s (wall time) from a daemon thread until the block ends. ``publish``
    returning False, or raising RuntimeError (rclpy's errors on a context being shut
    down), ends the beat."""

    def __init__(self, publish: Callable[[], object], period: float = 1.0):
        if not period > 0.0:
            raise ValueError(f"StatusBeat: period = {period!r} s: must be > 0")
        self._publish = publish
        self._period = float(period)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="status-beat", daemon=True)

    def _beat(self) -> bool:
        try:
            return self._publish() is not False
        except RuntimeError:
            return False

    def _run(self) -> None:
        while not self._stop.wait(self._period) and self._beat():
            pass

    def __enter__(self) -> "StatusBeat":
        if self._beat():
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
