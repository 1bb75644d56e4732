"""``precompute`` node: build a Q table and announce it (``ros2 run flutter_ros precompute``).

Builds (or reuses, see :mod:`flutter_ros.table_build`) the table for ``wing`` over
``machs`` × ``ks`` with ``method`` (bem | piston), ``thickness`` and ``n_modes``; reports
progress in the log and as a DiagnosticArray on ``/diagnostics``; writes ``output``
atomically; then publishes the announcement (std_msgs/String JSON: path, content_hash,
mach_range, modes, method, thickness, wing_hash) on ``announce_topic`` with
transient-local durability, and stays up so that a monitor started later still gets it
(``exit_when_done`` ends the node after announcing instead).
"""
from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import String

from flutter_ros.diagnostics import status_name
from flutter_ros.params import FILE, OUTPUT, TEXT, TOPIC, ParamSpec, declare
from flutter_ros.qos import TABLE_QOS
from solver_core import defaults
from solver_core.aero.registry import BEM_FORMULATIONS, DEFAULT_BEM_FORMULATION, DEFAULT_METHOD, METHODS
from solver_core.resources import resolve_user_path

__all__ = ["PrecomputeNode", "PARAMETERS", "main"]

#: What the precompute's status is about: its name is ``<node>: table build`` (fully
#: qualified node name, e.g. ``/left/precompute: table build``).
STATUS_WHAT = "table build"
#: The default-named precompute's status name.
STATUS_NAME = status_name("/precompute", STATUS_WHAT)
#: Seconds between repeats of the final status (the build's outcome) while the node spins.
STATUS_PERIOD_S = 1.0


PARAMETERS = [
    ParamSpec("wing", "config/wings/ha145_aluminium.yaml", "wing definition YAML (relative "
              "paths: working directory, then share/flutter_ros)", read_only=True, kind=FILE,
              resolve=resolve_user_path, lookup="the working directory, then share/flutter_ros"),
    ParamSpec("machs", [1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2.0, 2.2, 2.5, 2.8, 3.0],
              "Mach numbers of the table", unit="1", low=1.0001, high=20.0, read_only=True),
    ParamSpec("ks", [0.0, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3, 0.45,
                     0.7, 1.0, 1.5],
              "reduced frequencies k = omega b_ref / V of the table", unit="1", low=0.0,
              high=10.0, read_only=True),
    ParamSpec("method", DEFAULT_METHOD, "aerodynamic method", choices=METHODS, read_only=True),
    ParamSpec("bem_formulation", DEFAULT_BEM_FORMULATION, "with method bem: the paper's direct "
              "BEM on the real surfaces, or the mean-plane source BEM", choices=BEM_FORMULATIONS,
              read_only=True),
    ParamSpec("thickness", True, "thickness correction on", read_only=True),
    ParamSpec("n_modes", defaults.N_MODES, "number of structural modes", unit="modes", low=1, high=60,
              read_only=True),
    ParamSpec("output", "flutter_table.npz", "table file to write (atomically)", read_only=True,
              kind=OUTPUT),
    ParamSpec("reuse", True, "reuse an existing output made from the same wing and grid",
              read_only=True),
    ParamSpec("announce_topic", "flutter/table", "latched announcement topic (relative: in the "
              "node's namespace)", read_only=True, kind=TOPIC),
    ParamSpec("hardware_id", "", "hardware_id of the /diagnostics statuses; empty: the node's "
              "name", read_only=True, kind=TEXT),
    ParamSpec("exit_when_done", False, "exit after announcing instead of staying up",
              read_only=True),
    ParamSpec("workers", 0, "Mach rows on a local Dask cluster of this many worker processes; "
              "0: in this process", unit="processes", low=0, high=256, read_only=True),
    ParamSpec("scheduler", "", "Mach rows on the existing Dask cluster of this scheduler "
              "address (tcp://HOST:PORT); empty: none", read_only=True, kind=TEXT),
]


class PrecomputeNode(Node):
    """Builds the table in :meth:`run` and serves the latched announcement afterwards."""

    def __init__(self, **kwargs):
        super().__init__("precompute", **kwargs)
        self._p = declare(self, PARAMETERS)
        fqn = self.get_fully_qualified_name()
        if not self._parameter_overrides:
            self.get_logger().warning(
                f"no parameters were given for {fqn}: no params-file entry matches its name "
                f"(use a /**: key, or /**/{self.get_name()}:) and no -p; running on the "
                f"built-in defaults")
        self._status_name = status_name(fqn, STATUS_WHAT)
        self._hardware_id = self._p["hardware_id"] or self.get_name()
        self._diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._announce = self.create_publisher(String, self._p["announce_topic"], TABLE_QOS)
        self._last_report = 0.0
        self._final_status = None

    def _status(self, level, message, **values) -> None:
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [DiagnosticStatus(level=level, name=self._status_name, message=message,
                                       hardware_id=self._hardware_id,
                                       values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])]
        self._diag.publish(msg)

    def _progress(self, done, total, mach, k, elapsed) -> None:
        now = time.monotonic()
        if done == total or now - self._last_report >= 0.5:
            self._last_report = now
            text = f"{done}/{total} points (M = {mach:g}, k = {k:g}), {elapsed:.1f} s"
            self.get_logger().info(text)
            self._status(DiagnosticStatus.OK, f"building: {text}", done=done, total=total,
                         mach=mach, reduced_frequency=k, elapsed_s=f"{elapsed:.3f}")

    def run(self) -> bool:
        """Build or reuse, write, announce. False (and an ERROR status) on a user error."""
        from flutter_ros.table_build import TableRequest, announcement, build_or_reuse
        from solver_core.errors import FlutterCoreError

        p = self._p
        request = TableRequest(wing=str(resolve_user_path(p["wing"])), machs=list(p["machs"]),
                               ks=list(p["ks"]), method=p["method"], thickness=p["thickness"],
                               n_modes=p["n_modes"], bem_formulation=p["bem_formulation"])
        self._status(DiagnosticStatus.OK, f"starting: {request.method} table for {request.wing}")
        try:
            table, path, reused = build_or_reuse(request, p["output"], reuse=p["reuse"],
                                                 progress=self._progress,
                                                 log=self.get_logger().info,
                                                 workers=p["workers"] or None,
                                                 scheduler=p["scheduler"] or None)
        except (FlutterCoreError, OSError) as exc:
            self.get_logger().error(f"table build failed: {exc}")
            self._status(DiagnosticStatus.ERROR, f"table build failed: {exc}")
            return False
        notice = announcement(table, path)
        self._announce.publish(String(data=json.dumps(notice, sort_keys=True)))
        final = (DiagnosticStatus.OK, f"{'reused' if reused else 'built'} {path}", dict(notice))
        self._status(final[0], final[1], **final[2])
        # /diagnostics is volatile: a listener that joins after the build (an aggregator, or
        # one not yet discovered when a cached build takes under a second) would never hear
        # the outcome; diagnostic updaters repeat their status once a second, so does this
        self._final_status = final
        self.create_timer(STATUS_PERIOD_S, self._repeat_final_status)
        self.get_logger().info(f"announced {path} on {self._announce.topic_name}")
        return True

    def _repeat_final_status(self) -> None:
        level, message, values = self._final_status
        self._status(level, message, **values)


def main(args=None) -> int:
    """Entry point of ``lib/flutter_ros/precompute``.

    A bad parameter (value, type, topic name, a ``wing`` that is not there, an ``output``
    outside the allowed places) or a params file rcl cannot read: one line
    ``precompute: error: …`` on stderr, exit status 2, before anything is built."""
    from flutter_ros.params import config_errors, init_rclpy, one_line

    if not init_rclpy("precompute", args if args is not None else sys.argv):
        return 2
    node = None
    status = 0
    try:
        node = PrecomputeNode()
        if not node.run():
            status = 2
        elif not node._p["exit_when_done"]:
            rclpy.spin(node)
        else:
            # let late-joining readers pull the latched notice before exiting
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except config_errors() as exc:
        print(f"precompute: error: {one_line(exc)}", file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
