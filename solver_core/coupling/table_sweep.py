"""Q table sweeps on Dask (``dask.distributed``): the Mach rows of one or several wings as
tasks on a local cluster of worker processes or on an existing cluster.

The unit of work is one Mach number of one wing, all its reduced frequencies
(:class:`~.mach_rows.MachRowJob`): a worker computes exactly what the serial build
computes, so a table is the same (same content hash) whichever way it was built. Each
wing's job (aerodynamic model, modes at its points) is scattered to every worker once; a
worker that dies in the middle of a row has its task rerun on another by the scheduler
(Dask's own retry of tasks lost with their worker); a row that raises ends the whole sweep
with the wing, the Mach number and the worker's message, and no table is made.
"""
from __future__ import annotations

import contextlib
import math
import time
from typing import Callable, Optional, Sequence

from solver_core.errors import FlutterCoreError, InputError

__all__ = ["SweepError", "cluster", "sweep_rows", "table_rows", "check_cluster_options",
           "MAX_LOCAL_WORKERS"]

#: Most worker processes ``--workers`` may start on this machine (a local cluster).
MAX_LOCAL_WORKERS = 256

#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT_S = 20

#: progress(done_tasks, total_tasks, wing_label, mach, elapsed_s) after each row.
SweepProgress = Callable[[int, int, str, float, float], None]


class SweepError(FlutterCoreError):
    """A row of a sweep failed on a worker (message: wing, Mach number, worker's error), or
    the cluster could not be reached or started."""


def check_cluster_options(workers: Optional[int], scheduler: Optional[str],
                          prefix: str = "") -> None:
    """InputError for a bad ``workers`` (``--workers``: 1 … :data:`MAX_LOCAL_WORKERS`) or
    ``scheduler`` (``--scheduler``: an address ``PROTOCOL://HOST:PORT``), or both given."""
    w_name, s_name = (f"{prefix}workers", f"{prefix}scheduler") if prefix else (
        "--workers", "--scheduler")
    if workers is not None and scheduler:
        raise InputError(f"{w_name} = {workers} and {s_name} = {scheduler!r}: give one of them "
                         "(a local cluster of that many workers, or an existing cluster)")
    if workers is not None and not (isinstance(workers, int) and 1 <= workers <= MAX_LOCAL_WORKERS):
        raise InputError(f"{w_name} = {workers!r}: must be an integer between 1 and "
                         f"{MAX_LOCAL_WORKERS}")
    if scheduler:
        protocol, sep, rest = str(scheduler).partition("://")
        host, colon, port = rest.rpartition(":")
        if not (sep and protocol and colon and host and port.isdigit() and 0 < int(port) < 65536):
            raise InputError(f"{s_name} = {scheduler!r}: expected a scheduler address "
                             "PROTOCOL://HOST:PORT, e.g. tcp://10.0.0.5:8786")


@contextlib.contextmanager
def cluster(workers: Optional[int] = None, scheduler: Optional[str] = None):
    """A ``distributed.Client``: of a local cluster of ``workers`` processes (one thread
    each, no dashboard; stopped at the end), or connected to the scheduler at ``scheduler``
    (left running). SweepError when it cannot be started or reached."""
    check_cluster_options(workers, scheduler)
    import logging

    from distributed import Client, LocalCluster

    # The cluster's own log (worker start and stop, a lost worker, a failed task's
    # traceback) would bury the progress line and the one-line error: what matters of it
    # reaches the user as a SweepError.
    for name in ("distributed", "distributed.nanny", "distributed.scheduler",
                 "distributed.worker", "distributed.core", "distributed.client"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError) as exc:
            raise SweepError(f"--scheduler = {scheduler!r}: cannot connect within "
                             f"{CONNECT_TIMEOUT_S} s: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    try:
        local = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                             dashboard_address=None, silence_logs=logging.CRITICAL)
    except (OSError, RuntimeError, TimeoutError) as exc:
        raise SweepError(f"--workers = {workers}: the local cluster did not start: {exc}") from None
    try:
        with Client(local) as client:
            yield client
    finally:
        local.close()


def _compute_row(job, mach: float):
    """One Mach row on a worker (module level: the worker imports it by name)."""
    return job.row(mach)


def sweep_rows(client, jobs: Sequence, machs: Sequence[Sequence[float]],
               progress: Optional[SweepProgress] = None) -> list[list]:
    """The Mach rows of every wing: ``jobs[w]`` (a MachRowJob) at each Mach of
    ``machs[w]``, one task per (wing, Mach) on ``client``'s cluster, all submitted at once.
    Returns ``rows[w][i]`` in the order given. A failing task ends the sweep: the others
    are cancelled and SweepError names the wing, the Mach number and the worker's error."""
    from distributed import as_completed

    import uuid

    start = time.perf_counter()
    sweep_id = uuid.uuid4().hex[:12]
    scattered = [client.scatter(job, broadcast=True, hash=False) for job in jobs]
    where: dict = {}
    futures = []
    for w, (job, row_machs) in enumerate(zip(jobs, machs)):
        for i, m in enumerate(row_machs):
            future = client.submit(_compute_row, scattered[w], float(m),
                                   key=f"qtable-row-{sweep_id}-{w}-{i}")
            where[future.key] = (w, i, float(m))
            futures.append(future)
    rows: list[list] = [[None] * len(row_machs) for row_machs in machs]
    done = 0
    try:
        for future in as_completed(futures):
            w, i, m = where[future.key]
            if future.status == "error":
                exc = future.exception()
                raise SweepError(_failure(jobs[w].label, m, exc)) from None
            if future.status != "finished":
                raise SweepError(_failure(jobs[w].label, m, f"task {future.status}"))
            rows[w][i] = future.result()
            future.release()
            done += 1
            if progress is not None:
                progress(done, len(futures), jobs[w].label, m, time.perf_counter() - start)
    finally:
        for future in futures:
            if not future.done():
                future.cancel()
        for item in scattered:
            item.release()
    return rows


def table_rows(plans: Sequence, *, workers: Optional[int] = None,
               scheduler: Optional[str] = None, point_progress=None,
               row_progress: Optional[SweepProgress] = None,
               announce: Optional[Callable[[str], None]] = None,
               start: Optional[float] = None) -> list[list]:
    """The Mach rows of every :class:`~.table_builder.TableBuild` in ``plans``: one after
    the other in this process without ``workers`` or ``scheduler`` (``point_progress`` after
    each (M, k) point, elapsed from ``start``), else on Dask (:func:`cluster`,
    :func:`sweep_rows`; ``row_progress`` after each row, ``announce("<n> Mach rows on
    <where>")`` once the cluster is up). ``rows[p][i]`` in the order given."""
    if workers is None and not scheduler:
        return [plan.serial_rows(point_progress, start) for plan in plans]
    with cluster(workers, scheduler) as client:
        if announce is not None:
            where = (f"{workers} local worker processes" if workers
                     else f"the cluster of {scheduler}")
            announce(f"{sum(plan.mach.size for plan in plans)} Mach rows on {where}")
        return sweep_rows(client, [plan.job for plan in plans], [plan.mach for plan in plans],
                          progress=row_progress)


def _failure(label: str, mach: float, exc) -> str:
    from solver_core.cli import one_line

    what = exc if isinstance(exc, str) else (
        str(exc) if isinstance(exc, FlutterCoreError) else f"{type(exc).__name__}: {exc}")
    mach_text = repr(mach) if math.isfinite(mach) else str(mach)
    return one_line(f"wing {label or '(unnamed)'}, Mach {mach_text}: failed on a worker: {what}")
