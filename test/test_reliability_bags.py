"""Reliability (issue 6): damaged and foreign bags given to ``flutter-replay``.

A truncated bag, a bag without the air-data topics, air-data topics of the wrong or an
unknown message type, a directory that is not a bag: the tool prints what is wrong
(naming the bag or topic) and exits 2; and an existing good OUT_BAG is never replaced by
a half-written one — neither when the input is bad (even with ``--overwrite``), nor when
no monitor answers (exit 1), nor when writing fails midway (:func:`write_bag`).
The bags are written here with rosbags (the recorded flight ``test/data/flights/climb``
supplies a real one to damage).
"""
from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest

from flutter_ros.bags import FLOAT64, BagError, BagMessage, encode, read_bag, typestore, write_bag
from flutter_ros.replay import INPUT_TOPICS, main as replay_main

FLIGHT = Path(__file__).parent / "data" / "flights" / "climb"


def tree_digest(path: Path) -> str:
    """sha256 over every file (name and bytes) under ``path``."""
    h = hashlib.sha256()
    for f in sorted(p for p in path.rglob("*") if p.is_file()):
        h.update(str(f.relative_to(path)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def float_msg(topic, t_ns, value):
    Float64 = typestore().types[FLOAT64]
    return BagMessage(topic, FLOAT64, t_ns, encode(Float64(data=value), FLOAT64))


def string_msg(topic, t_ns, text):
    String = typestore().types["std_msgs/msg/String"]
    return BagMessage(topic, "std_msgs/msg/String", t_ns, encode(String(data=text), "std_msgs/msg/String"))


@pytest.fixture
def good_out(tmp_path):
    """An existing good output bag (a copy of the recorded flight) and its digest."""
    out = tmp_path / "out_bag"
    shutil.copytree(FLIGHT, out)
    return out, tree_digest(out)


def run_replay(capsys, in_bag, out_bag, *extra):
    status = replay_main([str(in_bag), str(out_bag), "--overwrite", "--discovery-timeout", "2",
                          "--answer-timeout", "2", *extra])
    err = capsys.readouterr().err
    return status, err


def assert_untouched(good_out, tmp_path):
    out, digest = good_out
    assert tree_digest(out) == digest
    # no staging directories left beside it
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".out_bag.")]


@pytest.mark.parametrize("fraction", [0.0, 0.05, 0.5, 0.95])
def test_truncated_bag(tmp_path, capsys, good_out, fraction):
    bag = tmp_path / "cut"
    shutil.copytree(FLIGHT, bag)
    storage = bag / "climb.mcap"
    data = storage.read_bytes()
    storage.write_bytes(data[: int(len(data) * fraction)])
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2, err
    assert "flutter-replay: error:" in err and str(bag) in err, err
    assert "Traceback" not in err
    assert_untouched(good_out, tmp_path)


def test_bag_without_metadata_and_a_plain_directory(tmp_path, capsys, good_out):
    bag = tmp_path / "nometa"
    shutil.copytree(FLIGHT, bag)
    (bag / "metadata.yaml").unlink()
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2 and str(bag) in err, err
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "notes.txt").write_text("not a bag")
    status, err = run_replay(capsys, plain, good_out[0])
    assert status == 2 and str(plain) in err, err
    status, err = run_replay(capsys, tmp_path / "absent", good_out[0])
    assert status == 2 and "does not exist" in err, err
    assert_untouched(good_out, tmp_path)


def test_metadata_garbled(tmp_path, capsys, good_out):
    bag = tmp_path / "garbled"
    shutil.copytree(FLIGHT, bag)
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2 and str(bag) in err, err
    assert_untouched(good_out, tmp_path)


def test_bag_without_the_expected_topics(tmp_path, capsys, good_out):
    bag = write_bag(tmp_path / "other", [float_msg("/other/topic", 10**9 * i, 1.0)
                                         for i in range(1, 4)])
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2, err
    for topic in INPUT_TOPICS.values():
        assert topic in err, err
    assert_untouched(good_out, tmp_path)


def test_air_data_topic_of_the_wrong_type(tmp_path, capsys, good_out):
    messages = [float_msg("/air_data/density", 10**9, 0.4), float_msg("/air_data/altitude", 10**9, 5000.0),
                string_msg("/air_data/mach", 10**9, "1.5")]
    bag = write_bag(tmp_path / "wrongtype", messages)
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2, err
    assert "/air_data/mach" in err and "std_msgs/msg/String" in err and FLOAT64 in err, err
    assert_untouched(good_out, tmp_path)


def unknown_type_bag(path, topic):
    """A bag whose ``topic`` carries a message type no typestore knows
    (``acme_msgs/msg/Gust``), registered from its own .msg definition."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("float64 speed\nstring note\n", "acme_msgs/msg/Gust"))
    Gust = store.types["acme_msgs/msg/Gust"]
    Float64 = store.types[FLOAT64]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        gust = writer.add_connection(topic, "acme_msgs/msg/Gust", typestore=store)
        plain = {t: writer.add_connection(t, FLOAT64, typestore=store)
                 for t in INPUT_TOPICS.values() if t != topic}
        for i in range(1, 4):
            writer.write(gust, i * 10**9, bytes(store.serialize_cdr(Gust(speed=3.0, note="x"),
                                                                   "acme_msgs/msg/Gust")))
            for name, conn in plain.items():
                writer.write(conn, i * 10**9, bytes(store.serialize_cdr(Float64(data=1.5), FLOAT64)))
    return path


def test_unknown_message_type_on_an_air_data_topic(tmp_path, capsys, good_out):
    bag = unknown_type_bag(tmp_path / "unknown", "/air_data/mach")
    status, err = run_replay(capsys, bag, good_out[0])
    assert status == 2, err
    assert "acme_msgs/msg/Gust" in err and "/air_data/mach" in err, err
    assert "Traceback" not in err
    assert_untouched(good_out, tmp_path)


def test_read_bag_with_an_unknown_type_elsewhere_still_reads(tmp_path):
    """An unknown type on a topic the replay does not use is carried, not decoded."""
    bag = unknown_type_bag(tmp_path / "extra", "/wind/gust")
    messages = read_bag(bag)
    assert {m.topic for m in messages} == {"/wind/gust", "/air_data/density", "/air_data/altitude",
                                           "/air_data/mach"}


def test_write_failing_midway_leaves_the_old_bag_and_no_staging(tmp_path, good_out):
    out, digest = good_out

    def messages():
        for i in range(1, 50):
            yield float_msg("/air_data/mach", i * 10**6, 1.5)
        raise OSError("disk full (injected)")

    with pytest.raises(BagError, match="disk full"):
        write_bag(out, messages(), overwrite=True)
    assert_untouched(good_out, tmp_path)

    def interrupted():
        yield float_msg("/air_data/mach", 10**6, 1.5)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_bag(out, interrupted(), overwrite=True)
    assert_untouched(good_out, tmp_path)


def test_existing_output_without_overwrite_is_refused_before_anything(tmp_path, capsys, good_out):
    status = replay_main([str(FLIGHT), str(good_out[0])])
    err = capsys.readouterr().err
    assert status == 2 and "already exists" in err, err
    assert_untouched(good_out, tmp_path)


@pytest.mark.ros
def test_no_monitor_running_exits_nonzero_and_keeps_the_good_output(tmp_path, capsys, good_out,
                                                                   ros_domain):
    """A good input bag but no monitor on this (private, loopback) domain: the replay gives
    up after --discovery-timeout, exits non-zero, and the old OUT_BAG is intact."""
    status, err = run_replay(capsys, FLIGHT, good_out[0])
    assert status in (1, 2), err
    assert "monitor" in err, err
    assert_untouched(good_out, tmp_path)
