"""flutter_ros.status_beat.StatusBeat: a status repeated while the node's thread is busy."""
from __future__ import annotations

import threading

import pytest

from flutter_ros.status_beat import StatusBeat


def _beat_threads():
    return [t for t in threading.enumerate() if t.name == "status-beat"]


def test_first_beat_is_published_on_entering_in_the_callers_thread():
    calls = []
    with StatusBeat(lambda: calls.append(threading.current_thread().name), period=3600.0):
        assert calls == [threading.current_thread().name]    # before the block's own work
    assert calls == [threading.current_thread().name]
    assert _beat_threads() == []                              # joined


def test_repeats_from_its_thread_while_the_block_runs():
    third = threading.Event()
    calls = []

    def publish():
        calls.append(threading.current_thread().name)
        if len(calls) == 3:
            third.set()

    with StatusBeat(publish, period=0.01):
        assert third.wait(60.0)
    assert calls[:3] == [threading.current_thread().name, "status-beat", "status-beat"]
    assert _beat_threads() == []


def test_a_publisher_that_says_false_at_once_starts_no_thread():
    calls = []
    with StatusBeat(lambda: calls.append(1) or False, period=0.001):
        assert _beat_threads() == []
    assert calls == [1]


def test_a_publisher_raising_runtime_error_ends_the_beat_quietly():
    calls = []
    second = threading.Event()

    def publish():
        calls.append(1)
        if len(calls) == 2:
            second.set()
            raise RuntimeError("context is not valid")

    with StatusBeat(publish, period=0.001):
        assert second.wait(60.0)
        for thread in _beat_threads():
            thread.join(60.0)                 # ends by itself, the block still running
        assert _beat_threads() == []
    assert calls == [1, 1]


@pytest.mark.parametrize("period", [0.0, -1.0, float("nan")])
def test_period_must_be_positive(period):
    with pytest.raises(ValueError, match=r"period = .*must be > 0"):
        StatusBeat(lambda: None, period=period)
