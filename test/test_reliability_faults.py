"""Reliability (issue 6), faults through DDS: processes killed with SIGKILL, a free-running
best-effort stream. The real monitor process, loopback, own domain.

- an input publisher *process* (test/air_data_source.py) SIGKILLed: no clean shutdown, its
  DDS participant just vanishes (it stays in the graph until its lease runs out);
- a free-running seeded stream of good and bad samples at 200 Hz over best-effort
  (sensor_data) QoS: losses allowed, so every expectation is per answer;
- the monitor itself SIGKILLed and restarted several times during a 20 Hz feed.

Expectations come from the monitor's contract (docs/ROS.md: pairing, staleness, levels, the
counts on every status) and from what the test sent, never from the node's own output.
Figures are printed (``-s``) and kept in docs/RELIABILITY.md.
"""
from __future__ import annotations

import math
import os
import random
import signal
import statistics
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

from air_data_source import read_log

HERE = Path(__file__).resolve().parent
STALE_TIMEOUT = 0.5     # s, the monitor's default
LATENCY_MARGIN = 0.3    # s allowed on top of the contract for DDS and scheduling on 2 busy cores


@pytest.fixture
def source_factory(ros_domain, tmp_path):
    """Starts test/air_data_source.py processes in the session's domain; SIGKILLs every one
    still running after the test. ``start(rate, qos, **values)`` -> (Popen, event file)."""
    from flutter_ros.processes import ros_environment

    started = []

    def start(rate, qos="reliable", **values):
        log = tmp_path / f"source-{len(started)}.events"
        err = open(tmp_path / f"source-{len(started)}.stderr", "wb")
        cmd = [sys.executable, str(HERE / "air_data_source.py"), "--log", str(log),
               "--rate", repr(float(rate)), "--qos", qos]
        cmd += [f"{name}={value!r}" for name, value in values.items()]
        try:
            proc = subprocess.Popen(cmd, env=ros_environment(ros_domain), stdout=subprocess.DEVNULL,
                                    stderr=err, start_new_session=True)
        finally:
            err.close()
        started.append(proc)
        return proc, log

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)


def sigkill(proc):
    """SIGKILL ``proc`` (a child of this test) and reap it; returns the time of the kill."""
    killed = time.monotonic()
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    assert proc.returncode == -signal.SIGKILL
    return killed


# (killed input, its rate, the other inputs and their rate, bound of the STALE delay)
# density: the first Mach that finds density older than the timeout answers STALE, so
#   delay <= timeout + one Mach period (20 Hz) + one source period (the last round may be
#   missing from the event file) + LATENCY_MARGIN;
# mach: the watchdog (period timeout/2) answers STALE once Mach is older than the timeout:
#   delay <= timeout + timeout/2 + one source period + LATENCY_MARGIN.
KILL_CASES = {
    "density": (50.0, ("altitude", "mach"), 20.0, STALE_TIMEOUT + 1 / 20.0 + 1 / 50.0 + LATENCY_MARGIN),
    "mach": (20.0, ("density", "altitude"), 50.0, STALE_TIMEOUT + STALE_TIMEOUT / 2 + 1 / 20.0 + LATENCY_MARGIN),
}


LEASE_CASE = "density"      # the case that waits for the dead participant to leave the graph


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize("killed", list(KILL_CASES))
def test_input_publisher_process_sigkilled_gives_stale_in_time_and_recovers(
        killed, ros_node_factory, probe, source_factory):
    """An OK flight point (Mach 1.8, 16 km, standard density) into a monitor process
    (config/monitor.yaml, reliable inputs, stale_timeout 0.5 s). Input ``killed`` comes from
    a separate publisher process, the others from this test. The process is SIGKILLed:
    STALE naming that input must come no earlier than the timeout after its last value and
    no later than the bound above; from the first STALE on only STALE, no margin, until a
    new publisher process brings OK answers with a margin back. The margins on
    /flutter/margin are exactly those of the trusted answers, and no input message served
    two judged answers (so after the kill only the sample its last value closed is judged,
    pairing rule 3). The dead participant stays in the DDS graph
    until its lease runs out (LEASE_CASE waits for that, up to 30 s; figure printed)."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere

    source_rate, own_inputs, own_rate, bound = KILL_CASES[killed]
    flight = {"mach": 1.8, "density": standard_atmosphere(16000.0)[2], "altitude": 16000.0}
    proc = ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                       "stale_timeout": STALE_TIMEOUT})
    probe.node.destroy_publisher(probe.pubs.pop(killed))     # only the process publishes it
    source, events = source_factory(source_rate, **{killed: flight[killed]})
    probe.wait_for_monitor()
    topic = f"/air_data/{killed}"
    arrivals = []       # (wall time, level, key-values, message)

    def run(seconds, stop_when=None):
        end = time.monotonic() + seconds
        next_send = time.monotonic()
        while time.monotonic() < end:
            if time.monotonic() >= next_send:
                for name in own_inputs:         # Mach (if ours) last
                    probe.pubs[name].publish(probe.Float64(data=flight[name]))
                next_send += 1.0 / own_rate
            probe.executor.spin_once(timeout_sec=0.002)
            arrivals.extend((time.monotonic(), *s) for s in probe.statuses()[len(arrivals):])
            if stop_when is not None and stop_when():
                return True
        return False

    # cold numba cache: the first answer may take minutes
    assert run(300.0, stop_when=lambda: any(a[1] == "OK" for a in arrivals)), \
        (arrivals[-3:], ros_node_factory.logs())
    mark = len(arrivals)
    run(1.0)
    assert arrivals[mark:] and all(a[1] == "OK" for a in arrivals[mark:]), arrivals[mark:]
    assert probe.node.count_publishers(topic) == 1

    killed_at = sigkill(source)
    last_value = read_log(events)[1][-1][1]
    mark = len(arrivals)
    run(STALE_TIMEOUT + 1.5)
    after_kill = arrivals[mark:]
    stale = [a for a in after_kill if a[1] == "STALE" and killed in a[3]]
    assert stale, (killed, after_kill)
    delay = stale[0][0] - last_value
    assert STALE_TIMEOUT <= delay <= bound, (killed, delay, bound)
    first_stale = after_kill.index(stale[0])
    assert all(a[1] == "STALE" and "margin" not in a[2] for a in after_kill[first_stale:]), after_kill
    # SIGKILL: no goodbye, the dead participant is still in the graph
    still_in_graph = probe.node.count_publishers(topic) == 1

    # a new publisher process
    source, events = source_factory(source_rate, **{killed: flight[killed]})
    started = time.monotonic()
    mark = len(arrivals)
    assert run(60.0, stop_when=lambda: any(a[1] == "OK" for a in arrivals[mark:])), \
        (arrivals[-3:], ros_node_factory.logs())
    back = arrivals[mark:]
    first_ok = next(a for a in back if a[1] == "OK")
    assert "margin" in first_ok[2] and first_ok[2]["trusted"] is True, first_ok
    assert all(a[1] == "STALE" and "margin" not in a[2] for a in back[:back.index(first_ok)]), back
    mark = len(arrivals)
    run(1.0)
    assert arrivals[mark:] and all(a[1] == "OK" for a in arrivals[mark:]), arrivals[mark:]
    matched = read_log(events)[0]
    assert matched is not None

    # how long the killed participant stays in the graph (its lease; figure only, waited
    # for in one case): answers stay OK when it finally leaves
    gone = None
    if still_in_graph and killed == LEASE_CASE:
        mark = len(arrivals)
        if run(30.0, stop_when=lambda: probe.node.count_publishers(topic) == 1):
            gone = time.monotonic() - killed_at
            run(0.5)
        assert all(a[1] == "OK" for a in arrivals[mark:]), arrivals[mark:]
    # the new publisher process still feeds the monitor: stop it, so that no answer is half
    # delivered (its margin published before its status) when the two are compared
    source.terminate()
    source.wait(10)
    probe.spin(1.0)
    assert proc.poll() is None, ros_node_factory.logs()
    trusted = [v["margin"] for _, v, _ in probe.statuses() if v.get("trusted")]
    assert probe.floats["/flutter/margin"] == trusted
    # pairing rule 3: a value never serves two samples (the values are all equal, their
    # receipt times tell the messages apart), also around the kill
    judged = [v for lv, v, _ in probe.statuses() if lv != "STALE"]
    for name in flight:
        times = [v[f"input_{name}_time"] for v in judged]
        assert len(set(times)) == len(times), name
    lease = ("left the graph at once" if not still_in_graph else
             f"left the graph {gone:.1f} s after the kill" if gone is not None else
             "still in the graph at the end" if killed != LEASE_CASE else
             "still in the graph 30 s after the recovery")
    print(f"\n{killed} publisher process SIGKILLed: STALE {delay:.3f} s after its last value "
          f"(bound {bound:.3f} s), {len(stale)} STALE answers in {STALE_TIMEOUT + 1.5:g} s; new "
          f"process matched {matched - started:.2f} s after its start, first OK "
          f"{first_ok[0] - matched:.3f} s after the match; the dead participant {lease}")


STREAM_SEEDS = (20261213, 20261214)
STREAM_RATE = 200.0     # Hz, free-running (no waiting for answers)
STREAM_SECONDS = 3.0


def build_free_stream(rng, n):
    """``n`` samples (dicts input -> value; an input left out is not sent) of a random-walk
    flight (Mach 1.5-2.1, 13.5-17 km, standard density +-1 %: margins above 0.25 on the
    bundled table with config/monitor.yaml) in which every valid value occurs once per input, so an answer's input
    values say which samples they came from; about 35 % carry one bad value (BAD of
    test_reliability_dds), 10 % lack density or altitude."""
    from solver_core.flutter import standard_atmosphere
    from test_reliability_dds import BAD

    mach, alt = 1.8, 15000.0
    seen = {name: set() for name in ("mach", "density", "altitude")}
    samples = []

    def unique(name, value):
        while value in seen[name]:
            value = math.nextafter(value, math.inf)
        seen[name].add(value)
        return value

    while len(samples) < n:
        mach = min(2.1, max(1.5, mach + rng.uniform(-0.01, 0.01)))
        alt = min(17000.0, max(13500.0, alt + rng.uniform(-30.0, 30.0)))
        values = {"mach": unique("mach", mach), "altitude": unique("altitude", alt),
                  "density": unique("density", standard_atmosphere(alt)[2]
                                    * (1.0 + rng.uniform(-0.01, 0.01)))}
        r = rng.random()
        if r < 0.35:
            name = rng.choice(list(BAD))
            values[name] = rng.choice(BAD[name])
        elif r < 0.45:
            del values[rng.choice(["density", "altitude"])]
        samples.append(values)
    return samples


def bad_inputs(values):
    """Names of the inputs of ``values`` that the contract (docs/ROS.md, levels) calls bad:
    non-finite, non-physical (Mach <= 0, density outside [1e-6, 2] kg/m^3, altitude
    outside -610..86 000 m), subsonic, or outside the table's Mach range [1.2, 3.0]."""
    bad = []
    m, d, h = values["mach"], values["density"], values["altitude"]
    if not (math.isfinite(m) and 1.2 <= m <= 3.0):
        bad.append("mach")
    if not (math.isfinite(d) and 1e-6 <= d <= 2.0):
        bad.append("density")
    if not (math.isfinite(h) and -610.0 <= h <= 86000.0):
        bad.append("altitude")
    return bad


@pytest.mark.ros
@pytest.mark.slow
def test_free_running_best_effort_stream_judged_per_answer(ros_node_factory, rclpy_node):
    """Two seeded streams (STREAM_SEEDS), each STREAM_SECONDS at STREAM_RATE, free-running
    over best-effort (sensor_data) QoS into one monitor process (config/monitor.yaml: its
    default input_qos is sensor_data; stale_timeout 0.5 s). Losses and superseded samples
    are allowed, so each answer is judged by the input values it names (each valid value
    was sent once, on one topic): values that were never sent -> fail; a bad value among
    them -> ERROR, untrusted, no margin, the message naming a bad input and its value;
    all valid -> OK/WARN, trusted, finite margin > 0, true airspeed M a(h) of an independent
    ISA; STALE -> no margin. No valid value serves two judged answers (pairing rule 3). The
    margins on /flutter/margin are exactly those of the trusted answers; the counts on the
    final status add up (received = answered + dropped, received <= sent); the process is
    alive at the end and exits 0 on SIGINT. Figures printed: sent, received (lost on the
    way), answered, dropped, latency."""
    from conftest import Probe
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT, stop_node
    from solver_core.flutter import standard_atmosphere
    from test_reliability_dds import expected_for_bad, monitor_statuses, value_named
    from test_reliability_monitor_fuzz import isa_speed_of_sound

    probe = Probe(rclpy_node, reliable=False)
    proc = ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                            overrides={"table_path": str(DEFAULT_TABLE),
                                       "stale_timeout": STALE_TIMEOUT})
    probe.wait_for_monitor()
    receipt = []        # wall time (time.time(), the monitor's clock too) each status arrived

    def spin_once(timeout):
        probe.executor.spin_once(timeout_sec=timeout)
        receipt.extend([time.time()] * (len(probe.diagnostics) - len(receipt)))

    # warm-up (cold numba cache: minutes), a value outside every stream
    warm = {"mach": 1.45, "density": standard_atmosphere(16000.0)[2], "altitude": 16000.0}
    end = time.monotonic() + 300.0
    while not any(v.get("trusted") for _, v, _ in probe.statuses()) and time.monotonic() < end:
        probe.send(warm["mach"], warm["density"], warm["altitude"])
        for _ in range(10):
            spin_once(0.01)
    assert any(v.get("trusted") for _, v, _ in probe.statuses()), \
        (probe.statuses()[-3:], ros_node_factory.logs())
    probe.spin(STALE_TIMEOUT + 0.5)             # the watchdog's STALE after the warm-up
    receipt.extend([time.time()] * (len(probe.diagnostics) - len(receipt)))

    figures = []
    for seed in STREAM_SEEDS:
        samples = build_free_stream(random.Random(seed), int(STREAM_RATE * STREAM_SECONDS))
        origin = {name: {s[name]: i for i, s in enumerate(samples)
                         if name in s and not bad_inputs({**warm, name: s[name]})}
                  for name in ("mach", "density", "altitude")}
        sent_bad = {name: [s[name] for s in samples if name in s and s[name] not in origin[name]]
                    for name in origin}
        mark = len(probe.diagnostics)
        before = monitor_statuses(probe)[-1][2]
        t0 = time.perf_counter()
        for i, values in enumerate(samples):
            while time.perf_counter() < t0 + i / STREAM_RATE:
                spin_once(0.0)
            for name in ("density", "altitude", "mach"):
                if name in values:
                    probe.pubs[name].publish(probe.Float64(data=float(values[name])))
        sent_for = time.perf_counter() - t0

        def stream_answers():
            """(stamp ns, level, key-values, message, wall time received) since ``mark``."""
            from flutter_ros.diagnostics import STATUS_NAME, level_name, status_values

            return [(d.header.stamp.sec * 1_000_000_000 + d.header.stamp.nanosec,
                     level_name(st.level), status_values(st), st.message, receipt[mark + j])
                    for j, d in enumerate(probe.diagnostics[mark:len(receipt)])
                    for st in d.status if st.name == STATUS_NAME]

        def settled():
            # the watchdog's STALE, stale_timeout after the last Mach, carries the final counts
            return any(lv == "STALE" and "mach" in msg for _, lv, _, msg, _ in stream_answers())

        end = time.monotonic() + 30.0
        while not settled() and time.monotonic() < end:
            spin_once(0.01)
        assert settled(), (monitor_statuses(probe)[-3:], ros_node_factory.logs())
        answers = stream_answers()
        final = answers[-1][2]
        tally, used, spread, latency = Counter(), Counter(), [], []
        for stamp, level, kv, message, got_at in answers:
            context = (seed, level, message, {n: kv.get(f"input_{n}") for n in origin})
            if level == "STALE":
                assert "margin" not in kv and kv["trusted"] is False, context
                tally["STALE"] += 1
                continue
            latency.append(got_at - stamp * 1e-9)
            inputs = {n: kv[f"input_{n}"] for n in origin}
            for name, value in inputs.items():       # a value that was sent on that topic
                assert value in origin[name] or any(
                    value == b or (math.isnan(value) and math.isnan(b)) for b in sent_bad[name]), \
                    (context, name)
            bad = bad_inputs(inputs)
            if bad:
                assert level == "ERROR" and kv["trusted"] is False and "margin" not in kv, context
                assert any(expected_for_bad(n, inputs[n]) in message
                           and value_named(message, n, inputs[n]) for n in bad), context
                tally["ERROR (bad input)"] += 1
            else:
                assert level in ("OK", "WARN") and kv["trusted"] is True, context
                assert math.isfinite(kv["margin"]) and kv["margin"] > 0.0, context
                tas = inputs["mach"] * isa_speed_of_sound(inputs["altitude"])
                assert kv["true_airspeed"] == pytest.approx(tas, rel=1e-6), context
                tally[level] += 1
            indices = [origin[n][v] for n, v in inputs.items() if v in origin[n]]
            for name, value in inputs.items():
                if value in origin[name]:
                    used[(name, value)] += 1
            spread.append(max(indices) - min(indices) if indices else 0)
        twice = [k for k, c in used.items() if c > 1]
        assert not twice, twice[:5]
        received = final["samples_received"] - before["samples_received"]
        answered = final["samples_answered"] - before["samples_answered"]
        superseded = final["dropped_superseded"] - before["dropped_superseded"]
        incomplete = final["dropped_incomplete"] - before["dropped_incomplete"]
        sent_mach = sum("mach" in s for s in samples)
        assert final["samples_received"] == final["samples_answered"] + final["dropped_samples"]
        assert 0 < received <= sent_mach and received == answered + superseded + incomplete
        judged = sum(v for k, v in tally.items() if k != "STALE")
        assert judged <= answered
        latency.sort()
        figures.append(
            f"seed {seed}: {len(samples)} samples in {sent_for:.2f} s ({sent_mach} Mach values), "
            f"received {received} (lost on the way {sent_mach - received}), answered {answered} "
            f"({dict(sorted(tally.items()))}), dropped {superseded + incomplete} (superseded "
            f"{superseded}, incomplete {incomplete}); answers mixing cycles "
            f"{sum(s > 0 for s in spread)} (max index spread {max(spread, default=0)}); latency "
            f"Mach receipt -> answer p50 {1e3 * latency[len(latency) // 2]:.1f} ms, max "
            f"{1e3 * latency[-1]:.1f} ms")
        probe.spin(0.3)
    probe.spin(0.3)
    trusted = [kv["margin"] for _, _, kv, _ in monitor_statuses(probe) if kv.get("trusted")]
    assert probe.floats["/flutter/margin"] == trusted
    assert proc.poll() is None, ros_node_factory.logs()
    assert stop_node(proc) == 0, ros_node_factory.logs()
    print("\nfree-running best-effort stream at "
          f"{STREAM_RATE:g} Hz: " + "; ".join(figures))


RESTARTS = 5
FEED_RATE = 20.0            # Hz
RESTART_BOUND = 30.0        # s from the new process' start to its first answer (measured 3-5 s)


@pytest.mark.ros
@pytest.mark.slow
def test_monitor_sigkilled_and_restarted_during_a_feed(ros_node_factory, probe):
    """A 20 Hz feed of an OK flight point (Mach 1.8, 16 km, standard density) runs all the
    time; the monitor process (config/monitor.yaml, sensor_data inputs) is SIGKILLed at a
    seeded random moment 0.5-1.5 s after answering again and a new one is started at once,
    RESTARTS times. Each new process must answer within RESTART_BOUND s of its start, its
    first answer OK with a margin (a complete valid sample; a first Mach that finds density
    or altitude not yet matched is dropped, not STALE: inputs never heard are judged from the
    first input). The margins on /flutter/margin are exactly those of the trusted answers.
    Figures printed: time to the first answer after each restart, median and max."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere

    flight = (1.8, standard_atmosphere(16000.0)[2], 16000.0)
    params = dict(params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                  overrides={"table_path": str(DEFAULT_TABLE), "stale_timeout": STALE_TIMEOUT})
    proc = ros_node_factory("monitor", **params)
    probe.wait_for_monitor()
    rng = random.Random(5)
    next_send = [time.monotonic()]

    def feed_until(condition, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if time.monotonic() >= next_send[0]:
                probe.send(*flight)
                next_send[0] += 1.0 / FEED_RATE
            probe.executor.spin_once(timeout_sec=0.005)
            if condition():
                return True
        return False

    def new_process_statuses(mark, old_received):
        # the new process counts from 0; the killed one had received old_received Mach
        # values (anything of it still on the way comes before the new process' first)
        later = probe.statuses()[mark:]
        for k, (lv, v, msg) in enumerate(later):
            if v["samples_received"] < min(old_received, 10):
                return later[k:]
        return []

    def first_ok(mark, old_received):
        return next((k for k, (lv, _, _) in enumerate(new_process_statuses(mark, old_received))
                     if lv == "OK"), None)

    assert feed_until(lambda: any(v.get("trusted") for _, v, _ in probe.statuses()), 300.0), \
        ros_node_factory.logs()
    first_status, delays, kill_after, stale_first = [], [], [], 0
    for restart in range(RESTARTS):
        wait = rng.uniform(0.5, 1.5)
        feed_until(lambda: False, wait)
        kill_after.append(wait)
        old_received = probe.statuses()[-1][1]["samples_received"]
        assert old_received >= 10, probe.statuses()[-1]
        sigkill(proc)
        mark = len(probe.statuses())
        proc = ros_node_factory("monitor", **params)
        started = time.monotonic()
        assert feed_until(lambda: new_process_statuses(mark, old_received), RESTART_BOUND), \
            (restart, ros_node_factory.logs())
        first_status.append(time.monotonic() - started)
        assert feed_until(lambda: first_ok(mark, old_received) is not None,
                          started + RESTART_BOUND - time.monotonic()), \
            (restart, new_process_statuses(mark, old_received), ros_node_factory.logs())
        delays.append(time.monotonic() - started)
        new = new_process_statuses(mark, old_received)
        k = first_ok(mark, old_received)
        assert new[k][1]["trusted"] is True and "margin" in new[k][1], (restart, new[k])
        # before it: only STALE statuses, no margin: "warming up" while the table warms up,
        # and the watchdog's of a monitor that has heard nothing for longer than the timeout
        assert all(lv == "STALE" and "margin" not in v and v["samples_answered"] == 0
                   for lv, v, _ in new[:k]), (restart, new[:k + 1])
        stale_first += k > 0
    feed_until(lambda: False, 0.5)
    probe.spin(0.3)
    assert proc.poll() is None, ros_node_factory.logs()
    trusted = [v["margin"] for _, v, _ in probe.statuses() if v.get("trusted")]
    assert probe.floats["/flutter/margin"] == trusted
    print(f"\nmonitor SIGKILLed and restarted {RESTARTS} times during a {FEED_RATE:g} Hz feed "
          f"(killed {', '.join(f'{w:.2f}' for w in kill_after)} s after answering again): "
          f"first status {', '.join(f'{d:.2f}' for d in first_status)} s after the new "
          f"process' start (median {statistics.median(first_status):.2f}, max "
          f"{max(first_status):.2f}), first OK {', '.join(f'{d:.2f}' for d in delays)} s "
          f"(median {statistics.median(delays):.2f} s, max {max(delays):.2f} s, bound "
          f"{RESTART_BOUND:g} s); {stale_first} of {RESTARTS} said STALE (never received) first")
