"""Starting the nodes as separate processes with an isolated DDS environment.

Used by the demo, the flight generator, the benchmark and the tests. Discovery stays on
loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) in a chosen ``ROS_DOMAIN_ID``, so
nothing is sent on an external interface and parallel runs do not hear each other.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Mapping, Optional, Sequence

__all__ = ["ros_environment", "node_command", "start_node", "stop_node", "clean_shared_memory",
           "free_domain_id", "PACKAGE_ROOT"]

#: The source tree (config/, test/data/ live here).
PACKAGE_ROOT = Path(__file__).resolve().parent.parent


def free_domain_id(seed: Optional[int] = None) -> int:
    """A ROS_DOMAIN_ID in 1..100 derived from ``seed`` (default: this process id)."""
    return 1 + (os.getpid() if seed is None else seed) % 100


def ros_environment(domain_id: int, base: Optional[Mapping[str, str]] = None) -> dict[str, str]:
    """``base`` (default os.environ) with loopback-only discovery in ``domain_id``."""
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(int(domain_id))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env.pop("ROS_STATIC_PEERS", None)
    env["PYTHONUNBUFFERED"] = "1"
    return env


def node_command(node: str, params_files: Sequence[str | os.PathLike] = (),
                 overrides: Mapping[str, object] = (), executable: Optional[str] = None,
                 remaps: Mapping[str, str] = ()) -> list[str]:
    """Command line of node ``node`` ("monitor" or "precompute").

    ``executable`` is a path to an installed script (e.g. ``lib/flutter_ros/monitor`` of
    a colcon install tree); by default the module runs with this interpreter. ``remaps``
    become ``-r FROM:=TO`` rules (``{"__ns": "/left"}``, ``{"__node": "monitor_left"}``).
    """
    cmd = [executable] if executable else [sys.executable, "-m", f"flutter_ros.{node}_node"]
    cmd.append("--ros-args")
    for source, target in dict(remaps).items():
        cmd += ["-r", f"{source}:={target}"]
    for f in params_files:
        cmd += ["--params-file", str(f)]
    for name, value in dict(overrides).items():
        if isinstance(value, bool):
            value = str(value).lower()
        cmd += ["-p", f"{name}:={value}"]
    return cmd


def start_node(node: str, domain_id: int, params_files: Sequence[str | os.PathLike] = (),
               overrides: Mapping[str, object] = (), *, executable: Optional[str] = None,
               env: Optional[Mapping[str, str]] = None, log_path: Optional[str | os.PathLike] = None,
               remaps: Mapping[str, str] = ()) -> subprocess.Popen:
    """Start node ``node`` as a child process; its output goes to ``log_path`` (or DEVNULL)."""
    out = open(log_path, "wb") if log_path else subprocess.DEVNULL
    try:
        return subprocess.Popen(node_command(node, params_files, overrides, executable, remaps),
                                env=ros_environment(domain_id, env), stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
    finally:
        if log_path:
            out.close()


def stop_node(process: subprocess.Popen, timeout: float = 10.0) -> int:
    """SIGINT, then SIGKILL after ``timeout`` s; returns the exit status."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout)
    return process.returncode


def clean_shared_memory() -> None:
    """Remove Fast DDS shared-memory files left by killed processes (``fastdds shm clean``)."""
    fastdds = Path(sys.executable).parent / "fastdds"
    if fastdds.exists():
        subprocess.run([str(fastdds), "shm", "clean"], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=30, check=False)
