"""The ch10_bridge node (issue 17) as a process: Chapter 10 over UDP (IRIG 106 transfer
format 1) in, the monitor's stamped air data out, and the monitor answering it; a damaged
recording played from file; bad parameters.

The datagrams are made by the test encoder (test/telemetry_encoder.py, written from the
standard, not from the node's reassembler) from the bundled recording accel_12km.c10.
"""
from __future__ import annotations

import io
import socket
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "test"))

import telemetry_encoder as enc  # noqa: E402

pytestmark = pytest.mark.ros

CH10 = REPO / "test" / "data" / "ch10"
MONITOR_PARAMS = [REPO / "config" / "monitor.yaml"]


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _packets(name):
    from solver_core.telemetry.ch10_stream import iter_packets

    return list(iter_packets(io.BytesIO((CH10 / f"{name}.c10").read_bytes()), name))


def _listener(node):
    """conftest's Probe (the monitor's FlutterMargin answers as ``answers``, /diagnostics,
    ``wait_until``, ``spin``) with the stamped air data, the Imu samples of one accelerometer,
    and the bridge's statuses as (level, message, key-values) in ``bridge``."""
    from conftest import Probe

    class Listener(Probe):
        def __init__(self, node):
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from sensor_msgs.msg import Imu

            from flutter_ros_msgs.msg import AirData

            super().__init__(node)
            self.answers = self.margins
            qos = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
            self.air, self.imu = [], []
            node.create_subscription(AirData, "/air_data/sample", self.air.append, qos)
            node.create_subscription(Imu, "/flutter/accel/tip_front", self.imu.append, qos)

        @property
        def bridge(self):
            from flutter_ros.diagnostics import level_name, status_values

            return [(level_name(s.level), s.message, status_values(s))
                    for d in self.diagnostics for s in d.status if s.name.endswith(": telemetry")]

    return Listener(node)


@pytest.mark.slow
def test_udp_stream_reaches_the_monitor_and_it_answers(ros_node_factory, rclpy_node):
    """accel_12km.c10 sent over loopback as transfer-format-1 datagrams of at most 1472
    bytes (the analog packets segmented), at five times its recorded speed: the bridge
    publishes every step as AirData stamped with Chapter 10 time, the monitor answers them,
    the accelerometer comes out at 200 Hz with Chapter 10 stamps, and the bridge's
    diagnostics count every packet, lose no datagram, and go STALE when the stream ends."""
    from flutter_ros.make_flights import DEFAULT_TABLE

    port = _free_udp_port()
    monitor = ros_node_factory("monitor", MONITOR_PARAMS, {"table_path": str(DEFAULT_TABLE),
                                                          "input_qos": "reliable"})
    bridge = ros_node_factory("ch10_bridge", [], {"port": port, "stale_timeout": 1.0,
                                                  "diagnostics_period": 0.25})
    listen = _listener(rclpy_node)
    assert listen.wait_until(lambda: rclpy_node.count_publishers("/flutter/status") > 0
                             and rclpy_node.count_publishers("/flutter/accel/tip_front") > 0
                             and listen.bridge, 180.0), ros_node_factory.logs()
    # the monitor answers only once its table is warm (minutes if its compiled kernels are
    # not cached): its watchdog's first STALE answer says it is
    assert listen.wait_until(lambda: rclpy_node.count_subscribers("/air_data/sample") > 0
                             and listen.answers, 300.0), ros_node_factory.logs()
    listen.spin(1.0)
    assert listen.bridge[-1][0] == "STALE" and "no Chapter 10 packet yet" in listen.bridge[-1][1]

    packets = _packets("accel_12km")
    datagrams = []
    for raw in packets:
        datagrams.append((raw.rtc, enc.udp_datagrams([raw.data], 1472,
                                                     first_sequence=len(datagrams))))
    sequence = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as out:
        start, rtc0 = time.monotonic(), packets[0].rtc
        for rtc, group in datagrams:
            due = start + (rtc - rtc0) / 1e7 / 5.0
            while time.monotonic() < due:
                listen.executor.spin_once(timeout_sec=max(0.0, min(0.005, due - time.monotonic())))
            for d in group:
                # one sequence count over the whole stream, as a sender keeps it
                word = int.from_bytes(d[:4], "little")
                d = ((word & 0xFF) | (sequence << 8)).to_bytes(4, "little") + d[4:]
                sequence = (sequence + 1) % (1 << 24)
                out.sendto(d, ("127.0.0.1", port))
    assert sequence > len(packets)            # some packets went in several segments
    # the monitor's fast path answers the newest sample when several wait (issue 18): some
    # are superseded while the first answers' matched-point searches run, and a few later
    # (measured: 20 of 277 at five times the recorded speed)
    steps = 277

    def answered():
        # the watchdog's STALE answers (before the stream, and once Mach falls silent) aside
        return [a for a in listen.answers if a.sample > 0 and a.level != 3]
    assert listen.wait_until(lambda: answered() and answered()[-1].sample == steps, 30.0), \
        (len(answered()), len(listen.air), listen.bridge[-1:], ros_node_factory.logs())
    assert 250 <= len(answered()) <= steps
    assert listen.wait_until(lambda: listen.bridge and listen.bridge[-1][0] == "STALE"
                             and "no Chapter 10 packet for" in listen.bridge[-1][1], 10.0)
    last_values = [v for level, _, v in listen.bridge if int(v.get("packets", 0)) == len(packets)]
    assert last_values, listen.bridge[-3:]
    values = last_values[-1]
    assert int(values["datagrams_lost"]) == 0 and int(values["damaged_packets"]) == 0
    assert int(values["air_data_published"]) == steps and int(values["incomplete_steps"]) == 0
    assert "year 2026 from TMATS G\\OD" in values["time_source"]
    # answers carry the monitor's own receipt stamps; the inputs were Ch10-stamped
    levels = [a.level for a in answered()]
    assert set(levels) == {0, 1, 2} and levels[0] == 0 and levels[-1] == 2  # OK, WARN, ERROR
    assert levels == sorted(levels)
    assert listen.wait_until(lambda: len(listen.imu) >= 5532, 20.0), len(listen.imu)
    stamps = [m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec for m in listen.imu]
    assert all(b - a == 5_000_000 for a, b in zip(stamps, stamps[1:]))
    flight_start = 1784023200 * 10 ** 9           # 2026-07-14T10:00:00Z
    assert flight_start + 10 ** 9 <= stamps[0] < stamps[-1] < flight_start + 30 * 10 ** 9
    # the stamped air data against the truth bag of the independent encoder: same Chapter 10
    # times, same values
    from flutter_ros.bags import decode, read_bag

    truth = {}
    for m in read_bag(CH10 / "accel_12km_truth"):
        truth.setdefault(m.timestamp, {})[m.topic.rsplit("/", 1)[1]] = decode(m).data
    assert len(listen.air) == steps
    for msg in listen.air:
        stamp = msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec
        want = truth[stamp]
        assert (msg.mach, msg.density, msg.altitude) == pytest.approx(
            (want["mach"], want["density"], want["altitude"]), rel=1e-13)
    assert monitor.poll() is None and bridge.poll() is None


@pytest.mark.slow
def test_damaged_recording_played_from_file_says_what_it_refused(ros_node_factory, rclpy_node):
    """damaged.c10 played from file at five times its speed: WARN naming refused words by
    reason and the time gap, then ERROR naming the truncated packet's byte offset."""
    ros_node_factory("ch10_bridge", [], {"source": "file",
                                         "file_path": str(CH10 / "damaged.c10"), "rate": 5.0,
                                         "diagnostics_period": 0.2, "stale_timeout": 60.0})
    listen = _listener(rclpy_node)
    assert listen.wait_until(lambda: listen.bridge and listen.bridge[-1][0] == "ERROR", 60.0), \
        (listen.bridge[-3:], ros_node_factory.logs())
    level, message, values = listen.bridge[-1]
    assert "recording damaged" in message and "byte offset 7128: truncated packet" in message
    warned = " ".join(m for lv, m, _ in listen.bridge if lv == "WARN")
    for reason in ("failure warning", "no computed data", "functional test", "parity",
                   "no time packet for over 1.5 s"):
        assert reason in warned, (reason, warned)
    assert int(values["refused_parity"]) == 4 and int(values["refused_failure_warning"]) == 3
    assert int(values["refused_no_computed_data"]) == 5
    assert int(values["refused_functional_test"]) == 2


@pytest.mark.parametrize("overrides, says", [
    ({"source": "file"}, "file_path = '': source file needs a recording"),
    ({"map_path": "config/telemetry/no_such_map.yaml"}, "map_path"),
    ({"port": 0}, "Parameter port out of range. Min: 1, Max: 65535, value: 0"),
])
def test_bad_parameters_are_one_line_and_exit_2(ros_domain, overrides, says, tmp_path):
    from flutter_ros.processes import start_node

    log = tmp_path / "bridge.log"
    proc = start_node("ch10_bridge", ros_domain, [], overrides, log_path=log)
    assert proc.wait(60) == 2
    text = log.read_text()
    errors = [line for line in text.splitlines() if line.startswith("ch10_bridge: error:")]
    assert len(errors) == 1 and says in errors[0] and "Traceback" not in text, text


def test_bad_map_encoding_is_one_line(ros_domain, tmp_path):
    from flutter_ros.processes import start_node

    bad = tmp_path / "map.yaml"
    bad.write_text((REPO / "config" / "telemetry" / "air_data_arinc429.yaml").read_text()
                   .replace("encoding: bnr", "encoding: bnx", 1))
    log = tmp_path / "bridge.log"
    proc = start_node("ch10_bridge", ros_domain, [], {"map_path": str(bad)}, log_path=log)
    assert proc.wait(60) == 2
    text = log.read_text()
    assert "ch10_bridge: error:" in text and "encoding = 'bnx'" in text
    assert "Traceback" not in text


def test_a_map_label_that_never_comes_is_a_warning(ros_node_factory, rclpy_node, tmp_path):
    """A map naming label 216 for the static pressure, on a recording that sends 217: the
    bridge keeps publishing (density from the pressure altitude) and WARNs naming what has
    not come."""
    bad = tmp_path / "map.yaml"
    bad.write_text((REPO / "config" / "telemetry" / "air_data_arinc429.yaml").read_text()
                   .replace('label: "217"', 'label: "216"'))
    ros_node_factory("ch10_bridge", [], {"source": "file", "map_path": str(bad),
                                         "file_path": str(CH10 / "leave_table.c10"),
                                         "rate": 4.0, "diagnostics_period": 0.2,
                                         "stale_timeout": 1.0})
    listen = _listener(rclpy_node)
    assert listen.wait_until(lambda: any("not come" in m for _, m, _ in listen.bridge), 60.0), \
        (listen.bridge[-3:], ros_node_factory.logs())
    level, message, values = next(b for b in listen.bridge if "not come" in b[1])
    assert level == "WARN" and "static_pressure (ARINC 429 label 216 on channel 3)" in message
    assert int(values["air_data_published"]) > 0
