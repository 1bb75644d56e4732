"""The monitor node as a separate process over DDS (loopback only, own domain)."""
from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.ros


def test_without_table_every_sample_is_error_and_silence_is_stale(ros_node_factory, probe):
    proc = ros_node_factory("monitor", overrides={"input_qos": "reliable", "stale_timeout": 0.4})
    probe.wait_for_monitor()
    probe.send(2.0, 0.3, 9000.0)
    assert probe.wait_until(lambda: any(lv == "ERROR" for lv, _, _ in probe.statuses()), 10.0), \
        ros_node_factory.logs()
    level, values, message = [s for s in probe.statuses() if s[0] == "ERROR"][0]
    assert "no flutter table" in message
    assert values["input_mach"] == 2.0 and values["input_density"] == 0.3
    assert not probe.floats["/flutter/margin"]           # never a margin it cannot stand behind
    # then silence: the watchdog reports STALE
    assert probe.wait_until(lambda: probe.statuses()[-1][0] == "STALE", 5.0)
    assert "mach" in probe.statuses()[-1][2]
    assert proc.poll() is None


def test_bad_parameter_value_is_refused_at_start(ros_node_factory, ros_domain):
    proc = ros_node_factory("monitor", overrides={"warn_margin": -0.5})
    assert proc.wait(30) == 2
    log = ros_node_factory.logs()
    assert "warn_margin" in log and "-0.5" in log


@pytest.mark.slow
def test_live_sensor_qos_answers_and_a_params_file_changes_the_level(ros_node_factory, rclpy_node,
                                                                     tmp_path):
    """Default config (sensor-data QoS, best-effort publisher) on the bundled table: OK at
    Mach 1.8, 16 km (margin about 0.54); the same sample under a params file that raises
    warn_margin to 0.7 is WARN."""
    from conftest import Probe
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT, stop_node
    from solver_core.flutter import standard_atmosphere

    density = standard_atmosphere(16000.0)[2]
    probe = Probe(rclpy_node, reliable=False)
    strict = tmp_path / "strict.yaml"
    strict.write_text("/**/monitor:\n  ros__parameters:\n    warn_margin: 0.7\n")
    levels = []
    for files in ([PACKAGE_ROOT / "config/monitor.yaml"],
                  [PACKAGE_ROOT / "config/monitor.yaml", strict]):
        proc = ros_node_factory("monitor", params_files=files,
                                overrides={"table_path": str(DEFAULT_TABLE), "stale_timeout": 30.0})
        probe.wait_for_monitor()
        before = len(probe.statuses())
        # best effort: send until answered (a sample lost on the way is simply sent again)
        answered = lambda: len(probe.statuses()) > before  # noqa: E731
        deadline = time.monotonic() + 300.0     # a cold numba cache compiles first
        while time.monotonic() < deadline:
            probe.send(1.8, density, 16000.0)
            if probe.wait_until(answered, 0.5):
                break
        assert answered(), ros_node_factory.logs()
        level, values, message = probe.statuses()[-1]
        assert 0.3 < values["margin"] < 0.7, message
        levels.append(level)
        stop_node(proc)
        probe.spin(1.0)
    assert levels == ["OK", "WARN"]


def test_runtime_parameter_changes_are_validated(ros_node_factory, probe):
    """A bad value is refused with a reason naming it; a good one takes effect."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    ros_node_factory("monitor", overrides={"input_qos": "reliable", "stale_timeout": 30.0})
    probe.wait_for_monitor()
    client = AsyncParameterClient(probe.node, "monitor")
    assert client.wait_for_services(timeout_sec=60.0)

    def set_one(name, value):
        future = client.set_parameters([Parameter(name, value=value)])
        assert probe.wait_until(future.done, 30.0)
        return future.result().results[0]

    bad = set_one("warn_margin", -0.5)
    assert not bad.successful and "warn_margin" in bad.reason and "-0.5" in bad.reason
    bad = set_one("input_qos", "reliable")            # read-only after start
    assert not bad.successful
    good = set_one("stale_timeout", 0.2)
    assert good.successful
    # the new timeout is in force: the watchdog's STALE names it
    assert probe.wait_until(lambda: any("timeout 0.2 s" in m for _, _, m in probe.statuses()), 10.0)


@pytest.mark.slow
def test_cold_start_says_warming_up_before_its_first_answer(ros_node_factory, probe, tmp_path):
    """With an empty kernel cache (a NUMBA_CACHE_DIR of its own) the monitor compiles for
    tens of seconds before it subscribes. Its first /diagnostics message is the margin
    status "warming up" (STALE), repeated until the table is warm, with no margin
    published; the first answer comes after the last of them."""
    import os
    from pathlib import Path

    from flutter_ros.diagnostics import STATUS_NAME
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.flutter import standard_atmosphere

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    started = time.monotonic()
    ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                     overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                "stale_timeout": 30.0}, env=env)
    probe.wait_for_monitor(timeout=600.0)
    subscribed = time.monotonic() - started
    probe.send(1.8, standard_atmosphere(16000.0)[2], 16000.0)
    assert probe.wait_until(lambda: any("sample" in v for _, v, _ in probe.statuses()), 60.0), \
        ros_node_factory.logs()
    first = probe.diagnostics[0].status[0]
    assert (first.name, first.message) == (STATUS_NAME, "warming up")
    statuses = probe.statuses()
    warming = [i for i, (_, _, message) in enumerate(statuses) if message == "warming up"]
    answers = [i for i, (_, values, _) in enumerate(statuses) if "sample" in values]
    assert warming and max(warming) < min(answers)
    for i in warming:
        level, values, _ = statuses[i]
        assert level == "STALE" and values["table_path"] == str(Path(DEFAULT_TABLE).resolve())
        assert "margin" not in values
    assert statuses[answers[0]][0] == "OK"
    assert len(probe.floats["/flutter/margin"]) == 1     # the answer's, none while warming up
    print(f"cold start: subscribed after {subscribed:.1f} s, {len(warming)} 'warming up' "
          "statuses before it")
