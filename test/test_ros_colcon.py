"""colcon build into a temp dir, then start the monitor the way ``ros2 run`` does.

``ros2 run flutter_ros monitor`` finds the package through the ament index on
AMENT_PREFIX_PATH (share/ament_index/resource_index/packages/flutter_ros) and runs
<prefix>/lib/flutter_ros/monitor. There is no ros2 CLI on these machines
(ROS_NOTES.md), so the test does those two steps itself, after sourcing the install
tree's setup.bash, and checks that a params file changes what the node does.

The install tree holds both packages of the repository: flutter_ros (ament_python, the
repository's root) and the interface package flutter_ros_msgs (ament_cmake, msgs/; colcon
stops crawling at the root package, so msgs/ is named as a base path too), built from the
venv's wheels (repaired by make venv, flutter_ros.build_msgs); the monitor started from the
tree publishes FlutterMargin with the tree's own type support.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from solver_core.tables import load_table

REPO = Path(__file__).resolve().parent.parent
pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope="module")
def install_tree(tmp_path_factory):
    base = tmp_path_factory.mktemp("colcon")
    colcon = Path(sys.executable).parent / "colcon"
    env = dict(os.environ)
    # the venv is the underlay (what sourcing /opt/ros/jazzy/setup.bash would give):
    # ament_cmake, rosidl and std_msgs come from its wheels; rosidl finds its type support
    # generators through the ament index on AMENT_PREFIX_PATH
    for var in ("CMAKE_PREFIX_PATH", "AMENT_PREFIX_PATH"):
        env[var] = os.pathsep.join([sys.prefix] + [
            p for p in env.get(var, "").split(os.pathsep) if p])
    start = time.monotonic()
    result = subprocess.run(
        [str(colcon), "--log-base", str(base / "log"), "build", "--base-paths", str(REPO),
         str(REPO / "msgs"), "--build-base", str(base / "build"), "--install-base",
         str(base / "install"), "--cmake-args", f"-DPython3_EXECUTABLE={sys.executable}",
         "-DBUILD_TESTING=OFF"],
        cwd=base, capture_output=True, text=True, timeout=600, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 packages finished" in result.stdout, result.stdout
    print(f"colcon build of flutter_ros and flutter_ros_msgs: {time.monotonic() - start:.1f} s")
    # Source the install tree the way a user does and keep the resulting environment.
    dump = subprocess.run(["bash", "-c", f"source {base / 'install' / 'setup.bash'} && env -0"],
                          capture_output=True, timeout=60, check=True).stdout
    env = dict(item.split("=", 1) for item in dump.decode().split("\0") if "=" in item)
    return base / "install", env


def resolve_executable(env, package, executable):
    """What `ros2 run PACKAGE EXECUTABLE` runs, resolved through the ament index."""
    code = ("from ament_index_python.packages import get_package_prefix; "
            f"print(get_package_prefix({package!r}))")
    prefix = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, timeout=60, check=True).stdout.strip()
    path = Path(prefix) / "lib" / package / executable
    return Path(prefix), path


def test_install_tree_layout(install_tree):
    install, env = install_tree
    prefix, monitor = resolve_executable(env, "flutter_ros", "monitor")
    assert prefix == install / "flutter_ros"
    msgs, _ = resolve_executable(env, "flutter_ros_msgs", "")
    assert msgs == install / "flutter_ros_msgs"
    assert (msgs / "share/flutter_ros_msgs/msg/FlutterMargin.msg").is_file()
    assert (prefix / "share/ament_index/resource_index/packages/flutter_ros").is_file()
    for exe in ("monitor", "precompute", "ch10_bridge", "flutter-replay"):
        assert os.access(prefix / "lib/flutter_ros" / exe, os.X_OK), exe
    assert (prefix / "share/flutter_ros/config/monitor.yaml").is_file()
    assert (prefix / "share/flutter_ros/config/telemetry/air_data_arinc429.yaml").is_file()
    assert (prefix / "share/flutter_ros/package.xml").is_file()


def test_ros2_run_style_start_and_params_file(install_tree, ros_node_factory, probe, tmp_path):
    install, env = install_tree
    prefix, monitor = resolve_executable(env, "flutter_ros", "monitor")
    override = tmp_path / "override.yaml"
    # The params file moves the inputs to other topics and makes them reliable: the
    # monitor must now answer samples sent there (and only there).
    override.write_text("/**/monitor:\n  ros__parameters:\n"
                        "    mach_topic: /test_flight/mach\n"
                        "    density_topic: /test_flight/density\n"
                        "    altitude_topic: /test_flight/altitude\n"
                        "    input_qos: reliable\n    stale_timeout: 30.0\n")
    proc = ros_node_factory("monitor", params_files=[prefix / "share/flutter_ros/config/monitor.yaml",
                                                     override],
                            executable=str(monitor), env=env)
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {n: probe.node.create_publisher(Float64, f"/test_flight/{n}", qos)
            for n in ("density", "altitude", "mach")}
    # the installed params file loads the bundled table first (compiled kernels warm up)
    assert probe.wait_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 120.0), \
        ros_node_factory.logs()
    assert probe.pubs["mach"].get_subscription_count() == 0   # default topic not used any more
    probe.spin(0.3)
    for name, value in (("density", 0.3), ("altitude", 9000.0), ("mach", 2.0)):
        pubs[name].publish(Float64(data=value))
    # the monitor's "warming up" statuses (no sample) may come first: wait for the answer
    def answers():
        return [s for s in probe.statuses() if "input_mach" in s[1]]

    assert probe.wait_until(answers, 10.0), ros_node_factory.logs()
    level, values, message = answers()[0]
    assert values["input_mach"] == 2.0 and values["input_altitude"] == 9000.0
    assert proc.poll() is None
    # it is the install tree's code that runs, not the source tree's
    assert str(prefix / "lib") in ros_node_factory.logs()


def test_install_tree_carries_the_shipped_files(install_tree):
    """Wings, params files, the bundled table and the Nastran reference data are installed
    under share/flutter_ros, and the installed code finds them there (not in the source tree)."""
    install, env = install_tree
    share = install / "flutter_ros" / "share" / "flutter_ros"
    tracked = subprocess.run(["git", "ls-files", "config", "data"], cwd=REPO, capture_output=True,
                             text=True, check=True).stdout.split()
    assert tracked and "data/tables/ha145_aluminium_bem.npz" in tracked
    for name in tracked:
        assert (share / name).is_file(), name
    code = "from solver_core.resources import share_root; print(share_root())"
    root = subprocess.run([sys.executable, "-c", code], env=env, cwd=install, capture_output=True,
                          text=True, timeout=60, check=True).stdout.strip()
    assert Path(root) == share


def test_installed_monitor_answers_with_only_its_installed_params_file(install_tree,
                                                                       ros_node_factory, probe):
    """What `ros2 run flutter_ros monitor --ros-args --params-file
    install/flutter_ros/share/flutter_ros/config/monitor.yaml` runs answers a supersonic sample
    with a margin out of the box: the params file names the bundled table, found in share/."""
    install, env = install_tree
    prefix, monitor = resolve_executable(env, "flutter_ros", "monitor")
    proc = ros_node_factory("monitor", params_files=[prefix / "share/flutter_ros/config/monitor.yaml"],
                            executable=str(monitor), env=env)
    probe.wait_for_monitor(120.0)

    def answered():
        return [s for s in probe.statuses() if "margin" in s[1]]

    # best-effort inputs (the installed default): send until one sample is answered
    deadline = time.monotonic() + 60.0
    while not answered() and time.monotonic() < deadline and proc.poll() is None:
        probe.send(2.0, 0.25, 12000.0)
        probe.spin(0.5)
    assert answered(), ros_node_factory.logs()
    level, values, message = answered()[0]
    assert level in ("OK", "WARN"), message
    assert values["input_mach"] == 2.0 and math.isfinite(values["margin"])
    assert values["table_hash"] == load_table(prefix / "share/flutter_ros/data/tables/"
                                              "ha145_aluminium_bem.npz").content_hash
    assert probe.floats["/flutter/margin"] and probe.floats["/flutter/margin"][0] == values["margin"]
    # the typed answer from the install tree's monitor, with the tree's own message package
    assert probe.wait_until(lambda: any(m.trusted for m in probe.margins), 10.0)
    typed = next(m for m in probe.margins if m.trusted)
    assert typed.margin == values["margin"] and typed.header.frame_id == "/monitor"


def test_install_tree_message_package_is_the_one_imported(install_tree):
    """With the tree sourced, Python imports flutter_ros_msgs from the tree (not the venv's
    copy of make venv), and rosbags' RIHS01 hash of the .msg equals the tree's generated one."""
    import json

    install, env = install_tree
    code = ("import flutter_ros_msgs.msg as m, flutter_ros.margin_msg as mm; "
            "from flutter_ros.bags import typestore; "
            "print(m.__file__); print(mm.msg_path()); "
            "print(typestore().hash_rihs01(mm.FLUTTER_MARGIN))")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=install, capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()
    module, msg, rihs = out[-3:]
    tree = install / "flutter_ros_msgs"
    assert Path(module).is_relative_to(tree) and Path(msg).is_relative_to(tree), out
    generated = json.loads((tree / "share/flutter_ros_msgs/msg/FlutterMargin.json").read_text())
    assert rihs == next(h["hash_string"] for h in generated["type_hashes"]
                        if h["type_name"] == "flutter_ros_msgs/msg/FlutterMargin")
