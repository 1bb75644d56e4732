"""CPU affinity and real-time priority of the monitor process (Linux; no ROS).

On a flight computer the monitor shares its cores with the telemetry bridge, the damping
identification and a recorder. Two options keep its period when the machine is busy
(docs/ROS.md, "Flight computer"):

- ``cpu_affinity`` (a CPU list as ``taskset`` and the kernel write it: ``"1"``, ``"0,2"``,
  ``"2-3"``; empty: any CPU) — every thread of the process, the DDS threads included, is
  pinned to those CPUs (``sched_setaffinity`` per thread: the call acts on one thread);
- ``realtime_priority`` (1–99; 0: off) — every thread of the process is put under
  ``SCHED_FIFO`` at that priority, where the process is permitted to (``CAP_SYS_NICE`` or an
  ``RLIMIT_RTPRIO`` of at least that priority); where it is not, the node says so and runs on
  under the normal scheduler.

Both act on the threads that exist when :func:`apply` is called (the node calls it once its
DDS entities exist and its table is warmed up, before it spins: the warm-up may compile for
half a minute, which a FIFO thread would do at the expense of everything else on its core).
"""
from __future__ import annotations

import os
from typing import Optional

__all__ = ["parse_cpu_list", "cpu_set", "apply", "thread_ids"]


def parse_cpu_list(text: str) -> set[int]:
    """The CPUs of a list ``"0,2-3"`` (empty: none). ValueError naming what is wrong."""
    cpus: set[int] = set()
    for part in (p.strip() for p in text.split(",")):
        if not part:
            if text.strip():
                raise ValueError(f"{text!r}: an empty element (write e.g. 0,2-3)")
            continue
        lo, sep, hi = part.partition("-")
        try:
            first, last = int(lo), int(hi) if sep else int(lo)
        except ValueError:
            raise ValueError(f"{text!r}: {part!r} is not a CPU number or range (e.g. 0,2-3)") \
                from None
        if first < 0 or last < first:
            raise ValueError(f"{text!r}: {part!r} is not a range of CPU numbers >= 0")
        cpus.update(range(first, last + 1))
    return cpus


def cpu_set(cpu_affinity: str) -> Optional[set[int]]:
    """The CPUs of ``cpu_affinity`` (None: empty, any CPU). ValueError for a list that does
    not parse or names no CPU of this machine."""
    if not cpu_affinity.strip():
        return None
    cpus = parse_cpu_list(cpu_affinity)
    count = os.cpu_count() or 1
    if not cpus & (os.sched_getaffinity(0) | set(range(count))):
        raise ValueError(f"{cpu_affinity!r}: names no CPU of this machine (0-{count - 1})")
    return cpus


def thread_ids() -> list[int]:
    """The ids of this process' threads (``/proc/self/task``)."""
    try:
        return sorted(int(t) for t in os.listdir("/proc/self/task"))
    except OSError:
        return [0]


def apply(cpu_affinity: str, realtime_priority: int) -> list[str]:
    """Apply the options to every thread of this process; return what was done or refused,
    one line each (for the node's log). ValueError for a CPU list that does not parse or
    names no CPU of this machine."""
    said: list[str] = []
    cpus = cpu_set(cpu_affinity)
    threads = thread_ids()
    if cpus is not None:
        done = _each(threads, lambda tid: os.sched_setaffinity(tid, cpus))
        said.append(f"cpu_affinity {cpu_affinity}: {done}")
    if realtime_priority > 0:
        param = os.sched_param(int(realtime_priority))
        done = _each(threads, lambda tid: os.sched_setscheduler(tid, os.SCHED_FIFO, param))
        said.append(f"realtime_priority {realtime_priority} (SCHED_FIFO): {done}")
    return said


def _each(threads: list[int], call) -> str:
    """Run ``call(tid)`` for every thread; a summary ("set on 9 threads" / refused why)."""
    ok, refused = 0, None
    for tid in threads:
        try:
            call(tid)
            ok += 1
        except ProcessLookupError:
            pass          # the thread ended meanwhile
        except OSError as exc:
            refused = exc
    if refused is not None and ok == 0:
        why = refused.strerror or str(refused)
        if isinstance(refused, PermissionError):
            why += ": not permitted to this process (SCHED_FIFO needs CAP_SYS_NICE or an " \
                   "RLIMIT_RTPRIO that allows the priority); left as it was"
        return f"refused ({why})"
    tail = f", refused on others ({refused.strerror or refused})" if refused else ""
    return f"set on {ok} thread{'s' if ok != 1 else ''}{tail}"

