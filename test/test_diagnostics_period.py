"""When the monitor's margin status goes out on /diagnostics (issue 18; no ROS).

The rule (flutter_ros.diagnostics_period, docs/ROS.md): every ``diagnostics_period`` s of
the node clock, and at once for the first answer, on a change of level or table and when
the clock goes back; 0 s: every answer. The expected decisions below follow from that rule
and the times given, not from running the code.
"""
from __future__ import annotations

import pytest

from flutter_ros.diagnostics_period import DiagnosticsPeriod
from flutter_ros.monitor_core import ERROR, OK, STALE, WARN

S = 1_000_000_000


def run(period, answers):
    """Feed (time s, level, table) answers; the times (s) of those published."""
    rule, out = DiagnosticsPeriod(period), []
    for t, level, table in answers:
        ns = round(t * S)
        if rule.due(ns, level, table):
            rule.published(ns, level, table, wall_ns=ns)
            out.append(t)
    return out


def test_100_hz_of_one_level_is_published_once_a_second():
    answers = [(i / 100, OK, "h") for i in range(301)]      # 0 .. 3 s at 100 Hz
    assert run(1.0, answers) == [0.0, 1.0, 2.0, 3.0]


def test_every_change_of_level_goes_out_at_once_and_restarts_the_period():
    answers = [(0.0, OK, "h"), (0.1, OK, "h"), (0.2, WARN, "h"), (0.3, WARN, "h"),
               (0.4, ERROR, "h"), (0.5, ERROR, "h"), (1.3, ERROR, "h"), (1.4, ERROR, "h"),
               (1.5, STALE, "h"), (1.6, OK, "h")]
    assert run(1.0, answers) == [0.0, 0.2, 0.4, 1.4, 1.5, 1.6]


def test_a_new_table_goes_out_at_once():
    assert run(1.0, [(0.0, OK, "a"), (0.1, OK, "a"), (0.2, OK, "b"), (0.3, OK, "b")]) == [0.0, 0.2]


def test_the_clock_going_back_publishes_at_once():
    # a replay restarting: 10 s -> 2 s of node clock
    assert run(1.0, [(10.0, OK, "h"), (10.5, OK, "h"), (2.0, OK, "h"), (2.5, OK, "h")]) == \
        [10.0, 2.0]


def test_period_zero_publishes_every_answer():
    answers = [(i / 100, OK, "h") for i in range(50)]
    assert run(0.0, answers) == [t for t, _, _ in answers]


def test_exactly_one_period_later_is_due():
    rule = DiagnosticsPeriod(0.25)
    rule.published(0, OK, "h", wall_ns=0)
    assert not rule.due(S // 4 - 1, OK, "h")
    assert rule.due(S // 4, OK, "h")


def test_repeat_is_due_after_a_period_of_wall_time_without_a_status():
    rule = DiagnosticsPeriod(1.0)
    assert not rule.repeat_due(5 * S)          # nothing published yet: nothing to repeat
    rule.published(0, OK, "h", wall_ns=2 * S)
    assert not rule.repeat_due(3 * S - 1)
    assert rule.repeat_due(3 * S)
    assert not DiagnosticsPeriod(0.0).repeat_due(10 * S)   # every answer: no heartbeat


@pytest.mark.parametrize("period", [-1.0, float("nan")])
def test_a_bad_period_is_refused(period):
    with pytest.raises(ValueError):
        DiagnosticsPeriod(period)
