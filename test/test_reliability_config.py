"""Reliability (issue 6): bad configuration gets one clear message at start-up.

Checked directly on the validation functions (fast): every monitor and precompute
parameter (flutter_ros.monitor_node.PARAMETERS, flutter_ros.precompute_node.PARAMETERS)
with wrong-type, non-finite, out-of-range and not-a-choice values through
:func:`flutter_ros.params.check_value`; the precompute grid and wing-file checks
(:func:`flutter_ros.table_build.build_or_reuse` refuses before building); the wing YAML
loader (missing file, not YAML, a code-executing tag, duplicate keys, a bad field). One
bad params file goes through a real monitor process (loopback, own domain, bounded).
"""
from __future__ import annotations

import math
import os
import re
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
WING = REPO / "config" / "wings" / "ha145_aluminium.yaml"


def specs():
    from flutter_ros.monitor_node import PARAMETERS as MONITOR
    from flutter_ros.precompute_node import PARAMETERS as PRECOMPUTE

    return [("monitor", s) for s in MONITOR] + [("precompute", s) for s in PRECOMPUTE]


def bad_values(spec):
    """Values that must be refused for ``spec`` (derived from its documented type/range)."""
    out = []
    if isinstance(spec.default, bool):
        return out                  # typed by rclpy; check_value has no range to check
    if isinstance(spec.default, (int, float)):
        out += [math.nan, math.inf, -math.inf, "0.5", None, True]
        if spec.low is not None:
            out.append(spec.low - max(1e-6, abs(spec.low) * 1e-6))
        if spec.high is not None:
            out.append(spec.high + max(1e-6, abs(spec.high) * 1e-6))
    elif isinstance(spec.default, list):
        out += [[math.nan], [1.5, math.inf], ["a"], [True]]
        if spec.low is not None:
            out.append([spec.low - 0.5])
        if spec.high is not None:
            out.append([spec.high + 0.5])
    elif spec.choices:
        out += ["bogus", "", spec.choices[0].upper() + "x"]
    return out


CASES = [(node, spec, value) for node, spec in specs() for value in bad_values(spec)]


@pytest.mark.parametrize("node, spec, value", CASES,
                         ids=[f"{n}-{s.name}-{v!r}" for n, s, v in CASES])
def test_every_bad_parameter_value_is_refused_naming_it(node, spec, value):
    from flutter_ros.params import ParameterValueError, check_value

    with pytest.raises(ParameterValueError) as info:
        check_value(spec, value)
    message = str(info.value)
    assert message.startswith(f"parameter {spec.name} = "), message
    assert repr(value) in message, message
    assert "\n" not in message


def test_every_default_is_accepted():
    from flutter_ros.params import check_value

    for _, spec in specs():
        assert check_value(spec, spec.default) == spec.default


def test_case_count():
    """Enough cases to matter: every numeric/list/choice parameter has several."""
    assert len(CASES) >= 60, len(CASES)


# -- precompute: grid, modes, wing file ---------------------------------------------------------

@pytest.mark.parametrize("field, machs, ks, words", [
    ("machs", [2.0, 1.5], [0.0, 0.1], ["mach[1]", "increasing"]),
    ("machs", [1.5, 1.5], [0.0, 0.1], ["mach[1]", "increasing"]),
    ("machs", [0.9, 1.5], [0.0, 0.1], ["mach[0]", "> 1.0"]),
    ("machs", [], [0.0, 0.1], ["mach", "at least 1"]),
    ("ks", [1.5], [0.1], ["reduced_frequency", "at least 2"]),
    ("ks", [1.5], [0.1, 0.05], ["reduced_frequency[1]", "increasing"]),
    ("ks", [1.5], [-0.1, 0.05], ["reduced_frequency[0]"]),
    ("ks", [1.5], [0.0, math.nan], ["reduced_frequency[1]", "finite"]),
])
def test_precompute_grid_refused_before_building(tmp_path, field, machs, ks, words):
    from flutter_ros.table_build import TableRequest, build_or_reuse
    from solver_core.errors import InputError

    request = TableRequest(wing=str(WING), machs=machs, ks=ks, method="piston", n_modes=2)
    with pytest.raises(InputError) as info:
        build_or_reuse(request, tmp_path / "t.npz")
    for word in words:
        assert word in str(info.value), (word, str(info.value))
    assert not any(tmp_path.iterdir())


def test_precompute_n_modes_and_missing_wing(tmp_path):
    from flutter_ros.table_build import TableRequest, build_or_reuse
    from solver_core.errors import InputError

    with pytest.raises(InputError, match="n_modes = 0"):
        build_or_reuse(TableRequest(wing=str(WING), machs=[1.5], ks=[0, 0.1], n_modes=0),
                       tmp_path / "t.npz")
    missing = tmp_path / "nowhere.yaml"
    with pytest.raises(InputError) as info:
        build_or_reuse(TableRequest(wing=str(missing), machs=[1.5], ks=[0, 0.1]), tmp_path / "t.npz")
    assert str(missing) in str(info.value) and "cannot read" in str(info.value)
    assert not (tmp_path / "t.npz").exists()


def wing_variant(tmp_path, old, new):
    text = WING.read_text()
    assert old in text
    path = tmp_path / "wing.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, words", [
    ("max_thickness: 0.041", "max_thickness: -0.041", ["max_thickness", "-0.041"]),
    ("max_thickness: 0.041", "max_thickness: thick", ["max_thickness", "thick"]),
    ("leading_edge_sweep_deg: 15.0", "leading_edge_sweep_deg: .nan", ["leading_edge_sweep_deg"]),
    ("semispan: 5.5251", "semispan: 5.5251\n  semispan: 6.0", ["semispan", "twice"]),
    ("length: in", "length: furlong", ["length", "furlong"]),
])
def test_wing_yaml_bad_field_is_one_clear_message(tmp_path, old, new, words):
    from solver_core.wing import load_wing
    from solver_core.errors import InputError

    path = wing_variant(tmp_path, old, new)
    with pytest.raises(InputError) as info:
        load_wing(path)
    message = str(info.value)
    assert str(path) in message, message
    for word in words:
        assert word in message, (word, message)


def test_wing_yaml_tags_are_refused_and_never_run(tmp_path):
    """YAML is loaded safely: a python/object tag is an error, and its code does not run."""
    from solver_core.wing import load_wing
    from solver_core.errors import InputError

    marker = tmp_path / "yaml_ran"
    path = tmp_path / "evil.yaml"
    path.write_text(f"name: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(InputError, match="tag refused"):
        load_wing(path)
    assert not marker.exists()


@pytest.mark.parametrize("content", [b"", b"\xff\xfe\x00binary", b"[unclosed", b"- a list\n"])
def test_wing_file_not_a_wing(tmp_path, content):
    from solver_core.wing import load_wing
    from solver_core.errors import InputError

    path = tmp_path / "w.yaml"
    path.write_bytes(content)
    with pytest.raises(InputError) as info:
        load_wing(path)
    assert str(path) in str(info.value)


def test_precompute_output_outside_the_allowed_places_is_refused(tmp_path):
    """An output whose directory does not exist is refused up front (nothing built, no
    directory created). There is no documented allowed-places policy yet; the least is
    not to create directory trees wherever the parameter points."""
    from flutter_ros.table_build import TableRequest, build_or_reuse
    from solver_core.errors import InputError

    target = tmp_path / "not" / "here" / "t.npz"
    request = TableRequest(wing=str(WING), machs=[2.0], ks=[0.0, 0.1], method="piston",
                           thickness=False, n_modes=1)
    try:
        with pytest.raises(InputError):
            build_or_reuse(request, target)
    finally:
        assert not (tmp_path / "not").exists()


# -- through a real node process ------------------------------------------------------------------

@pytest.mark.ros
@pytest.mark.parametrize("line, words", [
    ("    warn_margin: high\n", ["warn_margin"]),
    ("    stale_timeout: -1.0\n", ["stale_timeout", "-1.0"]),
])
def test_monitor_process_with_a_bad_params_file_exits_with_one_message(ros_node_factory,
                                                                     tmp_path, line, words):
    params = tmp_path / "monitor.yaml"
    params.write_text("/**/monitor:\n  ros__parameters:\n" + line)
    proc = ros_node_factory("monitor", params_files=[params])
    assert proc.wait(60) == 2
    log = ros_node_factory.logs()
    for word in words:
        assert word in log, log
    assert "Traceback" not in log, log
