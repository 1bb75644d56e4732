"""The interface package build's repair of the wheels' CMake files, and who announced a
table (no ROS processes, no cmake run: the build itself runs in make venv and in
test_ros_colcon.py)."""
from __future__ import annotations

import os
import sysconfig
from types import SimpleNamespace

import numpy


def test_wheel_cmake_include_folders_are_rewritten_once(tmp_path):
    """ROS_NOTES: the wheels' exported CMake files name their build container's Python and
    numpy include folders; the repair puts this interpreter's there, keeps the file's mode,
    leaves other files alone and changes nothing on a second run."""
    from flutter_ros.build_msgs import fix_wheel_cmake

    wheel = ('INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;'
             '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"\n')
    target = tmp_path / "share" / "std_msgs" / "cmake" / "export_std_msgs__pyExport.cmake"
    target.parent.mkdir(parents=True)
    target.write_text("# head\n" + wheel)
    os.chmod(target, 0o640)
    other = tmp_path / "share" / "other" / "cmake" / "otherConfig.cmake"
    other.parent.mkdir(parents=True)
    other.write_text("set(x 1)\n")
    changed = fix_wheel_cmake(tmp_path)
    assert changed == [target]
    text = target.read_text()
    assert "/opt/python" not in text
    assert (f'"{sysconfig.get_paths()["include"]};{numpy.get_include()}"') in text
    assert text.startswith("# head\n")
    assert oct(target.stat().st_mode & 0o777) == oct(0o640)
    assert other.read_text() == "set(x 1)\n"
    assert fix_wheel_cmake(tmp_path) == []           # idempotent
    assert not list(target.parent.glob(".*.tmp"))   # no temp file left


def _endpoint(name, namespace, gid):
    return SimpleNamespace(node_name=name, node_namespace=namespace, endpoint_gid=list(gid))


def test_the_announcer_is_the_graphs_publisher_of_the_table_topic():
    """Jazzy's rclpy gives no publisher GID with a message: one publisher of the topic is the
    announcer; several are all named; a GID in the message info (later rclpy) picks one."""
    from flutter_ros.monitor_node import announcer

    a, b = bytes(range(16)), bytes(range(16, 32))
    one = SimpleNamespace(get_publishers_info_by_topic=lambda t: [_endpoint("rogue", "/", a)])
    info = {"source_timestamp": 1, "received_timestamp": 2}        # what Jazzy hands over
    assert announcer(one, "/flutter/table", info) == {"announcer_node": "/rogue",
                                                     "announcer_gid": a.hex()}
    two = SimpleNamespace(get_publishers_info_by_topic=lambda t: [
        _endpoint("precompute", "/left", a), _endpoint("bench", "/lab", b)])
    both = announcer(two, "/left/flutter/table", info)
    assert both["announcer_node"] == "one of /left/precompute, /lab/bench"
    assert both["announcer_gid"] == f"one of {a.hex()}, {b.hex()}"
    with_gid = {"publisher_gid": {"data": b + bytes(8)}}              # 24 bytes, rmw's size
    assert announcer(two, "/left/flutter/table", with_gid)["announcer_node"] == "/lab/bench"
    none = SimpleNamespace(get_publishers_info_by_topic=lambda t: [])
    assert announcer(none, "/flutter/table", info) == {"announcer_node": "unknown",
                                                      "announcer_gid": "unknown"}
