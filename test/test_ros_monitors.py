"""Several monitors on one aircraft (issue 16): namespaces, renamed nodes, distinguishable
diagnostics, pinned tables, the typed FlutterMargin answer. Nodes as processes over DDS on
loopback (the session's domain), probed from this process.

References: topic and status names from the issue's stated convention (``__ns`` alone
moves every topic; status ``<fully qualified node name>: flutter margin``); table hashes and
wing hashes read from the table files themselves; the lower-bound margin from its
definition (top of the searched speed range over the true airspeed M·a(h), a from the 1976
standard atmosphere); stamps from the /clock the test itself publishes.
"""
from __future__ import annotations

import json
import math
import time

import pytest

from flutter_ros.make_flights import DEFAULT_TABLE
from flutter_ros.processes import PACKAGE_ROOT

pytestmark = [pytest.mark.ros, pytest.mark.slow]

MONITOR_YAML = PACKAGE_ROOT / "config" / "monitor.yaml"
MAGNESIUM = PACKAGE_ROOT / "config" / "wings" / "ha145_magnesium.yaml"
#: A small piston table (seconds to build): Mach 1.3-2.4, 4 modes.
SMALL_GRID = {"machs": [1.3, 1.6, 2.0, 2.4], "ks": [0.0, 0.005, 0.02, 0.05, 0.1, 0.3],
              "n_modes": 4, "method": "piston"}
#: Replies in the tests: reliable inputs, no STALE flood while the test sets things up.
QUIET = {"input_qos": "reliable", "stale_timeout": 60.0}


@pytest.fixture(scope="module")
def magnesium_table(tmp_path_factory):
    """A valid table of another wing (the magnesium one), built here as the precompute
    node would (flutter_ros.table_build)."""
    from flutter_ros.table_build import TableRequest, build_or_reuse

    out = tmp_path_factory.mktemp("mg") / "ha145_magnesium_piston.npz"
    request = TableRequest(wing=str(MAGNESIUM), machs=SMALL_GRID["machs"], ks=SMALL_GRID["ks"],
                           method="piston", thickness=False, n_modes=SMALL_GRID["n_modes"])
    table, path, _ = build_or_reuse(request, out, reuse=False)
    return table, path


def _ask(probe, mach, density, altitude, timeout=120.0):
    """Send one sample through ``probe`` and return the monitor's answer to it."""
    before = len(probe.statuses())
    probe.send(mach, density, altitude)
    assert probe.wait_until(lambda: len([s for s in probe.statuses()[before:]
                                         if "input_mach" in s[1]]) > 0, timeout)
    return next(s for s in probe.statuses()[before:] if "input_mach" in s[1])


def _wait_for_table(probe, digest, timeout=240.0, mach=1.8, density=0.2, altitude=16000.0):
    """Ask until the answer comes from the table ``digest`` (a table announced at run
    time is warmed up first)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        level, values, message = _ask(probe, mach, density, altitude)
        if values.get("table_hash") == digest:
            return level, values, message
        probe.spin(0.5)
    raise AssertionError(f"no answer from table {digest[:12]} within {timeout} s")


def test_two_monitors_in_namespaces_keep_to_them(ros_node_factory, rclpy_node, tmp_path):
    """Monitors in /left and /tail (no remaps besides __ns) with different tables: a
    precompute in /left builds and announces a table that only the left monitor takes;
    each monitor's inputs, outputs and statuses stay its own; /diagnostics carries
    '/left/monitor: ...' and '/tail/monitor: ...'; nothing appears on the root names."""
    from conftest import Probe
    from solver_core.flutter import standard_atmosphere
    from solver_core.tables import load_table

    density = standard_atmosphere(16000.0)[2]
    bundled = load_table(DEFAULT_TABLE).content_hash
    left = Probe(rclpy_node, namespace="/left")
    tail = Probe(rclpy_node, namespace="/tail")
    root = Probe(rclpy_node)          # the default names: must stay silent
    ros_node_factory("monitor", params_files=[MONITOR_YAML], overrides=QUIET,
                     remaps={"__ns": "/left"})
    ros_node_factory("monitor", params_files=[MONITOR_YAML], overrides=QUIET,
                     remaps={"__ns": "/tail"})
    for p in (left, tail):
        p.wait_for_monitor()
    assert all(p.get_subscription_count() == 0 for p in root.pubs.values())
    # both start on the shipped file's bundled table
    assert _ask(left, 1.8, density, 16000.0)[1]["table_hash"] == bundled
    assert _ask(tail, 1.8, density, 16000.0)[1]["table_hash"] == bundled
    # a precompute in /left: announces on /left/flutter/table
    output = tmp_path / "left_table.npz"
    pre = ros_node_factory("precompute", overrides=dict(SMALL_GRID, wing=str(MAGNESIUM),
                                                        thickness=False, output=str(output)),
                           remaps={"__ns": "/left"})
    assert left.wait_until(lambda: output.exists(), 240.0), ros_node_factory.logs()
    announced = load_table(output).content_hash
    _wait_for_table(left, announced)
    assert pre.poll() is None
    # the tail monitor never took it
    tail_answer = _ask(tail, 1.8, density, 16000.0)
    assert tail_answer[1]["table_hash"] == bundled
    # inputs stay in their namespace: a sample sent to /tail is answered by tail alone
    left_count = len(left.statuses())
    _ask(tail, 2.0, density, 16000.0)
    left.spin(1.0)
    assert len(left.statuses()) == left_count
    # outputs: each namespace's Float64 and FlutterMargin come from its own monitor
    assert left.margins and tail.margins
    assert {m.header.frame_id for m in left.margins} == {"/left/monitor"}
    assert {m.header.frame_id for m in tail.margins} == {"/tail/monitor"}
    assert {m.table_hash for m in tail.margins if m.trusted} == {bundled}
    assert announced in {m.table_hash for m in left.margins if m.trusted}
    # /diagnostics: statuses told apart by name and hardware id
    names = {(s.name, s.hardware_id) for d in root.diagnostics for s in d.status}
    assert ("/left/monitor: flutter margin", "monitor") in names
    assert ("/tail/monitor: flutter margin", "monitor") in names
    assert ("/left/monitor: table", "monitor") in names          # the announced table taken
    assert ("/left/precompute: table build", "precompute") in names
    assert not any(n.startswith("/tail/") and n.endswith(": table") for n, _ in names)
    assert not any(n.startswith(("/monitor:", "flutter_monitor")) for n, _ in names)
    # nothing on the root names
    assert not root.floats and not root.margins and not root.statuses()
    # the graph as a third party sees it
    topics = dict(rclpy_node.get_topic_names_and_types())
    for ns in ("/left", "/tail"):
        for name in ("air_data/mach", "air_data/density", "air_data/altitude", "flutter/margin",
                     "flutter/speed", "flutter/frequency", "flutter/status", "flutter/table"):
            assert f"{ns}/{name}" in topics, (ns, name, sorted(topics))
    assert topics["/left/flutter/status"] == ["flutter_ros_msgs/msg/FlutterMargin"]
    # (the root probe's own endpoints aside) no monitor uses a root name
    assert rclpy_node.count_publishers("/flutter/margin") == 0
    assert rclpy_node.count_subscribers("/air_data/mach") == 0
    assert rclpy_node.count_publishers("/flutter/table") == 0
    assert rclpy_node.count_subscribers("/flutter/table") == 0
    # the start-up log names the resolved topics
    logs = ros_node_factory.logs()
    assert "/left/monitor monitoring /left/air_data/mach, /left/air_data/density" in logs
    assert "table announcements from /tail/flutter/table" in logs
    assert "announced" in logs and "on /left/flutter/table" in logs


def test_a_renamed_monitor_answers_from_the_same_params_file(ros_node_factory, probe,
                                                             rclpy_node):
    """-r __node:=monitor_left with the shipped params file (its /** key): the renamed
    monitor answers one sample exactly as the default-named one does; with a file keyed
    only /**/monitor it says at start-up that no parameters were given for it."""
    from conftest import Probe
    from solver_core.flutter import standard_atmosphere

    density = standard_atmosphere(12400.0)[2]
    renamed = Probe(rclpy_node, monitor="/monitor_left")
    ros_node_factory("monitor", params_files=[MONITOR_YAML], overrides=QUIET)
    ros_node_factory("monitor", params_files=[MONITOR_YAML], overrides=QUIET,
                     remaps={"__node": "monitor_left"})
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: all(p.get_subscription_count() == 2
                                        for p in probe.pubs.values()), 120.0)
    probe.spin(0.3)
    before = (len(probe.statuses()), len(renamed.statuses()))

    def answers(monitor_probe, start):
        # the watchdog's STALE statuses answer no sample: on a loaded machine a monitor
        # that waited a minute for its peer's start-up publishes them while the sample flies
        return [s for s in monitor_probe.statuses()[start:] if s[0] != "STALE"]

    probe.send(2.0, density, 12400.0)       # both subscribe /air_data/*
    assert probe.wait_until(lambda: answers(probe, before[0]) and answers(renamed, before[1]),
                            120.0)
    _, default_values, default_message = answers(probe, before[0])[-1]
    level, values, message = answers(renamed, before[1])[-1]
    assert message == default_message
    for key in ("margin", "flutter_speed", "flutter_frequency", "table_hash", "lowest_damping"):
        assert values[key] == default_values[key], key
    logs = ros_node_factory.logs()
    assert "no parameters were given" not in logs
    assert "/monitor_left monitoring /air_data/mach" in logs


def test_a_renamed_monitor_says_when_no_parameters_were_given_for_it(ros_node_factory,
                                                                      tmp_path):
    """A params file for /**/monitor only: the renamed node gets none of it, and says so."""
    only_default = tmp_path / "only_default.yaml"
    only_default.write_text("/**/monitor:\n  ros__parameters:\n    warn_margin: 0.2\n")
    proc = ros_node_factory("monitor", params_files=[only_default],
                            remaps={"__node": "monitor_left"}, test_defaults=False)
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and "monitoring" not in ros_node_factory.log_of(proc):
        time.sleep(0.2)      # waiting for a log file to be written: no DDS to wait on
    log = ros_node_factory.log_of(proc)
    assert "no parameters were given for /monitor_left" in log, log
    assert "/**/monitor_left" in log


def test_a_rogue_announcement_of_another_wing_is_refused(ros_node_factory, probe, rclpy_node,
                                                         magnesium_table):
    """A monitor pinned to the aluminium wing (expected_wing_hash = the bundled table's
    wing hash) is sent, by a node named rogue_bench, a valid announcement of a magnesium
    wing table: refused with an ERROR '/monitor: table' status naming the announced and
    the expected wing and the rogue (node name and publisher GID); the old table stays,
    the margins are unchanged; the table_path parameter still names the table in use."""
    import rclpy
    from rclpy.node import Node
    from rclpy.parameter_client import AsyncParameterClient
    from std_msgs.msg import String

    from flutter_ros.diagnostics import level_name, status_values
    from flutter_ros.qos import TABLE_QOS
    from flutter_ros.table_build import announcement
    from solver_core.flutter import standard_atmosphere
    from solver_core.tables import load_table

    aluminium = load_table(DEFAULT_TABLE)
    mg_table, mg_path = magnesium_table
    assert mg_table.wing_hash and mg_table.wing_hash != aluminium.wing_hash
    ros_node_factory("monitor", params_files=[MONITOR_YAML],
                     overrides=dict(QUIET, expected_wing_hash=aluminium.wing_hash))
    probe.wait_for_monitor()
    density = standard_atmosphere(16000.0)[2]
    before = _ask(probe, 1.8, density, 16000.0)[1]
    assert before["table_hash"] == aluminium.content_hash
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    rogue = Node("rogue_bench", context=context)
    try:
        pub = rogue.create_publisher(String, "/flutter/table", TABLE_QOS)
        # the monitor must know the rogue (graph discovery) to name it
        assert probe.wait_until(lambda: pub.get_subscription_count() > 0 and any(
            i.node_name == "rogue_bench"
            for i in rclpy_node.get_publishers_info_by_topic("/flutter/table")), 30.0)
        probe.spin(1.0)
        pub.publish(String(data=json.dumps(announcement(mg_table, mg_path))))

        def table_statuses():
            return [(level_name(s.level), status_values(s), s.message)
                    for d in probe.diagnostics for s in d.status if s.name == "/monitor: table"]

        assert probe.wait_until(table_statuses, 60.0), ros_node_factory.logs()
        level, values, message = table_statuses()[-1]
        # the rogue's GID as this process' graph knows it (a reference outside the monitor)
        gid = next(bytes(i.endpoint_gid).hex() for i in
                   rclpy_node.get_publishers_info_by_topic("/flutter/table")
                   if i.node_name == "rogue_bench")
    finally:
        rogue.destroy_node()
        rclpy.try_shutdown(context=context)
    assert level == "ERROR", message
    assert f"announced wing {mg_table.wing_hash}" in message
    assert f"expected wing {aluminium.wing_hash}" in message
    assert "rejected by /monitor" in message and "/rogue_bench" in message
    assert values["announcer_node"] == "/rogue_bench"
    assert values["announcer_gid"] == gid and len(gid) >= 32
    assert values["table_hash_in_use"] == aluminium.content_hash
    after = _ask(probe, 1.8, density, 16000.0)[1]
    assert after["table_hash"] == aluminium.content_hash
    # the same sample again, from the same table: the second solve is warm-started from the
    # first (Newton from the previous point), so equal to the solver's tolerance, not bit
    # for bit; the magnesium table would differ by far more
    for key in ("margin", "flutter_speed", "flutter_frequency"):
        assert after[key] == pytest.approx(before[key], rel=1e-6), key
    client = AsyncParameterClient(rclpy_node, "monitor")
    assert client.wait_for_services(timeout_sec=30.0)
    future = client.get_parameters(["table_path"])
    assert probe.wait_until(future.done, 30.0)
    assert future.result().values[0].string_value.endswith(DEFAULT_TABLE.name)


def test_refused_table_path_is_refused_by_set_parameters(ros_domain, magnesium_table, tmp_path):
    """In this process, the real node: a table_path that does not load (missing), or is of
    another wing than pinned, or not an accepted hash, is refused by SetParameters with the
    reason (one line naming parameter and value); the parameter keeps naming the table in
    use; a good one is taken."""
    import shutil

    import rclpy
    from rclpy.parameter import Parameter

    from flutter_ros.monitor_node import MonitorNode
    from solver_core.tables import load_table

    aluminium = load_table(DEFAULT_TABLE)
    mg_table, mg_path = magnesium_table
    copy = tmp_path / "copy.npz"
    shutil.copyfile(DEFAULT_TABLE, copy)
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        node = MonitorNode(context=context, parameter_overrides=[
            Parameter("table_path", value=str(DEFAULT_TABLE)),
            Parameter("expected_wing_hash", value=aluminium.wing_hash),
            Parameter("accepted_table_hashes", value=[aluminium.content_hash])])
        try:
            good = node.core.solver
            for path, words in ((tmp_path / "absent.npz", "not found"),
                                (mg_path, f"is not the expected wing {aluminium.wing_hash}")):
                result = node.set_parameters([Parameter("table_path", value=str(path))])[0]
                assert not result.successful
                assert result.reason.startswith(f"parameter table_path = {str(path)!r}: ")
                assert words in result.reason and "\n" not in result.reason, result.reason
                assert node.get_parameter("table_path").value == str(DEFAULT_TABLE)
                assert node.core.solver is good
            result = node.set_parameters([Parameter("table_path", value=str(copy))])[0]
            assert result.successful, result.reason          # same content, another file
            assert node.get_parameter("table_path").value == str(copy)
            assert node.core.solver.content_hash == aluminium.content_hash
        finally:
            node.destroy_node()
        # a pin on the table hashes alone: the magnesium table is not among them
        node = MonitorNode(context=context, parameter_overrides=[
            Parameter("table_path", value=str(DEFAULT_TABLE)),
            Parameter("accepted_table_hashes", value=[aluminium.content_hash])])
        try:
            result = node.set_parameters([Parameter("table_path", value=str(mg_path))])[0]
            assert not result.successful and "accepted_table_hashes" in result.reason
            assert mg_table.content_hash in result.reason
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_third_party_subscriber_gets_stamped_flutter_margin(ros_node_factory, probe,
                                                            rclpy_node):
    """A subscriber of flutter/status gets one FlutterMargin per answer: stamped with the
    Mach sample's time (the /clock this test publishes, epoch-sized, integer ns equal),
    frame_id the monitor's name, the lower-bound flag where the searched speed range holds
    no flutter (margin = top of the range / V - 1), fields equal to the Float64 topics."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from flutter_ros.stamps import split_ns, stamp_ns
    from solver_core.flutter import standard_atmosphere

    # the README's sample: flutter at 675 m/s; V = 2 a(12400 m) = 590 m/s. Searching only
    # up to 650 m/s finds no flutter: the margin is then the lower bound 650 / V - 1.
    top = 650.0
    ros_node_factory("monitor", params_files=[MONITOR_YAML],
                     overrides=dict(QUIET, use_sim_time=True, speed_max=top))
    clock = rclpy_node.create_publisher(Clock, "/clock",
                                        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: clock.get_subscription_count() > 0, 30.0)
    _, _, rho, a = standard_atmosphere(12400.0)
    speed = 2.0 * a

    def answer_at(t_ns):
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = split_ns(t_ns)
        clock.publish(msg)
        probe.spin(0.2)          # the clock before the data (as flutter-replay does)
        before = len(probe.margins)
        probe.send(2.0, rho, 12400.0)
        assert probe.wait_until(lambda: any(stamp_ns(m.header.stamp) == t_ns
                                            for m in probe.margins[before:]), 60.0)
        return next(m for m in probe.margins[before:] if stamp_ns(m.header.stamp) == t_ns)

    t1 = 1_750_000_000_123_456_789
    bound = answer_at(t1)
    assert stamp_ns(bound.header.stamp) == t1 and bound.header.frame_id == "/monitor"
    assert bound.trusted and bound.margin_is_lower_bound
    assert bound.margin == pytest.approx(top / speed - 1.0, rel=1e-12)
    assert math.isnan(bound.flutter_speed) and math.isnan(bound.flutter_frequency)
    assert bound.critical_mode == -1
    assert bound.mach == 2.0 and bound.density == rho
    assert bound.true_airspeed == pytest.approx(speed, rel=1e-12)
    assert probe.wait_until(lambda: probe.floats["/flutter/margin"], 10.0)
    assert probe.floats["/flutter/margin"][-1] == bound.margin
    # the whole range again (the README's 100-2000 m/s): a flutter point is found
    client = AsyncParameterClient(rclpy_node, "monitor")
    assert client.wait_for_services(timeout_sec=30.0)
    future = client.set_parameters([Parameter("speed_max", value=2000.0)])
    assert probe.wait_until(future.done, 120.0) and future.result().results[0].successful
    t2 = t1 + 100_000_001
    found = answer_at(t2)
    assert stamp_ns(found.header.stamp) == t2
    assert found.trusted and not found.margin_is_lower_bound
    assert probe.wait_until(lambda: len(probe.floats["/flutter/frequency"]) >= 1, 10.0)
    assert found.margin == probe.floats["/flutter/margin"][-1]
    assert found.flutter_speed == probe.floats["/flutter/speed"][-1]
    assert found.flutter_frequency == probe.floats["/flutter/frequency"][-1]
    assert found.margin == pytest.approx(found.flutter_speed / speed - 1.0, rel=1e-12)
    assert found.critical_mode >= 0 and found.level in (found.OK, found.WARN, found.ERROR)
    # and the diagnostics agree on the same answer
    def agreeing():     # the /diagnostics array goes out just after the FlutterMargin
        return [s for s in probe.statuses() if s[1].get("margin") == found.margin]

    assert probe.wait_until(agreeing, 10.0)
    assert agreeing()[-1][1]["table_hash"] == found.table_hash
    assert agreeing()[-1][1]["flutter_speed"] == found.flutter_speed


def test_sim_time_clock_jumping_back_and_stopping_over_dds(ros_node_factory, probe,
                                                           rclpy_node):
    """The node on sim time (the core's rules tested in test_monitor_core.py): inputs
    silent, /clock jumps back (a bag loop restarting) -> STALE naming the jump within
    stale_timeout of sim time after it; /clock then stops -> STALE 'clock stalled' after
    clock_timeout of wall time."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from flutter_ros.stamps import split_ns
    from solver_core.flutter import standard_atmosphere

    ros_node_factory("monitor", params_files=[MONITOR_YAML],
                     overrides={"input_qos": "reliable", "use_sim_time": True,
                                "stale_timeout": 0.5, "clock_timeout": 1.0})
    clock = rclpy_node.create_publisher(Clock, "/clock",
                                        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: clock.get_subscription_count() > 0, 30.0)

    def tick(t_ns, wait=0.05):
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = split_ns(t_ns)
        clock.publish(msg)
        probe.spin(wait)

    s = 1_000_000_000
    tick(100 * s, 0.3)
    rho = standard_atmosphere(12400.0)[2]
    probe.send(2.0, rho, 12400.0)
    assert probe.wait_until(lambda: any("input_mach" in v for _, v, _ in probe.statuses()), 30.0)
    t = 100 * s
    while t < 102 * s:          # silent inputs, the clock runs on: STALE as before
        t += 50_000_000
        tick(t)
    jump = 10 * s
    before = len(probe.statuses())
    t = jump
    stale_at = None
    while t <= jump + 600_000_000 and stale_at is None:   # sim time after the jump
        tick(t, 0.1)
        for level, _, message in probe.statuses()[before:]:
            if level == "STALE" and "clock went back" in message:
                stale_at = t
        t += 50_000_000
    assert stale_at is not None, probe.statuses()[before:]
    # the watchdog fires every stale_timeout/2 of sim time: STALE within stale_timeout
    assert stale_at - jump <= 500_000_000
    # /clock stops: after clock_timeout (1 s) of wall time, 'clock stalled'
    before = len(probe.statuses())
    stopped = time.monotonic()
    assert probe.wait_until(lambda: any(m.startswith("clock stalled")
                                        for _, _, m in probe.statuses()[before:]), 20.0)
    waited = time.monotonic() - stopped
    assert waited >= 1.0 - 0.3        # not before the timeout (less the watch timer's period)
    level, values, message = next(s for s in probe.statuses()[before:]
                                  if s[2].startswith("clock stalled"))
    assert level == "STALE" and "margin" not in values
    assert probe.margins[-1].level == probe.margins[-1].STALE
