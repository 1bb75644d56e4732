"""The monitor node as a separate process over DDS (loopback only, own domain)."""
from __future__ import annotations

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
