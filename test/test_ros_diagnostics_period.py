"""Issue 18 over DDS: /diagnostics at the period ROS tools expect, the per-sample answer on
flutter/status, and the stamped air-data input (one message, one sample).

A monitor process at its default ``diagnostics_period`` (1 s) fed at 100 Hz for 3 s must give
one FlutterMargin per sample answered and about one margin status a second on /diagnostics,
with a status at once when the level changes (the feed stops: the watchdog's STALE). One
flutter_ros_msgs/AirData message is one complete sample, answered with the values the same
inputs give on the three Float64 topics. Speed is measured by bench/bench_monitor.py, not
here.
"""
from __future__ import annotations

import math
import time

import pytest

pytestmark = pytest.mark.ros

RATE_HZ = 100.0
SECONDS = 3.0


def _start(ros_node_factory, **overrides):
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT

    params = {"table_path": str(DEFAULT_TABLE), "input_qos": "reliable", "input_depth": 1000,
              "stale_timeout": 0.5, "matched_point": False}
    params.update(overrides)
    return ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides=params)


def test_diagnostics_once_a_second_answers_on_the_typed_topic(ros_node_factory, probe):
    from solver_core.flutter import standard_atmosphere

    proc = _start(ros_node_factory, diagnostics_period=1.0)
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: probe.node.count_publishers("/flutter/status") > 0, 30.0)
    probe.spin(0.5)
    altitude = 16000.0
    density = standard_atmosphere(altitude)[2]
    n = int(RATE_HZ * SECONDS)
    machs = [2.0 + 0.1 * i / n for i in range(n)]        # one level all along (OK)
    t0 = time.perf_counter()
    for i, mach in enumerate(machs):
        while time.perf_counter() < t0 + i / RATE_HZ:
            probe.executor.spin_once(timeout_sec=0.001)
        probe.send(mach, density, altitude)

    def settled():
        return any(lv == "STALE" and v.get("samples_received") == n
                   for lv, v, _ in probe.statuses())

    assert probe.wait_until(settled, 30.0), ros_node_factory.logs()
    fed_until = time.perf_counter()
    assert proc.poll() is None
    statuses = probe.statuses()
    final = [v for lv, v, _ in statuses if lv == "STALE" and v.get("samples_received") == n][0]
    answers = [m for m in probe.margins if m.level != m.STALE]
    # one typed answer per sample answered; the margins on the Float64 topic are theirs
    assert len(answers) == final["samples_answered"]
    assert len(answers) + final["dropped_samples"] == n
    assert [m.margin for m in answers] == probe.floats["/flutter/margin"]
    assert {m.mach for m in answers} <= set(machs) and all(m.level == m.OK for m in answers)
    # /diagnostics: the first answer at once, then one a second of the feed (the node
    # clock is the system clock here) and the STALE change at once: 3 s of feed -> 4 OK
    # statuses (0, 1, 2, 3 s) at most, not hundreds
    ok = [v for lv, v, _ in statuses if lv == "OK"]
    assert 2 <= len(ok) <= 4, [v["sample"] for v in ok]
    assert ok[0]["sample"] == answers[0].sample
    samples = [v["sample"] for v in ok]
    assert samples == sorted(samples) and len(set(samples)) == len(samples)
    # a STALE status came when the feed stopped, before the one-second period was over
    stale = [v for lv, v, _ in statuses if lv == "STALE"]
    assert stale
    # while STALE the status is repeated about once a second, not at the watchdog's rate
    probe.spin(2.5)
    repeated = [v for lv, v, _ in probe.statuses() if lv == "STALE"]
    elapsed = time.perf_counter() - fed_until + 1.0
    assert 2 <= len(repeated) <= math.ceil(elapsed) + 2, (len(repeated), elapsed)


def test_a_stamped_air_data_message_is_one_sample_answered_as_the_three_topics(
        ros_node_factory, probe):
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from flutter_ros_msgs.msg import AirData
    from solver_core.flutter import standard_atmosphere

    _start(ros_node_factory)
    pub = probe.node.create_publisher(AirData, "/air_data/sample",
                                      QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: pub.get_subscription_count() > 0, 30.0)
    probe.spin(0.3)
    altitude = 12400.0
    density = standard_atmosphere(altitude)[2]
    msg = AirData(mach=2.0, density=density, altitude=altitude)
    msg.header.frame_id = "adc_test"
    # (the watchdog's STALE "never received" answers come before: no sample yet)
    judged = lambda: [m for m in probe.margins if m.level != m.STALE]   # noqa: E731
    # three topics, then the stamped message, then three topics again, all the same values:
    # equal within the solver's tolerance (each warm start from the same point moves the
    # answer by ~1e-8; the in-process test in test_monitor_core.py holds the two inputs to
    # exactly the same answer)
    for k, send in enumerate((lambda: probe.send(2.0, density, altitude),
                              lambda: pub.publish(msg),
                              lambda: probe.send(2.0, density, altitude))):
        send()
        assert probe.wait_until(lambda: len(judged()) >= k + 1, 30.0), ros_node_factory.logs()
    probe.spin(0.3)
    first, stamped, by_topics = judged()[:3]
    assert (first.sample, stamped.sample, by_topics.sample) == (1, 2, 3)
    assert stamped.level == by_topics.level == stamped.WARN       # README: 0.144 at M 2, 12.4 km
    # (the flutter frequency of a warm start is converged to 1e-3, as in test_replay_flights)
    for name, rel in (("margin", 1e-6), ("flutter_speed", 1e-6), ("flutter_frequency", 1e-3),
                      ("true_airspeed", 1e-12), ("mach", 0.0), ("density", 0.0)):
        for other in (first, by_topics):
            assert getattr(stamped, name) == pytest.approx(getattr(other, name), rel=rel), name
    assert stamped.margin == pytest.approx(0.144, abs=5e-4)
    counts = [v for _, v, _ in probe.statuses() if "samples_received" in v][-1]
    assert counts["samples_received"] == 3 and counts["dropped_samples"] == 0
