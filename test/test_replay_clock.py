"""flutter-replay and the monitor's clock: exact stamps, and monitors set up wrong.

A flight recorded with epoch bag times (1.75e9 s, where a double resolves ~240 ns) is
replayed through a real monitor process. The monitor runs without a table, so every
complete sample is answered at once (ERROR "no flutter table loaded") and no kernels
are compiled: these tests are about time and setup, not numerics. A monitor not on sim
time, one that is matched but never answers and one whose /diagnostics QoS cannot match
must each end the replay with exit 1 and a line saying what is wrong, long before the
answer timeout (which these tests set far above the time the replay has: a replay that
only times out says "unanswered", which they refuse).
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from flutter_ros.bags import DIAGNOSTIC_ARRAY, FLOAT64, BagMessage, decode, encode, read_bag, \
    typestore, write_bag
from flutter_ros.diagnostics import STATUS_NAME
from flutter_ros.make_flights import REPLAY_PARAMS
from flutter_ros.processes import PACKAGE_ROOT, ros_environment
from flutter_ros.replay import INPUT_TOPICS
from flutter_ros.stamps import stamp_ns

pytestmark = pytest.mark.ros

#: 2025-06-15 15:06:40.123456789 UTC, a bag time no float in seconds holds exactly
EPOCH_START_NS = 1_750_000_000_123_456_789
STEPS = 40
PERIOD_NS = 100_000_000


@pytest.fixture
def epoch_flight(tmp_path):
    """STEPS steps at 10 Hz from EPOCH_START_NS (density, altitude, Mach each step)."""
    Float64 = typestore().types[FLOAT64]
    messages = []
    for i in range(STEPS):
        t = EPOCH_START_NS + i * PERIOD_NS
        for name, value in (("density", 0.166), ("altitude", 12000.0), ("mach", 2.0 + 0.01 * i)):
            messages.append(BagMessage(INPUT_TOPICS[name], FLOAT64, t,
                                       encode(Float64(data=value), FLOAT64)))
    return write_bag(tmp_path / "epoch_flight", messages)


def monitor_statuses(bag):
    """(bag time ns, header stamp ns, key-values) of every monitor status in ``bag``."""
    out = []
    for m in read_bag(bag):
        if m.topic == "/diagnostics" and m.msgtype == DIAGNOSTIC_ARRAY:
            diag = decode(m)
            out += [(m.timestamp, stamp_ns(diag.header.stamp),
                     {kv.key: kv.value for kv in s.values})
                    for s in diag.status if s.name == STATUS_NAME]
    return out


def test_every_answer_stamp_equals_its_mach_bag_time_in_ns(ros_node_factory, epoch_flight,
                                                           tmp_path):
    from flutter_ros.replay import replay

    ros_node_factory("monitor", REPLAY_PARAMS)
    out = tmp_path / "out"
    summary = replay(epoch_flight, out, log=lambda s: None)
    assert summary["answered"] == STEPS
    mach_times = [m.timestamp for m in read_bag(epoch_flight) if m.topic == INPUT_TOPICS["mach"]]
    statuses = [s for s in monitor_statuses(out) if s[2]["level"] != "STALE"]
    assert [stamp for _, stamp, _ in statuses] == mach_times
    assert [bag_time for bag_time, _, _ in statuses] == mach_times
    assert [int(v["sample"]) for _, _, v in statuses] == list(range(1, STEPS + 1))


def run_cli(ros_domain, *args):
    """``flutter-replay ARGS`` as a user runs it, in the test's domain."""
    return subprocess.run([sys.executable, "-m", "flutter_ros.replay", *map(str, args)],
                          env=ros_environment(ros_domain), capture_output=True, text=True,
                          timeout=600)


def replay_lines(run):
    """The lines flutter-replay itself wrote on stderr (not rclpy's log lines)."""
    return [line for line in run.stderr.splitlines() if line.startswith("flutter-replay:")]


def test_a_monitor_not_on_sim_time_is_named_at_its_first_answer(ros_node_factory, ros_domain,
                                                                epoch_flight, tmp_path):
    """config/monitor.yaml with reliable inputs but no use_sim_time: the monitor stamps
    its answers with the wall clock, never with a bag time."""
    ros_node_factory("monitor", [PACKAGE_ROOT / "config" / "monitor.yaml"],
                     {"input_qos": "reliable"})
    out = tmp_path / "out"
    run = run_cli(ros_domain, epoch_flight, out, "--answer-timeout", 120,
                  "--silence-timeout", 120)
    assert run.returncode == 1, run.stdout + run.stderr
    lines = replay_lines(run)
    assert len(lines) == 1 and lines[0].startswith("flutter-replay: failed: step 0 "), run.stderr
    assert "stamped" in lines[0] and "the wall clock" in lines[0], lines[0]
    assert "use_sim_time:=true" in lines[0] and "config/flights/monitor_replay.yaml" in lines[0]
    assert "unanswered" not in lines[0]
    assert not out.exists()


def silent_monitor(node, diagnostics_qos):
    """Endpoints of a monitor on ``node`` (subscribes the inputs reliable, publishes
    /diagnostics with ``diagnostics_qos``) that never publishes anything."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    subs = [node.create_subscription(Float64, t, lambda m: None, reliable)
            for t in INPUT_TOPICS.values()]
    return subs, node.create_publisher(DiagnosticArray, "/diagnostics", diagnostics_qos)


def test_a_matched_monitor_that_never_answers_is_reported_after_the_silence_timeout(
        rclpy_node, ros_domain, epoch_flight, tmp_path):
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    endpoints = silent_monitor(rclpy_node, QoSProfile(depth=10,
                                                      reliability=ReliabilityPolicy.RELIABLE))
    run = run_cli(ros_domain, epoch_flight, tmp_path / "out", "--answer-timeout", 120,
                  "--silence-timeout", 2)
    assert run.returncode == 1, run.stdout + run.stderr
    [line] = replay_lines(run)
    assert line.startswith("flutter-replay: failed: step 0 (t = 1750000000.123456789 s): "
                           "nothing on /flutter/status or /diagnostics for 2 s (--silence-timeout) "
                           "although the "
                           "monitor is matched"), line
    assert "use_sim_time:=true" in line
    assert endpoints


def test_a_diagnostics_publisher_of_incompatible_qos_is_named_before_replaying(
        rclpy_node, ros_domain, epoch_flight, tmp_path):
    """A best-effort /diagnostics publisher cannot feed the replay's reliable subscription:
    discovered but never matched."""
    from rclpy.qos import qos_profile_sensor_data

    endpoints = silent_monitor(rclpy_node, qos_profile_sensor_data)
    run = run_cli(ros_domain, epoch_flight, tmp_path / "out", "--answer-timeout", 120,
                  "--discovery-timeout", 120)
    assert run.returncode == 1, run.stdout + run.stderr
    [line] = replay_lines(run)
    assert line.startswith("flutter-replay: failed: the monitor's endpoints on /diagnostics are "
                           "discovered but do not match"), line
    assert "incompatible QoS" in line
    assert endpoints


def run_on_terminal(ros_domain, *args):
    """``flutter-replay ARGS`` with stderr on a pseudo-terminal: (exit status, what it
    wrote there). The terminal is read while the replay runs, so it never blocks."""
    import os
    import pty
    import select

    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "flutter_ros.replay", *map(str, args)],
                            env=ros_environment(ros_domain), stdout=subprocess.DEVNULL,
                            stderr=slave)
    os.close(slave)
    chunks = []
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 1.0)
            if ready:
                try:
                    data = os.read(master, 4096)
                except OSError:          # EIO: every writer has closed the terminal
                    break
                if not data:
                    break
                chunks.append(data)
            elif proc.poll() is not None:
                break
        status = proc.wait(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    return status, b"".join(chunks).decode(errors="replace")


def progress_lines(text):
    """The texts the progress line showed, in order (pads stripped)."""
    return [part.rstrip() for part in text.replace("\n", "\r").split("\r")
            if part.startswith("flutter-replay: ") and "steps sent" in part]


def test_progress_is_one_updating_line_on_a_terminal_or_when_asked(ros_node_factory, ros_domain,
                                                                   epoch_flight, tmp_path):
    import re

    ros_node_factory("monitor", REPLAY_PARAMS)
    final = "flutter-replay: 40/40 steps sent, 40 answered, bag time 1750000004.023456789 s"
    status, text = run_on_terminal(ros_domain, epoch_flight, tmp_path / "tty")
    assert status == 0, text
    shown = progress_lines(text)
    assert shown and shown[-1] == final, text
    sent = [int(re.match(r"flutter-replay: (\d+)/40 steps sent, (\d+) answered", s).group(1))
            for s in shown]
    assert sent == sorted(sent)
    # one line: rewritten with carriage returns, ended once, after the last update
    assert re.search(r"steps sent[^\n]*\n[^\n]*steps sent", text) is None, text
    assert text.rstrip(" ").endswith(final + "\r\n") or text.rstrip(" ").endswith(final + "\n")

    status, text = run_on_terminal(ros_domain, epoch_flight, tmp_path / "tty-quiet",
                                   "--no-progress")
    assert status == 0 and not progress_lines(text), text
    run = run_cli(ros_domain, epoch_flight, tmp_path / "pipe")          # not a terminal
    assert run.returncode == 0 and not progress_lines(run.stderr), run.stderr
    run = run_cli(ros_domain, epoch_flight, tmp_path / "pipe-asked", "--progress")
    assert run.returncode == 0 and progress_lines(run.stderr)[-1] == final, run.stderr
