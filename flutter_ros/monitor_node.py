"""``monitor`` node: live air data in, flutter margin out (``ros2 run flutter_ros monitor``).

Subscribes ``mach_topic``, ``density_topic`` (kg/m³) and ``altitude_topic`` (m), all
std_msgs/Float64, and ``air_data_topic`` (flutter_ros_msgs/AirData: the three together, one
message one sample); pairs the three topics into samples and judges each with
:class:`flutter_ros.monitor_core.MonitorCore` over the Q table from ``table_path`` or from
the latest announcement on ``table_topic``; publishes std_msgs/Float64 on
``margin_topic``, ``frequency_topic`` (Hz), ``speed_topic`` (m/s) — only values it can
stand behind —, one flutter_ros_msgs/FlutterMargin per answer on ``status_topic`` (stamped
with the Mach sample's time exactly, frame_id the node's fully qualified name: the
per-sample answer) and a stamped diagnostic_msgs/DiagnosticArray on ``/diagnostics``
(status ``<node>: flutter margin``) every ``diagnostics_period`` s (default 1 s, what ROS
tools expect) and at once on every change of level or table
(:mod:`flutter_ros.diagnostics_period`). Every default topic name is relative, so ``-r __ns:=/left``
alone moves inputs, outputs and table announcements into ``/left``. Pairing, levels, QoS,
several monitors: docs/ROS.md.

Under load (samples faster than it can solve them) the node does not queue solves:
:func:`spin` takes every input that is waiting (pairing only, cheap) and then solves only
the newest complete sample; the older ones are dropped and counted (``dropped_samples`` and
the other counts on every monitor status, :meth:`MonitorCore.counts`). Spun by any other
executor (``rclpy.spin``) the node solves every sample as it closes.
"""
from __future__ import annotations

import contextlib
import functools
import gc
import json
import os
import sys
import threading
import time
from typing import Optional

# One BLAS thread, set before numpy is first imported (by monitor_core below): the
# matrices are 10x10, and multi-threaded OpenBLAS on a busy 2-core machine makes each
# solve wait for its worker threads (milliseconds, the latency tail) for no gain.
for _blas_threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas_threads, "1")
from pathlib import Path

from rclpy.callback_groups import CallbackGroup
from rclpy.executors import ExternalShutdownException, ShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.time import Time
from rclpy.clock import Clock, ClockType
from diagnostic_msgs.msg import DiagnosticArray
from flutter_ros_msgs.msg import AirData, FlutterMargin
from std_msgs.msg import Float64, String

from flutter_ros.diagnostics import MARGIN, TABLE, answer_to_status, status_name, warming_up_status
from flutter_ros.diagnostics_period import DiagnosticsPeriod
from flutter_ros.margin_msg import fill_msg as fill_margin_msg
from flutter_ros.monitor_core import ERROR, OK, MonitorCore, MonitorSettings
from flutter_ros.params import (FILE, HASH, HASHES, TEXT, TOPIC, ParameterValueError, ParamSpec,
                                declare, one_line)
from flutter_ros import scheduling
from flutter_ros.qos import INPUT_QOS_KINDS, OUTPUT_QOS, TABLE_QOS, input_qos
from flutter_ros.status_beat import StatusBeat
from solver_core import defaults
from solver_core.resources import resolve_user_path

__all__ = ["MonitorNode", "PARAMETERS", "main", "TABLE_STATUS_NAME", "spin", "spin_fast_path",
           "MAX_DRAIN_SECONDS", "announcer", "EXECUTORS", "make_executor", "InputCallbackGroup"]

#: Longest wall time (s) :func:`spin` keeps taking waiting inputs before it solves the
#: pending sample anyway (inputs arriving faster than they can even be paired would
#: otherwise starve the solver).
MAX_DRAIN_SECONDS = 0.02

#: The ways :func:`spin` can run the node (parameter ``executor``): ``fast_path`` (the inputs
#: on their own wait set in the spinning thread, every other callback on a
#: SingleThreadedExecutor in a second thread), rclpy's SingleThreadedExecutor for all, or
#: the EventsExecutor of ``rclpy.experimental`` for all.
EXECUTORS = ("fast_path", "single_threaded", "events")

#: Longest wait (s) of the fast path's input wait set before it looks at the context
#: again (a shutdown also wakes it at once through the SIGINT guard condition).
FAST_PATH_WAIT_SECONDS = 0.25

#: Name of the default-named monitor's /diagnostics status about the table (``<node>:
#: table`` for any other): ERROR when an offered table is refused (naming the file, why,
#: and who offered it; the good table stays), OK when a table is taken at run time.
TABLE_STATUS_NAME = status_name("/monitor", TABLE)

PARAMETERS = [
    ParamSpec("table_path", "", "Q table file (.npz; relative paths: working directory, then "
              "share/flutter_ros); empty: wait for table_topic", kind=FILE, optional=True,
              resolve=resolve_user_path, lookup="the working directory, then share/flutter_ros"),
    ParamSpec("table_topic", "flutter/table", "latched table announcements (std_msgs/String JSON)",
              read_only=True, kind=TOPIC),
    ParamSpec("mach_topic", "air_data/mach", "Mach number input (std_msgs/Float64)",
              read_only=True, kind=TOPIC),
    ParamSpec("density_topic", "air_data/density", "air density input (std_msgs/Float64)",
              unit="kg/m^3", read_only=True, kind=TOPIC),
    ParamSpec("altitude_topic", "air_data/altitude", "geometric altitude input (std_msgs/Float64)",
              unit="m", read_only=True, kind=TOPIC),
    ParamSpec("air_data_topic", "air_data/sample", "stamped air-data input, Mach, density and "
              "altitude in one message (flutter_ros_msgs/AirData): one message, one sample",
              read_only=True, kind=TOPIC),
    ParamSpec("input_qos", "sensor_data", "QoS of the inputs: sensor_data (best effort, depth 5) "
              "for live telemetry, reliable for replay", choices=INPUT_QOS_KINDS,
              read_only=True),
    ParamSpec("input_depth", 100, "queue depth of reliable inputs", unit="messages", low=1,
              high=100000, read_only=True),
    ParamSpec("margin_topic", "flutter/margin", "flutter margin V_f/V - 1 output",
              read_only=True, kind=TOPIC),
    ParamSpec("frequency_topic", "flutter/frequency", "flutter frequency output", unit="Hz",
              read_only=True, kind=TOPIC),
    ParamSpec("speed_topic", "flutter/speed", "flutter speed (true airspeed) output", unit="m/s",
              read_only=True, kind=TOPIC),
    ParamSpec("status_topic", "flutter/status", "typed, stamped answer "
              "(flutter_ros_msgs/FlutterMargin), one per answer", read_only=True, kind=TOPIC),
    ParamSpec("hardware_id", "", "hardware_id of the /diagnostics statuses; empty: the node's "
              "name", read_only=True, kind=TEXT),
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
    ParamSpec("clock_timeout", 2.0, "with use_sim_time: STALE 'clock stalled' when the node "
              "clock has stood still this long (wall clock) with nothing answered", unit="s",
              low=0.01, high=3600.0, read_only=True),
    ParamSpec("expected_wing_hash", "", "wing_hash a table must have been made from (tables "
              "and announcements of another wing are refused); empty: any wing", read_only=True,
              kind=HASH),
    ParamSpec("accepted_table_hashes", [], "content hashes of the tables that may be loaded; "
              "not given: any", read_only=True, kind=HASHES),
    ParamSpec("diagnostics_period", 1.0, "period of the margin status on /diagnostics (node "
              "clock; at once on a change of level or table); 0: with every answer",
              unit="s", low=0.0, high=3600.0, read_only=True),
    ParamSpec("executor", "fast_path", "how the node is spun: fast_path (inputs taken on "
              "their own wait set, the other callbacks on a second thread), single_threaded "
              "or events (one rclpy executor for all)", choices=EXECUTORS, read_only=True),
    ParamSpec("gc_freeze", True, "after start-up, move every object into the garbage "
              "collector's permanent generation (gc.freeze), so that no collection on the "
              "sample path walks the start-up heap", read_only=True),
    ParamSpec("cpu_affinity", "", "CPUs the monitor's threads may run on (e.g. 1, 0,2-3); "
              "empty: any", read_only=True, kind=TEXT),
    ParamSpec("realtime_priority", 0, "SCHED_FIFO priority of the monitor's threads where "
              "permitted (1-99); 0: the normal scheduler", low=0, high=99, read_only=True),
]

#: Parameters whose run-time change rebuilds the solver of the table in use.
_RELOAD = ("flutter_method", "structural_damping", "speed_min", "speed_max")
#: Parameters whose run-time change updates the core's settings.
_SETTINGS = ("warn_margin", "min_damping", "stale_timeout", "matched_point")


def _default_atmosphere(altitude: float):
    from solver_core.flutter import standard_atmosphere

    return standard_atmosphere(altitude)


def announcer(node: Node, topic: str, info) -> dict[str, str]:
    """Who published a message on ``topic``: ``announcer_node`` (fully qualified node name)
    and ``announcer_gid`` (publisher GID, hex).

    Where the message info carries the publisher's GID (rmw's ``publisher_gid``; rclpy of
    ROS 2 Jazzy hands over only timestamps and sequence numbers) the publisher is the graph's
    endpoint of that GID. Otherwise the ROS graph's publishers of ``topic`` are named: one
    publisher is the announcer; several are all named (``one of …``), none is ``unknown``."""
    gid = b""
    try:
        gid = bytes((info or {})["publisher_gid"]["data"])
    except (KeyError, TypeError, ValueError):
        pass
    known = []
    for endpoint in node.get_publishers_info_by_topic(topic):
        theirs = bytes(endpoint.endpoint_gid)
        name = f"{endpoint.node_namespace.rstrip('/')}/{endpoint.node_name}"
        if gid and theirs and (gid.startswith(theirs) or theirs.startswith(gid.rstrip(b"\0"))):
            return {"announcer_node": name, "announcer_gid": gid.hex()}
        known.append((name, theirs.hex()))
    if gid:
        return {"announcer_node": "unknown", "announcer_gid": gid.hex()}
    if len(known) == 1:
        return {"announcer_node": known[0][0], "announcer_gid": known[0][1]}
    if not known:
        return {"announcer_node": "unknown", "announcer_gid": "unknown"}
    return {"announcer_node": "one of " + ", ".join(n for n, _ in known),
            "announcer_gid": "one of " + ", ".join(g for _, g in known)}


class InputCallbackGroup(CallbackGroup):
    """Callback group of the air-data subscriptions: executable by any executor, except
    while :func:`spin`'s fast path takes their messages on its own wait set; the executor
    that runs the node's other callbacks then leaves them out of its waits."""

    def __init__(self):
        super().__init__()
        #: True while the fast path takes the inputs (read by the executor's thread)
        self.taken_over = False

    def can_execute(self, entity) -> bool:
        return not self.taken_over

    def beginning_execution(self, entity) -> bool:
        return not self.taken_over

    def ending_execution(self, entity) -> None:
        pass


def _holding_lock(method):
    """``method`` run while holding the node's lock (:attr:`MonitorNode.lock`): with the
    fast path, timers, parameter changes and table announcements run on another thread
    than the inputs, and all of them read and change the one MonitorCore."""
    @functools.wraps(method)
    def run(self, *args, **kwargs):
        with self.lock:
            return method(self, *args, **kwargs)
    return run


class MonitorNode(Node):
    """The monitor: ROS plumbing around one :class:`MonitorCore`."""

    def __init__(self, **kwargs):
        super().__init__("monitor", **kwargs)
        #: held by every callback that touches the core (re-entrant: a table taken from an
        #: announcement sets table_path, whose parameter callback runs on the same thread)
        self.lock = threading.RLock()
        self._p = declare(self, PARAMETERS, on_change=self._on_parameters)
        self._fqn = self.get_fully_qualified_name()
        self._hardware_id = self._p["hardware_id"] or self.get_name()
        self._margin_status = status_name(self._fqn, MARGIN)
        self._table_status = status_name(self._fqn, TABLE)
        if not self._parameter_overrides:
            # a params file whose keys name another node (e.g. /**/monitor after
            # -r __node:=monitor_left) is silently ignored by rcl: say so
            self.get_logger().warning(
                f"no parameters were given for {self._fqn}: no params-file entry matches its "
                f"name (use a /**: key, or /**/{self.get_name()}:) and no -p; running on the "
                f"built-in defaults (table_path empty)")
        try:
            scheduling.cpu_set(self._p["cpu_affinity"])
        except ValueError as exc:
            raise ParameterValueError(f"parameter cpu_affinity = {self._p['cpu_affinity']!r}: "
                                      f"{exc}") from None
        self._table_hash = None
        self._last_level = None
        self._diag_period = DiagnosticsPeriod(self._p["diagnostics_period"])
        self._latest_answer = None      # the last answer, repeated by the heartbeat
        self._mirroring_table_path = False
        #: True while :func:`spin` drives the node: inputs are paired at once, solving waits
        #: until no input is waiting (False: every sample is solved as it closes).
        self.coalesce = False
        now = self._now()
        self.core = MonitorCore(None, self._settings(self._p), _default_atmosphere,
                                start_time=None if now == 0.0 else now)
        self._pub_margin = self.create_publisher(Float64, self._p["margin_topic"], OUTPUT_QOS)
        self._pub_frequency = self.create_publisher(Float64, self._p["frequency_topic"], OUTPUT_QOS)
        self._pub_speed = self.create_publisher(Float64, self._p["speed_topic"], OUTPUT_QOS)
        self._pub_status = self.create_publisher(FlutterMargin, self._p["status_topic"], OUTPUT_QOS)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", OUTPUT_QOS)
        # built once, filled per answer: nothing on the sample path allocates a message
        self._out_margin, self._out_speed, self._out_frequency = Float64(), Float64(), Float64()
        self._out_status = FlutterMargin()
        if self._p["table_path"]:
            if self._says_warming_up():
                # at once, before the table is even read (the warm-up repeats it)
                self._publish_warming_up(str(Path(self._p["table_path"]).resolve()),
                                         "table_path parameter", 0.0)
            self._load_table(self._p["table_path"], None, "table_path parameter", at_run_time=False)
        self._table_sub = self.create_subscription(String, self._p["table_topic"],
                                                   self._on_announcement, TABLE_QOS)
        qos = input_qos(self._p["input_qos"], self._p["input_depth"])
        # Created density, altitude, then Mach: when several are ready in one wait, the
        # executor takes them in creation order, so the Mach value of a step (the one a
        # STALE check hangs on) is handled after the other two (docs/ROS.md, pairing).
        self.input_group = InputCallbackGroup()
        self._inputs = []
        for name in ("density", "altitude", "mach"):
            self._inputs.append((name, self.create_subscription(
                Float64, self._p[f"{name}_topic"], lambda msg, n=name: self._on_input(n, msg.data),
                qos, callback_group=self.input_group)))
        # the stamped input: one message is one complete sample (after the three, so that
        # a round of take_waiting_inputs keeps the pairing order)
        self._air_data = self.create_subscription(AirData, self._p["air_data_topic"],
                                                  self._on_air_data, qos,
                                                  callback_group=self.input_group)
        self._watchdog = self.create_timer(self._p["stale_timeout"] / 2.0, self._on_watchdog)
        # /clock stopping stops the watchdog (a timer on the node clock): a wall-clock timer
        # says so (only on sim time; the system clock does not stop)
        self._clock_watch = self.create_timer(self._p["clock_timeout"] / 4.0, self._on_clock_watch,
                                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        # the margin status repeated when no answer came for a period (wall clock; not on
        # sim time, where a replay's /diagnostics must depend on bag time alone)
        self._heartbeat = None
        if self._diag_period.period_ns:
            self._heartbeat = self.create_timer(self._p["diagnostics_period"] / 2.0,
                                                self._on_heartbeat,
                                                clock=Clock(clock_type=ClockType.STEADY_TIME))
        # inputs never heard from are judged from now, when the subscriptions exist (the
        # table load and warm-up above take seconds)
        now = self._now_ns()
        self.core.begin_watch_ns(None if now == 0 else now)
        import flutter_ros
        by_name = dict(self._inputs)
        # the names the subscriptions and publishers actually have (remaps, namespace)
        self.get_logger().info(
            f"{self._fqn} monitoring {', '.join(by_name[n].topic_name for n in ('mach', 'density', 'altitude'))} "
            f"or {self._air_data.topic_name} ({self._p['input_qos']}); publishing "
            f"{', '.join(p.topic_name for p in (self._pub_margin, self._pub_frequency, self._pub_speed, self._pub_status, self._pub_diag))}; "
            f"table announcements from {self._table_sub.topic_name}; flutter_ros from "
            f"{Path(flutter_ros.__file__).parent}")

    # -- helpers ------------------------------------------------------------------------
    @property
    def fully_qualified_name(self) -> str:
        return self._fqn

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _now_ns(self) -> int:
        """Node clock now, int ns (sim time: the last /clock exactly; 0 before the first)."""
        return self.get_clock().now().nanoseconds

    @staticmethod
    def _settings(p) -> MonitorSettings:
        return MonitorSettings(warn_margin=p["warn_margin"], min_damping=p["min_damping"],
                               stale_timeout=p["stale_timeout"], matched_point=p["matched_point"],
                               clock_timeout=p["clock_timeout"])

    def _pin_problem(self, table=None, announced_wing=None) -> Optional[str]:
        """Why a table (or an announcement claiming ``announced_wing``) is not one this
        monitor is pinned to accept (``expected_wing_hash``, ``accepted_table_hashes``),
        or None."""
        expected = self._p["expected_wing_hash"]
        if announced_wing is not None and expected and announced_wing != expected:
            return (f"announced wing {announced_wing or '(none)'} is not the expected wing "
                    f"{expected} (expected_wing_hash)")
        if table is None:
            return None
        if expected and table.wing_hash != expected:
            return (f"the table's wing {table.wing_hash or '(none)'} is not the expected wing "
                    f"{expected} (expected_wing_hash)")
        accepted = self._p["accepted_table_hashes"]
        if accepted and table.content_hash not in accepted:
            return (f"content hash {table.content_hash} is not one of the "
                    f"{len(accepted)} accepted_table_hashes")
        return None

    def _load_table(self, path: str, expected_hash, source: str, at_run_time: bool = True,
                    who: Optional[dict] = None, announced_wing=None) -> Optional[str]:
        """Load, validate and swap to the table at ``path``; keep the old one on failure.

        Returns None when the table was taken, else the reason it was refused (one line).
        A refusal is also an ERROR ``<node>: table`` status on /diagnostics naming this
        monitor, the file, the reason and ``who`` offered it (the announcer's node and GID);
        a table taken at run time gives an OK one. While no table is in use, a "warming up"
        status is repeated on /diagnostics during the warm-up."""
        from flutter_ros.table_solver import TableSolver
        from solver_core.errors import FlutterCoreError
        from solver_core.tables import TableError

        who = dict(who or {})
        offered_by = (f" (announced by {who['announcer_node']}, publisher gid "
                      f"{who['announcer_gid']})" if who else "")
        try:
            problem = self._pin_problem(announced_wing=announced_wing)
            if problem:
                raise TableError(problem)
            lo, hi = self._p["speed_min"], self._p["speed_max"]
            if (lo > 0.0) != (hi > 0.0) or (hi > 0.0 and not lo < hi):
                raise ValueError(f"speed_min = {lo}, speed_max = {hi} m/s: give both "
                                 "(0 < speed_min < speed_max) or neither")
            solver = TableSolver(path, method=self._p["flutter_method"],
                                 structural_damping=self._p["structural_damping"],
                                 speed_range=(lo, hi) if hi > 0.0 else None,
                                 expected_hash=expected_hash)
            problem = self._pin_problem(table=solver.table)
            if problem:
                raise TableError(f"Q table file {solver.path}: {problem}")
        except (FlutterCoreError, OSError, ValueError) as exc:
            reason = one_line(exc)
            kept = "none" if self._table_hash is None else self._table_hash[:12]
            self.get_logger().error(f"table {path} from {source}{offered_by} rejected by "
                                    f"{self._fqn}, keeping {kept}: {reason}")
            self._publish_table_status(ERROR, f"table {path} from {source}{offered_by} rejected "
                                       f"by {self._fqn}, keeping {kept}: {reason}", path, source,
                                       who)
            return reason
        with self._warming_up(str(solver.path), source):
            solver.warm_up()
        self.core.set_solver(solver)
        self._table_hash = solver.content_hash
        self._p["table_path"] = str(solver.path)
        self.get_logger().info(f"table {solver.path} ({solver.identity['table_aero_method']}, "
                               f"{solver.identity['table_modes']} modes, Mach "
                               f"{solver.identity['table_mach_range']}, hash "
                               f"{solver.content_hash[:12]}, wing {solver.table.wing_hash[:12]}) "
                               f"from {source}{offered_by}")
        if at_run_time:
            self._publish_table_status(OK, f"table {solver.path} (hash {solver.content_hash[:12]}) "
                                       f"from {source}{offered_by} in use by {self._fqn}",
                                       str(solver.path), source, who)
        return None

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
        diag.status = [warming_up_status(path, source, seconds, self.core.counts(),
                                         name=self._margin_status, hardware_id=self._hardware_id)]
        self._pub_diag.publish(diag)
        return True

    def _publish_table_status(self, level: int, message: str, path: str, source: str,
                              who: Optional[dict] = None) -> None:
        """One ``<node>: table`` status on /diagnostics (stamped now, node clock)."""
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        if not self.context.ok():
            return
        level_byte = {OK: DiagnosticStatus.OK, ERROR: DiagnosticStatus.ERROR}[level]
        values = [KeyValue(key="table_path", value=str(path)), KeyValue(key="source", value=source),
                  KeyValue(key="table_hash_in_use", value=self._table_hash or "none")]
        values += [KeyValue(key=k, value=v) for k, v in (who or {}).items()]
        if self._p["expected_wing_hash"]:
            values.append(KeyValue(key="expected_wing_hash", value=self._p["expected_wing_hash"]))
        # the running sample counts ride on every array the monitor publishes
        values += [KeyValue(key=k, value=str(v)) for k, v in self.core.counts().items()]
        diag = DiagnosticArray()
        diag.header.stamp = self.get_clock().now().to_msg()
        diag.status = [DiagnosticStatus(level=level_byte, name=self._table_status, message=message,
                                        hardware_id=self._hardware_id, values=values)]
        self._pub_diag.publish(diag)

    def _mirror_table_path(self) -> None:
        """Set the table_path parameter to the table in use (taken from an announcement),
        without loading it again: the parameter always names the table in use."""
        from rclpy.parameter import Parameter

        self._mirroring_table_path = True
        try:
            self.set_parameters([Parameter("table_path", value=str(self.core.solver.path))])
        finally:
            self._mirroring_table_path = False

    # -- callbacks ----------------------------------------------------------------------
    @_holding_lock
    def _on_parameters(self, changes: dict) -> Optional[str]:
        """Apply checked run-time changes (all of one SetParameters call at once); returns
        the reason to refuse them (then nothing is changed), or None.

        A ``table_path`` is loaded here, so that one that does not load is refused by
        SetParameters with the reason (the old table stays in use and the parameter keeps
        naming it); a change of method, damping or speed range rebuilds the solver of the
        table in use, and is refused when that fails."""
        changes = {k: list(v) if isinstance(v, (list, tuple)) else v for k, v in changes.items()}
        if self._mirroring_table_path and set(changes) == {"table_path"}:
            return None
        old = dict(self._p)
        self._p.update(changes)
        reason = None
        if "table_path" in changes:
            value = changes["table_path"]
            if not value:
                if self.core.solver is not None:
                    reason = (f"parameter table_path = '': the table {self.core.solver.path} is "
                              f"in use (give another table; none cannot be set)")
            else:
                problem = self._load_table(str(value), None, "parameter table_path")
                if problem:
                    reason = f"parameter table_path = {value!r}: {problem}"
        elif any(name in changes for name in _RELOAD) and self.core.solver is not None:
            in_use = self.core.solver
            # the solver of the table in use (the table_path parameter names it)
            problem = self._load_table(str(in_use.path), in_use.content_hash,
                                       "parameter " + ", ".join(n for n in changes if n in _RELOAD))
            if problem:
                named = ", ".join(f"{n} = {changes[n]!r}" for n in changes if n in _RELOAD)
                reason = f"parameter {named}: {problem}"
        if reason:
            self._p.clear()
            self._p.update(old)
            return reason
        if any(name in changes for name in _SETTINGS):
            self.core.settings = self._settings(self._p)
        if "stale_timeout" in changes:
            self.destroy_timer(self._watchdog)
            self._watchdog = self.create_timer(float(changes["stale_timeout"]) / 2.0,
                                               self._on_watchdog)
        return None

    @_holding_lock
    def _on_announcement(self, msg: String, info) -> None:
        # (two arguments: rclpy hands over the message info, with the publisher's GID)
        who = announcer(self, self._table_sub.topic_name, info)
        try:
            notice = json.loads(msg.data)
            path, digest = str(notice["path"]), str(notice["content_hash"])
            wing = notice.get("wing_hash")
            wing = None if wing is None else str(wing)
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            self.get_logger().error(f"table announcement {msg.data[:200]!r} from "
                                    f"{who.get('announcer_node', 'unknown')} rejected by "
                                    f"{self._fqn}: {exc}")
            return
        if digest == self._table_hash:
            return
        if self._load_table(path, digest, "announcement", who=who, announced_wing=wing) is None:
            self._mirror_table_path()

    @_holding_lock
    def _on_input(self, name: str, value: float) -> None:
        receive = self.core.receive_ns if self.coalesce else self.core.on_input_ns
        answer = receive(name, value, self._now_ns())
        if answer is not None:
            self._publish(answer)

    @_holding_lock
    def _on_air_data(self, msg) -> None:
        receive = self.core.receive_sample_ns if self.coalesce else self.core.on_sample_ns
        answer = receive(msg.mach, msg.density, msg.altitude, self._now_ns())
        if answer is not None:
            self._publish(answer)

    @_holding_lock
    def solve_pending(self) -> None:
        """Solve and publish the pending sample, if any (see :func:`spin`)."""
        answer = self.core.solve_pending()
        if answer is not None:
            self._publish(answer)

    def take_waiting_inputs(self, deadline: float) -> int:
        """Take the input messages waiting in the subscriptions' queues and pair them, as
        the executor does from one wait — one message per input per round, density,
        altitude, Mach, then the stamped air data — round after round until none is left
        or ``time.monotonic()`` passes ``deadline``. Returns the number of messages taken."""
        taken, more = 0, True
        while more and time.monotonic() < deadline and self.context.ok():
            more = False
            for name, sub in self._inputs:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
                if got is not None:
                    more, taken = True, taken + 1
                    self._on_input(name, got[0].data)
            sub = self._air_data
            with sub.handle:
                got = sub.handle.take_message(sub.msg_type, sub.raw)
            if got is not None:
                more, taken = True, taken + 1
                self._on_air_data(got[0])
        return taken

    @_holding_lock
    def _on_watchdog(self) -> None:
        now = self._now_ns()
        if now == 0:
            return      # sim time and no /clock yet: there is no time to judge ages by
        answer = self.core.watchdog_ns(now)
        if answer is not None:
            self._publish(answer)

    @_holding_lock
    def _on_clock_watch(self) -> None:
        if not self.get_parameter("use_sim_time").value:
            return      # the system clock does not stop
        answer = self.core.clock_watch_ns(self._now_ns(), time.monotonic_ns())
        if answer is not None:
            self.get_logger().warning(answer.message)
            # the node clock stands: its period cannot pass, the wall clock's does
            self._publish(answer, wall_clock=True)

    @_holding_lock
    def _on_heartbeat(self) -> None:
        """Repeat the latest margin status (current counts, stamped now) when nothing went
        out on /diagnostics for ``diagnostics_period`` s of wall time (not on sim time)."""
        answer = self._latest_answer
        if answer is None or self.get_parameter("use_sim_time").value \
                or not self._diag_period.repeat_due(time.monotonic_ns()):
            return
        from dataclasses import replace

        self._publish_diagnostics(replace(answer, counts=self.core.counts()), self._now_ns())

    def _publish(self, answer, wall_clock: bool = False) -> None:
        """Publish ``answer``: its trusted values on the Float64 topics, its FlutterMargin,
        and its margin status on /diagnostics when :class:`DiagnosticsPeriod` says it is
        due (``wall_clock``: also when the period has passed on the wall clock)."""
        if not self.context.ok():
            return      # shutting down (SIGINT during a long solve): nothing to publish on
        values = answer.values if answer.trusted else {}
        if "margin" in values:
            self._out_margin.data = float(values["margin"])
            self._pub_margin.publish(self._out_margin)
        if "flutter_speed" in values:
            self._out_speed.data = float(values["flutter_speed"])
            self._out_frequency.data = float(values["flutter_frequency"])
            self._pub_speed.publish(self._out_speed)
            self._pub_frequency.publish(self._out_frequency)
        # the typed answer: stamped with the Mach sample's time exactly, NaN where the
        # monitor does not stand behind a value
        self._pub_status.publish(fill_margin_msg(self._out_status, answer, self._fqn))
        self._latest_answer = answer
        if self._diag_period.due(answer.time_ns, answer.level, self._table_hash) or (
                wall_clock and self._diag_period.repeat_due(time.monotonic_ns())):
            # Stamped with the receipt time of the input that completed the sample: in a
            # replay on sim time this is the bag time of that input, so outputs match
            # inputs (in int ns all the way: a float in s is hundreds of ns off at epoch
            # times); after the typed answer, whose latency it would add to (a recorder
            # waiting for the typed answer files a late status under its stamp: replay).
            self._publish_diagnostics(answer, answer.time_ns)
        if answer.level == ERROR and answer.level != self._last_level:
            self.get_logger().warning(answer.message)
        self._last_level = answer.level

    def _publish_diagnostics(self, answer, stamp_ns: int) -> None:
        """The margin status of ``answer`` on /diagnostics, stamped ``stamp_ns``."""
        diag = DiagnosticArray()
        diag.header.stamp = Time(nanoseconds=stamp_ns).to_msg()
        diag.status = [answer_to_status(answer, name=self._margin_status,
                                        hardware_id=self._hardware_id)]
        self._pub_diag.publish(diag)
        self._diag_period.published(stamp_ns, answer.level, self._table_hash,
                                    time.monotonic_ns())

    def settle(self) -> None:
        """Once started and warmed up, before spinning: apply ``cpu_affinity`` and
        ``realtime_priority`` to every thread (:mod:`flutter_ros.scheduling`), and with
        ``gc_freeze`` move the start-up heap into the collector's permanent generation."""
        for line in scheduling.apply(self._p["cpu_affinity"], self._p["realtime_priority"]):
            self.get_logger().info(line)
        if self._p["gc_freeze"]:
            gc.collect()
            gc.freeze()
            self.get_logger().info(f"gc.freeze(): {gc.get_freeze_count()} start-up objects "
                                   f"kept out of every collection")


def make_executor(kind: str, context):
    """The executor named ``kind`` (:data:`EXECUTORS`) in ``context``: for ``fast_path``,
    the SingleThreadedExecutor of the node's other callbacks."""
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def spin(node: MonitorNode, executor=None) -> None:
    """Run ``node`` until its context shuts down, solving only the newest sample.

    With the parameter ``executor`` at ``fast_path`` (the default) and no ``executor``
    given: :func:`spin_fast_path`. Otherwise the given executor (or the one the parameter
    names) runs every callback, one at a time, with ``spin_once``; when one leaves a
    complete sample pending, the input messages already waiting are taken at once
    (:meth:`MonitorNode.take_waiting_inputs`, for at most :data:`MAX_DRAIN_SECONDS`), and
    then the newest pending sample is solved; the samples it replaced are dropped and
    counted by the core. Under no load nothing is waiting and every sample is solved.
    """
    kind = node.get_parameter("executor").value
    if executor is None and kind == "fast_path":
        spin_fast_path(node)
        return
    if executor is None:
        executor = make_executor(kind, node.context)
        executor.add_node(node)
    node.coalesce = True
    # The executor keeps the ready list of its last wait across spin_once calls made with
    # the same arguments; after taking inputs directly that list is out of date (it would
    # take a Mach before the density that is now first in line), so the next call uses the
    # other of two equivalent "wait forever" timeouts, which starts a fresh wait.
    forever = (None, -1.0)
    if not isinstance(executor, SingleThreadedExecutor):
        # the EventsExecutor's spin_once(None) and spin_once(-1) do not block: they
        # busy-looped a core at 100 % here; a finite timeout waits for the next event
        forever = (1.0, 1.0)
    turn = 0
    try:
        while node.context.ok():
            executor.spin_once(timeout_sec=forever[turn])
            if node.core.pending and node.context.ok():
                with node.lock:
                    node.take_waiting_inputs(time.monotonic() + MAX_DRAIN_SECONDS)
                    node.solve_pending()
                turn = 1 - turn
    finally:
        node.coalesce = False


def spin_fast_path(node: MonitorNode) -> None:
    """Run ``node`` until its context shuts down: the air-data inputs in this thread, on
    a wait set of their own, everything else on a SingleThreadedExecutor in a second one.

    rclpy's executor rebuilds its wait set from every entity of the node (11 here: the
    inputs, timers, parameter services) and dispatches in Python on every wake-up; that
    costs more than the DDS transfer of a sample (docs/ROS.md, "Speed"). Here a wake-up
    for an input is one wait on the four input subscriptions (and the SIGINT guard
    condition) and one take per message; the timers, the table announcements, /clock and
    the parameter services keep rclpy's executor, in a thread of their own, so an input
    never waits behind them (the node's :attr:`~MonitorNode.lock` serialises the work on
    the core). Coalescing is :func:`spin`'s: every message waiting is taken and paired
    (for at most :data:`MAX_DRAIN_SECONDS`), then the newest complete sample is solved.

    An exception in a callback of the second thread ends this function with it, as a
    callback's exception ends :func:`spin`."""
    from contextlib import ExitStack

    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    from rclpy.signals import SignalHandlerGuardCondition

    executor = SingleThreadedExecutor(context=node.context)
    failure = []

    def run_others():
        try:
            executor.spin()
        except (ExternalShutdownException, ShutdownException):
            pass
        except BaseException as exc:     # handed to the fast path's thread, which raises it
            failure.append(exc)

    subscriptions = [sub for _, sub in node._inputs] + [node._air_data]
    sigint = SignalHandlerGuardCondition(context=node.context)
    wait_set = _rclpy.WaitSet(len(subscriptions), 1, 0, 0, 0, 0, node.context.handle)
    timeout_ns = int(FAST_PATH_WAIT_SECONDS * 1e9)
    node.input_group.taken_over = True
    node.coalesce = True
    executor.add_node(node)
    others = threading.Thread(target=run_others, name="monitor-callbacks", daemon=True)
    others.start()
    try:
        with ExitStack() as handles:
            for sub in subscriptions:
                handles.enter_context(sub.handle)
            handles.enter_context(sigint.handle)
            while node.context.ok() and not failure:
                wait_set.clear_entities()
                for sub in subscriptions:
                    wait_set.add_subscription(sub.handle)
                wait_set.add_guard_condition(sigint.handle)
                wait_set.wait(timeout_ns)
                if not node.context.ok():
                    break
                with node.lock:
                    node.take_waiting_inputs(time.monotonic() + MAX_DRAIN_SECONDS)
                    node.solve_pending()
        if failure:
            raise failure[0]
    finally:
        node.coalesce = False
        node.input_group.taken_over = False
        executor.shutdown(timeout_sec=5.0)
        others.join(timeout=5.0)
        sigint.destroy()


def main(args=None) -> int:
    """Entry point of ``lib/flutter_ros/monitor``.

    A bad parameter (value, type, a topic name rclpy would refuse, a ``table_path`` that is
    not there) or a params file rcl cannot read: one line ``monitor: error: …`` on stderr,
    exit status 2, before any subscription is made."""
    from flutter_ros.params import run_node

    def settle_and_spin(node):
        node.settle()
        spin(node)

    return run_node("monitor", args, MonitorNode, settle_and_spin)


if __name__ == "__main__":
    sys.exit(main())
