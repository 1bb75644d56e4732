"""Reliability (issue 6): damaged and foreign Q-table files give a clear TableError naming
the problem, and a monitor offered a bad table keeps its good one and reports ERROR.

The faults are injected into a small, valid table written by :func:`save_table`: each
test rewrites the ``.npz`` with one thing wrong (members re-hashed with the product's own
``content_hash_of`` where the fault must get past the hash check to reach a later one).
The expected words in each message come from docs/QTABLE_FORMAT.md's load checks.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from solver_core.tables import QTable, TableError, load_table, save_table
from solver_core.tables.qtable import content_hash_of

MACHS = np.array([1.2, 2.0, 3.0])
KS = np.array([0.0, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0])
ARRAY_NAMES = ("mach", "reduced_frequency", "Q_real", "Q_imag", "modal_mass",
               "modal_stiffness", "modal_damping", "natural_frequencies_hz")


def small_table(c=0.1):
    """A valid 2-mode table (the closed-form pair of test_reliability_solvers)."""
    w1, w2 = 2 * math.pi * 10.0, 2 * math.pi * 14.0
    Q0 = np.array([[0.0, 0.084], [-0.084, 0.0]])
    Q = Q0[None, None] - 1j * c * KS[None, :, None, None] * np.eye(2)[None, None]
    Q = np.broadcast_to(Q, (MACHS.size, KS.size, 2, 2)).copy()
    return QTable(mach=MACHS, reduced_frequency=KS, Q=Q, modal_mass=np.eye(2),
                  modal_stiffness=np.diag([w1 ** 2, w2 ** 2]), modal_damping=np.zeros((2, 2)),
                  semichord_ref=0.5, natural_frequencies_hz=np.array([10.0, 14.0]),
                  method="piston", thickness=False, description="reliability pair")


def members(path):
    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def rewrite(path, data, rehash=True):
    """Write ``data`` (member name -> array) as an npz at ``path``; with ``rehash`` the
    content_hash member is recomputed from the arrays and header present."""
    data = dict(data)
    if rehash:
        header = json.loads(str(data["header"][()]))
        arrays = {n: data[n].astype(float) for n in ARRAY_NAMES if n in data}
        data["content_hash"] = np.array(content_hash_of(arrays, header))
    with open(path, "wb") as fh:
        np.savez(fh, **data)


@pytest.fixture
def good(tmp_path):
    return save_table(small_table(), tmp_path / "good.npz")


def expect_error(path, *words):
    with pytest.raises(TableError) as info:
        load_table(path)
    message = str(info.value)
    assert str(path) in message or Path(path).name in message, message
    for word in words:
        assert word in message, (word, message)
    return message


def test_good_table_round_trips(good):
    table = load_table(good)
    assert table.content_hash == small_table().content_hash


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.5, 0.9, 0.999])
def test_truncated_file(good, tmp_path, fraction):
    data = good.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[:int(len(data) * fraction)])
    expect_error(cut, "not a Q table")


@pytest.mark.parametrize("where", [0.25, 0.5, 0.75])
def test_corrupted_bytes_inside_the_archive(good, tmp_path, where):
    """One byte flipped inside the archive: CRC error, name mismatch or hash mismatch —
    whichever it hits, the loader must say TableError, never a zipfile traceback."""
    data = bytearray(good.read_bytes())
    data[int(len(data) * where)] ^= 0xFF
    bad = tmp_path / "flipped.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(TableError):
        load_table(bad)


@pytest.mark.parametrize("version", [0, 2, "1", None, True, 1.0])
def test_wrong_format_version(good, tmp_path, version):
    """Any value but the integer 1, named as the file writes it (JSON: "1", null, true):
    true was taken as version 1 (bool is an int in Python), so was 1.0."""
    data = members(good)
    header = json.loads(str(data["header"][()]))
    header["format_version"] = version
    data["header"] = np.array(json.dumps(header, sort_keys=True))
    bad = tmp_path / "version.npz"
    rewrite(bad, data)
    expect_error(bad, f"format_version = {json.dumps(version)}:")


def test_hash_mismatch(good, tmp_path):
    data = members(good)
    data["modal_stiffness"] = data["modal_stiffness"] * 1.01
    bad = tmp_path / "altered.npz"
    rewrite(bad, data, rehash=False)
    expect_error(bad, "content_hash mismatch")


@pytest.mark.parametrize("member, index", [("Q_real", (1, 2, 0, 1)), ("Q_imag", (0, 0, 1, 1)),
                                           ("modal_mass", (0, 0)), ("mach", (1,)),
                                           ("natural_frequencies_hz", (0,))])
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_inside(good, tmp_path, member, index, value):
    data = members(good)
    arr = data[member].copy()
    arr[index] = value
    data[member] = arr
    bad = tmp_path / "nan.npz"
    rewrite(bad, data)
    expect_error(bad, "not finite")


@pytest.mark.parametrize("member, shape, word", [
    ("Q_real", (3, 8, 2, 3), "Q"), ("modal_mass", (3, 3), "modal_mass"),
    ("modal_stiffness", (2,), "modal_stiffness"), ("natural_frequencies_hz", (3,), "natural_frequencies_hz"),
    ("mach", (3, 1), "mach"),
])
def test_wrong_shapes(good, tmp_path, member, shape, word):
    data = members(good)
    data[member] = np.ones(shape)
    if member == "Q_real":
        data["Q_imag"] = np.zeros(shape)
    bad = tmp_path / "shape.npz"
    rewrite(bad, data)
    message = expect_error(bad, word)
    assert "shape" in message


def test_q_real_and_imag_disagree(good, tmp_path):
    data = members(good)
    data["Q_imag"] = data["Q_imag"][:, :-1]
    bad = tmp_path / "parts.npz"
    rewrite(bad, data)
    expect_error(bad, "Q_imag shape")


@pytest.mark.parametrize("content", [b"", b"hello, this is not a table\n", b"PK\x03\x04garbage"])
def test_a_file_that_is_not_a_table(tmp_path, content):
    bad = tmp_path / "text.npz"
    bad.write_bytes(content)
    expect_error(bad, "not a Q table")


def test_a_single_npy_array(tmp_path):
    bad = tmp_path / "single.npz"
    with open(bad, "wb") as fh:
        np.save(fh, np.ones(3))
    expect_error(bad, "single array")


def test_an_npz_of_other_arrays(tmp_path):
    bad = tmp_path / "other.npz"
    np.savez(bad, x=np.ones(3))
    expect_error(bad, "missing", "mach", "not a Q table")


def test_missing_file_a_directory_and_a_device(tmp_path):
    """Each says what it is: a directory or a device is not "not found" (it was "does not exist")."""
    import os

    expect_error(tmp_path / "absent.npz", "not found")
    expect_error(tmp_path, "is a directory")
    expect_error(Path(os.devnull), "is a character device, not a regular file")
    fifo = tmp_path / "pipe.npz"
    os.mkfifo(fifo)
    expect_error(fifo, "FIFO")          # refused unopened: opening would block


@pytest.mark.parametrize("member", ["header", "Q_real", "content_hash"])
def test_an_npz_that_would_need_pickle(good, tmp_path, member):
    """An object array (which numpy stores pickled) in place of one member: refused, and
    the pickle is never run (its payload would create a file if it were)."""
    marker = tmp_path / "pickle_ran"

    class Exploit:
        def __reduce__(self):
            return (Path.touch, (marker,))

    data = members(good)
    data[member] = np.array([Exploit(), 1], dtype=object)
    bad = tmp_path / "pickled.npz"
    with open(bad, "wb") as fh:
        np.savez(fh, **data)
    expect_error(bad, "pickle", member)
    assert not marker.exists()


def test_header_not_json_and_not_an_object(good, tmp_path):
    data = members(good)
    data["header"] = np.array("{not json")
    bad = tmp_path / "header.npz"
    rewrite(bad, data, rehash=False)
    expect_error(bad, "header", "JSON")
    data["header"] = np.array("[1, 2]")
    rewrite(bad, data, rehash=False)
    expect_error(bad, "header", "JSON object")


def test_members_of_the_wrong_dtype(good, tmp_path):
    data = members(good)
    data["modal_mass"] = np.array([["a", "b"], ["c", "d"]])
    bad = tmp_path / "dtype.npz"
    rewrite(bad, data, rehash=False)
    expect_error(bad, "modal_mass", "dtype")


def test_save_is_atomic_and_leaves_no_temp_files(tmp_path):
    path = save_table(small_table(), tmp_path / "t.npz")
    save_table(small_table(c=0.2), path)          # overwrite
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.npz"]
    assert load_table(path).content_hash == small_table(c=0.2).content_hash


# -- a monitor offered a bad table ------------------------------------------------------------

@pytest.fixture
def bad_tables(good, tmp_path):
    """name -> path of a bad table, one per kind of fault above."""
    out = {}
    data = good.read_bytes()
    (tmp_path / "truncated.npz").write_bytes(data[: len(data) // 2])
    out["truncated"] = tmp_path / "truncated.npz"
    altered = members(good)
    altered["modal_stiffness"] = altered["modal_stiffness"] * 1.01
    rewrite(tmp_path / "altered.npz", altered, rehash=False)
    out["hash mismatch"] = tmp_path / "altered.npz"
    nan = members(good)
    nan["Q_real"] = nan["Q_real"].copy()
    nan["Q_real"][0, 0, 0, 0] = np.nan
    rewrite(tmp_path / "nan.npz", nan)
    out["nan"] = tmp_path / "nan.npz"
    (tmp_path / "text.npz").write_text("not a table")
    out["not a table"] = tmp_path / "text.npz"
    out["missing"] = tmp_path / "absent.npz"
    return out


def test_table_solver_refuses_bad_tables_and_the_core_keeps_the_good_one(good, bad_tables):
    """The node's swap is "build a TableSolver, swap only if that succeeded"
    (MonitorNode._load_table); the same sequence on MonitorCore keeps the old solver."""
    from flutter_ros.monitor_core import MonitorCore, MonitorSettings
    from flutter_ros.table_solver import TableSolver
    from solver_core.flutter import standard_atmosphere

    solver = TableSolver(good)
    core = MonitorCore(solver, MonitorSettings(), standard_atmosphere)
    for name, path in bad_tables.items():
        with pytest.raises(TableError) as info:
            TableSolver(path)
        assert str(Path(path).name) in str(info.value), (name, info.value)
        assert core.solver is solver
    with pytest.raises(TableError, match="differs from the announced"):
        TableSolver(good, expected_hash="0" * 64)


@pytest.mark.ros
def test_monitor_node_offered_bad_tables_keeps_its_good_one_and_logs_error(good, bad_tables,
                                                                          ros_domain):
    """The real MonitorNode (in this process, own context, nothing spun): a good table by
    parameter, then each bad one by announcement and by the table_path parameter; the
    node keeps the good solver, logs an error naming the file, and the parameter change is
    still answered (rejections are reported, not raised)."""
    import rclpy
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from flutter_ros.monitor_node import MonitorNode

    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        node = MonitorNode(context=context,
                           parameter_overrides=[Parameter("table_path", value=str(good))])
        solver = node.core.solver
        assert solver is not None and solver.path == Path(good).resolve()
        errors = []
        real_logger = node.get_logger()

        class Recorder:
            def error(self, text, *a, **k):
                errors.append(text)

            def __getattr__(self, name):
                return getattr(real_logger, name)

        node.get_logger = lambda: Recorder()
        for name, path in bad_tables.items():
            # (message, message info): rclpy hands the callback both (issue 16: the
            # announcer is recorded); Jazzy's info has timestamps and sequence numbers
            node._on_announcement(String(data=json.dumps({"path": str(path),
                                                          "content_hash": "f" * 64})), {})
            assert node.core.solver is solver, name
            assert errors and "rejected" in errors[-1] and Path(path).name in errors[-1], (name, errors)
            count = len(errors)
            node.set_parameters([Parameter("table_path", value=str(path))])
            assert node.core.solver is solver, name
            assert len(errors) == count + 1 and Path(path).name in errors[-1], (name, errors)
        node._on_announcement(String(data="{not json"), {})
        assert "announcement" in errors[-1]
        # the good table still answers: a complete sample inside it is not an ERROR of the table
        node.core.on_input("density", 0.3, 1.0)
        node.core.on_input("altitude", 10000.0, 1.0)
        answer = node.core.on_input("mach", 2.0, 1.0)
        assert answer is not None and "table" not in answer.message
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.ros
def test_monitor_node_offered_a_corrupted_archive_keeps_its_good_one(good, tmp_path, ros_domain):
    import rclpy
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from flutter_ros.monitor_node import MonitorNode

    data = bytearray(good.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad = tmp_path / "flipped.npz"
    bad.write_bytes(bytes(data))
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    try:
        node = MonitorNode(context=context,
                           parameter_overrides=[Parameter("table_path", value=str(good))])
        solver = node.core.solver
        try:
            node._on_announcement(String(data=json.dumps({"path": str(bad),
                                                          "content_hash": "f" * 64})), {})
            assert node.core.solver is solver
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.ros
@pytest.mark.slow
def test_precompute_killed_at_random_points_leaves_no_partial_table(ros_node_factory, tmp_path):
    """The precompute node (piston, 2 modes, 2 × 3 grid) SIGKILLed just after it logs
    its last point (around the write; a kill at a random moment of the run was tried too:
    2.4 s in, no table, nothing left — left out for time). Afterwards the output either
    does not exist or is a complete, valid table (a temp file may be left beside it when
    the kill lands inside the write: see test_stale_temp_file_is_cleaned_up); the next run completes and writes the same table as an undisturbed one
    (to 1e-7 of each array's largest entry: two builds of the same request differ in the
    last digits — the modal solve is not bit-reproducible — so content hashes differ)."""
    import random
    import signal
    import time

    out = tmp_path / "tables" / "t.npz"
    out.parent.mkdir()
    overrides = {"wing": str(Path(__file__).resolve().parent.parent / "config" / "wings" /
                             "ha145_aluminium.yaml"),
                 "machs": [1.5, 2.0], "ks": [0.0, 0.1, 0.5], "method": "piston",
                 "thickness": False, "n_modes": 2, "output": str(out), "exit_when_done": True}
    start = time.monotonic()
    proc = ros_node_factory("precompute", overrides=overrides)
    assert proc.wait(180) == 0, ros_node_factory.logs()
    duration = time.monotonic() - start
    reference = load_table(out).arrays()

    def same_as_reference(path):
        for name, arr in load_table(path).arrays().items():
            scale = max(float(np.max(np.abs(reference[name]))), 1e-300)
            assert np.max(np.abs(arr - reference[name])) <= 1e-7 * scale, name
        return True

    out.unlink()
    rng = random.Random(66)
    kills = []
    proc = ros_node_factory("precompute", overrides=overrides)
    t0 = time.monotonic()
    # just after the build's last point is logged, i.e. around the atomic write
    done = ros_node_factory.logs().count("6/6 points")
    while ros_node_factory.logs().count("6/6 points") == done and proc.poll() is None \
            and time.monotonic() - t0 < 120:
        time.sleep(0.005)
    time.sleep(rng.uniform(0.0, 0.05))
    delay = time.monotonic() - t0
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    leftovers = sorted(p.name for p in out.parent.iterdir() if p != out)
    kills.append((round(delay, 2), out.exists(), leftovers))
    if out.exists():
        assert same_as_reference(out)
        out.unlink()
    # a kill inside np.savez leaves save_table's temp file (seen: '.t.npz.fj_595m1.tmp'),
    # never a partial t.npz; that litter is pinned by test_stale_temp_file_is_cleaned_up
    assert all(re.fullmatch(r"\.t\.npz\..+\.tmp", name) for name in leftovers), leftovers
    proc = ros_node_factory("precompute", overrides=overrides)
    assert proc.wait(180) == 0, ros_node_factory.logs()
    assert same_as_reference(out)
    print(f"\nprecompute SIGKILL: full run {duration:.1f} s; kills (delay s, table written) {kills}")


def test_stale_temp_file_is_cleaned_up(tmp_path):
    """What a SIGKILL inside ``np.savez`` leaves (observed in the precompute SIGKILL test):
    a partial ``.t.npz.<random>.tmp`` beside the output. The next successful save of that
    output should remove it (it is this output's own temp, by its name)."""
    path = tmp_path / "t.npz"
    stale = tmp_path / ".t.npz.fj_595m1.tmp"
    stale.write_bytes(b"PK\x03\x04partial")
    save_table(small_table(), path)
    assert load_table(path).content_hash == small_table().content_hash
    assert not stale.exists()


def test_table_file_is_readable_like_an_ordinary_file(tmp_path):
    """A table is written with the mode an ordinary new file gets under the umask (0644 for
    umask 022), not mkstemp's 0600: a monitor running as another user must read it."""
    import os
    import stat

    old = os.umask(0o022)
    try:
        path = save_table(small_table(), tmp_path / "t.npz")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644


WRITER = r'''
import sys, time
import numpy as np
from solver_core.tables import QTable, save_table

n, n_m, n_k = 20, 6, 40                 # ~3 MB of Q: a write takes long enough to be hit
rng = np.random.default_rng(7)
Q = rng.normal(size=(n_m, n_k, n, n)) + 1j * rng.normal(size=(n_m, n_k, n, n))
table = QTable(mach=np.linspace(1.2, 3.0, n_m), reduced_frequency=np.linspace(0, 2, n_k), Q=Q,
               modal_mass=np.eye(n), modal_stiffness=np.diag(np.arange(1.0, n + 1)),
               modal_damping=np.zeros((n, n)), semichord_ref=0.5,
               natural_frequencies_hz=np.sqrt(np.arange(1.0, n + 1)) / (2 * np.pi), method="piston",
               thickness=False, description="kill target")
print(table.content_hash, flush=True)
while True:
    save_table(table, sys.argv[1])
'''


@pytest.mark.slow
def test_save_table_sigkilled_many_times_never_leaves_a_partial_table(tmp_path):
    """save_table in a loop in a child process, SIGKILLed 25 times at random moments (seeded):
    after every kill the output is absent or a complete table with the writer's content
    hash — never a partial file; the next save in this process removes every temp file the
    kills left. (Unlike the precompute test, most kills land inside the write: the loop
    does nothing else.)"""
    import os
    import random
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "t.npz"
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]),
               OPENBLAS_NUM_THREADS="1")
    rng = random.Random(20261213)
    outcomes = {"absent": 0, "complete": 0, "temps_left": 0}
    expected_hash = None
    for _ in range(25):
        proc = subprocess.Popen([sys.executable, str(script), str(out)], env=env,
                                stdout=subprocess.PIPE, text=True)
        digest = proc.stdout.readline().strip()
        assert digest, "the writer died before its first save (its table refused?)"
        assert expected_hash in (None, digest)
        expected_hash = digest
        time.sleep(rng.uniform(0.0, 0.4))
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        proc.stdout.close()
        if out.exists():
            assert load_table(out).content_hash == expected_hash
            outcomes["complete"] += 1
        else:
            outcomes["absent"] += 1
        if any(p.name.endswith(".tmp") for p in tmp_path.iterdir()):
            outcomes["temps_left"] += 1
    print(outcomes)
    assert outcomes["temps_left"] > 0          # the kills did land inside writes
    save_table(small_table(), out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.npz", "writer.py"]
    assert load_table(out).content_hash == small_table().content_hash
