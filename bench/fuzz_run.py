"""Run one fuzz case of ``flutter-core`` and say which outcome class it falls in.

In process (:func:`run_in_process`): ``solver_core.cli.main(argv)`` with the file
descriptors 1 and 2 sent to files (so output of C code is caught too), warnings recorded
under the interpreter's own filters (what a user would see printed), ``SystemExit`` caught;
any other exception escaping ``main`` is a traceback. Through a real interpreter
(:func:`run_subprocess`): ``python -m solver_core argv`` under the same memory cap and time
limit. :func:`classify` turns a run, the sandbox changes and the case's checker into one of
:data:`OUTCOMES`.
"""
from __future__ import annotations

import os
import re
import resource
import stat
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from fuzz_checks import CHECKERS, output_path

__all__ = ["OUTCOMES", "GOOD", "BAD", "RunResult", "run_in_process", "run_subprocess",
           "classify", "error_line_problem"]

#: Outcome classes, the good ones first. ``unclear_error``: a refusal (exit status not 0)
#: that is not one line naming a file or field (several lines, no name, an exit status
#: other than 2).
GOOD = ("ok", "clean_error")
BAD = ("traceback", "warning_noise", "wrong_number", "unclear_error", "destroyed_or_touched",
       "resource", "crash")
OUTCOMES = GOOD + BAD

#: exit status of ``flutter``, documented, when the solution could not be trusted
UNCONVERGED = 3
#: output kept of a run, bytes per stream
MAX_OUTPUT = 64 << 20
_WARNING_LINE = re.compile(r"\b[A-Z]\w*Warning\b[:)]")
_ERROR_LINE = re.compile(r"^flutter-core( [\w-]+)?: error: \S")


@dataclass
class RunResult:
    """What one run did: exit status (None when it never returned), the text on stdout and
    stderr, the warnings raised (category: message), the traceback of an exception that
    escaped ``main`` ("" when none), whether it ran out of memory, and its wall time."""

    code: int | None
    stdout: str = ""
    stderr: str = ""
    warnings: list = field(default_factory=list)
    exception: str = ""
    memory_error: bool = False
    seconds: float = 0.0


def _exit_code(value) -> int:
    if value is None:
        return 0
    if isinstance(value, int):
        return value
    print(value, file=sys.stderr)
    return 1


def run_in_process(argv, cwd: Path, entry) -> RunResult:
    """``entry(argv)`` (``solver_core.cli.main``) with ``cwd`` as working directory; what it
    writes to sys.stdout/sys.stderr and to the descriptors 1 and 2 is kept."""
    out_file, err_file = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    saved = os.dup(1), os.dup(2)
    streams = sys.stdout, sys.stderr
    here = os.getcwd()
    numpy = sys.modules.get("numpy")
    errstate = numpy.geterr() if numpy is not None else None
    result = RunResult(code=None)
    start = time.perf_counter()
    try:
        os.dup2(out_file.fileno(), 1)
        os.dup2(err_file.fileno(), 2)
        sys.stdout = open(os.dup(out_file.fileno()), "w", encoding="utf-8", errors="replace")
        sys.stderr = open(os.dup(err_file.fileno()), "w", encoding="utf-8", errors="replace")
        os.chdir(cwd)
        with warnings.catch_warnings(record=True) as caught:
            try:
                result.code = _exit_code(entry(list(argv)))
            except SystemExit as exc:
                result.code = _exit_code(exc.code)
            except MemoryError:
                result.memory_error = True
                result.exception = traceback.format_exc(limit=-8)
            except BaseException:       # noqa: BLE001 - every escape is a finding
                result.exception = traceback.format_exc(limit=-12)
        result.warnings = [f"{w.category.__name__}: {w.message}" for w in caught]
    finally:
        result.seconds = time.perf_counter() - start
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.close()
            except (OSError, ValueError):
                pass
        sys.stdout, sys.stderr = streams
        if errstate is not None:
            numpy.seterr(**errstate)         # a case must not change how the next one warns
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        os.chdir(here)
    for fh, name in ((out_file, "stdout"), (err_file, "stderr")):
        fh.seek(0)
        setattr(result, name, fh.read(MAX_OUTPUT).decode("utf-8", errors="replace"))
        fh.close()
    return result


def _limit_memory(max_bytes: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (max_bytes, max_bytes))
    return apply


def run_subprocess(argv, cwd: Path, time_limit: float, memory_bytes: int) -> RunResult:
    """``python -m solver_core argv`` in ``cwd`` under RLIMIT_AS ``memory_bytes``; killed
    after ``time_limit`` s (then ``code`` is None)."""
    start = time.perf_counter()
    import solver_core

    tree = str(Path(solver_core.__file__).resolve().parent.parent)
    env = dict(os.environ, PYTHONUNBUFFERED="1",
               PYTHONPATH=os.pathsep.join([tree] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    try:
        proc = subprocess.run([sys.executable, "-m", "solver_core", *argv], cwd=cwd, env=env,
                              capture_output=True, timeout=time_limit,
                              preexec_fn=_limit_memory(memory_bytes))
    except subprocess.TimeoutExpired as exc:
        return RunResult(code=None, stdout=(exc.stdout or b"").decode(errors="replace"),
                         stderr=(exc.stderr or b"").decode(errors="replace"),
                         seconds=time.perf_counter() - start)
    err = proc.stderr.decode(errors="replace")
    res = RunResult(code=proc.returncode, stdout=proc.stdout.decode(errors="replace"), stderr=err,
                    seconds=time.perf_counter() - start)
    if "Traceback (most recent call last)" in err:
        res.exception = err[-4000:]
        res.memory_error = bool(re.search(r"^MemoryError\b", err, re.M))
    res.warnings = [line.strip() for line in err.splitlines() if _WARNING_LINE.search(line)]
    return res


def _without_usage(lines: list) -> list:
    """stderr lines without argparse's usage block (``usage:`` and its indented lines)."""
    kept, in_usage = [], False
    for line in lines:
        if line.startswith("usage:"):
            in_usage = True
            continue
        if in_usage and line.startswith(" "):
            continue
        in_usage = False
        kept.append(line)
    return [line for line in kept if line.strip()]


def error_line_problem(case, stderr: str) -> str:
    """"" when ``stderr`` is a clean refusal: one line (besides argparse's usage block)
    ``flutter-core CMD: error: ...`` naming a file of the case (an empty name as ``''``), an
    option, or a field (``name = value``, a snake_case or dotted name, an indexed array);
    otherwise what is wrong with it."""
    lines = _without_usage(stderr.splitlines())
    if not lines:
        return "nothing on stderr"
    if len(lines) > 1:
        return f"{len(lines)} lines on stderr: {lines[0][:120]!r} ... {lines[-1][:120]!r}"
    line = lines[0]
    if not _ERROR_LINE.match(line):
        return f"not a 'flutter-core CMD: error:' line: {line[:200]!r}"
    message = line.split(": error: ", 1)[1]
    names = {os.path.basename(n.path) for n in case.nodes} | {
        os.path.basename(a.rstrip("/")) for a in case.argv if a and not a.startswith("-")}
    names.discard("")
    if "" in case.argv:
        names.add("''")                 # an empty argument is named as given
    if (any(name in message for name in names) or re.search(r"(^|[\s'\"(])--?[A-Za-z]", message)
            or re.search(r"\b\w+(\.\w+|\[[\d, ]+\])* = ", message) or "argument" in message
            or re.search(r"\b[A-Za-z]+_[A-Za-z0-9_]+\b|\b[a-z]+\.[a-z_]+\b", message)):
        return ""
    return f"names no file, option or field: {line[:200]!r}"


def classify(case, run: RunResult, changes: list, work: Path) -> tuple[str, str]:
    """(outcome, one-line detail) of ``run`` of ``case``; ``changes``: the sandbox changes
    other than the outputs (:func:`fuzz_case.tree_changes`); ``work``: the working folder
    (outputs are read from there by the checker)."""
    if changes:
        return "destroyed_or_touched", "; ".join(changes[:4])
    if run.memory_error:
        return "resource", "MemoryError under the memory cap: " + _last_line(run.exception)
    if run.code is None and not run.exception:
        return "resource", f"time limit ({run.seconds:.1f} s)"
    if run.exception:
        return "traceback", _last_line(run.exception)
    if run.code is not None and run.code < 0:
        return "crash", f"killed by signal {-run.code}"
    if "Traceback (most recent call last)" in run.stderr:
        return "traceback", _last_line(run.stderr)
    if run.warnings:
        return "warning_noise", run.warnings[0][:300]
    if run.code == 0 or (run.code == UNCONVERGED and case.check == "flutter"):
        if case.expect_error:
            return "wrong_number", f"exit {run.code} for an input that breaks: {case.expect_error}"
        problems = [f"exit {run.code} but the output {out!r} is not a regular file ({kind})"
                    for out, kind in ((o, _file_kind(output_path(work, o))) for o in case.outputs) if kind]
        problems = problems or CHECKERS[case.check](case, run, work)
        if problems:
            return "wrong_number", "; ".join(problems[:3])
        if run.stderr.strip():
            return "warning_noise", f"stderr of a successful run: {run.stderr.strip().splitlines()[0][:200]!r}"
        return "ok", ""
    if run.code == 2:
        problem = error_line_problem(case, run.stderr)
        if problem:
            return "unclear_error", problem
        return "clean_error", run.stderr.strip().splitlines()[-1][:300]
    return "unclear_error", f"exit status {run.code}: {run.stderr.strip()[-200:]!r}"


def _file_kind(path: Path) -> str:
    """"" for a regular file (links followed), else what it is."""
    try:
        mode = os.stat(path).st_mode
    except OSError as exc:
        return f"cannot be opened: {exc.strerror}"
    if stat.S_ISREG(mode):
        return ""
    return {stat.S_IFDIR: "a folder", stat.S_IFCHR: "a character device", stat.S_IFIFO: "a FIFO"}.get(
        stat.S_IFMT(mode), "not a regular file")


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    if not lines:
        return ""
    frames = [line.strip() for line in lines if line.strip().startswith("File ")]
    ours = [f for f in frames if "solver_core" in f]
    where = (ours or frames or [""])[-1]
    return (lines[-1][:240] + (f" [{where[:160]}]" if where else "")).strip()
