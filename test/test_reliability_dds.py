"""Reliability (issue 6) through DDS: the real monitor process, loopback, own domain.

- a bounded, seeded stream of bad and good samples (sim time, so the receipt times —
  and with them staleness, out-of-order and duplicated stamps — are set by the test);
- an input publisher whose node is destroyed (its DDS participant leaves) and comes back;
- bad tables offered to a running monitor, by announcement and by parameter.

Every expectation comes from the sample or table definition and the monitor's contract in
docs/ROS.md (which input is bad, how old the missing input is, which file is broken), never
from the node's own output. Figures are printed (``-s``) and kept in docs/RELIABILITY.md.
"""
from __future__ import annotations

import json
import math
import random
import shutil
import time
from collections import Counter
from pathlib import Path

import pytest

SEED = 20261213
N_SAMPLES = 300
STEP_NS = 100_000_000               # 0.1 s of sim time between samples
SIM_TIMEOUT = 0.45                  # s: stale_timeout of the stream test (not a multiple of 0.1)
NO_ANSWER_WAIT = 0.10               # s of wall time to wait for an answer that must not come

# Bad values per input and what the contract (docs/ROS.md, levels) says about them.
BAD = {
    "mach": [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.5, -1e308, 5e-324,
             2.2250738585072014e-308, 1e-300, 0.8, 1.0, 1.2 - 1e-7, 3.0 + 1e-7, 1e300, 1e308],
    "density": [math.nan, math.inf, -math.inf, 0.0, -0.0, -0.4, 5e-324,
                2.2250738585072014e-308, 9.99e-7, 2.0000001, 1e300, 1e308],
    "altitude": [math.nan, math.inf, -math.inf, 1e308, -1e308, -611.0, 86001.0],
}
#: altitudes that are odd but valid (inside the 1976 atmosphere's -610..86 000 m)
ODD_VALID_ALTITUDES = [0.0, -0.0, 5e-324, 2.2250738585072014e-308, -600.0]


def expected_for_bad(name, value):
    """The word the ERROR message must contain for input ``name`` = ``value`` (contract:
    non-finite or non-physical input, subsonic Mach, Mach outside the table)."""
    if name == "mach" and math.isfinite(value) and 0.0 < value <= 1.0:
        return "subsonic"
    if name == "mach" and math.isfinite(value) and value > 1.0:
        return "outside the table"
    return "non-physical input"


def value_named(message, name, value):
    """The message names the input and its value (repr, or %g as the monitor prints)."""
    return name in message and (repr(value) in message or format(value, "g") in message)


def isa_speed_of_sound(h):
    from test_reliability_monitor_fuzz import isa_speed_of_sound as isa

    return isa(h)


def monitor_statuses(probe):
    """(stamp ns, level name, key-values, message) of every flutter-margin status."""
    from flutter_ros.diagnostics import STATUS_NAME, level_name, status_values

    return [(d.header.stamp.sec * 1_000_000_000 + d.header.stamp.nanosec, level_name(s.level),
             status_values(s), s.message)
            for d in probe.diagnostics for s in d.status if s.name == STATUS_NAME]


def build_stream(rng):
    """The seeded stream: a list of samples, each a dict with the sim clock (ns), the
    values sent (an input left out is not sent), and what must come back:
    ("valid",) OK/WARN with a finite margin; ("bad", name, word) ERROR without margin;
    ("stale", name) STALE naming it; ("none",) no answer at all."""
    from solver_core.flutter import standard_atmosphere

    samples = []
    clock = 100 * 1_000_000_000
    mach, alt = 1.6, 13000.0
    heard = {"density": None, "altitude": None}     # clock of the last value sent
    last_complete = False

    def flight():
        nonlocal mach, alt
        mach = min(2.1, max(1.5, mach + rng.uniform(-0.01, 0.012)))
        alt = min(16000.0, max(11000.0, alt + rng.uniform(-30.0, 30.0)))
        density = standard_atmosphere(alt)[2] * (1.0 + rng.uniform(-0.01, 0.01))
        return {"mach": mach, "density": density, "altitude": alt}

    def add(kind, values, expect, advance=True):
        nonlocal clock, last_complete
        if advance:
            clock += STEP_NS
        samples.append({"kind": kind, "clock": clock, "values": values, "expect": expect})
        for n in heard:
            if n in values:
                heard[n] = clock
        last_complete = "density" in values and "altitude" in values

    while len(samples) < N_SAMPLES:
        r = rng.random()
        if len(samples) >= N_SAMPLES - 5 or r < 0.42:
            add("valid", flight(), ("valid",))
        elif r < 0.47:
            values = flight()
            values["altitude"] = rng.choice(ODD_VALID_ALTITUDES)
            values["mach"] = min(values["mach"], 1.8)
            values["density"] = min(values["density"], 0.25)
            add("odd altitude", values, ("valid",))
        elif r < 0.80:
            values = flight()
            name = rng.choice(list(BAD))
            values[name] = rng.choice(BAD[name])
            add(f"bad {name}", values, ("bad", name, expected_for_bad(name, values[name])))
        elif r < 0.85:
            clock -= rng.choice([3, 10, 50]) * STEP_NS      # the clock goes back (then +0.1 s)
            add("backwards stamp", flight(), ("valid",))
        elif r < 0.89 and samples:
            add("same stamp", flight(), ("valid",), advance=False)
        elif r < 0.94 and last_complete:
            previous = samples[-1]["values"]
            add("duplicated mach", {"mach": previous["mach"]}, ("none",), advance=False)
        elif samples and len(samples) < N_SAMPLES - 15:
            missing = rng.choice(["density", "altitude"])
            for _ in range(rng.randint(4, 8)):
                values = flight()
                del values[missing]
                age = (clock + STEP_NS - heard[missing]) / 1e9
                add(f"{missing} missing", values,
                    ("stale", missing) if age > SIM_TIMEOUT else ("none",))
            add("valid after a gap", flight(), ("valid",))
    return samples[:N_SAMPLES]


@pytest.mark.ros
@pytest.mark.slow
def test_seeded_stream_of_bad_and_good_samples_through_dds(ros_node_factory, rclpy_node):
    """300 samples (seed SEED) in lockstep into a monitor process on the bundled table,
    config/monitor.yaml plus sim time (the test publishes /clock), reliable inputs and a
    0.45 s timeout. Each sample gets exactly the answer its definition calls for, stamped
    with its sim time; the process is alive at the end; /flutter/margin got exactly one
    value per valid sample."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from conftest import Probe
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT

    probe = Probe(rclpy_node)
    clock_pub = rclpy_node.create_publisher(Clock, "/clock",
                                            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    proc = ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides={"table_path": str(DEFAULT_TABLE), "use_sim_time": True,
                                       "input_qos": "reliable", "input_depth": 1000,
                                       "stale_timeout": SIM_TIMEOUT})
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: clock_pub.get_subscription_count() > 0, 30.0)
    samples = build_stream(random.Random(SEED))
    started = time.monotonic()
    published_clock = None
    tally, wall = Counter(), {}
    answered_valid = 0
    for i, sample in enumerate(samples):
        sent = time.monotonic()
        if sample["clock"] != published_clock:
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(sample["clock"], 1_000_000_000)
            clock_pub.publish(msg)
            published_clock = sample["clock"]
            time.sleep(0.004)           # the clock ahead of the data (as flutter-replay)
        values = sample["values"]
        for name in ("density", "altitude"):
            if name in values:
                probe.pubs[name].publish(probe.Float64(data=float(values[name])))
        time.sleep(0.002)               # Mach last, as flutter-replay
        probe.pubs["mach"].publish(probe.Float64(data=float(values["mach"])))
        before = len(monitor_statuses(probe))
        expect = sample["expect"]
        tally[sample["kind"]] += 1
        context = (i, sample, ros_node_factory.logs)
        if expect[0] == "none":
            probe.spin(NO_ANSWER_WAIT)
            assert len(monitor_statuses(probe)) == before, (context, monitor_statuses(probe)[before:])
            continue
        assert probe.wait_until(lambda: len(monitor_statuses(probe)) > before,
                                300.0 if i == 0 else 10.0), (context, ros_node_factory.logs())
        wall.setdefault(sample["kind"], []).append(time.monotonic() - sent)
        stamp, level, kv, message = monitor_statuses(probe)[before]
        assert stamp == sample["clock"], (context, stamp, message)
        assert "margin" not in kv or expect[0] == "valid", (context, message)
        if expect[0] == "stale":
            assert level == "STALE" and expect[1] in message, (context, message)
            continue
        for name, value in values.items():       # the answer is about this very sample
            got = kv[f"input_{name}"]
            assert (math.isnan(got) and math.isnan(value)) or got == value, (context, name, got)
        if expect[0] == "bad":
            _, name, word = expect
            assert level == "ERROR" and kv["trusted"] is False, (context, level, message)
            assert word in message and value_named(message, name, values[name]), (context, message)
            continue
        assert level in ("OK", "WARN"), (context, level, message)
        margin = kv["margin"]
        assert math.isfinite(margin) and margin > 0.0 and kv["trusted"] is True, (context, message)
        true_airspeed = values["mach"] * isa_speed_of_sound(values["altitude"])
        assert kv["true_airspeed"] == pytest.approx(true_airspeed, rel=1e-6), context
        answered_valid += 1
    elapsed = time.monotonic() - started
    probe.spin(0.5)
    expected_answers = sum(s["expect"][0] != "none" for s in samples)
    assert len(monitor_statuses(probe)) == expected_answers, "an answer nobody asked for"
    assert len(probe.floats["/flutter/margin"]) == answered_valid
    assert proc.poll() is None, ros_node_factory.logs()
    outcome = Counter(s["expect"][0] for s in samples)
    print(f"\nDDS stream: {len(samples)} samples in {elapsed:.1f} s (seed {SEED}); kinds "
          f"{dict(sorted(tally.items()))}; expected {dict(outcome)}; margins {answered_valid}; "
          f"median wall time to the answer (ms) "
          f"{ {k: round(1e3 * sorted(v)[len(v) // 2], 1) for k, v in sorted(wall.items())} }")


class Source:
    """One input publisher in a node and DDS participant of its own (own rclpy context),
    so that destroying it makes the publisher leave the DDS graph, not merely go quiet."""

    def __init__(self, name):
        import rclpy
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64

        self.context = rclpy.context.Context()
        rclpy.init(args=[], context=self.context)
        self.node = Node(f"{name}_source_{int(time.monotonic() * 1e3) % 100000}",
                         context=self.context)
        self.pub = self.node.create_publisher(Float64, f"/air_data/{name}",
                                              QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.Float64 = Float64

    def publish(self, msg):
        self.pub.publish(msg)

    def get_subscription_count(self):
        return self.pub.get_subscription_count()

    def destroy(self):
        import rclpy

        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


STALE_TIMEOUT = 0.5     # s, the monitor's default
PERIOD = 0.05           # s between samples (20 Hz)
LATENCY_MARGIN = 0.3    # s allowed on top of the contract for DDS and scheduling on 2 busy cores


@pytest.mark.ros
def test_input_publisher_destroyed_gives_stale_in_time_and_recovers(ros_node_factory, probe):
    """Samples at 20 Hz (Mach 1.8, 16 km, standard density: an OK sample) into a monitor
    process (reliable inputs, stale_timeout 0.5 s). The density publisher's node is
    destroyed: STALE naming density must arrive no earlier than 0.5 s after its last value
    and no later than 0.5 s + one sample period + LATENCY_MARGIN (contract: the first Mach
    that finds density older than the timeout answers STALE); no margin is published while
    it is gone; a new density publisher (new node) brings OK answers back. Then the same for
    the Mach publisher, whose silence the watchdog (period timeout/2) must report: STALE
    naming mach within 0.5 s + 0.25 s + LATENCY_MARGIN of its last value."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere

    density = standard_atmosphere(16000.0)[2]
    proc = ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                       "stale_timeout": STALE_TIMEOUT})
    sources = {n: Source(n) for n in ("mach", "density")}
    for name in sources:                 # the probe's own publishers of these two go away
        probe.node.destroy_publisher(probe.pubs[name])
    probe.pubs.update(sources)
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: all(s.get_subscription_count() > 0 for s in sources.values()), 60.0)
    arrivals = []                    # (wall time, level, key-values, message)

    def run(seconds, stop_when=None, skip=()):
        end = time.monotonic() + seconds
        last = {}
        while time.monotonic() < end:
            next_send = time.monotonic() + PERIOD
            for name, value in (("density", density), ("altitude", 16000.0), ("mach", 1.8)):
                if name not in skip:
                    probe.pubs[name].publish(probe.Float64(data=value))
                    last[name] = time.monotonic()
            while time.monotonic() < next_send:
                probe.executor.spin_once(timeout_sec=0.005)
                new = probe.statuses()[len(arrivals):]
                arrivals.extend((time.monotonic(), *s) for s in new)
            if stop_when is not None and stop_when():
                break
        return last

    # cold numba cache: the first answer may take minutes
    run(300.0, stop_when=lambda: any(a[1] in ("OK", "WARN", "ERROR") for a in arrivals))
    assert any(a[1] == "OK" for a in arrivals), (arrivals[-3:], ros_node_factory.logs())
    figures = {}
    for gone, bound in (("density", STALE_TIMEOUT + PERIOD + LATENCY_MARGIN),
                        ("mach", STALE_TIMEOUT + STALE_TIMEOUT / 2 + LATENCY_MARGIN)):
        mark = len(arrivals)
        last = run(1.0)
        assert [a[1] for a in arrivals[mark:]] and all(a[1] == "OK" for a in arrivals[mark:]), \
            arrivals[mark:]
        last_value = last[gone]
        sources[gone].destroy()
        mark = len(arrivals)
        run(STALE_TIMEOUT + 1.5, skip=(gone,))
        # the publisher really left the DDS graph
        assert probe.wait_until(lambda: probe.node.count_publishers(f"/air_data/{gone}") == 0, 5.0)
        stale = [a for a in arrivals[mark:] if a[1] == "STALE" and gone in a[3]]
        assert stale, (gone, arrivals[mark:])
        delay = stale[0][0] - last_value
        assert STALE_TIMEOUT <= delay <= bound, (gone, delay, bound)
        after = arrivals[arrivals.index(stale[0]):]
        assert all(a[1] == "STALE" and "margin" not in a[2] for a in after), after
        margins_before = len(probe.floats["/flutter/margin"])
        # it comes back: a new node, a new publisher
        sources[gone] = Source(gone)
        probe.pubs[gone] = sources[gone]
        back = time.monotonic()
        assert probe.wait_until(lambda: sources[gone].get_subscription_count() > 0, 30.0)
        matched = time.monotonic()
        mark = len(arrivals)
        run(10.0, stop_when=lambda: any(a[1] == "OK" for a in arrivals[mark:]))
        ok = [a for a in arrivals[mark:] if a[1] == "OK"]
        assert ok and "margin" in ok[0][2], arrivals[mark:]
        assert len(probe.floats["/flutter/margin"]) > margins_before
        figures[gone] = (delay, matched - back, ok[0][0] - matched, len(stale))
    for source in sources.values():
        source.destroy()
    assert proc.poll() is None
    print("\npublisher destroyed: " + "; ".join(
        f"{n}: STALE {d:.3f} s after its last value (bound {b:.2f} s), new publisher matched "
        f"in {m:.2f} s, OK {o:.3f} s after the match, {k} STALE answers"
        for (n, (d, m, o, k)), b in zip(figures.items(),
                                        (STALE_TIMEOUT + PERIOD + LATENCY_MARGIN,
                                         STALE_TIMEOUT + STALE_TIMEOUT / 2 + LATENCY_MARGIN))))


def bad_copies_of(table, folder):
    """name -> (path, words one of which the refusal must contain), from the load checks
    of docs/QTABLE_FORMAT.md, each a copy of ``table`` with one thing wrong."""
    import numpy as np

    from test_reliability_tables import members, rewrite

    data = Path(table).read_bytes()
    out = {}
    (folder / "truncated.npz").write_bytes(data[: len(data) // 2])
    out["truncated"] = (folder / "truncated.npz", ("not a Q table",))
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    (folder / "flipped.npz").write_bytes(bytes(flipped))
    out["byte flipped"] = (folder / "flipped.npz", ("damaged", "content_hash mismatch", "not a Q table"))
    nan = members(table)
    nan["Q_real"] = nan["Q_real"].copy()
    nan["Q_real"][1, 2, 0, 0] = np.nan
    rewrite(folder / "nan.npz", nan)                 # re-hashed: only the NaN is wrong
    out["NaN inside"] = (folder / "nan.npz", ("not finite",))
    (folder / "text.npz").write_text("this is not a table\n")
    out["text"] = (folder / "text.npz", ("not a Q table",))
    out["missing"] = (folder / "absent.npz", ("not found",))
    return out


@pytest.mark.ros
def test_bad_table_offered_to_a_running_monitor_keeps_the_good_one_and_says_so(
        ros_node_factory, probe, tmp_path):
    """A monitor process answering from the bundled table is offered bad tables — by
    announcement on /flutter/table (each fault above, plus the good file under a wrong
    hash) and by setting table_path — and must each time keep its table and put an ERROR
    '/monitor: table' status on /diagnostics naming the file and what is wrong (a
    table_path is refused by SetParameters too, with the reason);
    samples are still answered from the good table (its hash), and a good table offered
    last is taken (OK table status)."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from std_msgs.msg import String

    from flutter_ros.diagnostics import level_name, status_values
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.monitor_node import TABLE_STATUS_NAME
    from flutter_ros.qos import TABLE_QOS
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere
    from solver_core.tables import load_table

    good_hash = load_table(DEFAULT_TABLE).content_hash
    ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                     overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                "stale_timeout": 60.0})
    announce = probe.node.create_publisher(String, "/flutter/table", TABLE_QOS)
    probe.wait_for_monitor()
    assert probe.wait_until(lambda: announce.get_subscription_count() > 0, 30.0)
    client = AsyncParameterClient(probe.node, "monitor")
    assert client.wait_for_services(timeout_sec=60.0)
    density = standard_atmosphere(16000.0)[2]
    assert TABLE_STATUS_NAME == "/monitor: table"     # <node>: table (issue 16)

    def table_statuses():
        return [(level_name(s.level), status_values(s), s.message)
                for d in probe.diagnostics for s in d.status if s.name == TABLE_STATUS_NAME]

    def answer_hash():
        before = len(probe.statuses())
        probe.send(1.8, density, 16000.0)
        assert probe.wait_until(lambda: len(probe.statuses()) > before, 300.0), ros_node_factory.logs()
        level, values, message = probe.statuses()[-1]
        assert level == "OK" and "margin" in values, message
        return values["table_hash"]

    assert answer_hash() == good_hash
    good_copy = tmp_path / "good_copy.npz"
    shutil.copyfile(DEFAULT_TABLE, good_copy)
    offers = [(name, path, words, "announcement")
              for name, (path, words) in bad_copies_of(DEFAULT_TABLE, tmp_path).items()]
    offers.append(("wrong announced hash", good_copy, ("differs from the announced",), "announcement"))
    offers += [("truncated by parameter", tmp_path / "truncated.npz", ("not a Q table",), "parameter"),
               ("missing by parameter", tmp_path / "absent.npz", ("not found",), "parameter")]
    for name, path, words, how in offers:
        before = len(table_statuses())
        if how == "announcement":
            # a hash other than the one in use (the monitor ignores a re-announcement of
            # its own table); for the damaged files it is never reached
            digest = "0" * 64 if name == "wrong announced hash" else "f" * 64
            announce.publish(String(data=json.dumps({"path": str(path), "content_hash": digest})))
        else:
            future = client.set_parameters([Parameter("table_path", value=str(path))])
            assert probe.wait_until(future.done, 30.0)
            # issue 16: refused by SetParameters itself, with the reason, so the parameter
            # keeps naming the table in use
            result = future.result().results[0]
            assert not result.successful, name
            assert result.reason.startswith(f"parameter table_path = {str(path)!r}: "), result.reason
            assert any(w in result.reason for w in words), (name, result.reason)
        assert probe.wait_until(lambda: len(table_statuses()) > before, 30.0), (name, ros_node_factory.logs())
        level, values, message = table_statuses()[-1]
        assert level == "ERROR", (name, message)
        assert str(path) in message and values["table_path"] == str(path), (name, message)
        assert any(w in message for w in words), (name, words, message)
        assert f"keeping {good_hash[:12]}" in message and values["table_hash_in_use"] == good_hash
        assert answer_hash() == good_hash, name            # still answering from the good one
    # a good table (another file, same content) is still taken after all that
    before = len(table_statuses())
    future = client.set_parameters([Parameter("table_path", value=str(good_copy))])
    assert probe.wait_until(future.done, 30.0)
    assert future.result().results[0].successful
    assert probe.wait_until(lambda: len(table_statuses()) > before, 60.0)
    level, values, message = table_statuses()[-1]
    assert level == "OK" and values["table_path"] == str(good_copy.resolve()), message
    assert answer_hash() == good_hash
    print(f"\nbad tables offered over DDS: {len(offers)} refused with an ERROR table status, "
          f"the good table kept every time")


@pytest.mark.parametrize("mach", [3.0 + 1e-7, 1.2 - 1e-7])
def test_mach_just_outside_the_table_is_named_with_its_value(mach):
    """Seen in the DDS stream above: Mach 3.0000001 is answered "mach = 3 outside the
    table [1.2, 3]". The value named must be the one received (no ROS needed to show it)."""
    import re

    from test_reliability_monitor_fuzz import MACH_RANGE, PistonSection

    from flutter_ros.monitor_core import ERROR, MonitorCore, MonitorSettings
    from solver_core.flutter import standard_atmosphere

    core = MonitorCore(PistonSection(), MonitorSettings(), standard_atmosphere, start_time=0.0)
    core.on_input("density", 0.3, 0.0)
    core.on_input("altitude", 10000.0, 0.0)
    answer = core.on_input("mach", mach, 0.01)
    assert answer.level == ERROR and "outside the table" in answer.message
    named = float(re.search(r"mach = (\S+)", answer.message).group(1))
    assert not MACH_RANGE[0] <= named <= MACH_RANGE[1], answer.message


@pytest.mark.ros
def test_method_change_after_a_refused_table_path_applies_to_the_table_in_use(tmp_path, ros_domain):
    """docs/ROS.md: a refused table leaves the old one in use, and changing flutter_method
    at run time reloads (the table in use) with the new method. In this process, the real
    MonitorNode, nothing spun."""
    import rclpy
    from rclpy.parameter import Parameter

    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.monitor_node import MonitorNode

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        node = MonitorNode(context=context,
                           parameter_overrides=[Parameter("table_path", value=str(DEFAULT_TABLE))])
        try:
            good = node.core.solver
            node.set_parameters([Parameter("table_path", value=str(tmp_path / "absent.npz"))])
            assert node.core.solver is good                 # refused, the good one stays
            node.set_parameters([Parameter("flutter_method", value="k")])
            assert node.core.solver.method == "k"
            assert node.core.solver.content_hash == good.content_hash
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
