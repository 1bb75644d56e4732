"""Parameter specifications and the params files in config/ (no node processes)."""
from __future__ import annotations

from pathlib import Path

import pytest
from solver_core.strict_yaml import parse_yaml

from flutter_ros.params import (FILE, OUTPUT, TOPIC, ParameterValueError, ParamSpec,
                                check_value)

REPO = Path(__file__).resolve().parent.parent


def _kind(value):
    """The YAML type of a value: bool, int, float (the strict reader's numbers are int and
    float subclasses that keep their text), else its type."""
    for kind in (bool, int, float):
        if isinstance(value, kind):
            return kind
    return type(value)


@pytest.mark.parametrize("path,node", [("config/monitor.yaml", "monitor"),
                                       ("config/flights/monitor_replay.yaml", "monitor"),
                                       ("config/precompute.yaml", "precompute")])
def test_params_files_name_only_declared_parameters_with_valid_values(path, node):
    from flutter_ros import monitor_node, precompute_node

    specs = {s.name: s for s in (monitor_node.PARAMETERS if node == "monitor"
                                 else precompute_node.PARAMETERS)}
    data = parse_yaml((REPO / path).read_text(), path)   # the strict reader of user files
    params = data["/**"]["ros__parameters"]     # any node name (renamed nodes, issue 16)
    for name, value in params.items():
        if name == "use_sim_time":
            continue
        assert name in specs, f"{path}: {name} is not a parameter of {node}"
        spec = specs[name]
        # YAML int for a double parameter raises at declare time in rclpy (ROS_NOTES.md)
        assert _kind(value) is _kind(spec.default) or (
            isinstance(spec.default, list) and all(isinstance(v, float) for v in value)), \
            f"{path}: {name} = {value!r}: type {type(value).__name__}, declared {type(spec.default).__name__}"
        check_value(spec, value)


def test_descriptors_state_unit_and_range():
    from flutter_ros.monitor_node import PARAMETERS

    by_name = {s.name: s for s in PARAMETERS}
    d = by_name["stale_timeout"].descriptor()
    assert "[s]" in d.description
    assert d.floating_point_range[0].from_value == 0.001
    assert "range" in d.additional_constraints
    assert "one of" in by_name["input_qos"].descriptor().additional_constraints
    assert "topic name" in by_name["mach_topic"].descriptor().additional_constraints
    assert "existing readable file or empty" in \
        by_name["table_path"].descriptor().additional_constraints


def test_a_kind_needs_a_string_default_and_a_known_name():
    with pytest.raises(ValueError, match="kind = 'socket'"):
        ParamSpec("x", "", "", kind="socket")
    with pytest.raises(ValueError, match="needs a str default"):
        ParamSpec("x", 1.0, "", kind=TOPIC)


@pytest.mark.parametrize("spec,value,needle", [
    (ParamSpec("warn_margin", 0.15, "", unit="1", low=0.0, high=10.0), -0.5, ">= 0.0"),
    (ParamSpec("stale_timeout", 0.5, "", unit="s", low=0.001, high=3600.0), float("nan"), "finite"),
    (ParamSpec("input_qos", "sensor_data", "", choices=("sensor_data", "reliable")), "fast", "one of"),
    (ParamSpec("machs", [1.2], "", low=1.0001, high=20.0), [1.2, 0.9], ">= 1.0001"),
    (ParamSpec("mach_topic", "/m", "", kind=TOPIC), "/air data", "topic name"),
    (ParamSpec("mach_topic", "/m", "", kind=TOPIC), 3, "must be a string"),
    (ParamSpec("wing", "w.yaml", "", kind=FILE), str(REPO / "nowhere.yaml"), "not found"),
    (ParamSpec("table_path", "", "", kind=FILE, optional=True), "t\x00.npz", "NUL"),
    (ParamSpec("output", "t.npz", "", kind=OUTPUT), str(REPO), "is a directory"),
])
def test_bad_values_are_refused_naming_parameter_and_value(spec, value, needle):
    with pytest.raises(ParameterValueError, match=needle) as err:
        check_value(spec, value)
    assert spec.name in str(err.value) and repr(value) in str(err.value)
