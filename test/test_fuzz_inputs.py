"""Fuzz campaign of the command line (issue 15, section 6): the fast sample, and the harness.

The generators, the runner and the pool are bench/fuzz_*.py (shared with
bench/fuzz_inputs.py, the 100,000-case campaign; bench/ imports nothing from here, so this
file puts bench/ on sys.path). ``test_no_bad_outcome`` draws a fixed-seed sample of every
input kind (wing YAML, BDF deck, OUTPUT4, Q-table npz, output and input paths, command-line
arguments), runs it through ``solver_core.cli.main`` in two worker processes under a memory
cap and a time limit, one case of each kind also through ``python -m solver_core``, and
fails for any case whose outcome is not ``ok`` or ``clean_error``, listing them.

The other tests hold the harness to what it claims: each bad outcome class is detected
(a fake command line raising, warning, printing wrong numbers, overwriting its input,
sleeping, aborting), a worker killed by a case is replaced and its chunk resumed, the same
seed draws the same cases, and a reproducer saved is the case that ran.
"""
from __future__ import annotations

import json
import os
import sys
import time
import warnings
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))

from fuzz_case import Case, Node, load_reproducer, materialize, save_reproducer, snapshot, tree_changes  # noqa: E402
from fuzz_pool import Pool  # noqa: E402
from fuzz_run import BAD, GOOD  # noqa: E402
from fuzz_worker import KINDS, draw_cases, run_case  # noqa: E402

#: cases per kind of the fast sample, and its seed
SAMPLE = 150
SEED = 20261215
TIME_LIMIT = 10.0


@pytest.fixture(scope="module")
def sample():
    """{kind: [Result]} of the fast sample (one pool run for every kind)."""
    pool = Pool(workers=2, time_limit=TIME_LIMIT, memory_mb=1536, subprocess_every=SAMPLE)
    out = {kind: [] for kind in KINDS}
    for result in pool.run({kind: SAMPLE for kind in KINDS}, SEED):
        out[result.kind].append(result)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
def test_no_bad_outcome(sample, kind):
    results = sample[kind]
    assert len(results) == SAMPLE
    bad = [r for r in results if r.outcome in BAD or (r.sub_outcome or "ok") in BAD]
    lines = [f"{r.outcome if r.outcome in BAD else 'subprocess ' + r.sub_outcome}: "
             f"{r.case.label if r.case else '?'} -> {r.detail if r.outcome in BAD else r.sub_detail} "
             f"[{r.where}; flutter-core {' '.join(r.case.argv) if r.case else ''}]"[:400] for r in bad]
    assert not bad, f"{len(bad)} of {SAMPLE} {kind} cases:\n" + "\n".join(lines[:25])


@pytest.mark.slow
def test_the_sample_reaches_both_good_outcomes_and_a_real_interpreter(sample):
    """The generators are not all refused nor all accepted, and the subprocess runs happened."""
    for kind, results in sample.items():
        outcomes = {r.outcome for r in results}
        assert {"ok", "clean_error"} <= outcomes | set(BAD), (kind, outcomes)
        assert any(r.outcome == "ok" for r in results), kind
        assert any(r.outcome == "clean_error" or r.outcome in BAD for r in results), kind
        assert sum(r.sub_outcome is not None for r in results) == 1, kind


# --- the harness, with fake command lines ------------------------------------------------

def _modes_json(freqs):
    import math

    return json.dumps({"source": "x", "kind": "wing", "n_nodes": 9, "n_elements": 4,
                       "frequencies_hz": [None if not math.isfinite(f) else f for f in freqs],
                       "modal_mass_unit_peak_kg": [1.0] * len(freqs),
                       "mass_normalised_modal_mass": [1.0] * len(freqs),
                       "modal_stiffness": [(2 * math.pi * f) ** 2 for f in freqs]})


def fake_main(argv):
    """A command line whose behaviour is chosen by its second argument."""
    how = argv[1]
    if how == "ok":
        print(_modes_json([1.0, 2.0, 3.0]))
        return 0
    if how == "refuse":
        print("flutter-core modes: error: ../in/wing.yaml: planform.semispan = -1: must be > 0",
              file=sys.stderr)
        return 2
    if how == "raise":
        raise ValueError("boom")
    if how == "warn":
        warnings.warn("overflow encountered in multiply", RuntimeWarning)
        print("flutter-core modes: error: ../in/wing.yaml: bad", file=sys.stderr)
        return 2
    if how == "c_stderr":
        print(_modes_json([1.0, 2.0, 3.0]))
        os.write(2, b"noise from C\n")
        return 0
    if how == "nan":
        print(_modes_json([1.0, float("nan"), 3.0]))
        return 0
    if how == "descending":
        print(_modes_json([3.0, 2.0, 1.0]))
        return 0
    if how == "two_lines":
        print("flutter-core modes: error: ../in/wing.yaml: bad\nmore", file=sys.stderr)
        return 2
    if how == "no_name":
        print("flutter-core modes: error: something went wrong", file=sys.stderr)
        return 2
    if how == "status_1":
        return 1
    if how == "overwrite":
        Path("../in/wing.yaml").write_text("gone\n")
        print(_modes_json([1.0, 2.0, 3.0]))
        return 0
    if how == "stray":
        Path(".out.npz.tmp").write_text("left behind\n")
        return 2
    if how == "memory":
        import numpy as np

        np.ones(10 ** 14)
    raise AssertionError(how)


def _case(how, expect_error=""):
    return Case(kind="test", label=how, argv=["modes", how], check="modes", params={"n": 3},
                expect_error=expect_error,
                nodes=[Node("in/wing.yaml", data=b"name: x\n"),
                       Node("outside/victim", data=b"unrelated\n", input=False)])


@pytest.mark.parametrize("how, outcome", [
    ("ok", "ok"), ("refuse", "clean_error"), ("raise", "traceback"), ("warn", "warning_noise"),
    ("c_stderr", "warning_noise"), ("nan", "wrong_number"), ("descending", "wrong_number"),
    ("two_lines", "unclear_error"), ("no_name", "unclear_error"), ("status_1", "unclear_error"),
    ("overwrite", "destroyed_or_touched"), ("stray", "destroyed_or_touched"), ("memory", "resource"),
])
def test_each_outcome_is_recognised(tmp_path, how, outcome):
    result = run_case(_case(how), tmp_path / "case", fake_main)
    assert result["outcome"] == outcome, result
    assert not (tmp_path / "case").exists()


def test_an_accepted_input_that_breaks_a_rule_is_a_wrong_number(tmp_path):
    result = run_case(_case("ok", expect_error="planform.semispan = -1: must be > 0"), tmp_path / "c", fake_main)
    assert result["outcome"] == "wrong_number" and "semispan" in result["detail"]
    result = run_case(_case("refuse", expect_error="planform.semispan = -1: must be > 0"), tmp_path / "d",
                      fake_main)
    assert result["outcome"] == "clean_error"


def test_output_through_a_real_interpreter_is_judged_alike(tmp_path):
    """A real ``python -m solver_core`` run of a bad wing: a one-line error, exit 2."""
    case = Case(kind="test", label="semispan -1", argv=["modes", "../in/w.yaml", "--n", "3", "--json"],
                check="modes", params={"n": 3},
                nodes=[Node("in/w.yaml", data=b"name: w\nunits: SI\nplanform: {root_chord: 1.0, tip_chord: 1.0, "
                                              b"semispan: -1.0, leading_edge_sweep_deg: 0.0}\n")])
    from solver_core.cli import main

    result = run_case(case, tmp_path / "c", main, subprocess_check=True, time_limit=60,
                      memory_bytes=3 << 30)
    assert result["outcome"] == result["sub_outcome"] == "clean_error", result


def test_tree_changes_see_inputs_links_and_new_files(tmp_path):
    case = Case(kind="test", label="", argv=[], outputs=["link.npz"],
                nodes=[Node("in/a.op4", data=b"input\n"), Node("outside/v", data=b"v\n", input=False),
                       Node("work/link.npz", kind="symlink", target="../outside/v", input=False)])
    materialize(case, tmp_path)
    before = snapshot(tmp_path)
    (tmp_path / "outside" / "v").write_text("through the link: the output\n")
    assert tree_changes(case, before, snapshot(tmp_path)) == []
    (tmp_path / "in" / "a.op4").write_text("changed\n")
    (tmp_path / "work" / ".x.tmp").write_text("")
    changes = tree_changes(case, before, snapshot(tmp_path))
    assert changes == ["input in/a.op4: changed (size 6 -> 8, bytes, mtime)", "created work/.x.tmp"], changes


def test_the_same_seed_draws_the_same_cases():
    for kind in KINDS:
        runs = []
        for _ in range(2):
            cases = []
            draw_cases(kind, 1234, 8, lambda i, case: cases.append((case.label, case.argv,
                                                                    [n.path for n in case.nodes])))
            runs.append(cases)
        assert runs[0] == runs[1] and len(runs[0]) == 8, kind


def test_a_reproducer_is_the_case_that_ran(tmp_path):
    case = Case(kind="paths", label="fifo", argv=["modes", "../in/w.yaml", "-o", "f"], outputs=["f"],
                expect_error="x", params={"n": 2},
                nodes=[Node("in/w.yaml", data=b"\x00\xff"), Node("work/f", kind="fifo", input=False),
                       Node("in/big", data=b"h", pad=b"ab", repeat=3)])
    folder = save_reproducer(tmp_path / "traceback" / "paths-1", case, "traceback", "why", "log text")
    assert load_reproducer(folder) == case
    assert (folder / "files" / "in" / "w.yaml").read_bytes() == b"\x00\xff"
    assert "log text" in (folder / "README.txt").read_text()
    assert sorted(p.name for p in (tmp_path / "traceback").iterdir()) == ["paths-1"]
    materialize(case, tmp_path / "again")
    assert (tmp_path / "again" / "in" / "big").read_bytes() == b"hababab"


@pytest.mark.slow
def test_the_pool_survives_cases_that_end_their_worker():
    """Sleeping past the limit -> resource, abort -> crash, an unrelated file changed before
    the abort -> destroyed_or_touched (judged by the parent from the start snapshot); every
    case still gets one result, the pool restarts its workers."""
    pool = Pool(workers=2, time_limit=0.5, memory_mb=1536, entry=f"{__name__}:pool_fake_main", chunk_size=4)
    results = list(pool.run({"wing": 9}, seed=5))
    assert len(results) == 9
    by_command = {}
    for r in results:
        by_command.setdefault(r.case.argv[0], set()).add(r.outcome)
    assert by_command["modes"] == {"resource"}, by_command
    assert by_command["steady"] == {"crash", "destroyed_or_touched"}, by_command
    assert pool.restarts == sum(r.outcome in ("resource", "crash", "destroyed_or_touched") for r in results)


def pool_fake_main(argv):
    """Wing cases: ``modes`` sleeps past the time limit, ``steady`` aborts (after changing an
    unrelated file when its Mach number is 2.0)."""
    if argv[0] == "modes":
        time.sleep(120)
    if argv[argv.index("--mach") + 1] == "2.0":
        Path("../outside/stray").write_text("written before the crash\n")
    os.abort()


def test_good_and_bad_outcomes_partition_the_classes():
    assert set(GOOD) == {"ok", "clean_error"}
    assert set(BAD) == {"traceback", "warning_noise", "wrong_number", "unclear_error",
                        "destroyed_or_touched", "resource", "crash"}


def test_a_defect_is_counted_once_whatever_its_numbers_and_paths(tmp_path):
    from fuzz_pool import Result
    from fuzz_tally import Tally, signature

    a = signature("op4", "ValueError: array must not contain infs or NaNs [File \"x.py\", line 108] (seed 5, case 7)")
    b = signature("op4", "ValueError: array must not contain infs or NaNs [File \"x.py\", line 108] (seed 9, case 1)")
    c = signature("paths", "FileNotFoundError: '/tmp/fuzz-sandboxes-ab12/w0-1-2/work/nope/.out.npz.8b6jrj1l.tmp'")
    d = signature("paths", "FileNotFoundError: '/tmp/fuzz-sandboxes-zz99/w1-7-9/work/nope/.out.npz.x_y-abcd.tmp'")
    assert a == b and c == d and a != c
    tally = Tally(tmp_path, reproducers=1)
    for i, detail in enumerate(["KeyError: 3 (seed 1, case 1)", "KeyError: 4 (seed 1, case 2)", "TypeError: x"]):
        tally.add(Result(kind="npz", outcome="traceback", detail=detail, case=_case(f"c{i}"), seconds=0.1))
    tally.add(Result(kind="npz", outcome="ok", detail="", case=_case("fine"), seconds=0.1))
    assert tally.signatures["traceback"] == {"npz: KeyError: #": 2, "npz: TypeError: x": 1}
    assert [p.name for p in (tmp_path / "traceback").iterdir()] == ["npz-1"]   # one per class here
    assert tally.bad == 3 and tally.total == 4 and "2 distinct" in tally.report(["npz"])


def test_a_dropped_option_is_an_option_name_never_a_value():
    """Run 5 dropped the drawn Mach number "--1" as if it were an option, kept the rule it broke
    and reported exit 0 as a wrong number: only option names may be dropped."""
    from fuzz_args import droppable_options

    argv = ["qtable", "../in/wing.yaml", "--mach", "1.5", "--1", "--k", "-1e-9", "0.2", "--method",
            "piston", "--modes", "-0", "--quiet", "-o", "q.npz", "--aero-mesh", "2", "5", "--json"]
    assert [argv[i] for i in droppable_options(argv)] == ["--mach", "--k", "--modes", "-o",
                                                          "--aero-mesh"]
