"""Reliability (issue 6): property-based fuzzing of the monitor's sample-handling path.

:class:`flutter_ros.monitor_core.MonitorCore` is fed random streams of air-data values —
NaN, ±inf, ±0, negative, huge (1e308), denormal (5e-324), values just outside the table's
Mach range and the atmosphere's altitude range, subsonic Mach — with random, backwards
(out-of-order) and repeated receipt times, duplicated messages, a topic that never
arrives, and watchdog ticks in between. Invariants checked on every answer:

- no exception escapes ``on_input`` or ``watchdog``;
- every answer has a level OK/WARN/ERROR/STALE and a non-empty message;
- an invalid sample (non-finite or non-positive Mach or density, non-finite altitude,
  Mach <= 1, Mach outside the table, altitude outside the atmosphere) is ERROR, carries
  no margin and no flutter speed, and the message names the offending input;
- a STALE answer carries no margin and names the stale input;
- a margin that is produced equals the closed-form one below.

The solver is closed-form, written here, so the reference values come from outside the
monitor: a two-degree-of-freedom typical section under first-order piston theory whose
aerodynamic stiffness is Q = 4 q c / M (q = ½ρV², c chord, unit span). Coalescence flutter
occurs at a fixed value Q_f of that stiffness (a property of the structure alone), so

    V_f(M, ρ) = sqrt(Q_f · M / (2 c ρ)),

and at constant altitude (ρ, a fixed) the matched point V_f(M*) = M*·a gives
M* = Q_f / (2 c ρ a²). The modal damping is a made-up but closed-form vector
g = (0.08, 0.1·(1 − V/V_f)) so the WARN/ERROR damping branches are reachable too.
The speed of sound comes from the product's standard atmosphere (valid −610..86 000 m).

A last test runs a few of the same invalid samples through the real
:class:`flutter_ros.table_solver.TableSolver` on the bundled HA145 table.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from flutter_ros.make_flights import DEFAULT_TABLE
from flutter_ros.monitor_core import (ERROR, INPUTS, LEVEL_NAMES, OK, STALE, WARN,
                                      MonitorCore, MonitorSettings)
from solver_core.flutter import standard_atmosphere
from solver_core.flutter.atmosphere import ALTITUDE_RANGE
from solver_core.flutter.result import FlutterResult

TABLE = DEFAULT_TABLE
MACH_RANGE = (1.2, 3.0)
SPEED_TOP = 5000.0          # m/s: top of the "searched" range of the closed-form solver
Q_FLUTTER = 2.0e5           # N/m: coalescence value of the aerodynamic stiffness
CHORD = 0.5                 # m
FLUTTER_HZ = 24.0

#: inputs tried, by test (reported in docs/RELIABILITY.md; printed by the last test)
TRIED = {"values": 0, "streams": 0, "answers": 0, "invalid_answers": 0, "margins": 0}


def closed_form_flutter_speed(mach, density):
    """V_f = sqrt(Q_f M / (2 c ρ)), m/s (module docstring)."""
    return math.sqrt(Q_FLUTTER * mach / (2.0 * CHORD * density))


class PistonSection:
    """Closed-form solver (module docstring) with the FlutterSolver methods."""

    mach_range = MACH_RANGE
    identity = {"table_path": "closed-form", "flutter_method": "piston-section"}

    def flutter(self, mach, density, previous=None):
        vf = closed_form_flutter_speed(mach, density)
        found = vf <= SPEED_TOP
        k = 2 * math.pi * FLUTTER_HZ * 0.5 * CHORD / vf
        return FlutterResult(vf if found else None, FLUTTER_HZ, 1, k, None, True, 0, 0.0,
                             (1.0, SPEED_TOP), "closed form")

    def modal_damping(self, mach, density, speed):
        vf = closed_form_flutter_speed(mach, density)
        return np.array([0.08, 0.1 * (1.0 - speed / vf)])


def invalid_reason(inputs):
    """Which input makes a complete sample invalid (None if it is valid) — written from
    the monitor's documented contract (docs/ROS.md), not from its code."""
    mach, density, altitude = (inputs[n][0] for n in INPUTS)
    if not math.isfinite(mach) or mach <= 0:
        return "mach"
    # a density a flight can meet: 1e-6 .. 2 kg/m^3 (the 1976 atmosphere spans 7e-6 at
    # 86 km to 1.35 at -610 m; docs/ROS.md)
    if not math.isfinite(density) or not 1.0e-6 <= density <= 2.0:
        return "density"
    if not math.isfinite(altitude):
        return "altitude"
    if mach <= 1.0:
        return "subsonic"
    if not MACH_RANGE[0] <= mach <= MACH_RANGE[1]:
        return "mach"
    if not ALTITUDE_RANGE[0] <= altitude <= ALTITUDE_RANGE[1]:
        return "altitude"
    return None


def check_answer(answer, core_settings):
    """The invariants of the module docstring on one answer."""
    TRIED["answers"] += 1
    assert answer.level in LEVEL_NAMES
    assert isinstance(answer.message, str) and answer.message
    if answer.level == STALE:
        assert "margin" not in answer.values and "flutter_speed" not in answer.values
        assert "stale input" in answer.message
        return
    assert set(answer.inputs) == set(INPUTS), answer
    why = invalid_reason(answer.inputs)
    if why is not None:
        TRIED["invalid_answers"] += 1
        assert answer.level == ERROR, answer
        assert "margin" not in answer.values and "flutter_speed" not in answer.values, answer
        assert why in answer.message, (why, answer.message)
        return
    mach, density, altitude = (answer.inputs[n][0] for n in INPUTS)
    a = standard_atmosphere(altitude)[3]
    vf = closed_form_flutter_speed(mach, density)
    if vf > SPEED_TOP and SPEED_TOP <= mach * a:
        # no flutter in the searched range, but the aircraft is faster than its top:
        # nothing to stand behind, so no margin at all
        assert answer.level == ERROR, answer
        assert "margin" not in answer.values, answer
        assert "above the searched speed range" in answer.message
        return
    margin = answer.values["margin"]
    TRIED["margins"] += 1
    assert math.isfinite(margin)
    if vf <= SPEED_TOP:
        assert margin == pytest.approx(vf / (mach * a) - 1.0, rel=1e-12, abs=1e-12)
        assert answer.values["margin_is_lower_bound"] is False
    else:
        assert margin == pytest.approx(SPEED_TOP / (mach * a) - 1.0, rel=1e-12)
        assert answer.values["margin_is_lower_bound"] is True
    if margin <= 0 or answer.values["lowest_damping"] < 0:
        assert answer.level == ERROR
    elif margin < core_settings.warn_margin or answer.values["lowest_damping"] < core_settings.min_damping:
        assert answer.level == WARN
    else:
        assert answer.level == OK
    matched = Q_FLUTTER / (2.0 * CHORD * density * a * a)
    if core_settings.matched_point and MACH_RANGE[0] + 1e-3 < matched < MACH_RANGE[1] - 1e-3 \
            and closed_form_flutter_speed(MACH_RANGE[1], density) <= SPEED_TOP:
        assert answer.values["matched_mach"] == pytest.approx(matched, abs=1e-4)


SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, 2.2250738585072014e-308,
           1e308, -1e308, -1.0, 1.0, 0.999999, 1.0000001, 1e-6, 9.99e-7, 2.0, 2.0000001]
MACH_EDGES = [1.2, 3.0, 1.19999999, 3.00000001, 0.8, 1.5, 2.2]
ALT_EDGES = [ALTITUDE_RANGE[0], ALTITUDE_RANGE[1], ALTITUDE_RANGE[0] - 1e-6,
             ALTITUDE_RANGE[1] + 1e-6, 0.0, 11000.0, 20000.0]

values = {
    "mach": st.one_of(st.sampled_from(SPECIAL + MACH_EDGES), st.floats(0.5, 3.5),
                      st.floats(allow_nan=True, allow_infinity=True)),
    "density": st.one_of(st.sampled_from(SPECIAL), st.floats(1e-3, 2.0),
                         st.floats(allow_nan=True, allow_infinity=True)),
    "altitude": st.one_of(st.sampled_from(SPECIAL + ALT_EDGES), st.floats(-1000.0, 90000.0),
                          st.floats(allow_nan=True, allow_infinity=True)),
}
steps = st.one_of(st.sampled_from([0.0, 0.001, 0.01, 0.1, 0.3, 0.6, 2.0, -0.05, -1.0]),
                  st.floats(0.0, 1.0))


@st.composite
def event(draw):
    kind = draw(st.sampled_from(INPUTS + ("duplicate", "watchdog")))
    if kind in INPUTS:
        return kind, draw(values[kind]), draw(steps)
    return kind, None, draw(steps)


FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(stream=st.lists(event(), min_size=1, max_size=40),
       timeout=st.sampled_from([0.05, 0.5, 3.0]), matched=st.booleans())
def test_random_streams_never_raise_and_never_give_a_margin_for_an_invalid_sample(
        stream, timeout, matched):
    core_settings = MonitorSettings(stale_timeout=timeout, matched_point=matched)
    core = MonitorCore(PistonSection(), core_settings, standard_atmosphere, start_time=0.0)
    TRIED["streams"] += 1
    time, last = 0.0, None
    for kind, value, dt in stream:
        time += dt
        if kind == "watchdog":
            answer = core.watchdog(time)
        elif kind == "duplicate":
            if last is None:
                continue
            TRIED["values"] += 1
            answer = core.on_input(*last)           # same value, same receipt time
        else:
            TRIED["values"] += 1
            last = (kind, value, time)
            answer = core.on_input(kind, value, time)
        if answer is not None:
            check_answer(answer, core_settings)


@FUZZ
@given(good=st.lists(st.tuples(st.floats(1.25, 2.9), st.floats(0.05, 1.2),
                               st.floats(0.0, 20000.0)), min_size=1, max_size=10),
       missing=st.sampled_from(INPUTS[1:]))
def test_one_topic_missing_gives_stale_naming_it_and_no_margin(good, missing):
    core_settings = MonitorSettings(stale_timeout=0.5)
    core = MonitorCore(PistonSection(), core_settings, standard_atmosphere, start_time=0.0)
    TRIED["streams"] += 1
    stale_seen = False
    for i, sample in enumerate(good):
        time = 0.3 * (i + 1)
        for name, value in zip(INPUTS[::-1], sample[::-1]):   # altitude, density, mach last
            if name == missing:
                continue
            TRIED["values"] += 1
            answer = core.on_input(name, value, time)
            if answer is not None:
                check_answer(answer, core_settings)
                assert answer.level == STALE
                assert f"{missing} never received" in answer.message
                stale_seen = True
    watch = core.watchdog(0.3 * len(good) + 1.0)
    assert watch is None or watch.level == STALE
    if 0.3 * len(good) > 0.5:
        assert stale_seen


@FUZZ
@given(sample=st.tuples(st.floats(1.25, 2.9), st.floats(0.05, 1.2), st.floats(0.0, 20000.0)),
       copies=st.integers(2, 5))
def test_duplicated_sample_is_answered_once_then_not_reused(sample, copies):
    """The same Mach message delivered several times: the first closes the sample, the
    repeats find no fresh density/altitude and are not judged (docs/ROS.md pairing)."""
    core = MonitorCore(PistonSection(), MonitorSettings(), standard_atmosphere, start_time=0.0)
    TRIED["streams"] += 1
    mach, density, altitude = sample
    core.on_input("density", density, 0.1)
    core.on_input("altitude", altitude, 0.1)
    answers = [core.on_input("mach", mach, 0.1) for _ in range(copies)]
    TRIED["values"] += 2 + copies
    assert answers[0] is not None and "margin" in answers[0].values
    check_answer(answers[0], core.settings)
    assert all(a is None for a in answers[1:])


@pytest.fixture(scope="module")
def table_solver():
    from flutter_ros.table_solver import TableSolver

    return TableSolver(TABLE)


@pytest.mark.parametrize("mach, density, altitude, named", [
    (math.nan, 0.4, 5000.0, "mach"), (math.inf, 0.4, 5000.0, "mach"),
    (-1.5, 0.4, 5000.0, "mach"), (0.0, 0.4, 5000.0, "mach"),
    (1.5, math.nan, 5000.0, "density"), (1.5, -math.inf, 5000.0, "density"),
    (1.5, 0.0, 5000.0, "density"), (1.5, -0.4, 5000.0, "density"),
    (1.5, 0.4, math.nan, "altitude"), (1.5, 0.4, 1e308, "altitude"),
    (0.95, 0.4, 5000.0, "subsonic"), (1.0, 0.4, 5000.0, "subsonic"),
    (1.1999999, 0.4, 5000.0, "outside the table"), (3.0000001, 0.4, 5000.0, "outside the table"),
])
def test_invalid_samples_through_the_real_table_solver(table_solver, mach, density, altitude, named):
    core = MonitorCore(table_solver, MonitorSettings(), standard_atmosphere, start_time=0.0)
    core.on_input("density", density, 0.0)
    core.on_input("altitude", altitude, 0.0)
    answer = core.on_input("mach", mach, 0.01)
    TRIED["values"] += 3
    assert answer.level == ERROR
    assert "margin" not in answer.values and "flutter_speed" not in answer.values
    assert named in answer.message


def test_implausible_density_gives_no_margin_through_the_real_table_solver(table_solver):
    """ρ = 1e300 kg/m³ passes the monitor's physical check (finite, > 0); the p-k search
    then evaluates no root at any speed (every k leaves the table) yet reports "no flutter
    in the speed range", and the modal damping is all NaN. The answer is ERROR, but its
    values still hold margin = V_top/V − 1 as a lower bound, and the node publishes any
    margin present in an answer. At such a density the true flutter speed is ~0 m/s."""
    core = MonitorCore(table_solver, MonitorSettings(), standard_atmosphere, start_time=0.0)
    core.on_input("density", 1e300, 0.0)
    core.on_input("altitude", 5000.0, 0.0)
    answer = core.on_input("mach", 1.5, 0.01)
    assert answer.level == ERROR
    assert "margin" not in answer.values


@FUZZ
@given(samples=st.lists(st.tuples(values["mach"], values["density"], values["altitude"],
                                  steps), min_size=1, max_size=15),
       order=st.permutations(INPUTS[1:]))
def test_complete_samples_of_random_values(samples, order):
    """Every sample complete (density and altitude, then Mach), values from the special
    and random strategies, times possibly going backwards."""
    core_settings = MonitorSettings(stale_timeout=0.5)
    core = MonitorCore(PistonSection(), core_settings, standard_atmosphere, start_time=0.0)
    TRIED["streams"] += 1
    time = 0.0
    for mach, density, altitude, dt in samples:
        time += dt
        given_values = {"mach": mach, "density": density, "altitude": altitude}
        for name in (*order, "mach"):
            TRIED["values"] += 1
            answer = core.on_input(name, given_values[name], time)
        assert answer is not None
        check_answer(answer, core_settings)


@settings(max_examples=25, deadline=None)
@given(silent=st.sampled_from(INPUTS), gap=st.floats(0.0, 5.0), timeout=st.sampled_from([0.2, 0.5, 1.0]))
def test_publisher_that_disappears_gives_stale_in_time_and_recovers(silent, gap, timeout):
    """Samples every 50 ms with the watchdog ticking every timeout/4; input ``silent`` stops
    for ``gap`` s. Within timeout + one tick of its last message a STALE answer naming it
    must appear when the gap is longer than timeout + tick (none when shorter than
    the timeout); no margin while it is missing; the first complete sample after it returns
    is judged again (a margin)."""
    core = MonitorCore(PistonSection(), MonitorSettings(stale_timeout=timeout, matched_point=False),
                       standard_atmosphere, start_time=0.0)
    TRIED["streams"] += 1
    tick, period = timeout / 4.0, 0.05
    values_ = {"mach": 2.0, "density": 0.3, "altitude": 10000.0}
    t, next_tick = 0.0, tick
    stop = 1.0
    stale_at = None
    answers_after = []
    while t < stop + gap + 0.5:
        t = round(t + period, 9)
        missing = stop <= t < stop + gap
        for name in ("density", "altitude", "mach"):
            if name == silent and missing:
                continue
            TRIED["values"] += 1
            answer = core.on_input(name, values_[name], t)
            if answer is not None:
                check_answer(answer, core.settings)
                if missing and answer.level == STALE and silent in answer.message and stale_at is None:
                    stale_at = t
                if missing:
                    assert "margin" not in answer.values
                if t >= stop + gap and name == "mach":
                    answers_after.append(answer)
        while next_tick <= t:
            answer = core.watchdog(next_tick)
            if answer is not None:
                check_answer(answer, core.settings)
                if missing and stale_at is None and silent in answer.message:
                    stale_at = next_tick
            next_tick = round(next_tick + tick, 9)
    if gap > timeout + tick + period:
        assert stale_at is not None, (silent, gap, timeout)
        assert stale_at - stop <= timeout + tick + period + 1e-9, (stale_at, stop)
    if gap < timeout - period:
        assert stale_at is None
    assert answers_after and "margin" in answers_after[-1].values


def isa_speed_of_sound(h):
    """a (m/s) of the 1976 standard atmosphere at geometric altitude h, 0 <= h <= 20 km,
    written here: geopotential H = r0 h/(r0 + h), T = 288.15 - 0.0065 H below 11 km and
    216.65 K above, a = sqrt(1.4 * 287.05287 * T) (ICAO Doc 7488 constants)."""
    H = 6356766.0 * h / (6356766.0 + h)
    T = 288.15 - 0.0065 * H if H <= 11000.0 else 216.65
    return math.sqrt(1.4 * 287.05287 * T)


@settings(max_examples=25, deadline=None)
@given(mach=st.one_of(st.sampled_from([1.2, 3.0]), st.floats(1.2, 3.0)),
       altitude=st.floats(0.0, 20000.0), density_scale=st.floats(0.02, 1.5))
def test_real_solver_answers_are_consistent(table_solver, mach, altitude, density_scale):
    """Valid samples through the real TableSolver on the bundled table: no exception; a
    margin is V_f/(M a) - 1 with a from the independent ISA above (to 1e-6), or, when no
    flutter lies below the top of the searched range, that top over the airspeed (a
    lower bound, said so in the message); the level follows the documented thresholds;
    an ERROR that is not about the margin or the damping carries no margin."""
    density = density_scale * standard_atmosphere(altitude)[2]
    core = MonitorCore(table_solver, MonitorSettings(matched_point=False), standard_atmosphere,
                       start_time=0.0)
    core.on_input("density", density, 0.0)
    core.on_input("altitude", altitude, 0.0)
    answer = core.on_input("mach", mach, 0.01)
    TRIED["values"] += 3
    TRIED["answers"] += 1
    assert answer is not None and answer.message
    values = answer.values
    if "margin" not in values:
        assert answer.level == ERROR and "no trustworthy answer" in answer.message, answer
        return
    TRIED["margins"] += 1
    true_airspeed = mach * isa_speed_of_sound(altitude)
    assert values["true_airspeed"] == pytest.approx(true_airspeed, rel=1e-6)
    if values["margin_is_lower_bound"]:
        assert "no flutter below" in answer.message
        assert "flutter_speed" not in values
    else:
        assert 0.0 < values["flutter_speed"] < math.inf and values["flutter_frequency"] > 0.0
        # the two atmospheres agree to ~1e-7 in a (gas constants to the last digit)
        expected = values["flutter_speed"] / true_airspeed - 1.0
        assert values["margin"] == pytest.approx(expected, abs=1e-6 * (1.0 + abs(expected)))
    if answer.level in (OK, WARN):
        assert values["margin"] > 0.0 and values["lowest_damping"] >= 0.0
    if answer.level == OK:
        assert values["margin"] >= 0.15 and values["lowest_damping"] >= 0.03


@pytest.mark.ros
@pytest.mark.slow
def test_invalid_samples_through_dds_then_a_monitor_restart(ros_node_factory, probe):
    """The same invalid values over DDS (reliable QoS, loopback, own domain) into a monitor
    process on the bundled table: 60 invalid samples drawn (fixed seed) from the special
    values, each answered ERROR naming the input, and not one message on /flutter/margin;
    then one valid sample, which must get its margin (the channel works). Bounded: 5 s per
    answer, 300 s for the first (cold numba cache). Then the restart fault (below)."""
    import random

    from flutter_ros.make_flights import DEFAULT_TABLE

    overrides = {"table_path": str(DEFAULT_TABLE), "input_qos": "reliable", "stale_timeout": 60.0}
    proc = ros_node_factory("monitor", overrides=overrides)
    probe.wait_for_monitor()
    rng = random.Random(6)
    bad = {"mach": [math.nan, math.inf, -math.inf, 0.0, -1.5, 0.95, 1.0, 1.1999999, 3.0000001, 1e308],
           "density": [math.nan, math.inf, -math.inf, 0.0, -0.0, -0.4],
           "altitude": [math.nan, math.inf, -math.inf, -1e308, ALTITUDE_RANGE[1] + 1.0]}
    good = {"mach": 2.0, "density": 0.3, "altitude": 10000.0}
    samples = []
    for _ in range(60):
        sample = dict(good)
        name = rng.choice(INPUTS)
        sample[name] = rng.choice(bad[name])
        samples.append(sample)
    samples.append(dict(good))
    for i, sample in enumerate(samples):
        before = len(probe.statuses())
        probe.send(sample["mach"], sample["density"], sample["altitude"])
        assert probe.wait_until(lambda: len(probe.statuses()) > before, 300.0 if i == 0 else 5.0), \
            (i, sample, ros_node_factory.logs())
        TRIED["values"] += 3
        level, values, message = probe.statuses()[-1]
        if i < len(samples) - 1:
            assert level == "ERROR", (sample, message)
            assert "margin" not in values, (sample, message)
            named = [n for n in INPUTS if sample[n] != good[n]][0]
            assert named in message or "subsonic" in message or "outside the table" in message, \
                (sample, message)
    probe.spin(0.3)
    assert len(probe.floats["/flutter/margin"]) == 1, probe.floats["/flutter/margin"]
    assert "margin" in probe.statuses()[-1][1]

    # Fault: the monitor SIGKILLed mid-flight and started again while samples keep coming
    # at 20 Hz. Figure printed: seconds from the restart to the first answer (process start,
    # table load and kernel warm-up included); bound asserted: 60 s.
    import signal
    import time

    def answered_within(seconds):
        before = len(probe.statuses())
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            probe.send(good["mach"], good["density"], good["altitude"])
            TRIED["values"] += 3
            if probe.wait_until(lambda: any(lv != "STALE" for lv, _, _ in probe.statuses()[before:]), 0.05):
                return time.monotonic()
        return None

    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    restart = time.monotonic()
    ros_node_factory("monitor", overrides=overrides)
    first = answered_within(60.0)
    assert first is not None, ros_node_factory.logs()
    level, values, message = [s for s in probe.statuses() if s[0] != "STALE"][-1]
    assert "margin" in values, message
    print(f"\nmonitor SIGKILL + restart: answering again {first - restart:.1f} s after the restart")


def test_zz_report_inputs_tried(capsys):
    """Prints how many inputs the fuzz tests above tried (figures for docs/RELIABILITY.md)."""
    with capsys.disabled():
        print(f"\nreliability fuzz: {TRIED}")
    if TRIED["streams"]:
        assert TRIED["values"] > TRIED["streams"]
