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
from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator

import numpy as np

from flutter_ros.bags import FLOAT64, BagMessage, encode, typestore
from flutter_ros.replay import INPUT_TOPICS
from solver_core.telemetry.air_data import AirDataStep
from solver_core.telemetry.decoder import AccelBlock

__all__ = ["IMU", "ACCEL_TOPIC", "step_messages", "accel_messages", "ImuEncoder",
           "Float64Encoder", "convert", "Conversion", "convert_recording"]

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


def convert(items: Iterable, accelerometers) -> Iterator[BagMessage]:
    """Bag messages of decoded ``items`` (AirDataStep and AccelBlock, as the decoder gives
    them; ``accelerometers`` the map's), in the order given: air data by step,
    accelerometers by block (the bag writer orders nothing; a reader sorts by bag time)."""
    float64 = Float64Encoder()
    imus = {a.name: ImuEncoder(a.name) for a in accelerometers}
    for item in items:
        if isinstance(item, AirDataStep):
            yield from step_messages(item, float64)
        else:
            yield from accel_messages(item, imus[item.name])


@dataclass
class Conversion:
    """What a conversion found, filled in when its message stream is exhausted: messages
    yielded, the decoder's summary lines, the air-data quantities and the accelerometers of
    the map that never came, and the damage that ended it (message, byte offset) if any."""

    messages: int = 0
    summary: list = field(default_factory=list)
    missing: list = field(default_factory=list)
    missing_accelerometers: list = field(default_factory=list)
    damage: tuple | None = None


def _decode(path, telemetry_map, year, where, result: Conversion) -> Iterator:
    """The decoded items of the recording ``path``, in order; at the end (after damage, or
    a time packet that cannot be dated: then ``result.damage``) the decoder's summary and
    what never came are put into ``result``."""
    from solver_core.telemetry.ch10_stream import Ch10Error, iter_packets, open_recording
    from solver_core.telemetry.decoder import Ch10Decoder

    decoder = Ch10Decoder(telemetry_map, year=year, year_source="option --year", where=where)
    try:
        with open_recording(path) as stream:
            for raw in iter_packets(stream, where):
                yield from decoder.feed(raw)
    except Ch10Error as exc:
        result.damage = (str(exc), exc.offset)
    result.summary = decoder.summary_lines()
    result.missing = decoder.missing()
    result.missing_accelerometers = decoder.missing_accelerometers()


def _counted(messages: Iterable[BagMessage], result: Conversion) -> Iterator[BagMessage]:
    for message in messages:
        result.messages += 1
        yield message


def _serial(path, map_path, year, where, result: Conversion) -> Iterator[BagMessage]:
    from solver_core.telemetry.telemetry_map import load_map

    telemetry_map = load_map(map_path)
    items = _decode(path, telemetry_map, year, where, result)
    return _counted(convert(items, telemetry_map.accelerometers), result)


# The two-process conversion: the child decodes, the parent makes the messages and writes
# the bag, so that the rosbags writer (about 7 us a message) and the decoder share the two
# cores. Decoded items cross the pipe in batches of bytes: a step as its time, the three
# values and which of them it has; an accelerometer block as its index, sample count, and
# the times and values arrays. Nothing is pickled but the final summary.
_STEP = struct.Struct("<cqdddB")
_BLOCK = struct.Struct("<cHI")
_BATCH_BYTES = 1 << 20


def _pack(item, accel_index) -> list[bytes]:
    if isinstance(item, AirDataStep):
        v, nan = item.values, float("nan")
        mask = sum(1 << i for i, n in enumerate(_ORDER) if n in v)
        return [_STEP.pack(b"S", item.time_ns, *(v.get(n, nan) for n in _ORDER), mask)]
    return [_BLOCK.pack(b"A", accel_index[item.name], len(item.times_ns)),
            item.times_ns.astype("<i8").tobytes(), item.values.astype("<f8").tobytes()]


def _unpack(blob: bytes, accelerometers) -> Iterator:
    """The items of one batch, as :func:`_pack` wrote them."""
    offset, end = 0, len(blob)
    while offset < end:
        if blob[offset:offset + 1] == b"S":
            _, stamp, *values, mask = _STEP.unpack_from(blob, offset)
            offset += _STEP.size
            yield AirDataStep(stamp, {n: values[i] for i, n in enumerate(_ORDER) if mask >> i & 1},
                              None)
        else:
            _, index, n = _BLOCK.unpack_from(blob, offset)
            offset += _BLOCK.size
            yield AccelBlock(accelerometers[index].name,
                             np.frombuffer(blob, "<i8", n, offset),
                             np.frombuffer(blob, "<f8", n, offset + 8 * n))
            offset += 16 * n


def _child(path, map_path, year, where, conn) -> None:
    from solver_core.telemetry.telemetry_map import load_map

    try:
        telemetry_map = load_map(map_path)
        accel_index = {a.name: i for i, a in enumerate(telemetry_map.accelerometers)}
        result = Conversion()
        batch: list[bytes] = []
        size = 0
        for item in _decode(path, telemetry_map, year, where, result):
            parts = _pack(item, accel_index)
            batch += parts
            size += sum(map(len, parts))
            if size >= _BATCH_BYTES:
                conn.send_bytes(b"".join(batch))
                batch, size = [], 0
        if batch:
            conn.send_bytes(b"".join(batch))
        conn.send_bytes(b"")
        conn.send(("done", {"summary": result.summary, "missing": result.missing,
                            "missing_accelerometers": result.missing_accelerometers,
                            "damage": result.damage}))
    except BaseException as exc:    # to the parent as one line; it raises it there
        conn.send_bytes(b"")
        conn.send(("error", str(exc) if isinstance(exc, ValueError)
                   else f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def _parallel(path, map_path, year, where, result: Conversion) -> Iterator[BagMessage]:
    import multiprocessing

    from solver_core.errors import InputError
    from solver_core.telemetry.telemetry_map import load_map

    accelerometers = load_map(map_path).accelerometers
    context = multiprocessing.get_context("spawn")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(str(path), str(map_path), year, where, send),
                            name="ch10-decoder", daemon=True)
    child.start()
    send.close()

    def items():
        while True:
            blob = receive.recv_bytes()
            if not blob:
                return
            yield from _unpack(blob, accelerometers)

    try:
        yield from _counted(convert(items(), accelerometers), result)
        kind, payload = receive.recv()
        if kind == "error":
            raise InputError(payload)
        result.summary, result.missing = payload["summary"], payload["missing"]
        result.missing_accelerometers = payload["missing_accelerometers"]
        result.damage = payload["damage"]
    except EOFError:
        raise InputError(f"{where}: the decoding process ended without a result "
                         f"(exit status {child.exitcode})") from None
    finally:
        receive.close()
        child.join(timeout=10)
        if child.is_alive():
            child.kill()


def convert_recording(path, map_path, *, year: int | None = None, where: str = "",
                      jobs: int = 1) -> tuple[Iterator[BagMessage], Conversion]:
    """(the bag messages of the Chapter 10 file ``path`` decoded with the map file
    ``map_path``, the :class:`Conversion` they fill in as they are consumed). ``jobs`` 2:
    decoded in a second process while this one writes (the same messages in the same order,
    a test holds them equal); 1: in this process."""
    result = Conversion()
    run = _parallel if jobs > 1 else _serial
    return run(path, map_path, year, where, result), result
