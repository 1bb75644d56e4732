"""``monitor`` node: live air data in, flutter margin out (``ros2 run flutter_ros monitor``).

Subscribes ``mach_topic``, ``density_topic`` (kg/m³) and ``altitude_topic`` (m), all
std_msgs/Float64; pairs them into samples and judges each with
:class:`flutter_ros.monitor_core.MonitorCore` over the Q table from ``table_path`` or from
the latest announcement on ``table_topic``; publishes std_msgs/Float64 on
``margin_topic``, ``frequency_topic`` (Hz), ``speed_topic`` (m/s) — only values it can
stand behind — and one stamped diagnostic_msgs/DiagnosticArray per answer on
``/diagnostics``. Pairing, levels and QoS: docs/ROS.md.

Under load (samples faster than it can solve them) the node does not queue solves:
:func:`spin` takes every input that is waiting (pairing only, cheap) and then solves only
the newest complete sample; the older ones are dropped and counted (``dropped_samples`` and
the other counts on every monitor status, :meth:`MonitorCore.counts`). Spun by any other
executor (``rclpy.spin``) the node solves every sample as it closes.
"""
from __future__ import annotations

import contextlib
import json
import os
import sys
import time

# One BLAS thread, set before numpy is first imported (by monitor_core below): the
# matrices are 10x10, and multi-threaded OpenBLAS on a busy 2-core machine makes each
# solve wait for its worker threads (milliseconds, the latency tail) for no gain.
for _blas_threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas_threads, "1")
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.time import Time
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64, String

from flutter_ros.diagnostics import HARDWARE_ID, answer_to_status, warming_up_status
from flutter_ros.monitor_core import ERROR, INPUTS, OK, MonitorCore, MonitorSettings
from flutter_ros.params import FILE, TOPIC, ParamSpec, declare
from flutter_ros.qos import INPUT_QOS_KINDS, OUTPUT_QOS, TABLE_QOS, input_qos
from flutter_ros.status_beat import StatusBeat
from solver_core import defaults
from solver_core.resources import resolve_user_path

__all__ = ["MonitorNode", "PARAMETERS", "main", "TABLE_STATUS_NAME", "spin", "MAX_DRAIN_SECONDS"]

#: Longest wall time (s) :func:`spin` keeps taking waiting inputs before it solves the
#: pending sample anyway (inputs arriving faster than they can even be paired would
#: otherwise starve the solver).
MAX_DRAIN_SECONDS = 0.02

#: Name of the /diagnostics status about the table: ERROR when an offered table is refused
#: (naming the file and why; the good table stays), OK when a table is taken at run time.
TABLE_STATUS_NAME = "flutter_monitor: table"

PARAMETERS = [
    ParamSpec("table_path", "", "Q table file (.npz; relative paths: working directory, then "
              "share/flutter_ros); empty: wait for table_topic", kind=FILE, optional=True,
              resolve=resolve_user_path, lookup="the working directory, then share/flutter_ros"),
    ParamSpec("table_topic", "/flutter/table", "latched table announcements (std_msgs/String JSON)",
              read_only=True, kind=TOPIC),
    ParamSpec("mach_topic", "/air_data/mach", "Mach number input (std_msgs/Float64)",
              read_only=True, kind=TOPIC),
    ParamSpec("density_topic", "/air_data/density", "air density input (std_msgs/Float64)",
              unit="kg/m^3", read_only=True, kind=TOPIC),
    ParamSpec("altitude_topic", "/air_data/altitude", "geometric altitude input (std_msgs/Float64)",
              unit="m", read_only=True, kind=TOPIC),
    ParamSpec("input_qos", "sensor_data", "QoS of the inputs: sensor_data (best effort, depth 5) "
              "for live telemetry, reliable for replay", choices=INPUT_QOS_KINDS,
              read_only=True),
    ParamSpec("input_depth", 100, "queue depth of reliable inputs", unit="messages", low=1,
              high=100000, read_only=True),
    ParamSpec("margin_topic", "/flutter/margin", "flutter margin V_f/V - 1 output",
              read_only=True, kind=TOPIC),
    ParamSpec("frequency_topic", "/flutter/frequency", "flutter frequency output", unit="Hz",
              read_only=True, kind=TOPIC),
    ParamSpec("speed_topic", "/flutter/speed", "flutter speed (true airspeed) output", unit="m/s",
              read_only=True, kind=TOPIC),
    ParamSpec("warn_margin", 0.15, "WARN below this flutter margin (CS 25.629: 0.15)",
              unit="1", low=0.0, high=10.0),
    ParamSpec("min_damping", 0.03, "WARN when the lowest modal damping g is below this "
              "(MIL-A-8870C: 0.03)", unit="1", low=-1.0, high=1.0),
    ParamSpec("stale_timeout", 0.5, "an input older than this is STALE", unit="s", low=0.001,
              high=3600.0),
    ParamSpec("matched_point", True, "compute the matched-point margin at constant altitude"),
    ParamSpec("flutter_method", defaults.FLUTTER_METHOD, "flutter solution method",
              choices=("pk", "k")),
    ParamSpec("speed_min", defaults.SPEED_MIN, "lowest true airspeed searched for flutter (0 "
              "and speed_max 0: the solver's range from the table's k range)", unit="m/s",
              low=0.0, high=1.0e4),
    ParamSpec("speed_max", defaults.SPEED_MAX, "highest true airspeed searched for flutter; "
              "above it the margin is a lower bound", unit="m/s", low=0.0, high=1.0e4),
    ParamSpec("structural_damping", defaults.STRUCTURAL_DAMPING, "structural damping g added "
              "to every mode", unit="1", low=0.0, high=0.5),
]

def _default_atmosphere(altitude: float):
    from solver_core.flutter import standard_atmosphere

    return standard_atmosphere(altitude)


class MonitorNode(Node):
    """The monitor: ROS plumbing around one :class:`MonitorCore`."""

    def __init__(self, **kwargs):
        super().__init__("monitor", **kwargs)
        self._p = declare(self, PARAMETERS, on_change=self._on_parameter)
        self._table_hash = None
        self._last_level = None
        #: True while :func:`spin` drives the node: inputs are paired at once, solving waits
        #: until no input is waiting (False: every sample is solved as it closes).
        self.coalesce = False
        now = self._now()
        self.core = MonitorCore(None, self._settings(self._p), _default_atmosphere,
                                start_time=None if now == 0.0 else now)
        self._pub_margin = self.create_publisher(Float64, self._p["margin_topic"], OUTPUT_QOS)
        self._pub_frequency = self.create_publisher(Float64, self._p["frequency_topic"], OUTPUT_QOS)
        self._pub_speed = self.create_publisher(Float64, self._p["speed_topic"], OUTPUT_QOS)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", OUTPUT_QOS)
        if self._p["table_path"]:
            if self._says_warming_up():
                # at once, before the table is even read (the warm-up repeats it)
                self._publish_warming_up(str(Path(self._p["table_path"]).resolve()),
                                         "table_path parameter", 0.0)
            self._load_table(self._p["table_path"], None, "table_path parameter", at_run_time=False)
        self.create_subscription(String, self._p["table_topic"], self._on_announcement, TABLE_QOS)
        qos = input_qos(self._p["input_qos"], self._p["input_depth"])
        # Created density, altitude, then Mach: when several are ready in one wait, the
        # executor takes them in creation order, so the Mach value of a step (the one a
        # STALE check hangs on) is handled after the other two (docs/ROS.md, pairing).
        self._inputs = []
        for name in ("density", "altitude", "mach"):
            self._inputs.append((name, self.create_subscription(
                Float64, self._p[f"{name}_topic"], lambda msg, n=name: self._on_input(n, msg.data),
                qos)))
        self._watchdog = self.create_timer(self._p["stale_timeout"] / 2.0, self._on_watchdog)
        # inputs never heard from are judged from now, when the subscriptions exist (the
        # table load and warm-up above take seconds)
        now = self._now_ns()
        self.core.begin_watch_ns(None if now == 0 else now)
        import flutter_ros
        self.get_logger().info(f"monitoring {', '.join(self._p[n + '_topic'] for n in INPUTS)} "
                               f"({self._p['input_qos']}); flutter_ros from "
                               f"{Path(flutter_ros.__file__).parent}")

    # -- helpers ------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _now_ns(self) -> int:
        """Node clock now, int ns (sim time: the last /clock exactly; 0 before the first)."""
        return self.get_clock().now().nanoseconds

    @staticmethod
    def _settings(p) -> MonitorSettings:
        return MonitorSettings(warn_margin=p["warn_margin"], min_damping=p["min_damping"],
                               stale_timeout=p["stale_timeout"], matched_point=p["matched_point"])

    def _load_table(self, path: str, expected_hash, source: str, at_run_time: bool = True) -> bool:
        """Load, validate and swap to the table at ``path``; keep the old one on failure.

        A refusal is also an ERROR ``TABLE_STATUS_NAME`` status on /diagnostics; a table
        taken at run time (not the one of the start) an OK one. While no table is in use,
        a "warming up" status is repeated on /diagnostics during the warm-up."""
        from flutter_ros.table_solver import TableSolver
        from solver_core.errors import FlutterCoreError

        try:
            lo, hi = self._p["speed_min"], self._p["speed_max"]
            if (lo > 0.0) != (hi > 0.0) or (hi > 0.0 and not lo < hi):
                raise ValueError(f"speed_min = {lo}, speed_max = {hi} m/s: give both "
                                 "(0 < speed_min < speed_max) or neither")
            solver = TableSolver(path, method=self._p["flutter_method"],
                                 structural_damping=self._p["structural_damping"],
                                 speed_range=(lo, hi) if hi > 0.0 else None,
                                 expected_hash=expected_hash)
        except (FlutterCoreError, OSError, ValueError) as exc:
            kept = "none" if self._table_hash is None else self._table_hash[:12]
            self.get_logger().error(f"table from {source} rejected, keeping {kept}: {exc}")
            self._publish_table_status(ERROR, f"table {path} from {source} rejected, keeping "
                                       f"{kept}: {exc}", path, source)
            return False
        with self._warming_up(str(solver.path), source):
            solver.warm_up()
        self.core.set_solver(solver)
        self._table_hash = solver.content_hash
        self._p["table_path"] = str(solver.path)
        self.get_logger().info(f"table {solver.path} ({solver.identity['table_aero_method']}, "
                               f"{solver.identity['table_modes']} modes, Mach "
                               f"{solver.identity['table_mach_range']}, hash "
                               f"{solver.content_hash[:12]}) from {source}")
        if at_run_time:
            self._publish_table_status(OK, f"table {solver.path} (hash {solver.content_hash[:12]}) "
                                       f"from {source} in use", str(solver.path), source)
        return True

    def _says_warming_up(self) -> bool:
        """True while no table is in use and the node is not on sim time."""
        # not on sim time: the clock stands at 0 until /clock, and flutter-replay records
        # every /diagnostics message from its own start, so a replay's output would get as
        # many start-up statuses as the warm-up took seconds
        return self.core.solver is None and not self.get_parameter("use_sim_time").value

    def _warming_up(self, path: str, source: str):
        """Context of a table warm-up: when :meth:`_says_warming_up`, a StatusBeat repeating
        the "warming up" status on /diagnostics every second (first at once); else nothing."""
        if not self._says_warming_up():
            return contextlib.nullcontext()
        start = time.monotonic()
        return StatusBeat(lambda: self._publish_warming_up(path, source, time.monotonic() - start))

    def _publish_warming_up(self, path: str, source: str, seconds: float) -> bool:
        """One "warming up" status on /diagnostics (stamped now); False once shutting down."""
        if not self.context.ok():
            return False
        diag = DiagnosticArray()
        diag.header.stamp = self.get_clock().now().to_msg()
        diag.status = [warming_up_status(path, source, seconds, self.core.counts())]
        self._pub_diag.publish(diag)
        return True

    def _publish_table_status(self, level: int, message: str, path: str, source: str) -> None:
        """One TABLE_STATUS_NAME status on /diagnostics (stamped now, node clock)."""
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        if not self.context.ok():
            return
        level_byte = {OK: DiagnosticStatus.OK, ERROR: DiagnosticStatus.ERROR}[level]
        values = [KeyValue(key="table_path", value=str(path)), KeyValue(key="source", value=source),
                  KeyValue(key="table_hash_in_use", value=self._table_hash or "none")]
        # the running sample counts ride on every array the monitor publishes
        values += [KeyValue(key=k, value=str(v)) for k, v in self.core.counts().items()]
        diag = DiagnosticArray()
        diag.header.stamp = self.get_clock().now().to_msg()
        diag.status = [DiagnosticStatus(level=level_byte, name=TABLE_STATUS_NAME, message=message,
                                        hardware_id=HARDWARE_ID, values=values)]
        self._pub_diag.publish(diag)

    # -- callbacks ----------------------------------------------------------------------
    def _on_parameter(self, name, value) -> None:
        self._p[name] = list(value) if isinstance(value, (list, tuple)) else value
        if name in ("warn_margin", "min_damping", "stale_timeout", "matched_point"):
            self.core.settings = self._settings(self._p)
        if name == "stale_timeout":
            self.destroy_timer(self._watchdog)
            self._watchdog = self.create_timer(float(value) / 2.0, self._on_watchdog)
        elif name == "table_path" and value:
            self._load_table(str(value), None, "parameter table_path")
        elif name in ("flutter_method", "structural_damping", "speed_min", "speed_max"):
            # rebuild the solver of the table in use (not of the table_path parameter, which
            # may name a file that was refused and is not in use)
            in_use = self.core.solver
            if in_use is not None:
                self._load_table(str(in_use.path), in_use.content_hash, f"parameter {name}")

    def _on_announcement(self, msg: String) -> None:
        try:
            notice = json.loads(msg.data)
            path, digest = str(notice["path"]), str(notice["content_hash"])
        except (ValueError, KeyError, TypeError) as exc:
            self.get_logger().error(f"table announcement {msg.data[:200]!r} rejected: {exc}")
            return
        if digest == self._table_hash:
            return
        self._load_table(path, digest, "announcement")

    def _on_input(self, name: str, value: float) -> None:
        receive = self.core.receive_ns if self.coalesce else self.core.on_input_ns
        answer = receive(name, value, self._now_ns())
        if answer is not None:
            self._publish(answer)

    def solve_pending(self) -> None:
        """Solve and publish the pending sample, if any (see :func:`spin`)."""
        answer = self.core.solve_pending()
        if answer is not None:
            self._publish(answer)

    def take_waiting_inputs(self, deadline: float) -> int:
        """Take the input messages waiting in the subscriptions' queues and pair them, as
        the executor does from one wait — one message per input per round, density,
        altitude, Mach — round after round until none is left or ``time.monotonic()``
        passes ``deadline``. Returns the number of messages taken."""
        taken, more = 0, True
        while more and time.monotonic() < deadline and self.context.ok():
            more = False
            for name, sub in self._inputs:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
                if got is not None:
                    more, taken = True, taken + 1
                    self._on_input(name, got[0].data)
        return taken

    def _on_watchdog(self) -> None:
        now = self._now_ns()
        if now == 0:
            return      # sim time and no /clock yet: there is no time to judge ages by
        answer = self.core.watchdog_ns(now)
        if answer is not None:
            self._publish(answer)

    def _publish(self, answer) -> None:
        if not self.context.ok():
            return      # shutting down (SIGINT during a long solve): nothing to publish on
        values = answer.values if answer.trusted else {}
        if "margin" in values:
            self._pub_margin.publish(Float64(data=float(values["margin"])))
        if "flutter_speed" in values:
            self._pub_speed.publish(Float64(data=float(values["flutter_speed"])))
            self._pub_frequency.publish(Float64(data=float(values["flutter_frequency"])))
        diag = DiagnosticArray()
        # Stamped with the receipt time of the input that completed the sample: in a
        # replay on sim time this is the bag time of that input, so outputs match inputs
        # (in int ns all the way: a float in s is hundreds of ns off at epoch times).
        diag.header.stamp = Time(nanoseconds=answer.time_ns).to_msg()
        diag.status = [answer_to_status(answer)]
        self._pub_diag.publish(diag)
        if answer.level == ERROR and answer.level != self._last_level:
            self.get_logger().warning(answer.message)
        self._last_level = answer.level


def spin(node: MonitorNode, executor=None) -> None:
    """Run ``node`` until its context shuts down, solving only the newest sample.

    Callbacks run one at a time in a SingleThreadedExecutor, as with ``rclpy.spin``. When
    one leaves a complete sample pending, the input messages already waiting are taken at
    once (:meth:`MonitorNode.take_waiting_inputs`, for at most :data:`MAX_DRAIN_SECONDS`),
    and then the newest pending sample is solved; the samples it replaced are dropped and
    counted by the core. Under no load nothing is waiting and every sample is solved.
    """
    if executor is None:
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
    node.coalesce = True
    # The executor keeps the ready list of its last wait across spin_once calls made with
    # the same arguments; after taking inputs directly that list is out of date (it would
    # take a Mach before the density that is now first in line), so the next call uses the
    # other of two equivalent "wait forever" timeouts, which starts a fresh wait.
    forever = (None, -1.0)
    turn = 0
    try:
        while node.context.ok():
            executor.spin_once(timeout_sec=forever[turn])
            if node.core.pending and node.context.ok():
                node.take_waiting_inputs(time.monotonic() + MAX_DRAIN_SECONDS)
                node.solve_pending()
                turn = 1 - turn
    finally:
        node.coalesce = False


def main(args=None) -> int:
    """Entry point of ``lib/flutter_ros/monitor``.

    A bad parameter (value, type, a topic name rclpy would refuse, a ``table_path`` that is
    not there) or a params file rcl cannot read: one line ``monitor: error: …`` on stderr,
    exit status 2, before any subscription is made."""
    from flutter_ros.params import config_errors, init_rclpy, one_line

    if not init_rclpy("monitor", args if args is not None else sys.argv):
        return 2
    node = None
    try:
        node = MonitorNode()
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except config_errors() as exc:
        print(f"monitor: error: {one_line(exc)}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
