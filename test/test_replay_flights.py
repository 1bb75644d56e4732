"""Replay regression: every bundled flight through a real monitor process, against its golden bag.

The golden bags in test/data/golden/ were produced deliberately by
``python -m flutter_ros.make_flights --golden`` (never by these tests). Besides the
golden comparison, the answers are checked against references from outside the monitor:
the margin at a few samples against ``flutter-core flutter`` on the same table (a fresh
full p-k search, not the monitor's warm-started update) and the
standard-atmosphere speed of sound; and the levels where the flight says they must be.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from flutter_ros.bag_check import compare_bags
from flutter_ros.make_flights import DEFAULT_TABLE, FLIGHT_DIR, FLIGHTS, GOLDEN_DIR, REPLAY_PARAMS
from flutter_ros.timeline import read_timeline

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _compile_kernels_in_process():
    """Run the monitor's numerics over one flight here first: the monitor processes then
    load solver_core's compiled kernels from numba's cache instead of compiling them in
    the middle of a replay (minutes on a cold cache and a busy machine)."""
    from flutter_ros.bags import air_data_steps, read_bag
    from flutter_ros.monitor_core import MonitorCore, MonitorSettings
    from flutter_ros.replay import INPUT_TOPICS
    from flutter_ros.table_solver import TableSolver
    from solver_core.flutter import standard_atmosphere

    solver = TableSolver(DEFAULT_TABLE, structural_damping=0.03, speed_range=(100.0, 2000.0))
    solver.warm_up()
    core = MonitorCore(solver, MonitorSettings(), standard_atmosphere)
    for i, step in enumerate(air_data_steps(read_bag(FLIGHT_DIR / "accel_12km"), INPUT_TOPICS)):
        for name in ("density", "altitude", "mach"):
            core.on_input(name, step.values[name], 0.1 * i)


@pytest.fixture(scope="module")
def replayed(tmp_path_factory, ros_domain):
    """Each flight replayed once through a fresh monitor: {name: output bag path}."""
    from flutter_ros.processes import ros_environment, start_node, stop_node
    from flutter_ros.replay import replay

    out_dir = tmp_path_factory.mktemp("replay")
    _compile_kernels_in_process()
    outputs = {}
    for name in FLIGHTS:
        log = out_dir / f"monitor-{name}.log"
        proc = start_node("monitor", ros_domain, REPLAY_PARAMS, {"table_path": str(DEFAULT_TABLE)},
                          log_path=log)
        try:
            if name == "density_dropout":   # this one through the command line, as a user runs it
                run = subprocess.run([sys.executable, "-m", "flutter_ros.replay",
                                      str(FLIGHT_DIR / name), str(out_dir / name)],
                                     env=ros_environment(ros_domain), capture_output=True,
                                     text=True, timeout=600)
                assert run.returncode == 0, run.stdout + run.stderr
                assert "'steps': 121" in run.stdout
            else:
                replay(FLIGHT_DIR / name, out_dir / name, log=lambda s: None)
        except Exception:
            print(log.read_text())
            raise
        finally:
            stop_node(proc)
        outputs[name] = out_dir / name
    return outputs


@pytest.mark.parametrize("name", list(FLIGHTS))
def test_flight_matches_golden(replayed, name):
    diffs = compare_bags(replayed[name], GOLDEN_DIR / name)
    assert not diffs, "\n".join(diffs[:40])


def test_replay_never_overwrites_a_bag_unless_asked(replayed):
    before = sorted(p.name for p in replayed["climb"].iterdir())
    run = subprocess.run([sys.executable, "-m", "flutter_ros.replay",
                          str(FLIGHT_DIR / "climb"), str(replayed["climb"])],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "already exists" in run.stderr
    assert sorted(p.name for p in replayed["climb"].iterdir()) == before


def test_check_command_prints_every_difference_and_fails(replayed):
    # a different flight as "golden": the command must list differences and exit 1
    run = subprocess.run([sys.executable, "-m", "flutter_ros.replay", "--check",
                          str(replayed["climb"]), str(GOLDEN_DIR / "accel_12km")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    lines = run.stdout.strip().splitlines()
    assert len(lines) > 10 and "difference(s)" in lines[-1]
    ok = subprocess.run([sys.executable, "-m", "flutter_ros.replay", "--check",
                         str(replayed["climb"]), str(GOLDEN_DIR / "climb")],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stdout
    assert "0 difference(s)" in ok.stdout


def _margin_reference(mach, density, altitude):
    """Margin from ``flutter-core flutter TABLE --mach M --density RHO --json`` (a full p-k
    search on the bundled table, with the monitor's configured structural damping and
    speed range), and the standard-atmosphere speed of sound."""
    import contextlib
    import io
    import json

    from solver_core.cli import main as flutter_core
    from solver_core.strict_yaml import parse_yaml
    from solver_core.flutter import standard_atmosphere

    params = {}
    for f in REPLAY_PARAMS:
        params.update(parse_yaml(f.read_text(), str(f))["/**"]["ros__parameters"])
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = flutter_core(["flutter", str(DEFAULT_TABLE), "--mach", repr(mach), "--density",
                               repr(density), "--damping", repr(params["structural_damping"]),
                               "--speed-range", repr(params["speed_min"]),
                               repr(params["speed_max"]), "--json"])
    assert status == 0, out.getvalue()
    result = json.loads(out.getvalue())
    speed = mach * standard_atmosphere(altitude)[3]
    return result["flutter_speed"] / speed - 1.0, result


@pytest.mark.parametrize("name,index", [("accel_12km", 10), ("accel_12km", 150),
                                        ("climb", 200), ("leave_table", 40)])
def test_replayed_margin_equals_full_flutter_search(replayed, name, index):
    row = read_timeline(replayed[name])[index]
    assert row.level in ("OK", "WARN", "ERROR") and row.get("margin") is not None
    reference, result = _margin_reference(row.get("input_mach"), row.get("input_density"),
                                          row.get("input_altitude"))
    assert row.get("margin") == pytest.approx(reference, rel=1e-3)
    assert row.get("flutter_frequency") == pytest.approx(result["flutter_frequency"], rel=1e-3)


def test_acceleration_goes_ok_warn_error_at_the_threshold_crossings(replayed):
    rows = read_timeline(replayed["accel_12km"])
    levels = [r.level for r in rows]
    changes = [lv for k, lv in enumerate(levels) if k == 0 or levels[k - 1] != lv]
    assert changes == ["OK", "WARN", "ERROR"]
    for r in rows:      # each level where its margin puts it (the margin is in every answer)
        m = r.get("margin")
        if m <= 0.0:
            assert r.level == "ERROR"
        elif m < 0.15:
            assert r.level in ("WARN", "ERROR")
    # the damping is in the margin statuses (/diagnostics: about one a second of bag time,
    # and every change of level at once): there, each level where margin and damping put it
    with_status = [r for r in rows if r.message]
    assert {r.time for r in with_status} >= {rows[k].time for k in range(len(rows))
                                            if k == 0 or levels[k - 1] != levels[k]}
    assert len(with_status) >= 27
    for r in with_status:
        m, g = r.get("margin"), r.get("lowest_damping")
        assert (r.level == "ERROR") == (m <= 0.0 or g < 0.0)
        assert (r.level == "WARN") == (not r.level == "ERROR" and (m < 0.15 or g < 0.03))


def test_leaving_the_table_gives_error_and_no_margin(replayed):
    from flutter_ros.bags import read_bag

    rows = read_timeline(replayed["leave_table"])
    outside = [r for r in rows if r.get("input_mach") > 3.0]
    inside = [r for r in rows if r.get("input_mach") <= 3.0]
    assert outside and inside
    assert all(r.level == "ERROR" for r in outside)
    # the message is in the margin statuses: the first ERROR at once, then once a second
    said = [r for r in outside if r.message]
    assert said and said[0] is outside[0]
    assert all("outside the table" in r.message for r in said)
    assert all("margin" not in r.values and "flutter_speed" not in r.values for r in outside)
    assert all(r.level != "ERROR" for r in inside)
    # and nothing was published on /flutter/margin for those samples
    margins = [m for m in read_bag(replayed["leave_table"]) if m.topic == "/flutter/margin"]
    assert len(margins) == len(inside)


def test_silent_density_sensor_gives_stale(replayed):
    rows = read_timeline(replayed["density_dropout"])
    gap = FLIGHTS["density_dropout"].density_gap     # flight time; bag time is +1 s
    stale = [r for r in rows if r.level == "STALE"]
    said = [r for r in stale if r.message]       # the margin statuses of these answers
    assert said and said[0] is stale[0] and all("density" in r.message for r in said)
    assert all(gap[0] + 1.0 < r.time < gap[1] + 1.0 for r in stale)
    assert all("margin" not in r.values for r in stale)
    # stale from the first sample after the timeout (0.35 s, config/flights) on
    assert min(r.time for r in stale) == pytest.approx(gap[0] + 1.0 + 0.3, abs=1e-6)
    after = [r for r in rows if r.time >= gap[1] + 1.0]
    assert after and all(r.level == "OK" for r in after)


@pytest.mark.parametrize("name", list(FLIGHTS))
def test_replay_records_the_typed_answer_and_check_compares_it(replayed, name, tmp_path):
    """Issue 16: the output bag carries one flutter_ros_msgs/FlutterMargin per answer on
    /flutter/status, stamped with the Mach sample's bag time (integer ns equal), from
    /monitor, with the values of the status it goes with (NaN where no margin was
    published); and --check catches a changed FlutterMargin. Issue 18: /diagnostics has
    the margin status of about one answer a second of bag time (and every change of
    level), each the status of a typed answer of the same stamp and sample."""
    import math

    from flutter_ros.bags import BagMessage, decode, encode, read_bag, write_bag
    from flutter_ros.diagnostics import status_values
    from flutter_ros.stamps import stamp_ns

    messages = read_bag(replayed[name])
    typed = [m for m in messages if m.topic == "/flutter/status"]
    diags = [m for m in messages if m.topic == "/diagnostics"]
    machs = {m.timestamp for m in messages if m.topic == "/air_data/mach"}
    seconds = (typed[-1].timestamp - typed[0].timestamp) / 1e9
    assert typed and seconds <= len(diags) < len(typed) / 3
    by_stamp = {m.timestamp: m for m in typed}
    for d in diags:
        status = decode(d).status[0]
        values = status_values(status)
        t = by_stamp[d.timestamp]
        a = decode(t)
        assert stamp_ns(a.header.stamp) == stamp_ns(decode(d).header.stamp) == t.timestamp
        assert t.timestamp in machs and a.header.frame_id == "/monitor"
        assert a.level == status.level and a.sample == values["sample"]
        assert a.trusted == values["trusted"]
        if a.trusted:
            assert a.margin == values["margin"]
            assert a.margin_is_lower_bound == values["margin_is_lower_bound"]
            assert a.table_hash == values["table_hash"]
        else:
            assert math.isnan(a.margin)
    # --check compares it: one margin changed in a copy is one difference
    i = next(k for k, m in enumerate(messages) if m.topic == "/flutter/status"
             and decode(m).trusted)
    changed = decode(messages[i])
    changed.margin += 1e-3
    copy = list(messages)
    copy[i] = BagMessage(messages[i].topic, messages[i].msgtype, messages[i].timestamp,
                         encode(changed, messages[i].msgtype))
    diffs = compare_bags(write_bag(tmp_path / "changed", copy), replayed[name])
    assert len(diffs) == 1 and "/flutter/status" in diffs[0] and ".margin" in diffs[0], diffs
