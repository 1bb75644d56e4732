"""The monitor's answer as a typed, stamped ``flutter_ros_msgs/msg/FlutterMargin``.

The message is defined in ``msgs/flutter_ros_msgs/msg/FlutterMargin.msg`` (the interface
package, built by ``make venv`` and by colcon; docs/ROS.md has every field's meaning and
unit). :func:`margin_fields` turns a :class:`flutter_ros.monitor_core.Answer` into the
message's field values (plain Python, no ROS), :func:`to_msg` into the rclpy message the
monitor publishes on ``flutter/status``: header stamp = the answer's time in integer ns
(the receipt time of the Mach value answered, exactly), frame_id = the monitor's fully
qualified name. Values the monitor does not stand behind (an untrusted answer) are NaN,
``critical_mode`` -1, so that the message never carries a margin the Float64 topics would
not.

For rosbags (replay, ``--check``) the type is registered from the .msg text
(:func:`register`), found beside the installed package (``share/flutter_ros_msgs/msg``) or
in the source tree; its RIHS01 hash equals the one rosidl generated (a test holds them
equal).
"""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import Any, Optional

from flutter_ros.monitor_core import STALE, Answer

__all__ = ["FLUTTER_MARGIN", "FIELDS", "margin_fields", "to_msg", "fill_msg", "msg_path",
           "msg_text", "register"]

FLUTTER_MARGIN = "flutter_ros_msgs/msg/FlutterMargin"
_PACKAGE = "flutter_ros_msgs"
_SOURCE = Path(__file__).resolve().parent.parent / "msgs" / _PACKAGE / "msg" / "FlutterMargin.msg"

#: The message's fields besides the header, in definition order.
FIELDS = ("level", "trusted", "sample", "margin", "margin_is_lower_bound", "flutter_speed",
          "flutter_frequency", "critical_mode", "divergence_speed", "mach", "density",
          "true_airspeed", "table_hash")


def margin_fields(answer: Answer) -> dict[str, Any]:
    """The FlutterMargin field values (besides the header) of ``answer``.

    margin, margin_is_lower_bound, flutter_speed, flutter_frequency, critical_mode and
    divergence_speed only from a trusted answer (else NaN, false, -1); mach and density
    from the sample answered (NaN for a STALE answer, which judged no sample);
    true_airspeed whenever it was computed."""
    nan = math.nan
    trusted = answer.values if answer.trusted else {}
    judged = answer.level != STALE

    def given(name: str) -> float:
        return float(answer.inputs[name][0]) if judged and name in answer.inputs else nan

    def value(name: str) -> float:
        v = trusted.get(name)
        return nan if v is None else float(v)

    mode = trusted.get("critical_mode")
    return {
        "level": int(answer.level),
        "trusted": bool(answer.trusted),
        "sample": int(answer.sample),
        "margin": value("margin"),
        "margin_is_lower_bound": bool(trusted.get("margin_is_lower_bound", False)),
        "flutter_speed": value("flutter_speed"),
        "flutter_frequency": value("flutter_frequency"),
        "critical_mode": -1 if mode is None else int(mode),
        "divergence_speed": value("divergence_speed"),
        "mach": given("mach"),
        "density": given("density"),
        "true_airspeed": float(answer.values.get("true_airspeed", nan)),
        "table_hash": str(answer.table.get("table_hash", "")),
    }


def to_msg(answer: Answer, frame_id: str):
    """The rclpy ``flutter_ros_msgs.msg.FlutterMargin`` of ``answer`` from monitor
    ``frame_id`` (its fully qualified name), stamped with ``answer.time_ns`` exactly."""
    from flutter_ros_msgs.msg import FlutterMargin
    from rclpy.time import Time

    msg = FlutterMargin(**margin_fields(answer))
    msg.header.stamp = Time(nanoseconds=answer.time_ns).to_msg()
    msg.header.frame_id = frame_id
    return msg


def fill_msg(msg, answer: Answer, frame_id: str):
    """``msg`` (an rclpy FlutterMargin, reused from answer to answer) filled with ``answer``
    as :func:`to_msg` would build it; returns ``msg``."""
    from flutter_ros.stamps import split_ns

    for name, value in margin_fields(answer).items():
        setattr(msg, name, value)
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(answer.time_ns)
    msg.header.frame_id = frame_id
    return msg


def msg_path() -> Path:
    """The FlutterMargin.msg in use: the installed package's (``<prefix>/share/
    flutter_ros_msgs/msg``, beside the Python package rclpy imports), else the source
    tree's. FileNotFoundError when neither exists."""
    candidates = []
    spec: Optional[importlib.machinery.ModuleSpec] = importlib.util.find_spec(_PACKAGE)
    if spec is not None and spec.origin:
        # <prefix>/lib/pythonX.Y/site-packages/flutter_ros_msgs/__init__.py
        prefix = Path(spec.origin).resolve().parents[4]
        candidates.append(prefix / "share" / _PACKAGE / "msg" / "FlutterMargin.msg")
    candidates.append(_SOURCE)
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f"{FLUTTER_MARGIN}: no FlutterMargin.msg in "
                            + " or ".join(str(c) for c in candidates)
                            + " (build the interface package: make venv)")


def msg_text() -> str:
    return msg_path().read_text(encoding="utf-8")


def register(store) -> None:
    """Register FlutterMargin (from the .msg text) in the rosbags typestore ``store``."""
    from rosbags.typesys import get_types_from_msg

    if FLUTTER_MARGIN not in store.types:
        store.register(get_types_from_msg(msg_text(), FLUTTER_MARGIN))
