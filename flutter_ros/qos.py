"""The QoS profiles the flutter_ros nodes share (docs/ROS.md, `precompute` and `monitor`).

- :data:`TABLE_QOS`: the table announcement, latched (reliable, transient local, depth 1):
  the precompute publishes it, the monitor subscribes, and a monitor started after the
  precompute still gets the table;
- :data:`OUTPUT_QOS`: the monitor's outputs (margin, speed, frequency, the FlutterMargin
  status, /diagnostics), reliable and volatile, depth 100;
- :func:`input_qos`: the monitor's air-data inputs, ``sensor_data`` (best effort, depth 5,
  live telemetry) or ``reliable`` with a given depth (replay); the replay publishes and
  records with :func:`reliable_qos` so that it matches the latter.
"""
from __future__ import annotations

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

__all__ = ["TABLE_QOS", "OUTPUT_QOS", "INPUT_QOS_KINDS", "input_qos", "reliable_qos"]

#: Latched announcements: a monitor started after the precompute still gets the table.
TABLE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: The monitor's choices of input QoS (its ``input_qos`` parameter).
INPUT_QOS_KINDS = ("sensor_data", "reliable")


def reliable_qos(depth: int) -> QoSProfile:
    """Reliable, volatile, keep the last ``depth`` messages."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


#: The monitor's outputs: reliable, so a recorder (the replay) loses none.
OUTPUT_QOS = reliable_qos(100)


def input_qos(kind: str, depth: int) -> QoSProfile:
    """Sensor-data QoS (best effort, depth 5) or reliable with ``depth`` (volatile)."""
    if kind == "sensor_data":
        return qos_profile_sensor_data
    return reliable_qos(depth)
