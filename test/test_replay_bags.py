"""Bag I/O and the --check comparison without ROS processes (rosbags only)."""
from __future__ import annotations

import os

import pytest

from flutter_ros.bag_check import Tolerances, compare_bags
from flutter_ros.bags import (DIAGNOSTIC_ARRAY, FLOAT64, BagError, BagMessage, air_data_steps,
                              encode, read_bag, typestore, write_bag)
from flutter_ros.replay import INPUT_TOPICS, main as replay_main


def float_msg(topic, t_ns, value):
    Float64 = typestore().types[FLOAT64]
    return BagMessage(topic, FLOAT64, t_ns, encode(Float64(data=value), FLOAT64))


def diag_msg(t_ns, level, message, values):
    types = typestore().types
    Time = types["builtin_interfaces/msg/Time"]
    Header = types["std_msgs/msg/Header"]
    Status = types["diagnostic_msgs/msg/DiagnosticStatus"]
    KeyValue = types["diagnostic_msgs/msg/KeyValue"]
    Array = types[DIAGNOSTIC_ARRAY]
    sec, nsec = divmod(t_ns, 10**9)
    msg = Array(header=Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=""),
                status=[Status(level=level, name="flutter_monitor: flutter margin",
                               message=message, hardware_id="flutter_ros",
                               values=[KeyValue(key=k, value=v) for k, v in values.items()])])
    return BagMessage("/diagnostics", DIAGNOSTIC_ARRAY, t_ns, encode(msg, DIAGNOSTIC_ARRAY))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip_and_steps(tmp_path, storage):
    msgs = [float_msg("/air_data/density", 10, 0.4), float_msg("/air_data/altitude", 10, 9000.0),
            float_msg("/air_data/mach", 10, 2.0), float_msg("/air_data/mach", 20, 2.1),
            float_msg("/other", 20, 5.0)]
    path = write_bag(tmp_path / "b", msgs, storage=storage)
    back = read_bag(path)
    assert [(m.topic, m.timestamp) for m in back] == [(m.topic, m.timestamp) for m in msgs]
    steps = air_data_steps(back, INPUT_TOPICS)
    assert [s.timestamp for s in steps] == [10, 20]
    assert steps[0].values == {"density": 0.4, "altitude": 9000.0, "mach": 2.0}
    assert steps[1].values == {"mach": 2.1}


def test_write_refuses_to_overwrite_and_replaces_atomically(tmp_path):
    good = write_bag(tmp_path / "b", [float_msg("/air_data/mach", 1, 2.0)])
    with pytest.raises(BagError, match="already exists"):
        write_bag(good, [float_msg("/air_data/mach", 1, 3.0)])

    def broken():
        yield float_msg("/air_data/mach", 1, 3.0)
        raise KeyboardInterrupt          # the writer dies half-way

    with pytest.raises(KeyboardInterrupt):
        write_bag(good, broken(), overwrite=True)
    # the good bag is untouched and no temp directory is left beside it
    assert [m.data for m in read_bag(good)] == [float_msg("/air_data/mach", 1, 2.0).data]
    assert sorted(os.listdir(tmp_path)) == ["b"]
    write_bag(good, [float_msg("/air_data/mach", 1, 3.0)], overwrite=True)
    assert len(read_bag(good)) == 1 and sorted(os.listdir(tmp_path)) == ["b"]


def test_bad_bags_are_reported_by_path(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        read_bag(tmp_path / "none")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "metadata.yaml").write_text("not: a bag\n")
    with pytest.raises(BagError, match="junk"):
        read_bag(tmp_path / "junk")
    with pytest.raises(BagError, match="storage"):
        write_bag(tmp_path / "x", [], storage="zip")
    wrong_type = [diag_msg(5, 0, "x", {})]
    with pytest.raises(BagError, match="expected std_msgs/msg/Float64"):
        air_data_steps([BagMessage("/air_data/mach", DIAGNOSTIC_ARRAY, 5, wrong_type[0].data)],
                       INPUT_TOPICS)


def test_check_reports_every_difference_within_tolerances(tmp_path):
    base = {"level": "OK", "margin": "0.25", "table_path": "/a/t.npz", "flutter_method": "pk"}
    golden = write_bag(tmp_path / "g", [
        float_msg("/flutter/margin", 10, 0.25), diag_msg(10, 0, "flutter margin 0.250", base),
        float_msg("/flutter/margin", 20, 0.20)])
    same = write_bag(tmp_path / "s", [
        float_msg("/flutter/margin", 10, 0.25 * (1 + 1e-9)),
        diag_msg(10, 0, "flutter margin 0.250", dict(base, table_path="/other/place/t.npz")),
        float_msg("/flutter/margin", 20, 0.20)])
    assert compare_bags(same, golden) == []
    other = write_bag(tmp_path / "o", [
        float_msg("/flutter/margin", 10, 0.26),
        diag_msg(10, 1, "flutter margin 0.260", dict(base, margin="0.26", flutter_method="k",
                                                        extra="1"))])
    diffs = compare_bags(other, golden)
    text = "\n".join(diffs)
    assert "/flutter/margin: 1 messages != golden 2" in text
    assert "0.26 != golden 0.25" in text                  # the float topic
    assert ".level" in text and "[margin]" in text and "[flutter_method]" in text
    assert "key 'extra' output only" in text
    assert "number 0.260 != golden 0.250" in text          # numbers inside the message
    assert len(diffs) == 7
    # a looser tolerance hides the numeric differences only
    loose = compare_bags(other, golden, Tolerances(rtol=0.1))
    assert len(loose) == 4


def test_check_command_exit_codes(tmp_path, capsys):
    a = write_bag(tmp_path / "a", [float_msg("/flutter/margin", 1, 0.5)])
    b = write_bag(tmp_path / "b", [float_msg("/flutter/margin", 1, 0.6)])
    assert replay_main(["--check", str(a), str(a)]) == 0
    assert replay_main(["--check", str(a), str(b)]) == 1
    assert "0.5 != golden 0.6" in capsys.readouterr().out
    assert replay_main(["--check", str(a), str(tmp_path / "missing")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert replay_main(["--check", "--rtol", "-1", str(a), str(b)]) == 2


def test_check_equal_infinities_are_equal_and_signs_and_finite_values_differ(tmp_path, capsys):
    """IEEE 754: inf == inf, -inf == -inf; inf != -inf and inf != any finite number. A
    replay whose Float64 values and key-values hold infinities checks clean against
    itself; against a golden with the other sign or a finite value each differs."""
    inf = float("inf")

    def bag(name, value, text):
        return write_bag(tmp_path / name, [
            float_msg("/flutter/margin", 10, value),
            diag_msg(10, 0, "flutter margin", {"divergence_margin": text, "level": "OK"})])

    plus = bag("plus", inf, "inf")
    minus = bag("minus", -inf, "-inf")
    finite = bag("finite", 1e308, "1e308")
    assert compare_bags(plus, bag("plus2", inf, "inf")) == []
    assert compare_bags(minus, bag("minus2", -inf, "-inf")) == []
    assert replay_main(["--check", str(plus), str(plus)]) == 0
    assert "0 difference(s)" in capsys.readouterr().out
    for golden in (minus, finite):
        diffs = compare_bags(plus, golden)
        assert len(diffs) == 2, diffs                 # the Float64 and the key-value
        assert any("/flutter/margin" in d for d in diffs)
        assert any("[divergence_margin]" in d for d in diffs)
        assert len(compare_bags(golden, plus)) == 2
    assert replay_main(["--check", str(plus), str(minus)]) == 1


def test_every_config_file_the_help_names_exists():
    """`flutter-replay --help` tells the user which params file to start the monitor
    with; each config/... path it names must be a file of the repository."""
    import re

    from flutter_ros.processes import PACKAGE_ROOT
    from flutter_ros.replay import build_parser

    text = build_parser().format_help()
    named = set(re.findall(r"config/[\w./-]*\w", text))
    assert named, text                                   # the help does name one
    missing = sorted(p for p in named if not (PACKAGE_ROOT / p).is_file())
    assert not missing, f"named in flutter-replay --help but not in the repository: {missing}"


def test_check_compares_stamps_in_integer_ns(tmp_path):
    """A header stamp 1 ns off at an epoch time (1.75e9 s, where a double resolves ~240
    ns) is a difference by default; --stamp-tol admits it; bag times likewise."""
    t = 1_750_000_000_123_456_789
    values = {"level": "OK", "margin": "0.25"}

    def bag(name, stamp, bag_time):
        m = diag_msg(stamp, 0, "flutter margin 0.250", values)
        return write_bag(tmp_path / name, [BagMessage(m.topic, m.msgtype, bag_time, m.data)])

    golden = bag("g", t, t)
    assert compare_bags(bag("same", t, t), golden) == []
    diffs = compare_bags(bag("stamp", t + 1, t), golden)
    assert diffs == [f"/diagnostics[0] (t={t * 1e-9:.3f} s).header.stamp: {t + 1} ns != "
                     f"golden {t} ns (diff 1 ns)"]
    assert compare_bags(tmp_path / "stamp", golden, Tolerances(stamp_tol=1e-9)) == []
    diffs = compare_bags(bag("time", t, t - 1), golden)
    assert len(diffs) == 1 and f"bag time {t - 1} ns != golden {t} ns" in diffs[0]


def test_check_refuses_a_stamp_tolerance_that_is_not_finite(tmp_path, capsys):
    a = write_bag(tmp_path / "a", [float_msg("/flutter/margin", 1, 0.5)])
    assert replay_main(["--check", "--stamp-tol", "inf", str(a), str(a)]) == 2
    err = capsys.readouterr().err
    assert "--stamp-tol = inf" in err and "Traceback" not in err


def test_a_stamp_off_the_replay_clock_is_explained_by_what_it_is_near():
    """Wall-clock stamp (within a day of the replay's own clock): the monitor is not on
    sim time. Time 0 (a sim-time monitor that never got /clock) or any other time: not
    this replay's clock, with the bag's range to compare."""
    from flutter_ros.replay import clock_mismatch_message

    wall = 1_797_000_000_000_000_000
    bag = (1_000_000_000, 2_000_000_000)
    line = clock_mismatch_message(3, 1_300_000_000, wall - 5_000_000_000, "4", bag, wall)
    assert line.startswith("step 3 (t = 1.300000000 s): the monitor answered sample 4 stamped "
                           "1796999995.000000000 s, the wall clock")
    assert "use_sim_time:=true" in line and "config/flights/monitor_replay.yaml" in line
    line = clock_mismatch_message(3, 1_300_000_000, 0, "4", bag, wall)
    assert "stamped 0.000000000 s, no time of this bag (1.000000000 to 2.000000000 s)" in line
    assert "use_sim_time:=true" in line and "publishes /clock in ROS_DOMAIN_ID=" in line


@pytest.mark.parametrize("option", ["--answer-timeout", "--partial-wait", "--discovery-timeout",
                                    "--silence-timeout"])
def test_replay_refuses_a_wait_that_is_not_positive(tmp_path, capsys, option):
    status = replay_main([str(tmp_path / "in"), str(tmp_path / "out"), option, "0"])
    err = capsys.readouterr().err
    assert status == 2 and f"{option} = 0.0: must be > 0 s" in err, err


def test_progress_line_rewrites_one_line_and_blanks_what_a_longer_text_left():
    import io

    from flutter_ros.progress import ProgressLine

    out = io.StringIO()
    line = ProgressLine(out, interval=3600.0)    # nothing is redrawn unless forced
    line.update("step 1/3")
    line.update("step 2/3")                      # within the interval: not drawn
    assert out.getvalue() == "\rstep 1/3"
    line.update("3/3", force=True)
    assert out.getvalue() == "\rstep 1/3\r3/3     "
    line.update("done")
    line.update("3/3", force=True)               # on screen already: not drawn again
    line.update("done")
    line.close()                                 # the last text, then the end of the line
    assert out.getvalue() == "\rstep 1/3\r3/3     \rdone\n"
    line.close()                                 # ended already: nothing more
    quiet = io.StringIO()
    ProgressLine(quiet).close()                  # never given a text: writes nothing
    assert out.getvalue().endswith("done\n") and quiet.getvalue() == ""


# -- the typed answer flutter_ros_msgs/FlutterMargin (issue 16) ---------------------------

def _answer(level=0, trusted=True, time_ns=1_750_000_000_123_456_789, **values):
    from flutter_ros.monitor_core import Answer

    return Answer(level=level, message="m", sample=7, time_ns=time_ns,
                  inputs={"mach": (2.0, time_ns), "density": (0.2929, time_ns - 5),
                          "altitude": (12400.0, time_ns - 3)},
                  values=values, table={"table_hash": "ab" * 32}, trusted=trusted)


def margin_msg(t_ns, frame_id="/monitor", **changes):
    """A FlutterMargin bag message: the fields of a found flutter point, then ``changes``."""
    from flutter_ros.bags import FLUTTER_MARGIN
    from flutter_ros.margin_msg import margin_fields

    types = typestore().types
    fields = margin_fields(_answer(time_ns=t_ns, margin=0.144, flutter_speed=675.3,
                                   flutter_frequency=120.6, critical_mode=1,
                                   margin_is_lower_bound=False, true_airspeed=590.1))
    fields.update(changes)
    sec, nsec = divmod(t_ns, 10**9)
    msg = types[FLUTTER_MARGIN](header=types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id=frame_id),
        **fields)
    return BagMessage("/flutter/status", FLUTTER_MARGIN, t_ns, encode(msg, FLUTTER_MARGIN))


def test_flutter_margin_type_from_the_msg_text_has_the_generated_hash():
    """rosbags registers FlutterMargin from the .msg text; its RIHS01 hash equals the one
    rosidl generated for the built package (share/flutter_ros_msgs/msg/FlutterMargin.json),
    so bags written by the replay name the same type as rclpy's publishers."""
    import json

    from flutter_ros.bags import FLUTTER_MARGIN
    from flutter_ros.margin_msg import msg_path

    generated = json.loads((msg_path().parent / "FlutterMargin.json").read_text())
    expected = next(h["hash_string"] for h in generated["type_hashes"]
                    if h["type_name"] == FLUTTER_MARGIN)
    assert typestore().hash_rihs01(FLUTTER_MARGIN) == expected


def test_flutter_margin_from_rclpy_decodes_with_rosbags_exactly():
    """The monitor's rclpy message (to_msg) read back by rosbags: the stamp in integer ns,
    every field as the answer holds it; NaN where an untrusted answer has no value."""
    import math

    from rclpy.serialization import serialize_message

    from flutter_ros.bags import FLUTTER_MARGIN, decode
    from flutter_ros.margin_msg import to_msg
    from flutter_ros.stamps import stamp_ns

    t = 1_750_000_000_123_456_789
    found = _answer(time_ns=t, margin=0.144, flutter_speed=675.3, flutter_frequency=120.6,
                    critical_mode=1, margin_is_lower_bound=False, divergence_speed=900.0,
                    true_airspeed=590.1)
    back = decode(BagMessage("/flutter/status", FLUTTER_MARGIN, t,
                             bytes(serialize_message(to_msg(found, "/left/monitor")))))
    assert stamp_ns(back.header.stamp) == t and back.header.frame_id == "/left/monitor"
    assert (back.margin, back.flutter_speed, back.flutter_frequency, back.critical_mode,
            back.divergence_speed) == (0.144, 675.3, 120.6, 1, 900.0)
    assert (back.mach, back.density, back.true_airspeed) == (2.0, 0.2929, 590.1)
    assert back.trusted and not back.margin_is_lower_bound and back.sample == 7
    assert back.table_hash == "ab" * 32 and back.level == 0
    # an ERROR without a trusted answer: no margin, no flutter values, the inputs it judged
    untrusted = _answer(level=2, trusted=False, time_ns=t, margin=0.5, true_airspeed=590.1)
    back = decode(BagMessage("/flutter/status", FLUTTER_MARGIN, t,
                             bytes(serialize_message(to_msg(untrusted, "/monitor")))))
    assert not back.trusted and back.level == 2 and back.critical_mode == -1
    assert all(math.isnan(v) for v in (back.margin, back.flutter_speed, back.flutter_frequency,
                                       back.divergence_speed))
    assert back.mach == 2.0 and back.density == 0.2929
    # a STALE answer judged no sample: no Mach or density either
    stale = _answer(level=3, trusted=False, time_ns=t)
    back = decode(BagMessage("/flutter/status", FLUTTER_MARGIN, t,
                             bytes(serialize_message(to_msg(stale, "/monitor")))))
    assert back.level == 3 and math.isnan(back.mach) and math.isnan(back.density)


def test_check_compares_flutter_margin_field_by_field(tmp_path):
    t = 2_000_000_001
    golden = write_bag(tmp_path / "golden", [margin_msg(t)])
    assert compare_bags(write_bag(tmp_path / "same", [margin_msg(t)]), golden) == []
    cases = {"margin": ({"margin": 0.145}, ".margin: 0.145 != golden 0.144"),
             "lower bound": ({"margin_is_lower_bound": True}, ".margin_is_lower_bound"),
             "mode": ({"critical_mode": 2}, ".critical_mode: 2 != golden 1"),
             "hash": ({"table_hash": "cd" * 32}, ".table_hash"),
             "nan": ({"flutter_speed": float("nan")}, ".flutter_speed: nan != golden 675.3")}
    for name, (change, words) in cases.items():
        diffs = compare_bags(write_bag(tmp_path / name.replace(" ", "_"), [margin_msg(t, **change)]),
                             golden)
        assert len(diffs) == 1 and words in diffs[0], (name, diffs)
    diffs = compare_bags(write_bag(tmp_path / "frame", [margin_msg(t, frame_id="/tail/monitor")]),
                         golden)
    assert len(diffs) == 1 and "frame_id: '/tail/monitor' != golden '/monitor'" in diffs[0]
    # one nanosecond off in the stamp (same bag time): a difference, unless --stamp-tol
    other = margin_msg(t + 1)
    shifted = write_bag(tmp_path / "stamp", [BagMessage(other.topic, other.msgtype, t, other.data)])
    diffs = compare_bags(shifted, golden)
    assert len(diffs) == 1 and "header.stamp: 2000000002 ns != golden 2000000001 ns" in diffs[0]
    assert compare_bags(shifted, golden, Tolerances(stamp_tol=1e-9)) == []
    # within rtol: equal
    assert compare_bags(write_bag(tmp_path / "close", [margin_msg(t, margin=0.144 * (1 + 1e-9))]),
                        golden) == []
