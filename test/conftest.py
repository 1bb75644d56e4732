"""ROS-related fixtures (importable without ROS: nothing here imports rclpy at load time).

- ``ros_domain``: one ROS_DOMAIN_ID per test session (derived from the pid, so parallel
  sessions differ), loopback-only discovery set in this process' environment before any
  ``rclpy.init``; Fast DDS shared memory is cleaned when the session ends.
- ``ros_node_factory``: starts flutter_ros nodes as separate processes in that domain and
  stops (SIGINT, then SIGKILL) every one of them after the test, printing their log on
  failure. A monitor it starts publishes its margin status on /diagnostics with every
  answer (``diagnostics_period`` 0, as before issue 18), unless the test gives that
  parameter or ``test_defaults=False``: these tests read the statuses of single samples
  (their messages, counts and keys). The default period (1 s) is tested by test_ros_diagnostics_period.py and the
  golden replays.
- ``rclpy_node``: an rclpy node in its own context in this process, for probing topics.
- ``probe``: a :class:`Probe` on that node: publishes air data, records the monitor's outputs.
"""
from __future__ import annotations

import os
import time
from collections import defaultdict
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def ros_domain():
    from flutter_ros.processes import clean_shared_memory, free_domain_id

    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                                            "ROS_LOCALHOST_ONLY")}
    domain = free_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    yield domain
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    clean_shared_memory()


@pytest.fixture
def ros_node_factory(ros_domain, tmp_path, request):
    from flutter_ros.processes import start_node, stop_node

    started = []

    def start(node, params_files=(), overrides=(), executable=None, env=None, remaps=(),
              test_defaults=True):
        # test_defaults=False: exactly the parameters given (a test of what a node does when
        # no parameter reaches it)
        if node == "monitor" and test_defaults:
            overrides = {"diagnostics_period": 0.0, **dict(overrides)}
        log = tmp_path / f"{node}-{len(started)}.log"
        proc = start_node(node, ros_domain, params_files, overrides, executable=executable,
                          env=env, log_path=log, remaps=remaps)
        started.append((proc, log))
        return proc

    start.log_of = lambda proc: next(log.read_text(errors="replace") for p, log in started
                                     if p is proc)
    start.logs = lambda: "\n".join(f"--- {log.name}\n{log.read_text(errors='replace')}"
                                   for _, log in started if log.exists())
    yield start
    for proc, _ in started:
        stop_node(proc)
    if request.node.rep_call.failed if hasattr(request.node, "rep_call") else False:
        print(start.logs())


@pytest.hookimpl(hookwrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    setattr(item, "rep_" + rep.when, rep)


@pytest.fixture
def rclpy_node(ros_domain):
    import rclpy
    from rclpy.node import Node

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node(f"probe_{os.getpid()}_{int(time.monotonic() * 1000) % 100000}", context=context)
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=context)


class Probe:
    """Publishes ``<namespace>/air_data/*`` (reliable or best effort) and records
    ``<namespace>/flutter/*`` (the Float64 topics and the FlutterMargin of flutter/status)
    and /diagnostics; :meth:`statuses` are those of the margin status of the monitor
    ``monitor`` (fully qualified name; default ``<namespace>/monitor``)."""

    def __init__(self, node, reliable: bool = True, namespace: str = "", monitor: str = None):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
        from std_msgs.msg import Float64

        from flutter_ros_msgs.msg import FlutterMargin

        self.node = node
        self.Float64 = Float64
        self.namespace = namespace.rstrip("/")
        self.monitor = monitor or f"{self.namespace}/monitor"
        self.margins = []
        # several probes on one node (one per namespace) share the node's executor: a node
        # belongs to one executor only
        self.executor = node.executor
        if self.executor is None:
            self.executor = SingleThreadedExecutor(context=node.context)
            self.executor.add_node(node)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE) if reliable \
            else qos_profile_sensor_data
        self.pubs = {n: node.create_publisher(Float64, f"{self.namespace}/air_data/{n}", qos)
                     for n in ("mach", "density", "altitude")}
        self.floats = defaultdict(list)
        self.diagnostics = []
        out_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic in ("/flutter/margin", "/flutter/speed", "/flutter/frequency"):
            # recorded under the default names ("/flutter/margin") whatever the namespace
            node.create_subscription(Float64, self.namespace + topic,
                                     lambda m, t=topic: self.floats[t].append(m.data), out_qos)
        node.create_subscription(FlutterMargin, f"{self.namespace}/flutter/status",
                                 lambda m: self.margins.append(m), out_qos)
        node.create_subscription(DiagnosticArray, "/diagnostics",
                                 lambda m: self.diagnostics.append(m), out_qos)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def wait_until(self, condition, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return condition()

    def wait_for_monitor(self, timeout: float = 180.0) -> None:
        ok = self.wait_until(lambda: all(p.get_subscription_count() > 0 for p in self.pubs.values())
                             and self.node.count_publishers("/diagnostics") > 0, timeout)
        assert ok, "monitor did not come up on DDS"
        self.spin(0.3)

    def send(self, mach, density, altitude) -> None:
        for name, value in (("density", density), ("altitude", altitude), ("mach", mach)):
            if value is not None:
                self.pubs[name].publish(self.Float64(data=float(value)))

    def statuses(self):
        """(level name, key-values, message) of every monitor status received."""
        from flutter_ros.diagnostics import is_margin_status, level_name, status_values

        return [(level_name(s.level), status_values(s), s.message)
                for d in self.diagnostics for s in d.status
                if is_margin_status(s.name, self.monitor)]


@pytest.fixture
def probe(rclpy_node):
    return Probe(rclpy_node)
