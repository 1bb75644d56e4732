"""A small pool of fuzz worker processes with a wall-time limit per case and restarts.

Workers are forked from a multiprocessing fork server that has imported the product and
run one small case of each command (:mod:`fuzz_warm`), so a restarted worker starts with
its kernels loaded. The parent hands out chunks of cases (a kind, a hypothesis seed, a
count), reads each case's ``start`` and ``done`` messages, and kills a worker whose case
runs past the time limit. A case that ends its worker (the time limit, a crash, a signal)
is an outcome of its own; the parent then judges the sandbox from the snapshot the worker
sent at the start, removes it, starts a new worker and resumes the chunk after that case.
"""
from __future__ import annotations

import hashlib
import multiprocessing
import multiprocessing.connection
import os
import shutil
import signal
import tempfile
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from fuzz_case import Case, snapshot, tree_changes
from fuzz_worker import SUBPROCESS_START

__all__ = ["Pool", "Result", "chunk_seed", "THREAD_VARIABLES"]

#: one thread per worker for every numerical library (2 workers on 2 cores)
THREAD_VARIABLES = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                    "NUMBA_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
#: seconds a worker may take to start (fork server start-up and warm-up included)
START_TIMEOUT = 300.0
#: cases after which a worker is replaced by a fresh one (bounds what state cases leave behind)
RECYCLE_AFTER = 2000
#: attempts at a chunk whose worker dies outside any case before it is given up
MAX_CHUNK_FAILURES = 3


@dataclass
class Result:
    """The outcome of one case; ``case`` is the case itself (for reproducers)."""

    kind: str
    outcome: str
    detail: str
    case: Case | None
    seconds: float
    log: str = ""
    sub_outcome: str | None = None
    sub_detail: str = ""
    where: str = ""              # "seed S, case I" of the chunk that drew it


def _quiet_resource_tracker() -> None:
    """Start multiprocessing's resource tracker (if not running) with its stderr on the null
    device. Numba's parallel backend makes a named semaphore in each worker that loads a
    parallel kernel; a worker killed at its time limit cannot unlink it, the tracker does at
    the end and would print a UserWarning about "leaked semaphore objects" for each."""
    from multiprocessing import resource_tracker

    if getattr(resource_tracker._resource_tracker, "_fd", None) is not None:
        return
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        resource_tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


def chunk_seed(seed: int, kind: str, number: int) -> int:
    """The hypothesis seed of chunk ``number`` of ``kind`` in a run with ``seed``."""
    return int(hashlib.sha256(f"{seed}/{kind}/{number}".encode()).hexdigest()[:8], 16)


class _Worker:
    def __init__(self, ctx, worker_id: int, config: dict):
        from fuzz_worker import worker_main

        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=worker_main, args=(child, worker_id, config), daemon=True)
        self.proc.start()
        child.close()
        self.chunk = None          # (chunk_id, kind, seed, count, skip, first)
        self.current = None        # (index, case, before, root, sub, started)
        self.deadline = float("inf")
        self.last_index = -1
        self.cases = 0
        self.killed_for_time = False
        if not self.conn.poll(START_TIMEOUT):
            self.kill()
            raise RuntimeError("fuzz worker did not start")
        self.conn.recv()

    def kill(self) -> None:
        if self.proc.is_alive():
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.join(10)
        self.conn.close()


class Pool:
    """``workers`` processes; each case limited to ``time_limit`` s of wall time and
    ``memory_mb`` MiB of address space; ``entry``: "module:function" run as the command
    line (``solver_core.cli:main``); every ``subprocess_every``-th case of a kind also runs
    through a real interpreter (0: none)."""

    def __init__(self, workers: int = 2, time_limit: float = 10.0, memory_mb: int = 1536,
                 entry: str = "solver_core.cli:main", subprocess_every: int = 0, chunk_size: int = 200,
                 sandbox_dir: str | None = None):
        self.workers, self.time_limit, self.chunk_size = workers, time_limit, chunk_size
        self.sandbox_dir = sandbox_dir
        self.config = {"memory_bytes": memory_mb << 20, "entry": entry, "time_limit": time_limit,
                       "subprocess_every": subprocess_every}
        self.restarts = 0

    def _context(self):
        _quiet_resource_tracker()
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["fuzz_warm"])
        return ctx

    def plan(self, counts: dict, seed: int) -> list:
        """Chunks (chunk_id, kind, seed, count, skip, first), kinds interleaved."""
        per_kind = {}
        for kind, n in counts.items():
            chunks, first = [], 0
            while first < n:
                size = min(self.chunk_size, n - first)
                chunks.append((kind, chunk_seed(seed, kind, len(chunks)), size, 0, first))
                first += size
            per_kind[kind] = chunks
        out = []
        while any(per_kind.values()):
            for kind in counts:
                if per_kind[kind]:
                    out.append((len(out),) + per_kind[kind].pop(0))
        return out

    def run(self, counts: dict, seed: int):
        """Yield a :class:`Result` for each of ``counts[kind]`` cases of every kind."""
        saved = {k: os.environ.get(k) for k in THREAD_VARIABLES}
        os.environ.update(THREAD_VARIABLES)
        sandboxes = tempfile.mkdtemp(prefix="fuzz-sandboxes-", dir=self.sandbox_dir)
        config = dict(self.config, sandboxes=sandboxes)
        ctx = self._context()
        pending = deque(self.plan(counts, seed))
        failures: dict = {}
        workers = []
        try:
            for i in range(self.workers):
                workers.append(_Worker(ctx, i, config))
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value
            while pending or any(w.chunk for w in workers):
                for w in workers:
                    if w.chunk is None and pending:
                        w.chunk = pending.popleft()
                        w.last_index = w.chunk[4] - 1
                        w.conn.send(w.chunk)
                now = time.monotonic()
                deadlines = [w.deadline for w in workers if w.current]
                timeout = max(0.0, min(deadlines) - now) if deadlines else 1.0
                ready = multiprocessing.connection.wait(
                    [w.conn for w in workers if w.chunk] + [w.proc.sentinel for w in workers if w.chunk],
                    timeout=min(timeout, 1.0))
                for slot, w in enumerate(workers):
                    if not w.chunk:
                        continue
                    dead = False
                    while not dead and w.conn.poll():
                        try:
                            message = w.conn.recv()
                        except (EOFError, OSError):
                            dead = True
                            break
                        yield from self._message(w, message, pending, failures)
                    if not dead and w.proc.sentinel in ready and not w.proc.is_alive():
                        dead = True
                    if not dead and w.current and time.monotonic() > w.deadline:
                        w.killed_for_time = True
                        w.kill()
                        dead = True
                    if dead:
                        yield from self._death(w, pending, failures)
                        workers[slot] = _Worker(ctx, slot, config)
                        self.restarts += 1
                    elif w.chunk is None and w.cases >= RECYCLE_AFTER:
                        w.conn.send(None)
                        w.proc.join(30)
                        w.kill()
                        workers[slot] = _Worker(ctx, slot, config)
        finally:
            for w in workers:
                try:
                    w.conn.send(None)
                except (OSError, ValueError):
                    pass
            for w in workers:
                w.proc.join(5)
                w.kill()
            shutil.rmtree(sandboxes, ignore_errors=True)

    def _message(self, w: _Worker, message, pending, failures):
        tag = message[0]
        if tag == "start":
            _, chunk_id, index, case, before, root, sub = message
            # a case may ask for more: a big model the product estimates to take longer
            own = max(self.time_limit, float(case.params.get("min_time_limit", 0.0)))
            limit = own + (own + SUBPROCESS_START + 10.0 if sub else 0.0)
            w.current = (index, case, before, root, sub, time.monotonic())
            w.deadline = time.monotonic() + limit
        elif tag == "done":
            _, chunk_id, index, result = message
            case = w.current[1] if w.current and w.current[0] == index else None
            w.current = None
            w.last_index = index
            w.cases += 1
            kind, seed = w.chunk[1], w.chunk[2]
            yield Result(kind=kind, case=case, where=f"seed {seed}, case {index}", **result)
        elif tag == "chunk":
            _, chunk_id, drawn = message
            _, kind, seed, count, skip, first = w.chunk
            if drawn < count:              # hypothesis drew fewer: draw the rest with another seed
                failures[chunk_id] = failures.get(chunk_id, 0) + 1
                if failures[chunk_id] <= MAX_CHUNK_FAILURES:
                    pending.appendleft((chunk_id, kind, seed + 7919 * failures[chunk_id], count - drawn, 0,
                                        first + drawn))
            w.chunk = None

    def _death(self, w: _Worker, pending, failures):
        """The worker ended: judge its case, resume its chunk after it."""
        code = w.proc.exitcode
        chunk_id, kind, seed, count, skip, first = w.chunk
        w.chunk = None
        if w.current:
            index, case, before, root, sub, started = w.current
            seconds = time.monotonic() - started
            changes = tree_changes(case, before, snapshot(Path(root))) if os.path.isdir(root) else []
            shutil.rmtree(root, ignore_errors=True)
            if changes:
                outcome, detail = "destroyed_or_touched", "; ".join(changes[:4])
            elif w.killed_for_time:
                outcome, detail = "resource", f"time limit: killed after {seconds:.1f} s"
            else:
                outcome, detail = "crash", (f"worker killed by signal {-code}" if code and code < 0
                                            else f"worker exited with status {code}")
            if w.killed_for_time and changes:
                detail = f"time limit, and {detail}"
            yield Result(kind=kind, outcome=outcome, detail=detail, case=case, seconds=seconds,
                         where=f"seed {seed}, case {index}")
            resume = index + 1
        else:
            failures[chunk_id] = failures.get(chunk_id, 0) + 1
            if failures[chunk_id] > MAX_CHUNK_FAILURES:
                raise RuntimeError(f"fuzz worker died {failures[chunk_id]} times outside a case in chunk "
                                   f"{chunk_id} ({kind}, seed {seed}): exit status {code}")
            resume = w.last_index + 1
        if resume < count:
            pending.appendleft((chunk_id, kind, seed, count, resume, first))
