"""Reliability (issue 6): bad configuration gets one clear message at start-up.

Checked directly on the validation functions (fast): every monitor and precompute
parameter (flutter_ros.monitor_node.PARAMETERS, flutter_ros.precompute_node.PARAMETERS)
with wrong-type, non-finite, out-of-range and not-a-choice values, and every string
parameter with names that break the ROS 2 topic-name rules, NUL characters, files that are
not there and outputs outside the allowed places, through
:func:`flutter_ros.params.check_value`; the same through the real nodes and their ``main``
in this process (exit status 2, one line on stderr); the precompute grid and wing-file checks
(:func:`flutter_ros.table_build.build_or_reuse` refuses before building); the wing YAML
loader (missing file, not YAML, a code-executing tag, duplicate keys, a bad field). Bad
params files go through a real monitor process (loopback, own domain, bounded).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
WING = REPO / "config" / "wings" / "ha145_aluminium.yaml"


def specs():
    from flutter_ros.monitor_node import PARAMETERS as MONITOR
    from flutter_ros.precompute_node import PARAMETERS as PRECOMPUTE

    return [("monitor", s) for s in MONITOR] + [("precompute", s) for s in PRECOMPUTE]


#: Topic names each breaking one rule of ROS 2 topic names (design.ros2.org, "Topic and
#: Service name mapping to DDS": not empty, no trailing or repeated '/', tokens of
#: alphanumerics and '_' not starting with a digit, '~' only first, balanced '{}' naming a
#: known substitution, at most 255 - 8 characters once expanded), and one with a NUL,
#: which rcl's C validators would silently cut ('/air\x00' would become '/air').
BAD_TOPICS = [("", "empty"), ("/", "forward slash"), ("/air_data/", "forward slash"),
              ("/air_data//mach", "repeated"), ("//mach", "repeated"),
              ("/air_data/1mach", "number"), ("/air data", "characters"),
              ("/air-data", "characters"), ("/air.data", "characters"),
              ("/m\u00e9ch", "characters"),
              ("/air/~mach", "tilde"), ("/air{", "curly"), ("{bogus}/mach", "substitution"),
              ("/" + "m" * 250, "length"), ("/air\x00data", "NUL")]
MISSING_DIR = REPO / "test" / "no_such_directory_here"


def bad_values(spec):
    """(value, word) pairs that must be refused for ``spec``, derived from its documented
    type, range, choices and kind; ``word`` (or None) must appear in the reason."""
    from flutter_ros.params import FILE, HASH, HASHES, OUTPUT, TEXT, TOPIC

    out = []
    if isinstance(spec.default, bool):
        return out                  # typed by rclpy; check_value has no range to check
    if isinstance(spec.default, (int, float)):
        out += [math.nan, math.inf, -math.inf, "0.5", None, True]
        if spec.low is not None:
            out.append(spec.low - max(1e-6, abs(spec.low) * 1e-6))
        if spec.high is not None:
            out.append(spec.high + max(1e-6, abs(spec.high) * 1e-6))
    elif spec.kind == HASHES:
        out += ["0" * 64, [math.nan], ["a"], [True], ["0" * 64, "F" * 64]]
    elif isinstance(spec.default, list):
        out += [[math.nan], [1.5, math.inf], ["a"], [True]]
        if spec.low is not None:
            out.append([spec.low - 0.5])
        if spec.high is not None:
            out.append([spec.high + 0.5])
    elif spec.choices:
        out += ["bogus", "", spec.choices[0].upper() + "x"]
    if not isinstance(spec.default, str):
        return [(v, None) for v in out]
    pairs = [(v, None) for v in out] + [(None, "string"), (5, "string"), (["/a"], "string")]
    if spec.kind == TOPIC:
        pairs += BAD_TOPICS
    elif spec.kind == FILE:
        pairs += [(str(WING) + "\x00.yaml", "NUL"), ("\x00", "NUL"),
                  (str(MISSING_DIR / "t.npz"), "not found"), ("no_such_file.npz", "not found"),
                  (str(REPO / "config"), "directory"), ("/dev/null", "regular file"),
                  ("f" * 300 + ".npz", "too long")]
        if not spec.optional:
            pairs.append(("", "empty"))
    elif spec.kind == HASH:
        pairs += [("abc", "sha256"), ("F" * 64, "sha256"), ("0" * 63, "sha256"),
                  ("0" * 65, "sha256"), ("g" * 64, "sha256"), ("\x00" * 64, "NUL")]
    elif spec.kind == TEXT:
        pairs += [("a\nb", "one line"), ("a\rb", "one line"), ("a\x00b", "NUL")]
    elif spec.kind == OUTPUT:
        pairs += [("", "empty"), (".", "not a file name"), ("..", "not a file name"),
                  (str(REPO / "config"), "directory"), ("/etc/passwd/t.npz", "not a directory"),
                  ("/no_such_directory_flutter/t.npz", "does not exist"),
                  ("~no_such_user_flutter/t.npz", "~"), ("t\x00.npz", "NUL"),
                  ("/tmp/" + "t" * 300 + ".npz", "too long")]
    return pairs


CASES = [(node, spec, value, word) for node, spec in specs() for value, word in bad_values(spec)]
STRING_CASES = [c for c in CASES if isinstance(c[1].default, str) and not c[1].choices]


@pytest.mark.parametrize("node, spec, value, word", CASES,
                         ids=[f"{n}-{s.name}-{v!r}"[:80] for n, s, v, _ in CASES])
def test_every_bad_parameter_value_is_refused_naming_it(node, spec, value, word):
    from flutter_ros.params import ParameterValueError, check_value

    assert os.getcwd() != "/"       # the outputs above must lie outside the working directory
    with pytest.raises(ParameterValueError) as info:
        check_value(spec, value, node_name=node)
    message = str(info.value)
    assert message.startswith(f"parameter {spec.name} = "), message
    assert repr(value) in message, message
    assert "\n" not in message
    if word is not None:
        assert word in message, (word, message)


def test_every_default_is_accepted():
    from flutter_ros.params import check_value

    for _, spec in specs():
        assert check_value(spec, spec.default) == spec.default


def test_case_count():
    """Enough cases to matter: every numeric/list/choice parameter has several, every
    topic, file and output parameter all of its kind's."""
    from flutter_ros.params import TOPIC

    assert len(CASES) >= 60, len(CASES)
    topics = [s for _, s in specs() if s.kind == TOPIC]
    # 9 of the monitor (table, 3 inputs, the stamped AirData input, 3 Float64 outputs, the
    # FlutterMargin status), 1 of the precompute
    assert len(topics) == 10, [s.name for s in topics]
    assert {s.name for _, s in specs() if isinstance(s.default, str) and not s.choices} == {
        s.name for _, s in specs() if s.kind and isinstance(s.default, str)}, \
        "a string parameter without a kind"


def test_runtime_changes_are_checked_for_form_not_on_the_file_system(tmp_path):
    """A runtime table_path is not looked up (the load refuses a missing file and says so on
    /diagnostics, test_reliability_dds.py); a NUL is refused at once."""
    from flutter_ros.monitor_node import PARAMETERS
    from flutter_ros.params import ParameterValueError, check_value

    spec = {s.name: s for s in PARAMETERS}["table_path"]
    missing = str(tmp_path / "absent.npz")
    assert check_value(spec, missing, at_start=False) == missing
    with pytest.raises(ParameterValueError, match="not found"):
        check_value(spec, missing)
    with pytest.raises(ParameterValueError, match="NUL"):
        check_value(spec, missing + "\x00", at_start=False)


def test_wing_lookup_without_an_ament_index(monkeypatch, tmp_path):
    """Outside an install (no AMENT_PREFIX_PATH) a wing that is nowhere is 'not found',
    not ament_index's EnvironmentError escaping as a traceback."""
    from flutter_ros.params import ParameterValueError, check_value
    from flutter_ros.precompute_node import PARAMETERS
    from solver_core.resources import resolve_user_path

    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.chdir(tmp_path)
    assert resolve_user_path("nowhere.yaml") == Path("nowhere.yaml")
    with pytest.raises(ParameterValueError, match=r"wing = 'nowhere.yaml': file not found"):
        check_value({s.name: s for s in PARAMETERS}["wing"], "nowhere.yaml")


@pytest.mark.parametrize("value", ["air_data/mach", "~/mach", "{node}/mach", "/a/_b_", "/A9"])
def test_topic_names_rclpy_accepts_are_accepted(value):
    """Relative, private and substituted names are valid ROS 2 names (expanded for the node)."""
    from flutter_ros.monitor_node import PARAMETERS
    from flutter_ros.params import check_value

    spec = {s.name: s for s in PARAMETERS}["mach_topic"]
    assert check_value(spec, value, node_name="monitor", namespace="/ns") == value


def test_a_topic_too_long_only_in_its_namespace_is_refused():
    """The 247-character limit applies to the expanded name: a relative name that fits alone
    is refused when the node's namespace makes it too long."""
    from flutter_ros.monitor_node import PARAMETERS
    from flutter_ros.params import ParameterValueError, check_value

    spec = {s.name: s for s in PARAMETERS}["mach_topic"]
    name = "m" * 200
    assert check_value(spec, name, node_name="monitor", namespace="/") == name
    with pytest.raises(ParameterValueError, match="length"):
        check_value(spec, name, node_name="monitor", namespace="/" + "n" * 60)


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
    assert f"wing file {str(missing)!r}: not found" in str(info.value)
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


# -- through the real nodes, in this process -------------------------------------------------------

#: (node, parameter, value, words) set as a parameter override on the real node.
NODE_CASES = [
    ("monitor", "mach_topic", "", ["empty"]),
    ("monitor", "density_topic", "/air_data//density", ["repeated"]),
    ("monitor", "margin_topic", "/flutter/margin\x00x", ["NUL"]),
    ("monitor", "table_topic", "{bogus}/table", ["substitution"]),
    ("monitor", "table_path", str(MISSING_DIR / "t.npz"), ["not found"]),
    ("monitor", "table_path", str(REPO / "config"), ["directory"]),
    ("precompute", "wing", "no_such_wing.yaml", ["not found", "share/flutter_ros"]),
    ("precompute", "output", "/no_such_dir_flutter/t.npz", ["does not exist"]),
    ("precompute", "announce_topic", "/flutter table", ["characters"]),
]


def node_class(name):
    from flutter_ros.monitor_node import MonitorNode
    from flutter_ros.precompute_node import PrecomputeNode

    return {"monitor": MonitorNode, "precompute": PrecomputeNode}[name]


@pytest.mark.ros
@pytest.mark.parametrize("node, name, value, words", NODE_CASES,
                         ids=[f"{n}-{p}-{v!r}"[:60] for n, p, v, _ in NODE_CASES])
def test_node_refuses_a_bad_string_parameter_when_it_starts(ros_domain, node, name, value, words):
    """The real node, constructed in its own context with the override, raises the one-line
    ParameterValueError from its constructor (before any subscription or build)."""
    import rclpy
    from rclpy.parameter import Parameter

    from flutter_ros.params import ParameterValueError

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        with pytest.raises(ParameterValueError) as info:
            node_class(node)(context=context, parameter_overrides=[Parameter(name, value=value)])
    finally:
        rclpy.try_shutdown(context=context)
    message = str(info.value)
    assert message.startswith(f"parameter {name} = {value!r}: "), message
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


@pytest.mark.ros
def test_monitor_refuses_a_runtime_table_path_with_a_nul(ros_domain):
    """table_path may change at run time: a NUL is refused with the reason (the parameter
    keeps its value); a missing file is left to the load, which reports it on /diagnostics."""
    import rclpy
    from rclpy.parameter import Parameter

    from flutter_ros.monitor_node import MonitorNode

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        node = MonitorNode(context=context)
        bad = str(REPO / "test" / "data" / "tables" / "x.npz\x00")
        result = node.set_parameters([Parameter("table_path", value=bad)])[0]
        assert not result.successful
        assert result.reason.startswith(f"parameter table_path = {bad!r}: "), result.reason
        assert "NUL" in result.reason
        assert node.get_parameter("table_path").value == ""
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def _stderr_lines(capfd):
    return [line for line in capfd.readouterr().err.splitlines() if line.strip()]


@pytest.mark.ros
@pytest.mark.parametrize("node, name, value, words",
                         [NODE_CASES[1], NODE_CASES[4], NODE_CASES[7]],
                         ids=["monitor-topic", "monitor-table_path", "precompute-output"])
def test_main_exits_2_with_one_line(ros_domain, monkeypatch, capfd, node, name, value, words):
    """The entry point (as ``ros2 run`` calls it, in this process): status 2, exactly one
    line on stderr naming the parameter and the value, no traceback; the node never gets to
    spin or build (either would fail the test)."""
    from flutter_ros import monitor_node, precompute_node

    def must_not_run(*a, **k):
        raise AssertionError("the node went on after a bad parameter")

    monkeypatch.setattr(monitor_node, "spin", must_not_run)
    monkeypatch.setattr(precompute_node.PrecomputeNode, "run", must_not_run)
    main = {"monitor": monitor_node.main, "precompute": precompute_node.main}[node]
    assert main([node, "--ros-args", "-p", f"{name}:={value}"]) == 2
    lines = _stderr_lines(capfd)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{node}: error: parameter {name} = {value!r}: "), lines
    for word in words:
        assert word in lines[0], (word, lines)
    if node == "precompute":
        assert not Path("/no_such_dir_flutter").exists()


@pytest.mark.ros
@pytest.mark.parametrize("content, words", [
    (None, ["params.yaml", "opening"]),
    ("/**/monitor:\n  ros__parameters:\n    mach_topic: [unclosed\n", ["params.yaml", "line 3"]),
], ids=["missing", "not-yaml"])
def test_main_with_a_params_file_rcl_cannot_read_exits_2_with_one_line(
        ros_domain, tmp_path, monkeypatch, capfd, content, words):
    """rcl refuses the file inside rclpy.init; its own 'Failed to parse global arguments'
    log line is held back, so one line says which file and why."""
    from flutter_ros import monitor_node

    monkeypatch.setattr(monitor_node, "spin", lambda *a, **k: pytest.fail("node started"))
    params = tmp_path / "params.yaml"
    if content is not None:
        params.write_text(content)
    assert monitor_node.main(["monitor", "--ros-args", "--params-file", str(params)]) == 2
    lines = _stderr_lines(capfd)
    assert len(lines) == 1 and lines[0].startswith("monitor: error: "), lines
    for word in words:
        assert word in lines[0], (word, lines)


@pytest.mark.ros
def test_yaml_tag_in_a_params_file_is_never_run(ros_domain, tmp_path, monkeypatch, capfd):
    """rcl's parser builds no objects from tags: the tagged value stays a plain list, which
    a string parameter refuses by type; the command in it never runs."""
    from flutter_ros import monitor_node

    monkeypatch.setattr(monitor_node, "spin", lambda *a, **k: pytest.fail("node started"))
    marker = tmp_path / "ran"
    params = tmp_path / "params.yaml"
    params.write_text("/**/monitor:\n  ros__parameters:\n    mach_topic: "
                      f"!!python/object/apply:os.system ['touch {marker}']\n")
    assert monitor_node.main(["monitor", "--ros-args", "--params-file", str(params)]) == 2
    lines = _stderr_lines(capfd)
    assert len(lines) == 1 and "mach_topic" in lines[0], lines
    assert not marker.exists()


# -- through a real node process ------------------------------------------------------------------

@pytest.mark.ros
@pytest.mark.parametrize("line, words", [
    ("    warn_margin: high\n", ["warn_margin"]),
    ("    stale_timeout: -1.0\n", ["stale_timeout", "-1.0"]),
    ('    mach_topic: "/air data/mach"\n', ["mach_topic", "'/air data/mach'", "topic name"]),
    (f"    table_path: {MISSING_DIR / 't.npz'}\n", ["table_path", str(MISSING_DIR), "not found"]),
])
def test_monitor_process_with_a_bad_params_file_exits_with_one_message(ros_node_factory,
                                                                     tmp_path, line, words):
    params = tmp_path / "monitor.yaml"
    params.write_text("/**/monitor:\n  ros__parameters:\n" + line)
    proc = ros_node_factory("monitor", params_files=[params])
    assert proc.wait(60) == 2
    log = ros_node_factory.logs()
    lines = [x for x in log.splitlines()[1:] if x.strip()]      # [0]: the '--- file' header
    assert len(lines) == 1 and lines[0].startswith("monitor: error: "), log
    for word in words:
        assert word in lines[0], (word, log)
    assert "Traceback" not in log, log
