"""Monitor answers as diagnostic_msgs/DiagnosticStatus key-values, and back.

One status per answer, named ``<node>: flutter margin`` after the monitor's fully qualified
node name (:func:`status_name`; the ROS convention, so that an aggregator tells two
monitors apart: ``/left/monitor: flutter margin``; :data:`STATUS_NAME` is the default-named
monitor's), hardware_id the monitor's ``hardware_id`` parameter (default: its node name).
Keys:

    level                 OK | WARN | ERROR | STALE (also in the status' level byte)
    sample                number of the complete sample answered (0 before the first)
    trusted               true when the values are published on /flutter/* (see Answer)
    samples_received, samples_answered, dropped_samples, dropped_superseded,
    dropped_incomplete    running sample counts of the monitor (MonitorCore.counts)
    input_mach, input_density (kg/m^3), input_altitude (m)      the values answered
    input_mach_time, input_density_time, input_altitude_time    their receipt times, s
                          (display only: the exact time of the Mach value, in int ns,
                          is the header stamp of the DiagnosticArray)
    true_airspeed, speed_of_sound, flutter_speed, divergence_speed (m/s),
    flutter_frequency (Hz), critical_mode, reduced_frequency, margin,
    margin_is_lower_bound, divergence_margin, matched_mach, matched_margin,
    lowest_damping, lowest_damping_mode           present only when computed
    table_*, flutter_method                       identity of the table answering

Floats are written with ``repr`` so a reader gets back the exact double.

While the monitor loads and warms up its first table it repeats, under the same name, a
status with message :data:`WARMING_UP` (level STALE: no margin yet), keys ``level``,
``table_path``, ``source``, ``warming_up_seconds`` and the sample counts, and no
``sample`` key (it answers no sample) — :func:`warming_up_status`.
"""
from __future__ import annotations

from typing import Any

from flutter_ros.monitor_core import COUNT_KEYS, INPUTS, LEVEL_NAMES, Answer
from flutter_ros.stamps import NS_PER_S

__all__ = ["STATUS_NAME", "HARDWARE_ID", "WARMING_UP", "MARGIN", "TABLE", "status_name",
           "is_margin_status", "status_node", "answer_to_status", "warming_up_status",
           "status_values", "level_name"]

#: What the monitor's two statuses are about, after ``<node>: ``.
MARGIN = "flutter margin"
TABLE = "table"
#: The default node's name, hardware id and margin status name (``monitor`` in ``/``).
DEFAULT_NODE = "/monitor"
HARDWARE_ID = "monitor"


def status_name(node: str, what: str = MARGIN) -> str:
    """``<node>: <what>``, ``node`` the fully qualified node name (``/left/monitor``)."""
    return f"{node}: {what}"


STATUS_NAME = status_name(DEFAULT_NODE)


def status_node(name: str) -> str:
    """The node part of a status name ``<node>: <what>`` ('' when there is none)."""
    node, sep, _ = name.partition(": ")
    return node if sep else ""


def is_margin_status(name: str, node: str | None = None) -> bool:
    """True for a monitor's margin status name — of the monitor ``node`` (fully qualified)
    when given, else of any monitor."""
    if node is not None:
        return name == status_name(node)
    return name.endswith(": " + MARGIN) and name.startswith("/")
#: Message of the monitor's status while its first table is loaded and warmed up.
WARMING_UP = "warming up"


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _level_bytes():
    from diagnostic_msgs.msg import DiagnosticStatus

    return {0: DiagnosticStatus.OK, 1: DiagnosticStatus.WARN, 2: DiagnosticStatus.ERROR,
            3: DiagnosticStatus.STALE}


def answer_to_status(answer: Answer, status_cls=None, key_value_cls=None, *,
                     name: str = STATUS_NAME, hardware_id: str = HARDWARE_ID):
    """A DiagnosticStatus (rclpy message, or ``status_cls`` e.g. a rosbags class) for
    ``answer``, named ``name`` (:func:`status_name` of the monitor).

    The level is set from the DiagnosticStatus byte constants (a plain int serializes
    garbage in rclpy, ROS_NOTES.md).
    """
    if status_cls is None:
        from diagnostic_msgs.msg import DiagnosticStatus as status_cls, KeyValue as key_value_cls
    pairs = [("level", answer.level_name), ("sample", answer.sample),
             ("trusted", answer.trusted)]
    pairs += [(k, answer.counts[k]) for k in COUNT_KEYS if k in answer.counts]
    for which in INPUTS:
        if which in answer.inputs:
            value, time_ns = answer.inputs[which]
            pairs += [(f"input_{which}", float(value)),
                      (f"input_{which}_time", time_ns / NS_PER_S)]
    pairs += sorted(answer.values.items())
    pairs += sorted(answer.table.items())
    values = [key_value_cls(key=k, value=_text(v)) for k, v in pairs]
    level = _level_bytes()[answer.level]
    return status_cls(level=level, name=name, message=answer.message,
                      hardware_id=hardware_id, values=values)


def warming_up_status(table_path: str, source: str, seconds: float, counts: dict, *,
                      name: str = STATUS_NAME, hardware_id: str = HARDWARE_ID):
    """The DiagnosticStatus "warming up" (STALE) for the table at ``table_path`` taken from
    ``source``, ``seconds`` (s) after the warm-up began, with the monitor's sample
    ``counts``."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    pairs = [("level", "STALE"), ("table_path", table_path), ("source", source),
             ("warming_up_seconds", round(float(seconds), 3))]
    pairs += [(k, counts[k]) for k in COUNT_KEYS if k in counts]
    return DiagnosticStatus(level=DiagnosticStatus.STALE, name=name, message=WARMING_UP,
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=_text(v)) for k, v in pairs])


def status_values(status) -> dict[str, Any]:
    """Key-values of a monitor status decoded: floats, ints and bools where they parse."""
    out: dict[str, Any] = {}
    for kv in status.values:
        text = kv.value
        if text in ("true", "false"):
            out[kv.key] = text == "true"
            continue
        try:
            out[kv.key] = int(text)
        except ValueError:
            try:
                out[kv.key] = float(text)
            except ValueError:
                out[kv.key] = text
    return out


def level_name(level_byte) -> str:
    """"OK", "WARN", "ERROR" or "STALE" of a status level (bytes or int)."""
    value = level_byte[0] if isinstance(level_byte, (bytes, bytearray)) else int(level_byte)
    return LEVEL_NAMES[value]
