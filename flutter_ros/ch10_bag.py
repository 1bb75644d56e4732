"""A Chapter 10 recording as a flight bag in the suite's own format (``flutter-core
ch10-to-bag``): the air-data topics of the bundled flights (std_msgs/Float64 on
/air_data/density, /air_data/altitude, /air_data/mach, one step's values at one bag time,
that order) and one sensor_msgs/Imu topic per accelerometer (/flutter/accel/<name>,
linear_acceleration.z in m/s², frame_id the accelerometer's name, orientation and angular
velocity marked absent by covariance[0] = -1). Bag time = Chapter 10 time (ns since
1970-01-01 UTC), and each message's header stamp the same.
"""
from __future__ import annotations

import struct
from typing import Callable, Iterable, Iterator

import numpy as np

from flutter_ros.bags import FLOAT64, BagMessage, encode, typestore
from flutter_ros.replay import INPUT_TOPICS
from solver_core.telemetry.air_data import AirDataStep
from solver_core.telemetry.decoder import AccelBlock

__all__ = ["IMU", "ACCEL_TOPIC", "step_messages", "accel_messages", "ImuEncoder",
           "Float64Encoder", "convert"]

IMU = "sensor_msgs/msg/Imu"
ACCEL_TOPIC = "/flutter/accel/{name}"
_ORDER = ("density", "altitude", "mach")


class Float64Encoder:
    """CDR bytes of std_msgs/Float64 (a 4-byte encapsulation header and the double): the
    same bytes rosbags' serialiser gives (a test holds them equal), in 1/20 of its time."""

    _HEADER = b"\x00\x01\x00\x00"

    def __call__(self, value: float) -> bytes:
        return self._HEADER + struct.pack("<d", value)


class ImuEncoder:
    """CDR bytes of the Imu message of one accelerometer, built once with rosbags and then
    patched at the stamp and linear_acceleration.z offsets (a test compares with rosbags)."""

    def __init__(self, frame_id: str):
        store = typestore()
        t = store.types
        vector, quat = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Quaternion"]
        absent = np.zeros(9)
        absent[0] = -1.0
        msg = t[IMU](
            header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                                            frame_id=frame_id),
            orientation=quat(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=absent,
            angular_velocity=vector(x=0.0, y=0.0, z=0.0), angular_velocity_covariance=absent,
            linear_acceleration=vector(x=0.0, y=0.0, z=0.0),
            linear_acceleration_covariance=np.zeros(9))
        self.template = bytearray(encode(msg, IMU))
        # the z of linear_acceleration: found by encoding a marker value once
        marked = t[IMU](**{**msg.__dict__, "linear_acceleration": vector(x=0.0, y=0.0, z=1234.5)})
        self.z_offset = encode(marked, IMU).find(struct.pack("<d", 1234.5))

    def __call__(self, time_ns: int, z: float) -> bytes:
        buf = self.template
        struct.pack_into("<iI", buf, 4, time_ns // 1_000_000_000, time_ns % 1_000_000_000)
        struct.pack_into("<d", buf, self.z_offset, z)
        return bytes(buf)


def step_messages(step: AirDataStep, float64: Callable[[float], bytes]) -> list[BagMessage]:
    return [BagMessage(INPUT_TOPICS[name], FLOAT64, step.time_ns, float64(step.values[name]))
            for name in _ORDER if name in step.values]


def accel_messages(block: AccelBlock, imu: ImuEncoder) -> Iterator[BagMessage]:
    topic = ACCEL_TOPIC.format(name=block.name)
    for t, v in zip(block.times_ns.tolist(), block.values.tolist()):
        yield BagMessage(topic, IMU, t, imu(t, v))


def convert(packets: Iterable, decoder, on_step=None) -> Iterator[BagMessage]:
    """Bag messages of ``packets`` (checked RawPackets) decoded by ``decoder``, in the order
    decoded: air data by step, accelerometers by block (the bag writer orders nothing; a
    reader sorts by bag time)."""
    float64 = Float64Encoder()
    imus = {a.name: ImuEncoder(a.name) for a in decoder.map.accelerometers}
    for raw in packets:
        for item in decoder.feed(raw):
            if isinstance(item, AirDataStep):
                if on_step is not None:
                    on_step(item)
                yield from step_messages(item, float64)
            else:
                yield from accel_messages(item, imus[item.name])
