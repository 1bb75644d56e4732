"""The monitor node under load over DDS (loopback only, own domain): air data at 1 kHz.

The node cannot solve every sample at that rate (about 1 ms each in-process on the bundled
10-mode table, more over DDS); it must stay up, solve only the newest sample when it falls
behind, and account for every sample: each one is either answered or counted as dropped on
its diagnostics (docs/ROS.md, "Load"). Speed itself is measured by bench/bench_monitor.py,
not here. The last test checks the node's wiring of the counts in process, without DDS.
"""
from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.ros

RATE_HZ = 1000.0
SECONDS = 3.0
STALE_TIMEOUT = 1.0


def test_high_rate_feed_every_sample_answered_or_counted_dropped(ros_node_factory, probe):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere

    # reliable on both ends with queues deeper than the whole feed: nothing is lost on the
    # way, so every sample sent reaches the monitor and must be accounted for there
    depth = int(RATE_HZ * SECONDS) + 100
    proc = ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                       "input_depth": depth, "stale_timeout": STALE_TIMEOUT})
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {n: probe.node.create_publisher(Float64, f"/air_data/{n}", qos)
            for n in ("density", "altitude", "mach")}
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 30.0)
    probe.spin(0.5)

    altitude = 16000.0
    density = standard_atmosphere(altitude)[2]
    n = int(RATE_HZ * SECONDS)
    # every Mach value distinct (and exact in repr), so each answer names its sample
    machs = [1.5 + 0.3 * i / n for i in range(n)]
    t0 = time.perf_counter()
    for i, mach in enumerate(machs):
        while time.perf_counter() < t0 + i / RATE_HZ:
            probe.executor.spin_once(timeout_sec=0.0)
        pubs["density"].publish(Float64(data=density))
        pubs["altitude"].publish(Float64(data=altitude))
        pubs["mach"].publish(Float64(data=mach))

    def settled():
        # the watchdog's STALE, stale_timeout after the last Mach, carries the final counts
        return any(lv == "STALE" and v.get("samples_received") == n
                   for lv, v, _ in probe.statuses())

    assert probe.wait_until(settled, 60.0), (probe.statuses()[-1:], ros_node_factory.logs())
    probe.spin(0.3)
    assert proc.poll() is None, ros_node_factory.logs()           # no crash

    statuses = probe.statuses()
    final = [v for lv, v, _ in statuses if lv == "STALE" and v.get("samples_received") == n][0]
    answers = [(lv, v) for lv, v, _ in statuses if lv != "STALE"]
    assert final["samples_received"] == n
    assert final["samples_answered"] == len(answers)
    assert final["dropped_samples"] == final["dropped_superseded"] + final["dropped_incomplete"]
    # every sample answered or counted as dropped, and never answered twice
    answered_machs = [v["input_mach"] for _, v in answers]
    assert len(set(answered_machs)) == len(answered_machs)
    assert set(answered_machs) <= set(machs)
    assert len(answers) + final["dropped_samples"] == n
    # every answer says received = answered + dropped (nothing pending when it is made),
    # and the counts only grow
    for _, v in answers:
        assert v["samples_received"] == v["samples_answered"] + v["dropped_samples"]
    received = [v["samples_received"] for _, v in answers]
    assert received == sorted(received)
    # no margin for a dropped sample: the margins published are exactly those of the
    # trusted answers, in order (each answer names its sample's Mach)
    trusted = [v["margin"] for lv, v in answers if v["trusted"]]
    assert trusted, "no trusted answer at Mach 1.5-1.8, 16 km (margin about 0.5 expected)"
    assert probe.floats["/flutter/margin"] == trusted
    print(f"\n{n} samples at {RATE_HZ:g} Hz: answered {len(answers)}, dropped "
          f"{final['dropped_samples']} (superseded {final['dropped_superseded']}, incomplete "
          f"{final['dropped_incomplete']})")


def test_node_wiring_of_the_counts_in_process(ros_domain, tmp_path):
    """The real MonitorNode in this process (own context, nothing spun, no table), its
    /diagnostics publisher replaced by a recorder: solving at once (coalesce off) every
    complete sample is answered; with coalesce on (as under spin) the inputs are only
    paired and solve_pending answers the newest; the counts are on the monitor statuses
    and on the table status too."""
    import rclpy

    from flutter_ros.diagnostics import STATUS_NAME, status_values
    from flutter_ros.monitor_node import TABLE_STATUS_NAME, MonitorNode

    class Recorder:
        def __init__(self):
            self.statuses = []

        def publish(self, msg):
            self.statuses += [(s.name, status_values(s)) for s in msg.status]

    from rclpy.parameter import Parameter

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        # every answer's status on /diagnostics (the default period would publish the
        # second ERROR "no table" a second later only)
        node = MonitorNode(context=context, parameter_overrides=[
            Parameter("diagnostics_period", value=0.0)])
        node._pub_diag = recorder = Recorder()

        def cycle(mach, density=0.3):
            if density is not None:
                node._on_input("density", density)
            node._on_input("altitude", 9000.0)
            node._on_input("mach", mach)

        cycle(2.0)
        cycle(2.01)
        cycle(2.02, density=None)         # incomplete, nothing stale yet: dropped
        assert [v["samples_answered"] for _, v in recorder.statuses] == [1, 2]
        node.coalesce = True
        for mach in (2.03, 2.04, 2.05):   # three complete samples before a solve
            cycle(mach)
        assert len(recorder.statuses) == 2
        node.solve_pending()
        name, last = recorder.statuses[-1]
        assert name == STATUS_NAME and last["input_mach"] == 2.05 and last["sample"] == 5
        expected = {"samples_received": 6, "samples_answered": 3, "dropped_samples": 3,
                    "dropped_superseded": 2, "dropped_incomplete": 1}
        assert {k: last[k] for k in expected} == expected
        node._load_table(str(tmp_path / "missing.npz"), None, "test")
        name, table = recorder.statuses[-1]
        assert name == TABLE_STATUS_NAME
        assert {k: table[k] for k in expected} == expected
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
