"""CPU lists and the affinity / SCHED_FIFO options of the monitor (issue 18; no ROS)."""
from __future__ import annotations

import os
import threading

import pytest

from flutter_ros import scheduling


@pytest.mark.parametrize("text,cpus", [("", set()), ("0", {0}), ("0,2", {0, 2}),
                                       ("1-3", {1, 2, 3}), (" 0 , 2-3 ", {0, 2, 3})])
def test_cpu_lists_as_taskset_writes_them(text, cpus):
    assert scheduling.parse_cpu_list(text) == cpus


@pytest.mark.parametrize("text", ["a", "1,,2", "3-1", "-1", "1-", "0.5"])
def test_bad_cpu_lists_are_refused_naming_the_list(text):
    with pytest.raises(ValueError, match="e.g. 0,2-3|range of CPU|empty element"):
        scheduling.parse_cpu_list(text)


def test_affinity_is_set_on_every_thread_of_the_process():
    """A helper thread started before apply() ends up on the same CPU set as the caller
    (sched_setaffinity acts on one thread: the DDS threads must be pinned too)."""
    if not hasattr(os, "sched_setaffinity"):
        pytest.skip("no sched_setaffinity")
    before = os.sched_getaffinity(0)
    cpu = min(before)
    seen, go = {}, threading.Event()

    def helper():
        go.wait(10)
        seen["cpus"] = os.sched_getaffinity(0)

    t = threading.Thread(target=helper)
    t.start()
    try:
        said = scheduling.apply(str(cpu), 0)
        go.set()
        t.join(10)
        assert seen["cpus"] == {cpu} and os.sched_getaffinity(0) == {cpu}
        assert said and said[0].startswith(f"cpu_affinity {cpu}: set on ")
    finally:
        go.set()
        for tid in scheduling.thread_ids():
            try:
                os.sched_setaffinity(tid, before)
            except OSError:
                pass


def test_a_cpu_list_naming_no_cpu_of_the_machine_is_refused():
    with pytest.raises(ValueError, match="names no CPU"):
        scheduling.apply(str((os.cpu_count() or 1) + 100), 0)


def test_nothing_asked_nothing_done():
    assert scheduling.apply("", 0) == []
