"""rosbag2 reading and writing (rosbags; mcap and sqlite3), with atomic bag writes.

A bag is handled as a list of :class:`BagMessage` (topic, type name, timestamp in integer
ns, CDR bytes). :func:`write_bag` writes into a fresh directory beside the target and
renames it into place, so a crash never leaves half a bag where a good one was.
Decoded values are compared, never raw bytes: rclpy leaves junk in alignment padding.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from solver_core.errors import InputError

__all__ = ["BagError", "BagMessage", "Step", "typestore", "read_bag", "write_bag", "decode",
           "encode", "air_data_steps", "FLOAT64", "DIAGNOSTIC_ARRAY", "STRING", "CLOCK",
           "FLUTTER_MARGIN"]

FLOAT64 = "std_msgs/msg/Float64"
STRING = "std_msgs/msg/String"
DIAGNOSTIC_ARRAY = "diagnostic_msgs/msg/DiagnosticArray"
CLOCK = "rosgraph_msgs/msg/Clock"
#: The monitor's typed answer (flutter_ros_msgs, registered from its .msg text).
FLUTTER_MARGIN = "flutter_ros_msgs/msg/FlutterMargin"
STORAGES = ("mcap", "sqlite3")


class BagError(InputError):
    """A bag cannot be read or written as asked; the message names the path and why."""


@dataclass(frozen=True)
class BagMessage:
    """One message of a bag: topic, ROS type name, receive timestamp (ns), CDR bytes."""

    topic: str
    msgtype: str
    timestamp: int
    data: bytes


@dataclass(frozen=True)
class Step:
    """Air-data values (by input name) that share one bag timestamp (ns)."""

    timestamp: int
    values: Mapping[str, float]


_TYPESTORE = None


def typestore():
    """The ROS 2 Jazzy message types of rosbags and flutter_ros_msgs/msg/FlutterMargin
    (shared, built once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import Stores, get_typestore

        from flutter_ros.margin_msg import register

        store = get_typestore(Stores.ROS2_JAZZY)
        register(store)
        _TYPESTORE = store
    return _TYPESTORE


def decode(message: BagMessage) -> Any:
    """The message's value as a rosbags dataclass (fields as in the .msg definition)."""
    return typestore().deserialize_cdr(message.data, message.msgtype)


def encode(msg: Any, msgtype: str) -> bytes:
    """CDR bytes of a rosbags message object (bytes, not memoryview, so rclpy takes it)."""
    return bytes(typestore().serialize_cdr(msg, msgtype))


def read_bag(path: str | os.PathLike) -> list[BagMessage]:
    """Every message of the rosbag2 directory ``path`` in timestamp order (stable).

    Raises :class:`BagError` if ``path`` is not a readable rosbag2 (mcap or sqlite3).
    """
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    from solver_core.input_paths import BAG, check_input

    path = Path(path)
    if not path.exists():
        raise BagError(f"bag {path}: does not exist")
    # a device or a FIFO says so (rosbags would block on a FIFO or read a device forever)
    check_input(path, label="bag", kind=BAG)
    try:
        with Reader(path) as reader:
            out = [BagMessage(c.topic, c.msgtype, int(t), bytes(raw))
                   for c, t, raw in reader.messages()]
    except (ReaderError, OSError, KeyError, ValueError) as exc:
        raise BagError(f"bag {path}: cannot be read as rosbag2 ({exc})") from None
    out.sort(key=lambda m: m.timestamp)
    return out


def write_bag(path: str | os.PathLike, messages: Iterable[BagMessage], *,
              storage: str = "mcap", overwrite: bool = False) -> Path:
    """Write ``messages`` as a rosbag2 (format version 9) at ``path``, atomically.

    The bag is written into a temporary directory beside ``path`` and renamed into place;
    an existing ``path`` is replaced only with ``overwrite`` and only when it is a rosbag2
    directory (the old bag is moved aside first and removed after the rename); missing
    parent directories are created only inside the working directory
    (:func:`solver_core.output_paths.check_output`, which the command calling this has run
    already with its inputs). Raises :class:`BagError` or
    :class:`~solver_core.output_paths.OutputPathError`.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer

    from solver_core.output_paths import BAG, check_output

    if storage not in STORAGES:
        raise BagError(f"bag storage = {storage!r}: must be one of {STORAGES}")
    path = Path(path)
    check_output(path, label="bag", kind=BAG, create_within=os.getcwd())
    if path.exists() and not overwrite:
        raise BagError(f"bag {path}: already exists (pass overwrite to replace it)")
    parent = path.parent if str(path.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=parent))
    inner = staging / path.name
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    try:
        with Writer(inner, version=9, storage_plugin=plugin) as writer:
            connections = {}
            for m in messages:
                key = (m.topic, m.msgtype)
                if key not in connections:
                    connections[key] = writer.add_connection(m.topic, m.msgtype,
                                                             typestore=typestore())
                writer.write(connections[key], int(m.timestamp), m.data)
        old = None
        if path.exists():
            old = staging / (path.name + ".old")
            os.replace(path, old)
        os.replace(inner, path)
    except BaseException as exc:
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(exc, (OSError, ValueError, KeyError)):
            raise BagError(f"bag {path}: cannot be written ({exc})") from None
        raise
    shutil.rmtree(staging, ignore_errors=True)
    return path


def air_data_steps(messages: Sequence[BagMessage], topics: Mapping[str, str]) -> list[Step]:
    """Group the air-data messages into steps of equal timestamp.

    ``topics`` maps input names (mach, density, altitude) to topic names; other topics
    are ignored. Raises :class:`BagError` for an air-data topic of a type other than
    std_msgs/msg/Float64.
    """
    by_topic = {topic: name for name, topic in topics.items()}
    steps: list[Step] = []
    for m in messages:
        name = by_topic.get(m.topic)
        if name is None:
            continue
        if m.msgtype != FLOAT64:
            raise BagError(f"topic {m.topic}: type {m.msgtype}: expected {FLOAT64}")
        value = float(decode(m).data)
        if steps and steps[-1].timestamp == m.timestamp:
            steps[-1].values[name] = value  # type: ignore[index]
        else:
            steps.append(Step(m.timestamp, {name: value}))
    return steps
