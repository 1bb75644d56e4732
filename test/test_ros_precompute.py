"""precompute node -> latched /flutter/table -> monitor swaps tables only after they validate."""
from __future__ import annotations

import json
import shutil

import pytest

from flutter_ros.make_flights import DEFAULT_TABLE

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _latest_table_hash(probe):
    statuses = probe.statuses()
    return statuses[-1][1].get("table_hash") if statuses else None


def _ask(probe, mach=1.6, density=0.3, altitude=11000.0, timeout=300.0):
    before = len(probe.statuses())
    probe.send(mach, density, altitude)
    assert probe.wait_until(lambda: len(probe.statuses()) > before, timeout)
    return probe.statuses()[-1]


def test_precompute_announces_latched_and_monitor_follows(ros_node_factory, probe, tmp_path):
    from std_msgs.msg import String

    from flutter_ros.qos import TABLE_QOS
    from solver_core.tables import load_table

    output = tmp_path / "small_table.npz"
    ros_node_factory("precompute", overrides={
        "machs": "[1.3, 1.6, 2.0]", "ks": "[0.0, 0.005, 0.02, 0.05, 0.1]", "n_modes": 4,
        "method": "piston", "output": str(output)})
    # the outcome on /diagnostics, repeated once a second, so a listener discovered after the
    # build still hears it (with cached kernels this build takes under a second: its
    # "building" statuses may all go out before the probe is discovered, so progress is
    # checked in the log, where every line arrives)
    build = lambda: [s for d in probe.diagnostics for s in d.status  # noqa: E731
                     if s.name == "/precompute: table build"]   # <node>: table build
    assert probe.wait_until(lambda: any(s.message.startswith(("built", "reused")) for s in build()),
                            240.0), ros_node_factory.logs()
    assert "15/15 points (M = 2, k = 0.1)" in ros_node_factory.logs()
    # a subscriber that joins after the announcement still gets it (transient local)
    notices = []
    probe.node.create_subscription(String, "/flutter/table", lambda m: notices.append(m.data),
                                   TABLE_QOS)
    assert probe.wait_until(lambda: notices, 20.0)
    notice = json.loads(notices[-1])
    table = load_table(notice["path"])
    assert notice["content_hash"] == table.content_hash
    assert notice["modes"] == 4 and notice["mach_range"] == [1.3, 2.0]
    assert notice["method"] == "piston" and notice["thickness"] is True

    # a monitor without table_path takes the announced table
    ros_node_factory("monitor", overrides={"input_qos": "reliable", "stale_timeout": 60.0,
                                           "speed_min": 100.0, "speed_max": 2000.0,
                                           "structural_damping": 0.03})
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: _ask(probe)[1].get("table_hash") == table.content_hash,
                            300.0), ros_node_factory.logs()

    # an announcement whose hash does not match the file is refused: the table stays
    announcer = probe.node.create_publisher(String, "/flutter/table", TABLE_QOS)
    copy = tmp_path / "default_copy.npz"
    shutil.copyfile(DEFAULT_TABLE, copy)
    announcer.publish(String(data=json.dumps({"path": str(copy), "content_hash": "0" * 64})))
    probe.spin(2.0)
    assert _ask(probe)[1].get("table_hash") == table.content_hash
    assert "rejected" in ros_node_factory.logs()
    # a valid newer announcement is taken
    default_hash = load_table(copy).content_hash
    announcer.publish(String(data=json.dumps({"path": str(copy), "content_hash": default_hash})))
    assert probe.wait_until(lambda: _ask(probe)[1].get("table_hash") == default_hash, 300.0), \
        ros_node_factory.logs()
    assert _ask(probe)[1].get("table_path").endswith("default_copy.npz")


def test_precompute_bad_wing_reports_error_and_exits(ros_node_factory, probe, tmp_path):
    bad = tmp_path / "bad_wing.yaml"
    bad.write_text("name: nothing useful\n")
    proc = ros_node_factory("precompute", overrides={"wing": str(bad), "output": str(tmp_path / "t.npz")})
    assert proc.wait(120) == 2
    assert "table build failed" in ros_node_factory.logs()
    assert not (tmp_path / "t.npz").exists()


def test_precompute_on_a_local_dask_cluster_builds_the_serial_table(ros_node_factory, probe,
                                                                    tmp_path):
    """Parameter workers: 2 runs the Mach rows on a local Dask cluster (issue 12); the table
    is the node's serial build, bit for bit (same content hash), and the log shows the
    sweep's progress. (Both builds in node processes: the structural modes of a process
    with other BLAS settings, e.g. this one, can differ in the last bits.)"""
    from solver_core.tables import load_table

    outputs = {}
    for workers in (0, 2):
        outputs[workers] = tmp_path / f"workers{workers}.npz"
        proc = ros_node_factory("precompute", overrides={
            "machs": "[1.3, 1.6, 2.0]", "ks": "[0.0, 0.05, 0.1]", "n_modes": 4,
            "method": "piston", "output": str(outputs[workers]), "workers": workers,
            "exit_when_done": True})
        assert probe.wait_until(lambda: proc.poll() is not None, 240.0), ros_node_factory.logs()
        assert proc.returncode == 0 and outputs[workers].is_file(), ros_node_factory.logs()
    logs = ros_node_factory.logs()
    assert "sweeping 3 Mach rows on 2 local worker processes" in logs
    assert "9/9 points" in logs
    swept, serial = load_table(outputs[2]), load_table(outputs[0])
    assert swept.content_hash == serial.content_hash
