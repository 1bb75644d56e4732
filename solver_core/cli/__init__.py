"""The ``flutter-core`` command line (also ``python -m solver_core``).

Each subcommand is one module in :mod:`solver_core.cli.commands` defining

    COMMAND: str                       the subcommand name, e.g. ``"modes"``
    HELP: str                          one line for the subcommand list
    add_arguments(parser) -> None      its options (argparse)
    run(args) -> int                   the work; returns the exit status

and importing its heavy dependencies inside ``run`` so that ``--help`` stays fast. A
command that reads or writes files also declares them, and :func:`main` checks them all
before ``run`` starts (:func:`check_paths`):

    INPUTS: dict[str, str]             argument dest -> what it names ("wing file"): each
                                       must be a regular file (solver_core.input_paths); a
                                       list-valued argument names several
    OUTPUTS: tuple[str, ...]           argument dests of the files it writes (None: not
                                       asked for), each checked by solver_core.output_paths
                                       against every input and every other output
    OUTPUT_KINDS: dict[str, str]       (optional) dest -> solver_core.output_paths kind
                                       (FILE by default; BAG for a rosbag2 directory)
    implicit_inputs(args) -> list      (optional) files read that no argument names
    outputs(args) -> dict              (optional) label -> file written, in place of
                                       OUTPUTS where the files follow from the arguments

Errors a user can cause (:class:`solver_core.errors.FlutterCoreError`) are printed as
one line naming the field and value, with exit status 2, never as a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import json
import math
import pkgutil
import sys
from typing import Any, Sequence

from solver_core import __version__
from solver_core.errors import FlutterCoreError

__all__ = ["main", "build_parser", "emit_json", "to_jsonable", "real_argument", "check_mesh_counts"]


def _command_modules():
    from solver_core.cli import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            yield importlib.import_module(f"{commands.__name__}.{info.name}")


def real_argument(text: str):
    """argparse ``type=`` for a real-valued option: the number read exactly by
    :func:`solver_core.numtext.read_decimal` (``nan``, ``inf``, ``1e999``, ``1_0`` refused), a
    :class:`~solver_core.numtext.GivenNumber` that keeps the text, so a range check later quotes
    the value as the user typed it (``--mach 2.0000000001``, not a rounded 2)."""
    from solver_core.numtext import NumberTextError, read_decimal

    try:
        return read_decimal(text)
    except NumberTextError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None


def check_mesh_counts(option: str, counts, high: int) -> None:
    """Refuse mesh division counts (``--aero-mesh NC NS``) outside [1, ``high``], naming the
    option: the same bound the wing file's mesh has, so an override is no way around it
    (``--aero-mesh 100000 2`` of piston theory ran past the fuzz campaign's time limit)."""
    from solver_core.errors import InputError

    if counts is not None and not all(1 <= int(c) <= high for c in counts):
        raise InputError(f"{option} = {' '.join(str(c) for c in counts)}: both counts must be "
                         f"integers in [1, {high}]")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per command module."""
    parser = argparse.ArgumentParser(
        prog="flutter-core",
        description="Supersonic flutter analysis: structure, BEM and piston-theory "
        "aerodynamics, Q tables, K and p-k flutter solutions.",
    )
    parser.add_argument("--version", action="version", version=f"flutter-core {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in _command_modules():
        p = sub.add_parser(module.COMMAND, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run, _module=module)
    return parser


def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, complex numbers and non-finite floats for JSON.

    Complex numbers become ``[re, im]``; NaN and infinities become ``null`` (JSON has
    no representation for them and a consumer must not mistake them for numbers).
    """
    try:
        import numpy as np
    except ImportError:  # pragma: no cover - numpy is a hard dependency
        np = None
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if np is not None:
        if isinstance(value, np.ndarray):
            return to_jsonable(value.tolist())
        if isinstance(value, np.generic):
            value = value.item()
    if isinstance(value, complex):
        return [to_jsonable(value.real), to_jsonable(value.imag)]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def emit_json(obj: Any, stream=None) -> None:
    """Print ``obj`` as JSON on stdout (machine-readable result of ``--json``)."""
    stream = stream or sys.stdout
    json.dump(to_jsonable(obj), stream, indent=2, allow_nan=False)
    stream.write("\n")


def check_paths(args, module) -> None:
    """Check the files ``module`` declares for the parsed ``args`` (module docstring): every
    input is a regular file, every output may be written and is no input and no other
    output. Raises the InputError of the first that is not; called before any work starts."""
    from solver_core.input_paths import check_input
    from solver_core.output_paths import check_output

    inputs = []
    for dest, what in getattr(module, "INPUTS", {}).items():
        value = getattr(args, dest)
        for path in value if isinstance(value, (list, tuple)) else [value]:
            check_input(path, label=what)
            inputs.append(path)
    if hasattr(module, "implicit_inputs"):
        inputs += module.implicit_inputs(args)
    written: dict[str, str] = {}
    kinds = {"--" + dest.replace("_", "-"): kind
             for dest, kind in getattr(module, "OUTPUT_KINDS", {}).items()}
    if hasattr(module, "outputs"):
        declared = module.outputs(args)
    else:
        declared = {"--" + dest.replace("_", "-"): getattr(args, dest)
                    for dest in getattr(module, "OUTPUTS", ())}
    for label, value in declared.items():
        if value is not None:
            check_output(value, label=label, inputs=inputs, outputs=written,
                         **({"kind": kinds[label]} if label in kinds else {}))
            written[label] = value


def one_line(text: str) -> str:
    """``text`` with every character that is not printable (newlines, tabs, a vertical tab
    or NEL read from a damaged file) written as its escape, so that an error is one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``flutter-core`` with ``argv`` (default: sys.argv[1:]); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        check_paths(args, getattr(args, "_module", None))
        return int(args._run(args) or 0)
    except FlutterCoreError as exc:
        print(f"flutter-core {args.command}: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"flutter-core {args.command}: interrupted", file=sys.stderr)
        return 130
