"""flutter-replay and the monitor's clock: exact stamps, a monitor not on sim time.

A flight recorded with epoch bag times (1.75e9 s, where a double resolves ~240 ns) is
replayed through a real monitor process. The monitor runs without a table, so every
complete sample is answered at once (ERROR "no flutter table loaded") and no kernels
are compiled: these tests are about time, not numerics.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from flutter_ros.bags import DIAGNOSTIC_ARRAY, FLOAT64, BagMessage, decode, encode, read_bag, \
    typestore, write_bag
from flutter_ros.diagnostics import STATUS_NAME
from flutter_ros.make_flights import REPLAY_PARAMS
from flutter_ros.processes import PACKAGE_ROOT, ros_environment
from flutter_ros.replay import INPUT_TOPICS
from flutter_ros.stamps import stamp_ns

pytestmark = pytest.mark.ros

#: 2025-06-15 15:06:40.123456789 UTC, a bag time no float in seconds holds exactly
EPOCH_START_NS = 1_750_000_000_123_456_789
STEPS = 40
PERIOD_NS = 100_000_000


@pytest.fixture
def epoch_flight(tmp_path):
    """STEPS steps at 10 Hz from EPOCH_START_NS (density, altitude, Mach each step)."""
    Float64 = typestore().types[FLOAT64]
    messages = []
    for i in range(STEPS):
        t = EPOCH_START_NS + i * PERIOD_NS
        for name, value in (("density", 0.166), ("altitude", 12000.0), ("mach", 2.0 + 0.01 * i)):
            messages.append(BagMessage(INPUT_TOPICS[name], FLOAT64, t,
                                       encode(Float64(data=value), FLOAT64)))
    return write_bag(tmp_path / "epoch_flight", messages)


def monitor_statuses(bag):
    """(bag time ns, header stamp ns, key-values) of every monitor status in ``bag``."""
    out = []
    for m in read_bag(bag):
        if m.topic == "/diagnostics" and m.msgtype == DIAGNOSTIC_ARRAY:
            diag = decode(m)
            out += [(m.timestamp, stamp_ns(diag.header.stamp),
                     {kv.key: kv.value for kv in s.values})
                    for s in diag.status if s.name == STATUS_NAME]
    return out


def test_every_answer_stamp_equals_its_mach_bag_time_in_ns(ros_node_factory, epoch_flight,
                                                           tmp_path):
    from flutter_ros.replay import replay

    ros_node_factory("monitor", REPLAY_PARAMS)
    out = tmp_path / "out"
    summary = replay(epoch_flight, out, log=lambda s: None)
    assert summary["answered"] == STEPS
    mach_times = [m.timestamp for m in read_bag(epoch_flight) if m.topic == INPUT_TOPICS["mach"]]
    statuses = [s for s in monitor_statuses(out) if s[2]["level"] != "STALE"]
    assert [stamp for _, stamp, _ in statuses] == mach_times
    assert [bag_time for bag_time, _, _ in statuses] == mach_times
    assert [int(v["sample"]) for _, _, v in statuses] == list(range(1, STEPS + 1))
