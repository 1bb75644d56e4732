"""A recorded flight in Chapter 10 form through the suite (issue 17): ``flutter-core
ch10-to-bag`` then ``flutter-replay`` through a real monitor, against the same flight's
bundled bag (test/data/ch10/<name>_truth, written by the independent encoder from the
values it put into the words) replayed through a fresh monitor: every margin, speed,
frequency and status equal to 1e-9.

Also against the flight's original bundled profile (test/data/golden/accel_12km, float
values before any quantisation): the margins agree to the words' resolution.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from flutter_ros.bag_check import Tolerances, compare_bags
from flutter_ros.make_flights import DEFAULT_TABLE, GOLDEN_DIR, REPLAY_PARAMS

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
CH10 = REPO / "test" / "data" / "ch10"
MAPS = {"accel_12km": "air_data_arinc429.yaml", "climb": "air_data_ms1553.yaml"}


def _replay(bag, out, ros_domain, log):
    from flutter_ros.processes import ros_environment, start_node, stop_node

    proc = start_node("monitor", ros_domain, REPLAY_PARAMS, {"table_path": str(DEFAULT_TABLE)},
                      log_path=log)
    try:
        run = subprocess.run([sys.executable, "-m", "flutter_ros.replay", str(bag), str(out)],
                             env=ros_environment(ros_domain), capture_output=True, text=True,
                             timeout=600)
    finally:
        stop_node(proc)
    assert run.returncode == 0, run.stdout + run.stderr + log.read_text()
    return out


@pytest.mark.parametrize("name", sorted(MAPS))
def test_chapter10_flight_replays_like_its_bundled_bag(name, tmp_path, ros_domain):
    converted = tmp_path / f"{name}.mcap"
    run = subprocess.run([sys.executable, "-m", "solver_core", "ch10-to-bag",
                          str(CH10 / f"{name}.c10"), "-o", str(converted), "--map",
                          str(REPO / "config" / "telemetry" / MAPS[name])],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    ours = _replay(converted, tmp_path / "ours", ros_domain, tmp_path / "m1.log")
    theirs = _replay(CH10 / f"{name}_truth", tmp_path / "theirs", ros_domain, tmp_path / "m2.log")
    # the replayed inputs and every output, bag time exact, values to 1e-9; the converted
    # bag's accelerometer topics are not replayed (the flight format's inputs are air data)
    diffs = compare_bags(ours, theirs, Tolerances(rtol=1e-9, atol=1e-12))
    assert not diffs, "\n".join(diffs[:30])
    from flutter_ros.timeline import read_timeline

    rows = read_timeline(ours)
    assert len(rows) >= 270 and {r.level for r in rows} >= {"OK", "WARN", "ERROR"}
    if name == "accel_12km":
        # the original profile's golden replay: the same flight before quantisation
        golden = read_timeline(GOLDEN_DIR / "accel_12km")
        assert len(golden) == len(rows)
        for a, b in zip(rows, golden):
            assert a.level == b.level or abs(b.get("margin") or 0.0) < 2e-3
            if a.get("margin") is not None and b.get("margin") is not None:
                assert abs(a.get("margin") - b.get("margin")) < 5e-4
