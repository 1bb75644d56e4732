"""The worker process of the fuzz pool: draws cases with hypothesis and runs them in process.

A worker receives chunks ``(chunk id, kind, seed, count, skip, first)``. For a chunk it runs a
hypothesis ``@given`` of that kind's strategy with ``@seed(seed)``, generation only (no
shrinking, no database, no deadline), so the same chunk always draws the same cases
(:func:`draw_cases`); the first ``skip`` of them are drawn but not run (a chunk is resumed
that way after the case that killed its worker). For each case it sends ``start`` (the case, the sandbox and its
snapshot: what the parent needs if the case kills the worker) and then ``done`` with the
outcome. Limits are set once at the start: RLIMIT_AS (the memory cap), RLIMIT_FSIZE (a
writer cannot fill the disk; SIGXFSZ ignored so that an over-long write fails as an error),
no core files; the wall-time limit is the parent's (it kills the worker).
"""
from __future__ import annotations

import contextlib
import os
import resource
import shutil
import signal
import sys
import time
from pathlib import Path

import fuzz_args
import fuzz_bdf
import fuzz_npz
import fuzz_op4
import fuzz_paths
import fuzz_wing
from fuzz_case import materialize, resolve, snapshot, tree_changes
from fuzz_run import BAD, classify, run_in_process, run_subprocess

#: seconds a real interpreter is given beyond the time limit to start (imports, kernels)
SUBPROCESS_START = 30.0

__all__ = ["STRATEGIES", "KINDS", "worker_main", "run_case", "set_limits", "draw_cases"]

STRATEGIES = {"wing": fuzz_wing.wing_cases, "bdf": fuzz_bdf.bdf_cases, "op4": fuzz_op4.op4_cases,
              "npz": fuzz_npz.npz_cases, "paths": fuzz_paths.path_cases, "args": fuzz_args.arg_cases}
KINDS = tuple(STRATEGIES)
#: cases of one label and command run per chunk (see draw_cases), and examples drawn per case
REPEATS = 3
DRAWS_PER_CASE = 4
#: largest file a case may write (bytes)
FILE_SIZE_LIMIT = 512 << 20


def set_limits(memory_bytes: int) -> None:
    """The worker's (or a subprocess') resource limits: address space, file size, no core."""
    resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    resource.setrlimit(resource.RLIMIT_FSIZE, (FILE_SIZE_LIMIT, FILE_SIZE_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def draw_cases(kind: str, seed: int, count: int, each) -> int:
    """Call ``each(index, case)`` for ``count`` cases hypothesis draws for ``kind`` with
    ``seed`` (index 0, 1, ...); returns how many it called (fewer when hypothesis runs out).

    Hypothesis's generation phase follows every new example with up to five copies of it
    with parts duplicated (its "mutator", made to find bugs that need a value twice), which
    here are runs of near-copies: the same damage on other random wings. It is switched off
    while the chunk is drawn (:func:`_without_mutations`), and a case whose label (what was
    done to the valid input) and command already came ``REPEATS`` times in this chunk is
    drawn but not run; valid inputs (labels "valid ...", "bundled ...") may come a tenth of
    the chunk. Up to ``DRAWS_PER_CASE`` times ``count`` examples are drawn."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as fixed_seed

    called = [0]
    seen: dict = {}
    cap_valid = max(REPEATS, count // 10)

    @settings(max_examples=count * DRAWS_PER_CASE, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck), report_multiple_bugs=False)
    @fixed_seed(seed)
    @given(STRATEGIES[kind]())
    def chunk(case):
        if called[0] >= count:
            return
        key = (case.label, case.argv[0] if case.argv else "")
        seen[key] = seen.get(key, 0) + 1
        if seen[key] > (cap_valid if case.label.startswith(("valid", "bundled")) else REPEATS):
            return
        index = called[0]
        called[0] += 1
        each(index, case)

    with _without_mutations():
        chunk()
    return called[0]


@contextlib.contextmanager
def _without_mutations():
    """Hypothesis without the mutator of its generation phase, for the duration (it is an
    internal method of hypothesis 6.173, the version requirements.txt pins: where it is
    missing nothing is changed, the per-label cap of :func:`draw_cases` remains)."""
    from hypothesis.internal.conjecture import engine

    runner = getattr(engine, "ConjectureRunner", None)
    original = getattr(runner, "generate_mutations_from", None)
    if original is None:
        yield
        return
    runner.generate_mutations_from = lambda self, data: None
    try:
        yield
    finally:
        runner.generate_mutations_from = original


def run_case(case, root: Path, entry, *, subprocess_check: bool = False, time_limit: float = 60.0,
             memory_bytes: int = 0, on_start=None) -> dict:
    """Materialize ``case`` under ``root``, run it in process (and through a real interpreter
    when ``subprocess_check``, allowed ``SUBPROCESS_START`` s more to start), classify; the
    sandbox is removed afterwards. Returns
    {outcome, detail, seconds, log, sub_outcome, sub_detail}."""
    work = materialize(case, root)
    before = snapshot(root)
    if on_start is not None:
        on_start(before)
    argv = [resolve(a, root) for a in case.argv]
    run = run_in_process(argv, work, entry)
    changes = tree_changes(case, before, snapshot(root))
    outcome, detail = classify(case, run, changes, work)
    result = {"outcome": outcome, "detail": detail, "seconds": run.seconds, "log": "",
              "sub_outcome": None, "sub_detail": ""}
    if outcome in BAD:
        result["log"] = _log(run)
    shutil.rmtree(root, ignore_errors=True)
    if subprocess_check:
        work = materialize(case, root)
        before = snapshot(root)
        own = max(time_limit, float(case.params.get("min_time_limit", 0.0)))
        sub = run_subprocess(argv, work, own + SUBPROCESS_START, memory_bytes)
        changes = tree_changes(case, before, snapshot(root))
        result["sub_outcome"], result["sub_detail"] = classify(case, sub, changes, work)
        if result["sub_outcome"] in BAD:
            result["log"] += "\n--- through a real interpreter:\n" + _log(sub)
        shutil.rmtree(root, ignore_errors=True)
    return result


def _log(run) -> str:
    parts = [f"exit status: {run.code}, {run.seconds:.2f} s"]
    for name in ("stdout", "stderr", "exception"):
        text = getattr(run, name)
        if text.strip():
            parts.append(f"--- {name}:\n{text[-3000:]}")
    if run.warnings:
        parts.append("--- warnings:\n" + "\n".join(run.warnings[:10]))
    return "\n".join(parts)


def _entry(spec: str):
    module, _, name = spec.partition(":")
    return getattr(__import__(module, fromlist=[name]), name)


def worker_main(conn, worker_id: int, config: dict) -> None:
    """The loop of one worker process (multiprocessing target)."""
    set_limits(config["memory_bytes"])
    entry = _entry(config["entry"])
    sandboxes = Path(config["sandboxes"])
    every = config.get("subprocess_every", 0)
    serial = 0
    conn.send(("ready", os.getpid()))
    while True:
        message = conn.recv()
        if message is None:
            return
        chunk_id, kind, seed, count, skip, first = message

        def each(index, case):
            nonlocal serial
            if index < skip:
                return
            serial += 1
            root = sandboxes / f"w{worker_id}-{os.getpid()}-{serial}"
            sub = bool(every) and (first + index) % every == every - 1
            started = time.perf_counter()

            def on_start(before):
                conn.send(("start", chunk_id, index, case, before, str(root), sub))

            try:
                result = run_case(case, root, entry, subprocess_check=sub, time_limit=config["time_limit"],
                                  memory_bytes=config["memory_bytes"], on_start=on_start)
            except MemoryError:
                shutil.rmtree(root, ignore_errors=True)
                result = {"outcome": "resource", "detail": "MemoryError while setting up or judging the case",
                          "seconds": time.perf_counter() - started, "log": "", "sub_outcome": None,
                          "sub_detail": ""}
            conn.send(("done", chunk_id, index, result))

        drawn = draw_cases(kind, seed, count, each)
        conn.send(("chunk", chunk_id, drawn))
        sys.stdout.flush()
