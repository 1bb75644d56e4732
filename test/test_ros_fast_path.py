"""The monitor's fast path (``executor: fast_path``, the default; issue 18) in this process:
the inputs are taken on their own wait set by the spinning thread, every other callback
runs on rclpy's executor in a second thread.

The real MonitorNode and a probe node share one context (DDS on loopback, own domain); no
table is loaded, so every answer is the ERROR "no table" answer, which is all the plumbing
needs. The monitors started as processes by the other ROS tests run the fast path too
(config/monitor.yaml); these tests check what only shows in process: which thread takes
what, coalescing behind a busy core, a failing callback, shutdown.
"""
from __future__ import annotations

import threading
import time

import pytest

pytestmark = pytest.mark.ros


class _Running:
    """A MonitorNode spun by ``spin_fast_path`` in a thread, and a probe node beside it."""

    def __init__(self, overrides):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from diagnostic_msgs.msg import DiagnosticArray
        from flutter_ros_msgs.msg import AirData, FlutterMargin
        from std_msgs.msg import Float64

        from flutter_ros.diagnostics import status_values
        from flutter_ros.monitor_node import MonitorNode

        self.context = rclpy.context.Context()
        rclpy.init(args=[], context=self.context)
        self.node = MonitorNode(context=self.context, parameter_overrides=[
            Parameter(k, value=v) for k, v in overrides.items()])
        self.probe = Node("fast_path_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.probe)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.air = self.probe.create_publisher(AirData, "/air_data/sample", qos)
        self.floats = {n: self.probe.create_publisher(Float64, f"/air_data/{n}", qos)
                       for n in ("density", "altitude", "mach")}
        self.answers = []
        self.diagnostics = []
        self.probe.create_subscription(FlutterMargin, "/flutter/status", self.answers.append, qos)
        self.probe.create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda m: self.diagnostics.extend(status_values(s) for s in m.status), qos)
        self.error = []
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()
        assert self.wait_until(lambda: self.air.get_subscription_count()
                               and all(p.get_subscription_count() for p in self.floats.values())
                               and self.probe.count_publishers("/flutter/status"), 30.0)
        self.spin(0.3)

    def _spin(self):
        from flutter_ros.monitor_node import spin_fast_path

        try:
            spin_fast_path(self.node)
        except BaseException as exc:     # for the test thread to see
            self.error.append(exc)

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def wait_until(self, condition, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return bool(condition())

    def send(self, mach, density=0.3, altitude=9000.0):
        from flutter_ros_msgs.msg import AirData

        msg = AirData()
        msg.mach, msg.density, msg.altitude = mach, density, altitude
        self.air.publish(msg)

    def close(self):
        import rclpy

        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=10.0)
        alive = self.thread.is_alive()
        self.probe.destroy_node()
        self.node.destroy_node()
        return alive


@pytest.fixture
def running(ros_domain):
    made = []

    def start(**overrides):
        # reliable inputs deeper than any burst here: every sample sent reaches the monitor
        made.append(_Running({"stale_timeout": 0.4, "diagnostics_period": 0.0,
                              "input_qos": "reliable", "input_depth": 100, **overrides}))
        return made[-1]

    yield start
    for r in made:
        r.close()


def test_inputs_answered_and_other_callbacks_on_the_second_thread(running):
    """Stamped and three-topic samples are answered one for one; the watchdog (a timer),
    a parameter change through the parameter service and shutdown all work while the
    inputs are taken by the fast path alone."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from std_msgs.msg import Float64
    from flutter_ros_msgs.msg import FlutterMargin

    r = running()
    node = r.node
    assert node.input_group.taken_over
    executor = node.executor    # the second thread's: it must not wait on the inputs
    assert executor is not None and executor is not r.executor
    assert not any(executor.can_execute(sub) for _, sub in node._inputs)
    assert not executor.can_execute(node._air_data)
    assert executor.can_execute(node._table_sub)

    for i in range(5):
        r.send(2.0 + 0.01 * i)
        r.spin(0.05)
    for i in range(5):
        r.floats["density"].publish(Float64(data=0.3))
        r.floats["altitude"].publish(Float64(data=9000.0))
        r.floats["mach"].publish(Float64(data=2.1 + 0.01 * i))
        r.spin(0.05)
    assert r.wait_until(lambda: len(r.answers) >= 10, 10.0), len(r.answers)
    answered = [a for a in r.answers if a.level != FlutterMargin.STALE]
    assert [a.sample for a in answered] == list(range(1, 11))
    assert [round(a.mach, 6) for a in answered] == [round(2.0 + 0.01 * i, 6) for i in range(5)] \
        + [round(2.1 + 0.01 * i, 6) for i in range(5)]
    assert all(a.level == FlutterMargin.ERROR and not a.trusted for a in answered)   # no table

    # the watchdog runs on the second thread: STALE after stale_timeout of silence
    assert r.wait_until(lambda: r.answers[-1].level == FlutterMargin.STALE, 5.0)

    # a parameter change through the service, answered by the second thread
    client = AsyncParameterClient(r.probe, node.get_fully_qualified_name())
    assert client.wait_for_services(timeout_sec=10.0)
    future = client.set_parameters([Parameter("warn_margin", value=0.25)])
    assert r.wait_until(future.done, 10.0)
    assert future.result().results[0].successful
    assert node.core.settings.warn_margin == 0.25

    assert not r.error
    assert not r.close(), "spin_fast_path did not return after shutdown"
    assert not r.error, r.error
    assert not node.input_group.taken_over       # any executor may take the inputs again


def test_samples_waiting_behind_a_busy_core_are_coalesced(running):
    """While the core is busy (its lock held), samples wait in the subscription; the fast
    path then takes them all and solves only the newest, counting the others as superseded."""
    r = running()
    with r.node.lock:                       # as a long solve or a table load would
        for i in range(20):
            r.send(2.0 + 0.001 * i)
        r.spin(0.5)                         # all 20 delivered to the monitor's reader
        assert not r.answers
    assert r.wait_until(lambda: any(v.get("samples_received") == 20 for v in r.diagnostics), 10.0)
    final = [v for v in r.diagnostics if v.get("samples_received") == 20][0]
    assert final["samples_answered"] == 1
    assert final["dropped_superseded"] == 19 and final["dropped_incomplete"] == 0
    answered = [a for a in r.answers if a.sample]
    assert len(answered) == 1 and round(answered[0].mach, 6) == round(2.019, 6)


def test_a_failing_callback_on_the_second_thread_ends_the_spin(running):
    """An exception in a timer, parameter or announcement callback is not lost in the
    second thread: spin_fast_path raises it, as spin raises a callback's exception."""
    r = running()

    def broken():
        raise RuntimeError("callback broke")

    r.node.create_timer(0.05, broken)
    assert r.wait_until(lambda: not r.thread.is_alive(), 10.0)
    assert len(r.error) == 1 and str(r.error[0]) == "callback broke"
    assert not r.node.input_group.taken_over
