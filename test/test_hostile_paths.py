"""Issue 15, paths: no command destroys an input or anything that is not an output file; a bad
path is one line naming it and why, exit 2, before any work; values are quoted as given.

Before the fix ``-o`` equal to an input replaced the input (``qtable wing.yaml -o wing.yaml``),
``flutter-replay IN IN --overwrite`` waited for a monitor to replace its own input bag,
``--overwrite`` deleted any directory or file named as OUT_BAG, ``-o`` a FIFO or a device put
a regular file in its place, a missing directory or a directory as ``-o`` gave a traceback
after the work was done, a directory or a FIFO given as input was "not found" (or blocked on
the FIFO), and ``--mach 3.0000000001`` was reported as "Mach = 3". The guard is
:mod:`solver_core.output_paths` (inputs: :mod:`solver_core.input_paths`).

Nothing here can write outside ``tmp_path``: devices and pseudo file systems are given only to
the guard itself, which refuses them before anything is created; FIFOs are made in
``tmp_path``. Expensive work is replaced by a function that fails the test if it is reached,
so "checked before any work" is what the tests assert.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import stat
import time
from pathlib import Path

import pytest

from solver_core import cli

REPO = Path(__file__).resolve().parents[1]
WING = REPO / "config" / "wings" / "ha145_aluminium.yaml"
DECK = REPO / "data" / "nastran" / "ha145_15deg_swept_wing" / "ha145_structure_aluminium.bdf"
OP4 = REPO / "data" / "nastran" / "ha145b_bah_wing" / "ha145b.op4"
TABLE = REPO / "data" / "tables" / "ha145_aluminium_bem.npz"
FLIGHT = REPO / "test" / "data" / "flights" / "climb"
#: the HA145B deck's MKAERO1 reduced frequencies and REFC (data/nastran/ha145b_bah_wing/README.md)
OP4_ARGS = ["--k", "0.000001", "0.001", "0.05", "0.1", "0.2", "0.5", "1.0", "--refc", "131.232",
            "--mach", "0"]


def fingerprint(path: Path):
    """What must not change: mode, inode, mtime and bytes of ``path`` and, for a directory,
    of everything under it."""
    path = Path(path)
    entries = [path, *sorted(path.rglob("*"))] if path.is_dir() and not path.is_symlink() else [path]
    out = []
    for entry in entries:
        st = os.lstat(entry)
        data = hashlib.sha256(entry.read_bytes()).hexdigest() if stat.S_ISREG(st.st_mode) else None
        out.append((entry.name, st.st_mode, st.st_ino, st.st_mtime_ns, data))
    return out


def must_not_run(*args, **kwargs):
    raise AssertionError("the work started before the paths were checked")


def one_line_error(capsys, command: str) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"{command}: error: "), err
    return lines[0]


# -- every flutter-core command that writes, with -o naming its input ------------------------------

#: writer -> (file copied into tmp_path as its input, argv(input, output)).
WRITERS = {
    "qtable": (WING, lambda i, o: ["qtable", i, "--mach", "2", "--k", "0", "0.2", "--method",
                                   "piston", "--modes", "2", "--quiet", "-o", o]),
    "import-nastran": (OP4, lambda i, o: ["import-nastran", i, *OP4_ARGS, "-o", o]),
    "vg --csv": (TABLE, lambda i, o: ["vg", i, "--mach", "2", "--density", "0.3", "--speed-range",
                                      "100", "700", "--n-speeds", "3", "--csv", o]),
    "vg --plot": (TABLE, lambda i, o: ["vg", i, "--mach", "2", "--density", "0.3", "--speed-range",
                                       "100", "700", "--n-speeds", "3", "--plot", o]),
    "modes --write-modes": (DECK, lambda i, o: ["modes", i, "--n", "2", "--write-modes", o]),
    "ch10-to-bag": (REPO / "test" / "data" / "ch10" / "leave_table.c10",
                    lambda i, o: ["ch10-to-bag", i, "-o", o]),
    # reads the shipped wing files (here: copies, wings_dir patched), names none of them
    "paper-tables": (WING, lambda i, o: ["paper-tables", "--cases", "swept_m13", "--structure",
                                         "plate", "-o", o]),
}

#: writers whose output is a rosbag2 directory
BAG_WRITERS = {"ch10-to-bag"}

#: what the expensive step of each writer is (replaced by must_not_run where the test says so)
HEAVY = {"qtable": "solver_core.structure.solve_modes",
         "import-nastran": "solver_core.tables.nastran_op4.import_op4",
         "vg --csv": "solver_core.flutter.vg_diagram.vg_diagram",
         "vg --plot": "solver_core.flutter.vg_diagram.vg_diagram",
         "modes --write-modes": "solver_core.structure.solve_modes",
         "paper-tables": "solver_core.validation.run_paper_tables",
         "ch10-to-bag": "solver_core.telemetry.ch10_stream.iter_packets"}


def writer_input(writer: str, tmp_path: Path, monkeypatch) -> Path:
    """A copy of the writer's input in tmp_path (paper-tables: its wing folder pointed there,
    and its minutes-long run replaced by an empty one: the -o write is what is tested)."""
    source, _ = WRITERS[writer]
    folder = tmp_path / "inputs"
    folder.mkdir()
    copy = folder / source.name
    shutil.copy2(source, copy)
    if writer == "paper-tables":
        monkeypatch.setattr("solver_core.validation.paper_cases.wings_dir", lambda: folder)
        monkeypatch.setattr("solver_core.validation.run_paper_tables", lambda *a, **k: [])
    return copy


def alias_of(inp: Path, how: str, tmp_path: Path, monkeypatch) -> str:
    """A path that names the file ``inp``: itself, relative, through ``sub/..``, a hard link,
    a symbolic link."""
    if how == "itself":
        return str(inp)
    if how == "relative":
        monkeypatch.chdir(inp.parent)
        return inp.name
    if how == "../ path":
        (inp.parent / "sub").mkdir()
        return str(inp.parent / "sub" / ".." / inp.name)
    link = tmp_path / f"link{inp.suffix}"
    if how == "hard link":
        os.link(inp, link)
    else:
        os.symlink(inp, link)
    return str(link)


ALIASES = ["itself", "relative", "../ path", "hard link", "symbolic link"]


@pytest.mark.parametrize("how", ALIASES)
@pytest.mark.parametrize("writer", list(WRITERS))
def test_output_naming_the_input_is_refused_and_the_input_kept(writer, how, tmp_path, monkeypatch,
                                                               capsys):
    """Each writer run for real with its output naming its input, under every name: exit 2,
    one line, and the input's bytes, inode and mtime unchanged."""
    inp = writer_input(writer, tmp_path, monkeypatch)
    before = fingerprint(inp)
    out = alias_of(inp, how, tmp_path, monkeypatch)
    status = cli.main(WRITERS[writer][1](str(inp) if how != "relative" else inp.name, out))
    line = one_line_error(capsys, f"flutter-core {writer.split()[0]}")
    assert status == 2
    assert repr(out) in line and "an output never replaces an input" in line, line
    assert fingerprint(inp) == before


def test_two_outputs_of_one_command_must_differ(tmp_path, capsys):
    inp = tmp_path / TABLE.name
    shutil.copy2(TABLE, inp)
    out = str(tmp_path / "v.out")
    status = cli.main(["vg", str(inp), "--mach", "2", "--density", "0.3", "--n-speeds", "3",
                       "--csv", out, "--plot", out])
    line = one_line_error(capsys, "flutter-core vg")
    assert status == 2 and "--plot = " in line and "the --csv output" in line, line
    assert not Path(out).exists()


def test_every_cli_writer_goes_through_the_guard():
    """Every option of a flutter-core command that takes a file to write (its help says
    "write" or "output") is declared in its module's OUTPUTS, which cli.main hands to the
    guard, and every declared output is in the WRITERS table above."""
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    declared, found = set(), set()
    for name, subparser in sub.choices.items():
        module = subparser.get_default("_module")
        outputs = getattr(module, "OUTPUTS", ())
        declared |= {f"{name} {dest}" for dest in outputs}
        for action in subparser._actions:
            if action.nargs != 0 and re.search(r"\b(write|output)\b", (action.help or "").lower()):
                found.add(f"{name} {action.dest}")
    assert found == declared
    covered = {"qtable output", "import-nastran output", "vg csv", "vg plot",
               "modes write_modes", "paper-tables output", "ch10-to-bag output"}
    assert covered == declared, "a writer was added: give it a row in WRITERS"


# -- bad outputs: one line, exit 2, before any work -------------------------------------------

def _bad(tmp_path: Path, case: str) -> tuple[str, str]:
    """(output path, a word of the reason) for each kind of unusable output."""
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "a_dir").mkdir()
    if case == "FIFO":
        os.mkfifo(tmp_path / "fifo")
    return {
        "missing directory": (str(tmp_path / "nowhere" / "out.x"), "does not exist"),
        "../ through a missing directory": (str(tmp_path / "nowhere" / ".." / "out.x"),
                                            "does not exist"),
        "existing directory": (str(tmp_path / "a_dir"), "is a directory"),
        "empty": ("", "not a file name"),
        "dot": (".", "not a file name"),
        "trailing slash": (str(tmp_path / "new") + "/", "not a file name"),
        "parent is a file": (str(tmp_path / "a_file" / "out.x"), "not a directory"),
        "FIFO": (str(tmp_path / "fifo"), "FIFO"),
        "name too long": (str(tmp_path / ("n" * 300)), "too long"),
        "temporary name too long": (str(tmp_path / ("n" * 250)), "too long"),
    }[case]


BAD_OUTPUTS = ["missing directory", "../ through a missing directory", "existing directory",
               "empty", "dot", "trailing slash", "parent is a file", "FIFO", "name too long",
               "temporary name too long"]


@pytest.mark.parametrize("case", BAD_OUTPUTS)
@pytest.mark.parametrize("writer", list(WRITERS))
def test_bad_output_is_one_line_before_any_work(writer, case, tmp_path, monkeypatch, capsys):
    if writer in BAG_WRITERS and case == "trailing slash":
        pytest.skip("a bag is a directory: OUT/ names it (output_paths kind BAG)")
    inp = writer_input(writer, tmp_path, monkeypatch)
    monkeypatch.setattr(HEAVY[writer], must_not_run)
    out, word = _bad(tmp_path, case)
    listing = sorted(os.listdir(tmp_path))
    status = cli.main(WRITERS[writer][1](str(inp), out))
    line = one_line_error(capsys, f"flutter-core {writer.split()[0]}")
    assert status == 2 and repr(out) in line and word in line, line
    assert sorted(os.listdir(tmp_path)) == listing           # nothing created or replaced
    if case == "FIFO":
        assert stat.S_ISFIFO(os.lstat(out).st_mode)


@pytest.mark.parametrize("path, word", [
    ("/dev/null", "is a character device"),
    ("/proc/flutter_issue15.npz", "no file can be created in /proc"),
    ("/proc/self/status", "no file can be created in /proc"),
    ("/sys/flutter_issue15.npz", "no file can be created in /sys"),
])
def test_devices_and_pseudo_file_systems_are_refused_by_the_guard(path, word):
    """Given to the guard only (a refused path is never written): a device by its type, /proc
    and /sys because no file can be created there, even by root."""
    from solver_core.output_paths import OutputPathError, check_output

    with pytest.raises(OutputPathError) as info:
        check_output(path, label="-o")
    assert str(info.value).startswith(f"-o = {path!r}: ") and word in str(info.value)


def test_the_writers_refuse_what_the_guard_refuses(tmp_path):
    """atomic_write, save_table and write_bag run the guard again as they write: a FIFO stays a
    FIFO, a directory that is no bag and a plain file named as a bag survive --overwrite."""
    from flutter_ros.bags import write_bag
    from solver_core.fileio import atomic_write
    from solver_core.output_paths import OutputPathError
    from solver_core.tables import load_table, save_table

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OutputPathError, match="FIFO"):
        atomic_write(fifo, lambda tmp: Path(tmp).write_text("x"))
    with pytest.raises(OutputPathError, match="FIFO"):
        save_table(load_table(TABLE), fifo)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "keep.txt").write_text("not a bag")
    plain = tmp_path / "plain.txt"
    plain.write_text("not a bag either")
    for target, word in ((folder, "no metadata.yaml"), (plain, "not a rosbag2 directory")):
        before = fingerprint(target)
        with pytest.raises(OutputPathError, match=word):
            write_bag(target, [], overwrite=True)
        assert fingerprint(target) == before
    assert sorted(os.listdir(tmp_path)) == ["fifo", "notes", "plain.txt"]


# -- inputs: what they are, said before they are opened ---------------------------------------

#: reader -> argv(input, a free output path in tmp_path)
READERS = {
    "modes": lambda i, o: ["modes", i],
    "flutter": lambda i, o: ["flutter", i, "--mach", "2", "--density", "0.3"],
    "vg": lambda i, o: ["vg", i, "--mach", "2", "--density", "0.3", "--csv", o],
    "matched": lambda i, o: ["matched", i, "--altitude", "12000"],
    "steady": lambda i, o: ["steady", i, "--mach", "2"],
    "aero": lambda i, o: ["aero", i, "--mach", "2", "--k", "0.1", "--motion", "plunge"],
    "qtable": lambda i, o: ["qtable", i, "--mach", "2", "--k", "0", "0.1", "-o", o],
    "import-nastran": lambda i, o: ["import-nastran", i, *OP4_ARGS, "-o", o],
}


@pytest.mark.timeout(30)       # before the fix a FIFO blocked the reader that opened it
@pytest.mark.parametrize("kind, word", [("directory", "is a directory"),
                                        ("FIFO", "is a FIFO (named pipe), not a regular file"),
                                        ("device", "is a character device, not a regular file")])
@pytest.mark.parametrize("reader", list(READERS))
def test_input_that_is_no_regular_file_says_what_it_is(reader, kind, word, tmp_path, capsys):
    if kind == "directory":
        inp = tmp_path / "folder.yaml"
        inp.mkdir()
    elif kind == "FIFO":
        inp = tmp_path / "pipe.yaml"
        os.mkfifo(inp)
    else:
        inp = Path("/dev/null")                   # read at most; stat only, in fact
    out = tmp_path / "out.x"
    status = cli.main(READERS[reader](str(inp), str(out)))
    line = one_line_error(capsys, f"flutter-core {reader}")
    assert status == 2 and repr(str(inp)) in line and word in line, line
    assert "not found" not in line and not out.exists()


@pytest.mark.timeout(30)
@pytest.mark.parametrize("argv", [["IN", "OUT"], ["--check", "IN", "OUT"]], ids=["replay", "check"])
def test_bag_input_that_is_a_fifo_or_a_device_says_so(argv, tmp_path, monkeypatch, capsys):
    import rclpy

    from flutter_ros.replay import main as replay_main

    monkeypatch.setattr(rclpy, "init", must_not_run)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    good = tmp_path / "good"
    shutil.copytree(FLIGHT, good)
    for inp, word in ((fifo, "is a FIFO (named pipe)"), (Path("/dev/null"), "is a character device")):
        args = [{"IN": str(inp), "OUT": str(tmp_path / "out") if argv[0] != "--check" else str(good)}
                .get(a, a) for a in argv]
        status = replay_main(args)
        line = one_line_error(capsys, "flutter-replay")
        assert status == 2 and repr(str(inp)) in line and word in line, line


# -- flutter-replay: never its input, at once, before any ROS set-up -----------------------------

def _bag_alias(how: str, bags: Path, inp: Path) -> Path:
    if how == "itself":
        return inp
    if how == "./bags/../bags/IN":
        return bags / ".." / bags.name / inp.name
    if how == "symbolic link":
        os.symlink(inp, bags / "link")
        return bags / "link"
    if how == "inside it":
        return inp / "sub"
    return bags                                      # "containing it"


@pytest.mark.parametrize("how", ["itself", "./bags/../bags/IN", "symbolic link", "inside it",
                                 "containing it"])
def test_replay_refuses_its_input_bag_at_once_whatever_the_flags(how, tmp_path, monkeypatch, capsys):
    import rclpy

    from flutter_ros.replay import main as replay_main

    monkeypatch.setattr(rclpy, "init", must_not_run)       # the guard runs before any ROS set-up
    bags = tmp_path / "bags"
    bags.mkdir()
    inp = bags / "IN"
    shutil.copytree(FLIGHT, inp)
    before = fingerprint(inp)
    out = _bag_alias(how, bags, inp)
    start = time.monotonic()
    status = replay_main([str(inp), str(out), "--overwrite", "--discovery-timeout", "1"])
    line = one_line_error(capsys, "flutter-replay")
    assert time.monotonic() - start < 5.0
    assert status == 2 and f"OUT_BAG = {str(out)!r}" in line and "the input" in line, line
    assert fingerprint(inp) == before


@pytest.mark.parametrize("case, word", [("a plain file", "not a rosbag2 directory"),
                                        ("a directory that is no bag", "no metadata.yaml"),
                                        ("a FIFO", "is a FIFO"),
                                        ("a missing directory outside the working directory",
                                         "does not exist")])
def test_replay_output_that_is_no_bag_is_never_replaced(case, word, tmp_path, monkeypatch, capsys):
    """--overwrite replaces a bag, nothing else (before the fix it moved any file or directory
    aside and deleted it)."""
    import rclpy

    from flutter_ros.replay import main as replay_main

    monkeypatch.setattr(rclpy, "init", must_not_run)
    inp = tmp_path / "IN"
    shutil.copytree(FLIGHT, inp)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    out = tmp_path / "target"
    if case == "a plain file":
        out.write_text("keep me")
    elif case == "a directory that is no bag":
        out.mkdir()
        (out / "keep.txt").write_text("keep me")
    elif case == "a FIFO":
        os.mkfifo(out)
    else:
        out = tmp_path / "nowhere" / "OUT"
    before = fingerprint(out) if os.path.lexists(out) else None
    status = replay_main([str(inp), str(out), "--overwrite"])
    line = one_line_error(capsys, "flutter-replay")
    assert status == 2 and word in line, line
    assert (fingerprint(out) if os.path.lexists(out) else None) == before
    assert not (tmp_path / "nowhere").exists()


# -- the ROS-side writers: precompute, demo, make_flights ------------------------------------------

@pytest.mark.parametrize("how", ["itself", "hard link", "symbolic link"])
def test_precompute_never_writes_its_table_over_the_wing(how, tmp_path, monkeypatch):
    from flutter_ros.table_build import TableRequest, build_or_reuse
    from solver_core.output_paths import OutputPathError

    wing = tmp_path / "inputs" / WING.name
    wing.parent.mkdir()
    shutil.copy2(WING, wing)
    before = fingerprint(wing)
    output = alias_of(wing, how, tmp_path, monkeypatch)
    request = TableRequest(wing=str(wing), machs=[2.0], ks=[0.0, 0.1], method="piston",
                           thickness=False, n_modes=1)
    with pytest.raises(OutputPathError) as info:
        build_or_reuse(request, output)
    assert str(info.value).startswith(f"precompute: output = {output!r}: is the input")
    assert fingerprint(wing) == before


def test_precompute_output_parameter_that_is_a_fifo_is_refused_at_start(tmp_path):
    from flutter_ros.params import ParameterValueError, check_value
    from flutter_ros.precompute_node import PARAMETERS

    fifo = tmp_path / "table.npz"
    os.mkfifo(fifo)
    spec = next(s for s in PARAMETERS if s.name == "output")
    with pytest.raises(ParameterValueError, match="FIFO"):
        check_value(spec, str(fifo), node_name="precompute")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.fixture
def no_ros_processes(monkeypatch):
    """Nothing may start a node or change this process' ROS environment: the tests below must
    be refused before either."""
    from flutter_ros import processes

    monkeypatch.setattr(processes, "start_node", must_not_run)
    monkeypatch.setattr(processes, "free_domain_id", must_not_run)


@pytest.mark.parametrize("where", ["inside the flight bag", "over the bundled table"])
def test_demo_refuses_outputs_over_its_inputs_before_anything(where, tmp_path, monkeypatch, capsys,
                                                             no_ros_processes):
    from flutter_ros import demo, make_flights

    flights = tmp_path / "flights"
    shutil.copytree(FLIGHT.parent / "accel_12km", flights / "accel_12km")
    table = tmp_path / "data" / "tables" / TABLE.name
    table.parent.mkdir(parents=True)
    shutil.copy2(TABLE, table)
    monkeypatch.setattr(make_flights, "FLIGHT_DIR", flights)
    monkeypatch.setattr(make_flights, "DEFAULT_TABLE", table)
    out = flights / "accel_12km" if where == "inside the flight bag" else tmp_path / "data"
    before = fingerprint(tmp_path)
    status = demo.main(["--out", str(out)])
    line = one_line_error(capsys, "demo")
    assert status == 2 and "the input" in line, line
    assert fingerprint(tmp_path) == before


def test_make_flights_never_writes_a_golden_bag_over_its_flight(tmp_path, monkeypatch, capsys,
                                                                no_ros_processes):
    from flutter_ros import make_flights

    flights = tmp_path / "flights"
    shutil.copytree(FLIGHT, flights / "climb")
    os.symlink(flights, tmp_path / "golden")          # the golden folder is the flight folder
    monkeypatch.setattr(make_flights, "FLIGHT_DIR", flights)
    monkeypatch.setattr(make_flights, "GOLDEN_DIR", tmp_path / "golden")
    before = fingerprint(flights)
    status = make_flights.main(["--golden", "climb"])
    line = one_line_error(capsys, "make_flights")
    assert status == 2 and "golden climb = " in line and "is the input" in line, line
    assert fingerprint(flights) == before


# -- values in messages are the values given ----------------------------------------------------

#: (argv, the words the error must contain): the value exactly as typed and the limits exactly.
VALUES = [
    (["flutter", str(TABLE), "--mach", "3.0000000001", "--density", "0.3"],
     "Mach = 3.0000000001 is outside the Q table range [1.2, 3.0]"),
    (["flutter", str(TABLE), "--mach", "1.1999999999", "--density", "0.3"],
     "Mach = 1.1999999999 is outside the Q table range [1.2, 3.0]"),
    (["flutter", str(TABLE), "--mach", "3.50", "--density", "0.3"], "Mach = 3.50 is outside"),
    (["vg", str(TABLE), "--mach", "3.0000000001", "--density", "0.3", "--csv", "{out}"],
     "Mach = 3.0000000001 is outside"),
    (["flutter", str(TABLE), "--mach", "2", "--density", "1e-400"], "density = 1e-400:"),
    (["flutter", str(TABLE), "--mach", "2", "--density", "0.3", "--damping", "1.00"],
     "structural_damping = 1.00:"),
    (["flutter", str(TABLE), "--mach", "2", "--density", "0.3", "--speed-range", "100.0", "50"],
     "speed_range = (100.0, 50):"),
    (["matched", str(TABLE), "--altitude", "1e5"], "altitude = 1e5 m:"),
    (["steady", str(WING), "--mach", "1.00000001"], "mach = 1.00000001: too close to 1"),
    (["steady", str(WING), "--mach", "1.0000"], "mach = 1.0000: the supersonic BEM needs M > 1"),
    (["aero", str(WING), "--mach", "2", "--k", "-0.0000001", "--motion", "plunge"],
     "reduced_frequency = -0.0000001:"),
    (["qtable", str(WING), "--mach", "2", "--k", "0.20", "0.1", "-o", "{out}"],
     "reduced_frequency[1] = 0.1 after 0.20:"),
    (["qtable", str(WING), "--mach", "1.00", "--k", "0", "0.1", "-o", "{out}"], "mach[0] = 1.00:"),
]


@pytest.mark.parametrize("argv, words", VALUES, ids=[" ".join(a[2:4]) + " " + w[:24] for a, w in VALUES])
def test_range_messages_quote_the_value_as_given(argv, words, tmp_path, capsys):
    argv = [a.replace("{out}", str(tmp_path / "out.x")) for a in argv]
    status = cli.main(argv)
    line = one_line_error(capsys, f"flutter-core {argv[0]}")
    assert status == 2 and words in line, line
