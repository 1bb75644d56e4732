"""Build the interface package ``flutter_ros_msgs`` into a Python prefix (``make venv``).

    python -m flutter_ros.build_msgs [--prefix PREFIX] [--build-dir DIR]

The package (``msgs/flutter_ros_msgs``: ament_cmake, ``rosidl_generate_interfaces``)
builds from the ROS 2 Jazzy PyPI wheels alone, with the machine's cmake and C/C++
compiler, after one repair of the wheels: their exported CMake files name the Python and
numpy include folders of the container they were built in (``/opt/python/cp311-cp311/…``),
on which CMake stops. :func:`fix_wheel_cmake` rewrites those two folders in
``PREFIX/share/**/*.cmake`` to this interpreter's (``sysconfig``'s include path,
``numpy.get_include()``), each file atomically; a file already repaired is left alone, so
running it again changes nothing. :func:`build` then configures, builds and installs the
package into PREFIX (default: this interpreter's ``sys.prefix``, i.e. the venv), where the
wheels' start-up hook finds its libraries: nothing to set at run time.

A colcon install tree builds the same package from the same sources (``colcon build
--base-paths . msgs``, docs/ROS.md); that needs the repaired venv as well.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

__all__ = ["MSGS_SOURCE", "fix_wheel_cmake", "build", "main"]

#: The interface package's source folder.
MSGS_SOURCE = Path(__file__).resolve().parent.parent / "msgs" / "flutter_ros_msgs"

#: Include folders the wheels' CMake files name (their build container's Python 3.11).
_WHEEL_PYTHON_INCLUDE = "/opt/python/cp311-cp311/include/python3.11"
_WHEEL_NUMPY_INCLUDE = "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"


def _replacements() -> dict[str, str]:
    import numpy

    return {_WHEEL_NUMPY_INCLUDE: numpy.get_include(),
            _WHEEL_PYTHON_INCLUDE: sysconfig.get_paths()["include"]}


def fix_wheel_cmake(prefix: str | os.PathLike) -> list[Path]:
    """Rewrite the wheels' build-container include folders in ``prefix/share/**/*.cmake``
    to this interpreter's; returns the files changed (none on a second run)."""
    changed = []
    pairs = _replacements()
    for path in sorted(Path(prefix, "share").glob("**/*.cmake")):
        text = path.read_text(encoding="utf-8", errors="surrogateescape")
        if "/opt/python/" not in text:
            continue
        new = text
        for old, replacement in pairs.items():
            new = new.replace(old, replacement)
        if new == text:
            continue
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8", errors="surrogateescape") as fh:
                fh.write(new)
            os.chmod(tmp, path.stat().st_mode & 0o7777)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        changed.append(path)
    return changed


def _missing_headers() -> list[str]:
    pairs = _replacements()
    return [f"{what} ({folder})" for what, folder in
            (("the Python headers", pairs[_WHEEL_PYTHON_INCLUDE]),
             ("numpy's headers", pairs[_WHEEL_NUMPY_INCLUDE]))
            if not Path(folder).is_dir()]


def build(prefix: str | os.PathLike, build_dir: str | os.PathLike, *, jobs: int = 2,
          log=print) -> dict[str, float]:
    """Configure, build and install ``flutter_ros_msgs`` into ``prefix``; returns the
    seconds each step took. Raises RuntimeError naming the step whose command failed."""
    prefix, build_dir = Path(prefix).resolve(), Path(build_dir).resolve()
    missing = _missing_headers()
    if missing:
        raise RuntimeError("cannot build flutter_ros_msgs: missing " + " and ".join(missing)
                           + " (Debian: apt-get install python3-dev)")
    fixed = fix_wheel_cmake(prefix)
    if fixed:
        log(f"build_msgs: repaired the include folders in {len(fixed)} CMake file(s) of the wheels")
    env = dict(os.environ)
    env["CMAKE_PREFIX_PATH"] = os.pathsep.join(
        [str(prefix)] + [p for p in env.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p])
    steps = {
        "configure": ["cmake", "-S", str(MSGS_SOURCE), "-B", str(build_dir),
                      f"-DCMAKE_INSTALL_PREFIX={prefix}", f"-DCMAKE_PREFIX_PATH={prefix}",
                      f"-DPython3_EXECUTABLE={sys.executable}", "-DBUILD_TESTING=OFF"],
        "build": ["cmake", "--build", str(build_dir), "--parallel", str(jobs)],
        "install": ["cmake", "--install", str(build_dir)],
    }
    seconds = {}
    for step, cmd in steps.items():
        start = time.monotonic()
        run = subprocess.run(cmd, env=env, capture_output=True, text=True)
        seconds[step] = time.monotonic() - start
        if run.returncode != 0:
            tail = "\n".join((run.stdout + run.stderr).strip().splitlines()[-40:])
            raise RuntimeError(f"flutter_ros_msgs {step} failed ({' '.join(cmd)}):\n{tail}")
    log("build_msgs: flutter_ros_msgs built into " + str(prefix) + " ("
        + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()) + ")")
    return seconds


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m flutter_ros.build_msgs",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--prefix", default=sys.prefix,
                        help="install prefix (default: this interpreter's, the venv)")
    parser.add_argument("--build-dir", default=None,
                        help="cmake build folder (default: PREFIX/build/flutter_ros_msgs)")
    args = parser.parse_args(argv)
    build_dir = args.build_dir or Path(args.prefix) / "build" / "flutter_ros_msgs"
    try:
        build(args.prefix, build_dir)
    except (RuntimeError, OSError) as exc:
        print(f"build_msgs: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
