"""``python -m flutter_ros.compile_kernels`` (run by ``make venv``): the monitor's kernels
compiled ahead, so that a monitor start finds all of them in the cache."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from flutter_ros.processes import PACKAGE_ROOT


def run_compile(*args, env=None):
    return subprocess.run([sys.executable, "-m", "flutter_ros.compile_kernels", *map(str, args)],
                          capture_output=True, text=True, timeout=900, env=env,
                          cwd=PACKAGE_ROOT)


@pytest.mark.parametrize("content, words", [
    ("x: [\n", ("not YAML",)),
    ("/**/monitor:\n  ros__parameters:\n    structural_damping: high\n",
     ("structural_damping = 'high'", "finite number")),
    ("/**/monitor:\n  ros__parameters:\n    flutter_method: q\n",
     ("flutter_method = 'q'", "one of 'pk', 'k'")),
    ("- just a list\n", ("not a ROS params file",)),
])
def test_a_bad_params_file_is_one_line_and_exit_2(tmp_path, content, words):
    params = tmp_path / "monitor.yaml"
    params.write_text(content)
    out = run_compile("--params-file", params)
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("compile_kernels: error: ") and \
        str(params) in lines[0], out.stderr
    assert all(w in lines[0] for w in words), lines[0]


def test_a_missing_table_is_one_line_and_exit_2(tmp_path):
    out = run_compile("--table", tmp_path / "absent.npz")
    assert out.returncode == 2
    assert out.stderr.strip() == f"compile_kernels: error: --table = '{tmp_path / 'absent.npz'}': " \
                                 "file not found"


def _cache_files(directory):
    return {(p.relative_to(directory), p.stat().st_mtime_ns, p.stat().st_size)
            for p in directory.rglob("*") if p.is_file()}


@pytest.mark.slow
@pytest.mark.ros
def test_a_monitor_started_after_it_compiles_nothing(tmp_path, ros_node_factory, probe):
    """compile_kernels into an empty cache, then a monitor with config/monitor.yaml on the
    bundled table over the same cache answers samples (find, warm update, continuation)
    without writing a single cache file: everything it needed was compiled ahead."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from solver_core.flutter import standard_atmosphere

    cache = tmp_path / "numba"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    out = run_compile(env=env)
    assert out.returncode == 0, out.stderr
    before = _cache_files(cache)
    assert any(p.suffix == ".nbc" for p, _, _ in before)
    ros_node_factory("monitor", params_files=[PACKAGE_ROOT / "config/monitor.yaml"],
                     overrides={"table_path": str(DEFAULT_TABLE), "input_qos": "reliable",
                                "stale_timeout": 30.0}, env=env)
    probe.wait_for_monitor()
    for i, (mach, altitude) in enumerate(((1.8, 16000.0), (1.81, 16000.0), (2.2, 15000.0))):
        probe.send(mach, standard_atmosphere(altitude)[2], altitude)
        assert probe.wait_until(lambda: sum("sample" in v for _, v, _ in probe.statuses()) > i,
                                120.0), ros_node_factory.logs()
    answers = [v for _, v, _ in probe.statuses() if "sample" in v]
    assert len(answers) == 3 and all("margin" in v for v in answers), answers
    # Numba writes a kernel's cache files before the call returns, so before the answer
    assert _cache_files(cache) == before
