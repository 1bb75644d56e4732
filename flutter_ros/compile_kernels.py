"""Compile the monitor's Numba kernels into the kernel cache (``make venv`` runs this).

A monitor whose kernels are not cached spends its first start compiling them (about 30 s
on a 2-core machine) before it subscribes. The cache is keyed on solver_core's sources
(:mod:`solver_core.numba_cache`), so compiling once here serves every later start of any
tree with the same sources — this checkout, a colcon install tree built from it.

    python -m flutter_ros.compile_kernels [--table T.npz] [--params-file monitor.yaml]

It does what a starting monitor does to a table (:meth:`TableSolver.warm_up`), with the
flutter method, structural damping and speed range of the monitor's params file (default
``config/monitor.yaml``) on the bundled table (default).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

__all__ = ["compile_monitor_kernels", "main"]


def _monitor_settings(params_file: Path) -> dict:
    """flutter_method, structural_damping and speed range (m/s, or None) of the monitor
    section of a ROS params file; ValueError naming the file and the field otherwise."""
    import yaml

    from flutter_ros.monitor_node import PARAMETERS
    from flutter_ros.params import ParameterValueError, check_value

    try:
        with open(params_file, encoding="utf-8") as fh:
            document = yaml.safe_load(fh) or {}
    except yaml.YAMLError as exc:
        raise ValueError(f"{params_file}: not YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(document, dict):
        raise ValueError(f"{params_file}: not a ROS params file (no mapping of node names)")
    specs = {spec.name: spec for spec in PARAMETERS}
    values = {name: spec.default for name, spec in specs.items()}
    for node, section in document.items():
        if str(node).rsplit("/", 1)[-1] in ("monitor", "**") and isinstance(section, dict):
            values.update(section.get("ros__parameters") or {})
    used = ("flutter_method", "structural_damping", "speed_min", "speed_max")
    try:
        method, damping, lo, hi = (check_value(specs[name], values[name], node_name="monitor",
                                               at_start=False) for name in used)
    except ParameterValueError as exc:
        raise ValueError(f"{params_file}: {exc}") from None
    return {"method": method, "structural_damping": float(damping),
            "speed_range": (float(lo), float(hi)) if hi > 0.0 else None}


def compile_monitor_kernels(table: Path, params_file: Path) -> float:
    """Load ``table`` and warm it up as the monitor would with ``params_file``; returns the
    wall time (s) it took (seconds when compiled, well under one when cached)."""
    from flutter_ros.table_solver import TableSolver

    start = time.monotonic()
    TableSolver(table, **_monitor_settings(params_file)).warm_up()
    return time.monotonic() - start


def main(argv=None) -> int:
    """Command line; exit status 2 with one line for a table or params file that will not do."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.processes import PACKAGE_ROOT
    from solver_core.errors import FlutterCoreError

    parser = argparse.ArgumentParser(prog="python -m flutter_ros.compile_kernels",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--table", type=Path, default=DEFAULT_TABLE,
                        help="Q table to warm up on (default: the bundled table)")
    parser.add_argument("--params-file", type=Path, default=PACKAGE_ROOT / "config" / "monitor.yaml",
                        help="monitor parameters to take method, damping, speed range from")
    args = parser.parse_args(argv)
    for option, value in (("--params-file", args.params_file), ("--table", args.table)):
        if not os.path.isfile(value):
            print(f"compile_kernels: error: {option} = '{value}': file not found", file=sys.stderr)
            return 2
    try:
        seconds = compile_monitor_kernels(args.table, args.params_file)
    except (FlutterCoreError, OSError, ValueError) as exc:
        print(f"compile_kernels: error: {exc}", file=sys.stderr)
        return 2
    import solver_core
    from solver_core.numba_cache import entry_directory, package_root

    print(f"compile_kernels: monitor kernels ready in {seconds:.1f} s, cache "
          f"{entry_directory(package_root(solver_core.__name__))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
